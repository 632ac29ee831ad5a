"use strict";
// Live plots as Fig. 4.19-4.21: task errors (equality-based) or values (set-based) over the
// last ``window`` seconds, green background where the task is enabled, pink where disabled,
// black lines at the activation thresholds.
class TaskPlot {
  constructor(parent, key, title, unit, options = {}) {
    this.key = key; this.title = title; this.unit = unit;
    this.window = options.window || 60;
    this.canvas = document.createElement("canvas");
    this.canvas.width = options.width || 440; this.canvas.height = options.height || 68;
    this.canvas.id = `plot-${key}`;
    parent.appendChild(this.canvas);
    this.t = []; this.values = []; this.enabled = []; this.thresholds = [];
    this.colors = ["#1565c0", "#c62828", "#2e7d32"];
  }
  push(t, values, enabled, thresholds) {
    this.t.push(t); this.values.push(values); this.enabled.push(enabled);
    if (thresholds) this.thresholds = thresholds.filter(v => v !== null);
    while (this.t.length && this.t[0] < t - this.window) { this.t.shift(); this.values.shift(); this.enabled.shift(); }
  }
  draw() {
    const ctx = this.canvas.getContext("2d"), w = this.canvas.width, h = this.canvas.height;
    const left = 34, top = 12, pw = w - left - 4, ph = h - top - 12;
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, w, h);
    if (!this.t.length) return;
    const t1 = this.t[this.t.length - 1], t0 = Math.max(t1 - this.window, 0);
    const span = Math.max(t1 - t0, 1e-3);
    let lo = Infinity, hi = -Infinity;
    this.values.forEach(v => v.forEach(x => { if (x !== null) { lo = Math.min(lo, x); hi = Math.max(hi, x); } }));
    this.thresholds.forEach(x => { lo = Math.min(lo, x); hi = Math.max(hi, x); });
    if (!isFinite(lo)) { lo = -1; hi = 1; }
    if (hi - lo < 1e-6) { lo -= 0.5; hi += 0.5; }
    const pad = 0.08 * (hi - lo); lo -= pad; hi += pad;
    const X = t => left + pw * (t - t0) / span, Y = v => top + ph * (hi - v) / (hi - lo);
    for (let k = 0; k < this.t.length; k++) {
      const a = X(this.t[k]), b = k + 1 < this.t.length ? X(this.t[k + 1]) : left + pw;
      ctx.fillStyle = this.enabled[k] ? "#d3efd3" : "#f6d5e0";
      ctx.fillRect(a, top, Math.max(b - a, 1), ph);
    }
    ctx.strokeStyle = "#000"; ctx.lineWidth = 1;
    this.thresholds.forEach(v => { ctx.beginPath(); ctx.moveTo(left, Y(v)); ctx.lineTo(left + pw, Y(v)); ctx.stroke(); });
    const dims = this.values[0].length;
    for (let d = 0; d < dims; d++) {
      ctx.strokeStyle = this.colors[d % this.colors.length]; ctx.lineWidth = 1.3; ctx.beginPath();
      let pen = false;
      for (let k = 0; k < this.t.length; k++) {
        const v = this.values[k][d];
        if (v === null) { pen = false; continue; }
        if (pen) ctx.lineTo(X(this.t[k]), Y(v)); else ctx.moveTo(X(this.t[k]), Y(v));
        pen = true;
      }
      ctx.stroke();
    }
    ctx.fillStyle = "#222"; ctx.font = "10px sans-serif";
    const last = this.values[this.values.length - 1].map(v => v === null ? "—" : v.toFixed(3)).join(", ");
    ctx.fillText(`${this.title} [${this.unit}]  ${last}`, left, 9);
    ctx.fillText(hi.toPrecision(3), 1, top + 8); ctx.fillText(lo.toPrecision(3), 1, top + ph);
    ctx.fillText(`${t0.toFixed(0)} s`, left, h - 1); ctx.fillText(`${t1.toFixed(0)} s`, left + pw - 30, h - 1);
    ctx.strokeStyle = "#999"; ctx.strokeRect(left, top, pw, ph);
  }
}
