"""python3 -m incline.sweep SPEC.yaml --out DIR [--scheduler ADDR | --workers N]

Exit status: 0 when every run succeeded, 1 when some failed (their errors
are in DIR/results.csv's status column), 2 for a bad spec or arguments,
130 when interrupted (rerun the same command to finish).
"""

import argparse
import sys

from . import SpecError, _spec, pending, report, run
from .tasks import evaluate_command


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python3 -m incline.sweep",
        description="Runs a grid of incline evaluate runs on Dask (a local cluster by default), "
                    "resumable: a rerun skips what is done.")
    parser.add_argument("spec", help="the sweep spec (YAML)")
    parser.add_argument("--out", required=True, help="results folder (runs/, results.csv, ...)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", help="a running dask-scheduler, tcp://HOST:PORT")
    where.add_argument("--workers", type=int,
                       help="local cluster of N single-threaded workers (default: one per core)")
    parser.add_argument("--map-cache", help="folder of built maps (default: OUT/maps)")
    parser.add_argument("--list", action="store_true",
                        help="print the runs still to do and their commands; run nothing")
    parser.add_argument("--report-only", action="store_true",
                        help="rewrite the table, summary and plots from OUT; run nothing")
    parser.add_argument("--quiet", action="store_true", help="no progress")
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        parser.error("--workers must be >= 1")
    try:
        spec = _spec(args.spec)
    except SpecError as e:
        print(f"incline.sweep: error: {e}", file=sys.stderr)
        return 2
    if args.list:
        todo = pending(spec, args.out)
        print(f"{spec.name}: {len(spec.runs)} runs, {len(todo)} to do, {len(spec.maps)} maps")
        for r in todo:
            cmd = evaluate_command("incline", r, f"<map {r['map']}>", spec.run_settings, "OUT")
            print(r["id"], " ".join(cmd[1:]))
        return 0
    if args.report_only:
        return 0 if report(spec, args.out) is not None else 1
    try:
        table = run(spec, args.out, scheduler=args.scheduler, workers=args.workers,
                    map_cache=args.map_cache, quiet=args.quiet)
    except KeyboardInterrupt:
        return 130
    except (OSError, ImportError) as e:
        print(f"incline.sweep: error: {e}", file=sys.stderr)
        return 2
    failed = int((table["status"] != "ok").sum()) if len(table) else 0
    if failed:
        print(f"incline.sweep: {failed} of {len(table)} runs failed (status in "
              f"{args.out}/results.csv)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
