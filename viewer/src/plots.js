// Time plots under the 3-D view, sharing one cursor: operator input vs achieved tip speed,
// each fixture's residual against ε (r = 0) and its form's allowance, solve and cycle time.
// Phase bands and status marks are painted on the canvas; legends are DOM text beside it.
import uPlot from "uplot";
import { KIND_COLOUR, statusKind } from "./data.js";

const PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf"];
const BAND = ["rgba(120,140,170,0.07)", "rgba(120,140,170,0.16)"];

function speeds(d) {
  const dt = 1 / d.rate_hz, n = d.rows, input = new Float64Array(n), tip = new Float64Array(n);
  const c = d.column("cycle"), tx = d.column("tip_x"), ty = d.column("tip_y"), tz = d.column("tip_z");
  const ix = d.column("in_dx"), iy = d.column("in_dy"), iz = d.column("in_dz");
  for (let r = 0; r < n; ++r) {
    input[r] = Math.hypot(ix[r], iy[r], iz[r]) / dt * 1e3;
    const a = r > 0 ? r - 1 : 0, b = r > 0 ? r : Math.min(1, n - 1), span = (c[b] - c[a]) * dt;
    tip[r] = span > 0 ? Math.hypot(tx[b] - tx[a], ty[b] - ty[a], tz[b] - tz[a]) / span * 1e3 : 0;
  }
  return [input, tip];
}

/// Per row, a phase fixture's value (its allowance) where the label is active, else NaN.
function perPhase(d, label, key, scale) {
  const v = new Float64Array(d.rows).fill(NaN);
  d.phases.forEach((p) => {
    const f = p.fixtures.find((x) => x.label === label);
    if (!f) return;
    for (let r = d.rowOfCycle(p.first); r < d.rows && d.cycleOfRow(r) < p.first + p.count; ++r) v[r] = f[key] * scale;
  });
  return v;
}

function residualPlot(d, label) {
  const f = d.phases.flatMap((p) => p.fixtures).find((x) => x.label === label);
  const angle = f.type === "direction" || f.type === "spin";
  const scale = angle ? 1e3 : 1e6, unit = angle ? "mrad" : "µm";
  const r = Array.from(d.column(f.column), (x) => x * scale);
  return {
    title: `residual ${label} (${f.type}): r = distance − ε`, unit: `r [${unit}]`,
    series: [
      { label: `r ${label}`, data: r, colour: PALETTE[0], width: 1.5 },
      { label: "ε (r = 0)", data: new Float64Array(d.rows).fill(0), colour: "#000", dash: [6, 4] },
      { label: "ε + allowance", data: perPhase(d, label, "allowance", scale), colour: "#d62728", dash: [2, 3] },
    ],
  };
}

function timePlot(d) {
  return {
    title: "solver and cycle time (worst of each kept interval)", unit: "time [µs]", log: true,
    series: [
      { label: "solve", data: d.column("solve_us"), colour: PALETTE[0], width: 1 },
      { label: "cycle", data: d.column("cycle_us"), colour: PALETTE[1], width: 1 },
    ],
  };
}

const logTick = (v) => (v == null ? "" : v >= 1 ? String(v) : v.toExponential(0));

export class Plots {
  constructor(container, d, onSeek) {
    this.d = d;
    this.cursorCycle = 0;
    this.x = Float64Array.from(d.column("cycle"), (c) => c / d.rate_hz);
    const [input, tip] = speeds(d);
    const specs = [{ title: "operator input vs achieved tip speed", unit: "speed [mm/s]", log: true, series: [
      { label: "input ‖Δx_d‖/dt", data: input, colour: "#7f7f7f", width: 1 },
      { label: "achieved tip", data: tip, colour: PALETTE[0], width: 1.5 }] }];
    for (const label of d.labels) specs.push(residualPlot(d, label));
    specs.push(timePlot(d));
    this.plots = specs.map((s) => this.makePlot(container, s, onSeek));
  }

  makePlot(container, spec, onSeek) {
    const box = document.createElement("div");
    box.className = "plot";
    const head = document.createElement("div");
    head.className = "plot-head";
    const title = document.createElement("span");
    title.className = "plot-title";
    title.textContent = spec.title;
    head.appendChild(title);
    for (const s of spec.series) {
      const key = document.createElement("span");
      key.className = "key";
      const swatch = document.createElement("i");
      swatch.style.borderColor = s.colour;
      if (s.dash) swatch.style.borderTopStyle = "dashed";
      key.append(swatch, document.createTextNode(s.label));
      head.appendChild(key);
    }
    box.appendChild(head);
    container.appendChild(box);
    const opts = {
      width: Math.max(container.clientWidth - 16, 300), height: 130, legend: { show: false },
      cursor: { sync: { key: "vfix" }, drag: { x: true, y: false } },
      scales: { x: { time: false }, y: spec.log ? { distr: 3 } : {} },
      axes: [{ label: "time [s]", size: 34, labelSize: 14 },
        { label: spec.unit, size: 64, labelSize: 14, values: spec.log ? (u, vals) => vals.map(logTick) : undefined }],
      series: [{}, ...spec.series.map((s) => ({ stroke: s.colour, width: s.width || 1, dash: s.dash, points: { show: false }, spanGaps: false }))],
      hooks: { drawClear: [(u) => this.drawBands(u)], draw: [(u) => this.drawCursor(u)] },
    };
    // uPlot draws gaps for null (a residual where its fixture is not active), not for NaN.
    const gap = spec.log ? (v) => (v > 0 ? v : null) : (v) => (Number.isFinite(v) ? v : null);
    const data = [this.x, ...spec.series.map((s) => Array.from(s.data, gap))];
    const u = new uPlot(opts, data, box);
    u.over.addEventListener("click", () => {
      if (u.cursor.left >= 0) onSeek(Math.round(u.posToVal(u.cursor.left, "x") * this.d.rate_hz));
    });
    return u;
  }

  /// Alternating phase bands with their names, and a tick per run of non-ok status.
  drawBands(u) {
    const d = this.d, ctx = u.ctx, top = u.bbox.top, h = u.bbox.height, px = (c) => u.valToPos(c / d.rate_hz, "x", true);
    ctx.save();
    ctx.font = `${11 * devicePixelRatio}px sans-serif`;
    d.phases.forEach((p, i) => {
      const x0 = px(p.first), x1 = px(p.first + p.count);
      ctx.fillStyle = BAND[i % 2];
      ctx.fillRect(x0, top, x1 - x0, h);
      ctx.fillStyle = "#556";
      if (ctx.measureText(p.name).width < x1 - x0 - 6) ctx.fillText(p.name, x0 + 3, top + 12 * devicePixelRatio);
    });
    for (const [first, count, s] of d.runs) {
      const x0 = px(first), x1 = Math.max(px(first + count), x0 + 2);
      ctx.fillStyle = KIND_COLOUR[statusKind(d.status_names[s])];
      ctx.fillRect(x0, top + h - 6 * devicePixelRatio, x1 - x0, 6 * devicePixelRatio);
    }
    ctx.restore();
  }

  drawCursor(u) {
    const x = u.valToPos(this.cursorCycle / this.d.rate_hz, "x", true), ctx = u.ctx;
    ctx.save();
    ctx.strokeStyle = "#111";
    ctx.lineWidth = devicePixelRatio;
    ctx.beginPath();
    ctx.moveTo(x, u.bbox.top);
    ctx.lineTo(x, u.bbox.top + u.bbox.height);
    ctx.stroke();
    ctx.restore();
  }

  setCycle(cycle) {
    this.cursorCycle = cycle;
    this.plots.forEach((u) => u.redraw(false, false));
  }
}
