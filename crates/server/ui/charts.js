// Small canvas charts: the MQE of both maps over examples with lap boundaries, and per-lap
// bars. Each keeps its data; `data-points` on the canvas says how many points it draws.

const SENSOR = "#7048e8", ACTION = "#0c8599", GRID = "#d7d9de", INK = "#6b7280";

function setup(canvas) {
  const ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.font = "11px system-ui, sans-serif";
  return ctx;
}

export class MqeChart {
  constructor(canvas) { this.canvas = canvas; this.reset(); }
  reset() { this.points = []; this.boundaries = []; this.draw(); }
  add(p, sensor, action) { this.points.push([p, sensor, action]); }
  boundary(examples, lap) { this.boundaries.push([examples, lap]); }
  draw() {
    const c = this.canvas, ctx = setup(c);
    const L = 40, R = 8, T = 16, B = 20, w = c.width - L - R, h = c.height - T - B;
    const n = Math.max(10, this.points.length);
    const ymax = Math.max(0.02, ...this.points.map((q) => Math.max(q[1], q[2]))) * 1.1;
    const X = (p) => L + (p / n) * w, Y = (v) => T + h - (v / ymax) * h;
    ctx.strokeStyle = GRID; ctx.fillStyle = INK;
    ctx.strokeRect(L, T, w, h);
    for (let i = 0; i <= 2; i++) {
      const v = (ymax * i) / 2;
      ctx.fillText(v.toFixed(3), 2, Y(v) + 4);
    }
    ctx.fillText("examples →", L + w - 62, c.height - 5);
    ctx.setLineDash([3, 3]);
    for (const [e, lap] of this.boundaries) {
      ctx.beginPath(); ctx.moveTo(X(e), T); ctx.lineTo(X(e), T + h); ctx.stroke();
      ctx.fillText(`${lap}`, X(e) + 2, T + 10);
    }
    ctx.setLineDash([]);
    for (const [col, k, name, yoff] of [[SENSOR, 1, "sensor map", 0], [ACTION, 2, "action map", 1]]) {
      ctx.strokeStyle = col; ctx.lineWidth = 1.5; ctx.beginPath();
      this.points.forEach((q, i) => (i ? ctx.lineTo(X(q[0]), Y(q[k])) : ctx.moveTo(X(q[0]), Y(q[k]))));
      ctx.stroke();
      ctx.fillStyle = col; ctx.fillText(name, L + 6 + yoff * 80, T - 4);
    }
    ctx.lineWidth = 1;
    c.dataset.points = String(this.points.length);
  }
}

export class LapBars {
  /// `series`: [[name, colour], …]; one bar per series and lap; `least`: the smallest top
  /// of the scale (1 for counts, so that a lap of zeros does not fill the chart).
  constructor(canvas, series, least) { this.canvas = canvas; this.series = series; this.least = least; this.reset(); }
  reset() { this.laps = []; this.draw(); }
  set(lap, values) { this.laps[lap] = values; this.draw(); }
  draw() {
    const c = this.canvas, ctx = setup(c);
    const L = 30, R = 4, T = 14, B = 18, w = c.width - L - R, h = c.height - T - B;
    const laps = this.laps.map((v, i) => [i, v]).filter(([, v]) => v);
    const ymax = Math.max(this.least, ...laps.flatMap(([, v]) => v)) * 1.1;
    ctx.strokeStyle = GRID; ctx.fillStyle = INK;
    ctx.strokeRect(L, T, w, h);
    if (laps.length) ctx.fillText(ymax >= 10 ? ymax.toFixed(0) : ymax.toPrecision(2), 2, T + 8);
    const slots = Math.max(4, laps.length), bw = w / slots, k = this.series.length;
    laps.forEach(([lap, v], i) => {
      v.forEach((val, j) => {
        const bh = (val / ymax) * h;
        ctx.fillStyle = this.series[j][1];
        ctx.fillRect(L + i * bw + 2 + (j * (bw - 4)) / k, T + h - bh, (bw - 4) / k, bh);
      });
      ctx.fillStyle = INK;
      ctx.fillText(String(lap), L + i * bw + bw / 2 - 3, c.height - 5);
    });
    this.series.forEach(([name, col], j) => { ctx.fillStyle = col; ctx.fillText(name, L + 4 + j * 60, T - 3); });
    c.dataset.points = String(laps.length);
  }
}
