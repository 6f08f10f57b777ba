"""A sweep's results: the table of every run, the grouped summary, plots.

``results.csv`` has one row per run: ``id``, ``label``, the run's
parameters, its localizer keys (by their names), ``status`` (``ok`` or the
error), ``wall_s`` (the run's own process), and every scalar of the
evaluate JSON (nested objects flattened with dots: ``translation_2d.mean``,
``replay.recoveries``; lists left out). ``summary.csv``/``summary.md``
group the successful runs as the spec's ``report.group_by`` says and give
each ``report.metrics`` entry's mean, spread (std), min and max over the
rest (the seeds); ``plots/`` has, per metric, the metric against each swept
parameter (a line per group of the others) and the error distributions.
"""

import math
import os

from .spec import PARAMS

# Keys of the evaluate JSON that echo the run's parameters: they are the
# parameter columns already.
_ECHOED = {"world", "route", "map", "sensors", "backend", "seed", "init_offset", "config",
           "preset", "set", "speed_mps", "imu_noise_rad", "odometry_error", "settle_s", "start",
           "start_pose", "kidnap_rules"}


def _flatten(obj, prefix, row):
    for k, v in obj.items():
        name = prefix + k
        if isinstance(v, dict):
            _flatten(v, name + ".", row)
        elif isinstance(v, (list, tuple)):
            continue
        else:
            row[name] = v


def _param_text(v):
    if isinstance(v, (list, tuple)):
        return ",".join(f"{x:g}" if isinstance(x, float) else str(x) for x in v)
    return v


def rows(records):
    """The table's rows (dicts), one per record."""
    out = []
    for rec in records:
        row = {"id": rec["id"], "label": rec.get("label", "")}
        params = rec["params"]
        for k in [k for k in PARAMS if k in params] + [k for k in params if k not in PARAMS]:
            row[k] = _param_text(params[k])
        for k, v in rec.get("keys", {}).items():
            row[k if k not in row else "key." + k] = v
        row["status"] = rec.get("status", "error: no status")
        row["wall_s"] = rec.get("wall_s")
        metrics = rec.get("metrics") or {}
        flat = {}
        _flatten({k: v for k, v in metrics.items() if k not in _ECHOED}, "", flat)
        for k, v in flat.items():
            row[k if k not in row else "metric." + k] = v
        out.append(row)
    return out


def write_table(records, out):
    """``out/results.csv`` (and ``results.parquet`` when pyarrow is there)
    from the records; returns the DataFrame."""
    import pandas as pd
    table = pd.DataFrame(rows(records))
    table.to_csv(os.path.join(out, "results.csv"), index=False)
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        pass
    else:
        table.to_parquet(os.path.join(out, "results.parquet"), index=False)
    return table


def _groups(table, group_by):
    if not group_by:
        return [((), table)]
    by = group_by[0] if len(group_by) == 1 else list(group_by)
    return [(k if isinstance(k, tuple) else (k,), g)
            for k, g in table.groupby(by, sort=False, dropna=False)]


def summarise(table, group_by, metrics):
    """Per group: n ok, n failed, and each metric's mean, std, min, max over
    the ok runs. Raises ValueError when no run succeeded or a metric is in
    no run's results."""
    import pandas as pd
    if table.empty or "status" not in table:
        raise ValueError("no run has a result: nothing to summarise")
    ok = table[table["status"] == "ok"]
    if ok.empty:
        raise ValueError(f"none of the {len(table)} runs succeeded: nothing to summarise "
                         "(their errors are in results.csv's status column)")
    missing = [m for m in metrics if m not in ok.columns]
    if missing:
        raise ValueError("report.metrics: " + ", ".join(missing) + " is in no run's evaluate "
                         "JSON (columns: " + ", ".join(c for c in ok.columns) + ")")
    out = []
    for key, g in _groups(table, group_by):
        row = dict(zip(group_by, key))
        good = g[g["status"] == "ok"]
        row["runs"] = len(good)
        row["failed"] = len(g) - len(good)
        for m in metrics:
            values = pd.to_numeric(good[m], errors="coerce").dropna()
            row[m + ".mean"] = values.mean() if len(values) else math.nan
            row[m + ".std"] = values.std(ddof=1) if len(values) > 1 else math.nan
            row[m + ".min"] = values.min() if len(values) else math.nan
            row[m + ".max"] = values.max() if len(values) else math.nan
        out.append(row)
    return pd.DataFrame(out)


def _cell(v, digits=4):
    if isinstance(v, float):
        return "—" if math.isnan(v) else f"{v:.{digits}g}"
    return str(v)


def markdown(summary, group_by, metrics):
    """The summary as a Markdown table: mean ± std [min, max] per metric."""
    head = list(group_by) + ["runs", "failed"] + metrics
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for _, r in summary.iterrows():
        cells = [_cell(r[g]) for g in group_by] + [str(r["runs"]), str(r["failed"])]
        for m in metrics:
            mean, std = r[m + ".mean"], r[m + ".std"]
            text = _cell(mean)
            if not math.isnan(std):
                text += f" ± {_cell(std, 2)}"
            if r["runs"] > 1:
                text += f" [{_cell(r[m + '.min'])}, {_cell(r[m + '.max'])}]"
            cells.append(text)
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_summary(table, spec, out, log):
    """``summary.csv`` and ``summary.md``; None (and a message) when there
    is nothing to summarise."""
    try:
        summary = summarise(table, spec.group_by, spec.metrics)
    except ValueError as e:
        log(f"no summary: {e}")
        return None
    summary.to_csv(os.path.join(out, "summary.csv"), index=False)
    with open(os.path.join(out, "summary.md"), "w", encoding="utf-8") as f:
        f.write(f"# Sweep {spec.name}\n\n{len(table)} runs, grouped by "
                f"{', '.join(spec.group_by) or '(nothing)'}: mean ± std [min, max] over the "
                "rest.\n\n")
        f.write(markdown(summary, spec.group_by, spec.metrics))
    log(f"wrote {os.path.join(out, 'results.csv')} and summary.md:\n"
        + markdown(summary, spec.group_by, spec.metrics))
    return summary


def _numeric(series):
    import pandas as pd
    values = pd.to_numeric(series, errors="coerce")
    return values if values.notna().all() else None


def write_plots(table, spec, out, log):
    """Per metric: against each swept parameter (a line per group of the
    other group_by parameters, mean and std over the rest); and the metrics'
    distributions per group (box plots). PNGs under ``out/plots``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    folder = os.path.join(out, "plots")
    os.makedirs(folder, exist_ok=True)
    ok = table[table["status"] == "ok"]
    written = []
    for param in [p for p in spec.swept if p != "seed" and p in ok.columns]:
        others = [g for g in spec.group_by if g != param]
        x_num = _numeric(ok[param])
        for metric in spec.metrics:
            fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
            for key, g in _groups(ok, others):
                stats = g.groupby(param, sort=True)[metric].agg(["mean", "std"])
                if x_num is not None:
                    xs = list(stats.index.astype(float))
                else:
                    xs = [str(v) for v in stats.index]
                label = ", ".join(f"{k}={v}" for k, v in zip(others, key)) or None
                ax.errorbar(xs, stats["mean"], yerr=stats["std"].fillna(0.0), marker="o",
                            capsize=3, label=label)
            ax.set_xlabel(param)
            ax.set_ylabel(metric)
            ax.set_title(f"{spec.name}: {metric} against {param}", fontsize=10)
            ax.grid(alpha=0.3)
            if others:
                ax.legend(fontsize=7)
            fig.tight_layout()
            path = os.path.join(folder, f"{metric}_vs_{param}.png")
            fig.savefig(path)
            plt.close(fig)
            written.append(path)
    dist = [m for m in spec.metrics if _numeric(ok[m]) is not None]
    if dist:
        groups = _groups(ok, spec.group_by)
        fig, axes = plt.subplots(1, len(dist), figsize=(max(4.0, 1.2 * len(groups)) * len(dist)
                                                         / max(1, len(dist) // 2), 4.2), dpi=110,
                                 squeeze=False)
        for ax, metric in zip(axes[0], dist):
            data = [list(g[metric].astype(float)) for _, g in groups]
            labels = ["\n".join(str(v) for v in key) or "all" for key, _ in groups]
            ax.boxplot(data, labels=labels)
            ax.set_title(metric, fontsize=9)
            ax.tick_params(axis="x", labelsize=7)
            ax.grid(alpha=0.3)
        fig.suptitle(f"{spec.name}: distributions over runs, by "
                     f"{', '.join(spec.group_by) or 'nothing'}", fontsize=10)
        fig.tight_layout()
        path = os.path.join(folder, "distributions.png")
        fig.savefig(path)
        plt.close(fig)
        written.append(path)
    log(f"wrote {len(written)} plots under {folder}")
    return written
