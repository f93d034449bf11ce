// The vfix run viewer: reads the run embedded in the page, draws the 3-D view and the time
// plots, and plays the run. `window.vfixViewer` exposes the shown cycle for tests.
import { readData, phaseAt, statusKind, residualState, STATE_COLOUR } from "./data.js";
import { SceneView } from "./scene.js";
import { Plots } from "./plots.js";

const el = (tag, cls, text) => {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  return e;
};

const SPEEDS = [0.01, 0.1, 0.25, 1, 4, 10];

class Viewer {
  constructor() {
    const t0 = performance.now();
    const d = (this.d = readData(document));
    this.timings = { data_ms: performance.now() - t0 };
    document.getElementById("title").textContent = `vfix run: ${d.title}`;
    document.getElementById("subtitle").textContent =
      `${d.cycles} cycles at ${d.rate_hz} Hz, ${d.phases.length} phases, ${d.rows} rows shown (${d.stride === 1 ? "every cycle" : `every ${d.stride}th cycle and each status change`})`;
    this.row = 0;
    this.playing = false;
    this.speed = 1;
    const t1 = performance.now();
    this.scene = new SceneView(document.getElementById("view3d"), d);
    const t2 = performance.now();
    this.plots = new Plots(document.getElementById("plots"), d, (c) => this.seek(c));
    this.timings.scene_ms = t2 - t1;
    this.timings.plots_ms = performance.now() - t2;
    this.buildControls(document.getElementById("controls"));
    this.buildPanel(document.getElementById("panel"));
    this.show(0);
  }

  buildControls(nav) {
    const d = this.d;
    this.playButton = el("button", "play", "play");
    this.playButton.addEventListener("click", () => this.toggle());
    const speed = el("select", "speed");
    for (const s of SPEEDS) {
      const o = el("option", "", `${s}× real time`);
      o.value = String(s);
      o.selected = s === this.speed;
      speed.appendChild(o);
    }
    speed.addEventListener("change", () => { this.speed = Number(speed.value); });
    this.scrubber = el("input", "scrubber");
    Object.assign(this.scrubber, { type: "range", min: "0", max: String(d.rows - 1), step: "1", value: "0" });
    this.scrubber.addEventListener("input", () => this.show(Number(this.scrubber.value)));
    nav.append(this.playButton, speed, this.scrubber);
    for (const what of ["tool", "robot"]) {
      const b = el("button", "frame", `view ${what}`);
      b.addEventListener("click", () => this.scene.frame(what));
      nav.appendChild(b);
    }
    for (const kind of ["hold", "conflict", "fault"]) {
      const b = el("button", `jump ${kind}`, `next ${kind}`);
      b.addEventListener("click", () => this.jump(kind));
      nav.appendChild(b);
    }
  }

  buildPanel(panel) {
    this.fields = new Map();
    const add = (key, label) => {
      const row = el("div", "field");
      const v = el("span", "value");
      row.append(el("span", "name", label), v);
      panel.appendChild(row);
      this.fields.set(key, v);
    };
    for (const [k, l] of [["cycle", "cycle"], ["t", "t [s]"], ["phase", "phase"], ["status", "status"],
      ["tip", "tip [mm]"], ["solve", "solve [µs]"], ["cycle_us", "cycle [µs]"], ["iter", "QP iterations"]]) add(k, l);
    panel.appendChild(el("h2", "", "joints q [m, rad]"));
    for (const j of this.d.robot.joints) if (j.column) add(j.column, j.name);
    panel.appendChild(el("h2", "", "residuals r [µm, mrad]"));
    for (const label of this.d.labels) add(`res_${label}`, label);
  }

  show(row) {
    const d = this.d;
    this.row = Math.max(0, Math.min(d.rows - 1, row));
    this.scrubber.value = String(this.row);
    this.scene.show(this.row);
    const cycle = d.cycleOfRow(this.row);
    this.plots.setCycle(cycle);
    this.updatePanel(cycle);
  }

  updatePanel(cycle) {
    const d = this.d, r = this.row, f = this.fields, phase = d.phases[phaseAt(d, cycle)];
    const status = d.status_names[d.statusCode[r]];
    f.get("cycle").textContent = String(cycle);
    f.get("t").textContent = (cycle / d.rate_hz).toFixed(3);
    f.get("phase").textContent = phase.name;
    f.get("status").textContent = status;
    f.get("status").style.color = statusKind(status) === "ok" ? "" : "#d62728";
    f.get("tip").textContent = ["tip_x", "tip_y", "tip_z"].map((c) => (d.column(c)[r] * 1e3).toFixed(4)).join(", ");
    f.get("solve").textContent = d.column("solve_us")[r].toFixed(2);
    f.get("cycle_us").textContent = d.column("cycle_us")[r].toFixed(2);
    f.get("iter").textContent = String(d.column("qp_iterations")[r]);
    for (const j of d.robot.joints) if (j.column) f.get(j.column).textContent = d.column(j.column)[r].toFixed(6);
    for (const label of d.labels) {
      const spec = phase.fixtures.find((x) => x.label === label), v = d.column(`res_${label}`)[r];
      const e = f.get(`res_${label}`);
      const angle = spec && (spec.type === "direction" || spec.type === "spin");
      e.textContent = Number.isFinite(v) ? (v * (angle ? 1e3 : 1e6)).toFixed(3) : "—";
      e.style.color = spec ? STATE_COLOUR[residualState(v, spec)] : "";
    }
  }

  seek(cycle) { this.show(this.d.rowOfCycle(cycle)); }

  /// Shows the first cycle after the shown one that starts a run of `kind` statuses.
  jump(kind) {
    const d = this.d, now = d.cycleOfRow(this.row);
    const run = d.runs.find(([first, , s]) => first > now && statusKind(d.status_names[s]) === kind);
    if (run) this.seek(run[0]);
    return run ? run[0] : -1;
  }

  toggle() {
    this.playing = !this.playing;
    this.playButton.textContent = this.playing ? "pause" : "play";
    if (!this.playing) return;
    let last = performance.now(), cycle = this.d.cycleOfRow(this.row);
    const step = (now) => {
      if (!this.playing) return;
      cycle += ((now - last) / 1000) * this.d.rate_hz * this.speed;
      last = now;
      if (cycle >= this.d.cycles - 1) { this.seek(this.d.cycles - 1); this.toggle(); return; }
      const row = this.d.rowOfCycle(cycle);
      if (row !== this.row) this.show(row);
      requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  }

  state() {
    const d = this.d, r = this.row, cycle = d.cycleOfRow(r);
    return { cycle, row: r, phase: d.phases[phaseAt(d, cycle)].name, status: d.status_names[d.statusCode[r]],
      tip: ["tip_x", "tip_y", "tip_z"].map((c) => d.column(c)[r]), playing: this.playing };
  }
}

function start() {
  try {
    const v = new Viewer();
    window.vfixViewer = { state: () => v.state(), seek: (c) => { v.seek(c); return v.state(); },
      jump: (kind) => v.jump(kind), timings: () => v.timings, play: () => { if (!v.playing) v.toggle(); }, pause: () => { if (v.playing) v.toggle(); },
      ready: true };
  } catch (e) {
    const msg = el("pre", "error", `The viewer could not start: ${e && e.message}`);
    document.body.prepend(msg);
    throw e;
  }
}
start();
