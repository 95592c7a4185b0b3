// haac plot: time series on a canvas, no dependency (the monitor's live view and trace.html).
"use strict";
(function (root) {
  const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"];

  function niceStep(span, n) {
    const raw = span / Math.max(1, n);
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    const m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
  }

  function fmt(v, step) {
    const d = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    return Math.abs(v) < step / 2 ? "0" : v.toFixed(Math.min(d, 6));
  }

  // One chart: series of (t, v) arrays drawn against x in [x0, x1], y auto-scaled.
  class Plot {
    constructor(canvas, opts) {
      this.canvas = canvas;
      this.opts = Object.assign({xlabel: "t, s", title: "", gap: Infinity}, opts || {});
      this.series = [];  // {name, color, t: [], v: []}
      this.marks = [];   // vertical lines: {x, color}
      this.xrange = null;
      this.frames = 0;
    }

    add(name, t, v) {
      const s = {name: name, color: COLORS[this.series.length % COLORS.length], t: t || [], v: v || []};
      this.series.push(s);
      return s;
    }

    get(name) { return this.series.find(s => s.name === name); }

    // keep only points with t >= tmin
    trim(tmin) {
      for (const s of this.series) {
        let i = 0;
        while (i < s.t.length && s.t[i] < tmin) i++;
        if (i > 0) { s.t.splice(0, i); s.v.splice(0, i); }
      }
    }

    extent() {
      let x0 = Infinity, x1 = -Infinity;
      for (const s of this.series) {
        if (s.t.length) { x0 = Math.min(x0, s.t[0]); x1 = Math.max(x1, s.t[s.t.length - 1]); }
      }
      return [x0, x1];
    }

    draw() {
      const c = this.canvas, dpr = root.devicePixelRatio || 1;
      const w = c.clientWidth || c.width, h = c.clientHeight || c.height;
      if (c.width !== Math.round(w * dpr)) { c.width = Math.round(w * dpr); c.height = Math.round(h * dpr); }
      const g = c.getContext("2d");
      g.setTransform(dpr, 0, 0, dpr, 0, 0);
      g.clearRect(0, 0, w, h);
      g.fillStyle = "#fff"; g.fillRect(0, 0, w, h);
      const L = 62, R = 10, T = 22, B = 30, pw = w - L - R, ph = h - T - B;
      let [x0, x1] = this.xrange || this.extent();
      if (!isFinite(x0)) { x0 = 0; x1 = 1; }
      if (x1 <= x0) x1 = x0 + 1;
      let y0 = Infinity, y1 = -Infinity;
      for (const s of this.series) {
        for (let i = 0; i < s.t.length; i++) {
          if (s.t[i] < x0 || s.t[i] > x1) continue;
          const v = s.v[i];
          if (v < y0) y0 = v;
          if (v > y1) y1 = v;
        }
      }
      if (!isFinite(y0)) { y0 = -1; y1 = 1; }
      if (y1 - y0 < 1e-12 * Math.max(1, Math.abs(y0))) { y0 -= 0.5 * (Math.abs(y0) || 1); y1 += 0.5 * (Math.abs(y1) || 1); }
      const pad = 0.05 * (y1 - y0); y0 -= pad; y1 += pad;
      const X = x => L + (x - x0) / (x1 - x0) * pw, Y = y => T + (y1 - y) / (y1 - y0) * ph;
      g.font = "11px sans-serif"; g.lineWidth = 1;
      // grid and ticks
      g.strokeStyle = "#e4e4e4"; g.fillStyle = "#444";
      const xs = niceStep(x1 - x0, 6), ys = niceStep(y1 - y0, 5);
      g.textAlign = "center"; g.textBaseline = "top";
      for (let x = Math.ceil(x0 / xs) * xs; x <= x1; x += xs) {
        g.beginPath(); g.moveTo(X(x), T); g.lineTo(X(x), T + ph); g.stroke();
        g.fillText(fmt(x, xs), X(x), T + ph + 4);
      }
      g.textAlign = "right"; g.textBaseline = "middle";
      for (let y = Math.ceil(y0 / ys) * ys; y <= y1; y += ys) {
        g.beginPath(); g.moveTo(L, Y(y)); g.lineTo(L + pw, Y(y)); g.stroke();
        g.fillText(fmt(y, ys), L - 4, Y(y));
      }
      g.strokeStyle = "#888"; g.strokeRect(L, T, pw, ph);
      g.textAlign = "right"; g.textBaseline = "bottom";
      g.fillText(this.opts.xlabel, L + pw, h - 1);
      // lines: at most two points (min and max) per pixel column
      g.save(); g.beginPath(); g.rect(L, T, pw, ph); g.clip();
      for (const s of this.series) {
        g.strokeStyle = s.color; g.lineWidth = 1.4; g.beginPath();
        // a gap in time longer than opts.gap breaks the line
        let col = -1, lo = 0, hi = 0, started = false, prev = -Infinity;
        const flush = () => {
          if (col < 0) return;
          if (!started) { g.moveTo(col, Y(lo)); started = true; } else g.lineTo(col, Y(lo));
          if (hi !== lo) g.lineTo(col, Y(hi));
        };
        for (let i = 0; i < s.t.length; i++) {
          const t = s.t[i];
          if (t < x0 || t > x1) continue;
          const px = Math.round(X(t)), v = s.v[i];
          if (t - prev > this.opts.gap) { flush(); col = -1; started = false; }
          prev = t;
          if (px !== col) { flush(); col = px; lo = hi = v; } else { lo = Math.min(lo, v); hi = Math.max(hi, v); }
        }
        flush();
        g.stroke();
      }
      for (const m of this.marks) {
        g.strokeStyle = m.color || "#d00"; g.setLineDash([5, 4]); g.beginPath();
        g.moveTo(X(m.x), T); g.lineTo(X(m.x), T + ph); g.stroke(); g.setLineDash([]);
      }
      g.restore();
      // legend
      g.textAlign = "left"; g.textBaseline = "middle";
      let lx = L;
      if (this.opts.title) { g.fillStyle = "#222"; g.fillText(this.opts.title, lx, 10); lx += g.measureText(this.opts.title).width + 14; }
      for (const s of this.series) {
        g.fillStyle = s.color; g.fillRect(lx, 6, 14, 4);
        g.fillStyle = "#222"; g.fillText(s.name, lx + 18, 9);
        lx += 26 + g.measureText(s.name).width;
      }
      this.frames++;
    }
  }

  root.HaacPlot = Plot;
})(typeof window !== "undefined" ? window : this);
