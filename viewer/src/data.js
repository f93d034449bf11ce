// The run's data as the C++ writer packs it (src/viewer/viewer_json.cpp): JSON in a
// <script type="application/json"> element, every per-cycle column a base64 Float32 array of
// (value - offset) over the kept rows: every `stride`-th cycle plus the first cycle of every
// phase and of every run of one status, so that a jump lands on the exact cycle; residuals
// and times keep the worst cycle up to the next kept row. Names are data: they reach the page
// only through textContent.

export function readData(doc) {
  const text = doc.getElementById("vfix-data").textContent;
  const d = JSON.parse(text);
  const columns = new Map();
  for (const c of d.columns) columns.set(c.name, decodeColumn(c));
  d.column = (name) => columns.get(name);
  d.hasColumn = (name) => columns.has(name);
  d.statusCode = decodeBytes(d.status);
  const cycles = columns.get("cycle");
  d.cycleOfRow = (row) => cycles[row];
  d.rowOfCycle = (cycle) => {  // the last kept row at or before `cycle`
    let lo = 0, hi = d.rows - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (cycles[mid] <= cycle) lo = mid; else hi = mid - 1;
    }
    return lo;
  };
  return d;
}

function decodeBytes(b64) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return bytes;
}

function decodeColumn(c) {
  const bytes = decodeBytes(c.data);
  const f = new Float32Array(bytes.buffer, 0, bytes.length / 4);
  const v = new Float64Array(f.length);
  for (let i = 0; i < f.length; ++i) v[i] = f[i] + c.offset;
  return v;
}

// Status words of the trajectory CSV, grouped into what the page marks.
const KIND = {
  ok: "ok", dead_band: "ok",
  hold: "hold", inactive: "hold",
  infeasible: "conflict",
  fault: "fault", solver_failure: "fault", verification_failed: "fault", invalid_input: "fault", rejected: "fault",
};
export function statusKind(word) { return KIND[word] || "fault"; }
export const KIND_COLOUR = { ok: "#2ca02c", hold: "#ff7f0e", conflict: "#9467bd", fault: "#d62728" };

// Which phase a cycle belongs to.
export function phaseAt(d, cycle) {
  let p = 0;
  while (p + 1 < d.phases.length && d.phases[p + 1].first <= cycle) ++p;
  return p;
}

// Satisfied, at the boundary, or violated: r is the true residual (<= 0 satisfied), the
// boundary band is the last 5 % of the tolerance, the allowance what the form may overshoot.
export function residualState(r, fixture) {
  if (!Number.isFinite(r)) return "none";
  if (r > fixture.allowance + fixture.slack) return "violated";
  if (r > -0.05 * fixture.epsilon) return "boundary";
  return "satisfied";
}
export const STATE_COLOUR = { satisfied: "#2ca02c", boundary: "#e6a100", violated: "#d62728", none: "#888888" };
