// incline's report page: draws the data the CLI embedded (window.INCLINE)
// - the trajectory over the map (wheel to zoom, drag to pan, hover for the
// time and error), the timelines (uPlot), the phase timings and the config.
// When everything is drawn, <body data-rendered="true"> (the tests wait for it).
"use strict";

(function () {
  const D = window.INCLINE;
  const $ = (id) => document.getElementById(id);
  const fmt = (v, digits) => (v === null || v === undefined || Number.isNaN(v) ? "-" : Number(v).toFixed(digits));

  // ---- summary table --------------------------------------------------------
  function summaryTable() {
    const rows = D.facts.map(([k, v]) => `<tr><th>${k}</th><td>${v}</td></tr>`).join("");
    $("facts").innerHTML = rows;
  }

  // ---- the map as an image --------------------------------------------------
  /// Cell classes: 0 unknown (grey), 1 occupied (black), 2..255 traversable,
  /// coloured from blue (low) to yellow (high).
  function mapImage() {
    const g = D.grid;
    if (!g) return null;
    const cells = Uint8Array.from(atob(g.cells), (c) => c.charCodeAt(0));
    const canvas = document.createElement("canvas");
    canvas.width = g.width;
    canvas.height = g.height;
    const ctx = canvas.getContext("2d");
    const img = ctx.createImageData(g.width, g.height);
    for (let row = 0; row < g.height; ++row) {
      for (let col = 0; col < g.width; ++col) {
        const v = cells[row * g.width + col];
        // Row 0 is the lowest y: the image's bottom row.
        const p = 4 * ((g.height - 1 - row) * g.width + col);
        let rgb;
        if (v === 0) rgb = [205, 205, 205];
        else if (v === 1) rgb = [20, 20, 20];
        else {
          const s = (v - 2) / 253;
          rgb = [Math.round(40 + 215 * s), Math.round(90 + 140 * s), Math.round(200 - 150 * s)];
        }
        img.data[p] = rgb[0];
        img.data[p + 1] = rgb[1];
        img.data[p + 2] = rgb[2];
        img.data[p + 3] = 255;
      }
    }
    ctx.putImageData(img, 0, 0);
    return canvas;
  }

  // ---- the trajectory view --------------------------------------------------
  function trajectoryView() {
    const canvas = $("trajectory");
    const tip = $("tip");
    const ctx = canvas.getContext("2d");
    const est = D.estimate;
    const truth = D.truth;
    const background = mapImage();
    if (!truth) $("legend-truth").style.display = "none";
    // The world box: the map's, else the paths'.
    let lo = [Infinity, Infinity];
    let hi = [-Infinity, -Infinity];
    const grow = (xs, ys) => {
      for (let i = 0; i < xs.length; ++i) {
        lo = [Math.min(lo[0], xs[i]), Math.min(lo[1], ys[i])];
        hi = [Math.max(hi[0], xs[i]), Math.max(hi[1], ys[i])];
      }
    };
    grow(est.x, est.y);
    if (truth) grow(truth.x, truth.y);
    // A margin of half the paths' size: the walls they saw are in view.
    const pad = 0.5 * Math.max(hi[0] - lo[0], hi[1] - lo[1], 1);
    lo = [lo[0] - pad, lo[1] - pad];
    hi = [hi[0] + pad, hi[1] + pad];
    // view: world x, y at the canvas centre and pixels per metre.
    const view = {
      cx: 0.5 * (lo[0] + hi[0]),
      cy: 0.5 * (lo[1] + hi[1]),
      scale: Math.min(canvas.width / (hi[0] - lo[0]), canvas.height / (hi[1] - lo[1])),
    };
    const toPx = (x, y) => [canvas.width / 2 + (x - view.cx) * view.scale, canvas.height / 2 - (y - view.cy) * view.scale];
    const toWorld = (px, py) => [view.cx + (px - canvas.width / 2) / view.scale, view.cy - (py - canvas.height / 2) / view.scale];
    let hover = -1;

    function path(xs, ys, colour, width) {
      ctx.strokeStyle = colour;
      ctx.lineWidth = width;
      ctx.beginPath();
      for (let i = 0; i < xs.length; ++i) {
        const [px, py] = toPx(xs[i], ys[i]);
        if (i === 0) ctx.moveTo(px, py);
        else ctx.lineTo(px, py);
      }
      ctx.stroke();
    }

    function draw() {
      ctx.fillStyle = "#fff";
      ctx.fillRect(0, 0, canvas.width, canvas.height);
      if (background) {
        const g = D.grid;
        const [x0, y1] = toPx(g.origin_x, g.origin_y + g.height * g.cell);
        ctx.imageSmoothingEnabled = false;
        ctx.drawImage(background, x0, y1, g.width * g.cell * view.scale, g.height * g.cell * view.scale);
      }
      if (truth) path(truth.x, truth.y, "#1a9850", 2);
      path(est.x, est.y, "#d7301f", 1.5);
      if (hover >= 0) {
        const [px, py] = toPx(est.x[hover], est.y[hover]);
        ctx.fillStyle = "#d7301f";
        ctx.beginPath();
        ctx.arc(px, py, 5, 0, 2 * Math.PI);
        ctx.fill();
      }
      // Scale bar: a round length near 100 px.
      const metres = Math.pow(10, Math.floor(Math.log10(100 / view.scale)));
      const bar = [1, 2, 5].map((k) => k * metres).filter((m) => m * view.scale <= 160).pop() || metres;
      ctx.fillStyle = "#000";
      ctx.fillRect(12, canvas.height - 18, bar * view.scale, 4);
      ctx.font = "12px sans-serif";
      ctx.fillText(`${bar} m`, 12, canvas.height - 24);
    }

    /// The estimate's error at time t (the nearest scored sample).
    function errorAt(t) {
      const e = D.errors;
      if (!e || e.t.length === 0) return null;
      let a = 0;
      let b = e.t.length - 1;
      while (b - a > 1) {
        const m = (a + b) >> 1;
        if (e.t[m] < t) a = m;
        else b = m;
      }
      const i = Math.abs(e.t[a] - t) <= Math.abs(e.t[b] - t) ? a : b;
      return Math.abs(e.t[i] - t) < 0.5 ? e.translation[i] : null;
    }

    canvas.addEventListener("wheel", (ev) => {
      ev.preventDefault();
      const [wx, wy] = toWorld(ev.offsetX, ev.offsetY);
      const f = ev.deltaY < 0 ? 1.25 : 0.8;
      view.scale *= f;
      // Keep the point under the cursor where it is.
      view.cx = wx - (ev.offsetX - canvas.width / 2) / view.scale;
      view.cy = wy + (ev.offsetY - canvas.height / 2) / view.scale;
      draw();
    });
    let drag = null;
    canvas.addEventListener("mousedown", (ev) => (drag = [ev.offsetX, ev.offsetY]));
    window.addEventListener("mouseup", () => (drag = null));
    canvas.addEventListener("mousemove", (ev) => {
      if (drag) {
        view.cx -= (ev.offsetX - drag[0]) / view.scale;
        view.cy += (ev.offsetY - drag[1]) / view.scale;
        drag = [ev.offsetX, ev.offsetY];
        draw();
        return;
      }
      // The nearest estimate within 12 px.
      let best = -1;
      let bestD = 144;
      for (let i = 0; i < est.x.length; ++i) {
        const [px, py] = toPx(est.x[i], est.y[i]);
        const d = (px - ev.offsetX) ** 2 + (py - ev.offsetY) ** 2;
        if (d < bestD) {
          bestD = d;
          best = i;
        }
      }
      hover = best;
      if (best >= 0) {
        const err = errorAt(est.t[best]);
        tip.style.display = "block";
        tip.style.left = `${ev.offsetX + 14}px`;
        tip.style.top = `${ev.offsetY + 14}px`;
        tip.textContent = `t ${fmt(est.t[best], 2)} s  x ${fmt(est.x[best], 2)}  y ${fmt(est.y[best], 2)}` +
          (err === null ? "" : `  error ${fmt(err, 3)} m`) + `  quality ${fmt(est.quality[best], 2)}`;
      } else {
        tip.style.display = "none";
      }
      draw();
    });
    canvas.addEventListener("mouseleave", () => {
      hover = -1;
      tip.style.display = "none";
      draw();
    });
    draw();
  }

  // ---- timelines -----------------------------------------------------------
  function timeline(id, title, t, series, extra) {
    const el = $(id);
    const width = Math.min(1100, el.parentElement.clientWidth || 900);
    const opts = {
      title,
      width,
      height: 220,
      scales: { x: { time: false } },
      axes: [{ label: "data time (s)" }, {}],
      series: [{ label: "t", value: (u, v) => fmt(v, 2) }].concat(series),
      ...(extra || {}),
    };
    return new uPlot(opts, [t].concat(series.map((s) => s.data)), el);
  }

  function timelines() {
    const s = D.estimate;
    if (D.errors && D.errors.t.length > 0) {
      timeline("chart-error", "error against the truth", D.errors.t, [
        { label: "translation (m)", stroke: "#d7301f", data: D.errors.translation, value: (u, v) => fmt(v, 3) },
        { label: "yaw (rad)", stroke: "#4575b4", data: D.errors.yaw, value: (u, v) => fmt(v, 4) },
      ]);
    } else {
      $("chart-error").textContent = "No ground truth in this run: no error to show.";
    }
    const flat = (v) => s.t.map(() => v);
    timeline("chart-quality", "quality (hit fraction) and its thresholds", s.t, [
      { label: "quality", stroke: "#1a9850", data: s.quality, value: (u, v) => fmt(v, 3) },
      { label: "low", stroke: "#d73027", dash: [6, 4], data: flat(D.thresholds.low), value: (u, v) => fmt(v, 2) },
      { label: "good", stroke: "#4575b4", dash: [6, 4], data: flat(D.thresholds.good), value: (u, v) => fmt(v, 2) },
    ]);
    timeline("chart-trace", "covariance trace", s.t, [
      { label: "trace", stroke: "#762a83", data: s.trace, value: (u, v) => fmt(v, 5) },
    ]);
    timeline("chart-cost", "correction time and particles", s.t, [
      { label: "correction (ms)", stroke: "#e08214", data: s.correct_ms, value: (u, v) => fmt(v, 2) },
      { label: "particles", stroke: "#542788", data: s.particles, scale: "n", value: (u, v) => fmt(v, 0) },
    ], { axes: [{ label: "data time (s)" }, { label: "ms" }, { side: 1, scale: "n", label: "particles" }] });
  }

  function phases() {
    $("phases").innerHTML = D.phases.map(([k, v]) => `<tr><th>${k}</th><td>${v}</td></tr>`).join("");
  }

  summaryTable();
  trajectoryView();
  timelines();
  phases();
  $("config").textContent = D.config;
  $("summary-json").textContent = JSON.stringify(D.summary, null, 2);
  document.body.dataset.rendered = "true";
})();
