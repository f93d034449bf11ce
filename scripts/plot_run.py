#!/usr/bin/python3
"""Plots a run of `vfix run --out TRAJ.csv` (docs/scenario-format.md): the tip path against the
operator's input, the speed of both, and every fixture residual against its tolerance ε
(r = 0) and, where given, its form's allowance; phases as bands, holds, conflicts and faults
as coloured marks.

    scripts/plot_run.py TRAJ.csv OUT.png [--scenario S.yaml] [--page RUN.html] [--title T]

--scenario gives the fixtures' types (angles are shown in mrad for direction and spin, lengths
in µm); --page takes each fixture's allowance, per phase, from the viewer page of the same run
(`vfix run --html` or `vfix view`: the library's rule, vfix::fixture_allowance) and draws
ε + allowance. Uses Debian's python3-matplotlib and python3-yaml (hence /usr/bin/python3).
"""
import argparse
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

KIND = {"hold": "hold", "inactive": "hold", "infeasible": "conflict", "fault": "fault",
        "solver_failure": "fault", "verification_failed": "fault", "invalid_input": "fault", "rejected": "fault"}
KIND_COLOUR = {"hold": "#ff7f0e", "conflict": "#9467bd", "fault": "#d62728"}
ANGULAR = {"direction", "spin"}


def read_run(path):
    """Columns of a trajectory CSV: numbers as float arrays (empty → NaN), phase/status as lists."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = csv.reader(f)
        header = next(rows)
        cells = [r for r in rows if r]
    text = {"phase", "status"}
    out = {}
    for i, name in enumerate(header):
        col = [r[i] for r in cells]
        out[name] = col if name in text else np.array([float(v) if v else math.nan for v in col])
    return header, out


def fixture_types(scenario_path):
    """label → (type, ε) from the scenario's phases (a label keeps one type)."""
    if not scenario_path:
        return {}
    import yaml
    with open(scenario_path, encoding="utf-8") as f:
        s = yaml.safe_load(f)
    types = {}
    for phase in s.get("phases", []):
        seen = {}
        for fx in phase.get("fixtures", []) or []:
            t = fx["type"]
            seen[t] = seen.get(t, 0) + 1
            label = fx.get("label")
            if label is None:  # generated as in docs/scenario-format.md
                n = sum(1 for g in phase["fixtures"] if g["type"] == t)
                label = t if n == 1 else f"{t}_{seen[t] - 1}"
            types[label] = (t, fx.get("epsilon"))
    return types


def page_allowances(page_path):
    """label → [(first cycle, cycles, allowance)] from the data of a viewer page."""
    if not page_path:
        return {}
    import json
    with open(page_path, encoding="utf-8") as f:
        html = f.read()
    start = html.index('<script id="vfix-data" type="application/json">')
    data = json.loads(html[html.index(">", start) + 1:html.index("</script>", start)])
    out = {}
    for p in data["phases"]:
        for fx in p["fixtures"]:
            out.setdefault(fx["label"], []).append((p["first"], p["count"], fx["allowance"]))
    return out


def spans(values):
    """(first, last+1, value) runs of equal consecutive values."""
    out, start = [], 0
    for k in range(1, len(values) + 1):
        if k == len(values) or values[k] != values[start]:
            out.append((start, k, values[start]))
            start = k
    return out


def decorate(ax, t, run, label_phases):
    """Phase bands (names on the first axis) and a strip of status marks at the bottom."""
    dt = t[1] - t[0] if len(t) > 1 else 1.0
    for i, (a, b, name) in enumerate(spans(run["phase"])):
        ax.axvspan(t[a], t[b - 1] + dt, color="#8c9bb0", alpha=0.06 if i % 2 == 0 else 0.16, lw=0)
        if label_phases:  # staggered, so that short phases' names do not overlap
            ax.text((t[a] + t[b - 1]) / 2, 1.02 + 0.07 * (i % 2), name, transform=ax.get_xaxis_transform(),
                    ha="center", va="bottom", fontsize=8, color="#445")
    for a, b, s in spans(run["status"]):
        kind = KIND.get(s)
        if kind:
            ax.axvspan(t[a], t[b - 1] + dt, ymin=0, ymax=0.06, color=KIND_COLOUR[kind], lw=0)


def status_handles():
    return [matplotlib.patches.Patch(color=c, label=f"status: {k}") for k, c in KIND_COLOUR.items()]


def plot_path(ax, run):
    """The achieved tip path and, each cycle, the position the operator asked for (tip before the
    cycle + its wanted increment): where they part, a fixture refused the motion."""
    tip = np.stack([run["tip_x"], run["tip_y"], run["tip_z"]], axis=1)
    step = np.stack([run["in_dx"], run["in_dy"], run["in_dz"]], axis=1)
    wanted = np.vstack([tip[:1], tip[:-1]]) + step
    centre = tip.mean(axis=0)
    _, _, vt = np.linalg.svd(tip - centre, full_matrices=False)  # the path's two main directions
    w = (wanted - centre) @ vt[:2].T * 1e3
    p = (tip - centre) @ vt[:2].T * 1e3
    ax.plot(w[:, 0], w[:, 1], ".", ms=2, color="#999", label="wanted: tip + input step")
    ax.plot(p[:, 0], p[:, 1], color="#1f77b4", lw=1.2, label="achieved tip")
    lo, hi = p.min(axis=0), p.max(axis=0)
    pad = 0.1 * max(hi - lo) + 1e-3
    ax.set_xlim(lo[0] - pad, hi[0] + pad)  # the achieved path sets the view; a far wanted point is off it
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("along the path's 1st principal direction [mm]")
    ax.set_ylabel("along its 2nd principal direction [mm]")
    ax.set_title("tip path, projected on its plane", fontsize=10)
    ax.legend(loc="upper left", bbox_to_anchor=(0, -0.18), fontsize=8, frameon=False, ncol=2, markerscale=4)


def plot_speed(ax, t, run, rate):
    dt = 1.0 / rate
    inp = np.linalg.norm(np.stack([run["in_dx"], run["in_dy"], run["in_dz"]]), axis=0) / dt * 1e3
    tip = np.stack([run["tip_x"], run["tip_y"], run["tip_z"]])
    ach = np.r_[0.0, np.linalg.norm(np.diff(tip, axis=1), axis=0) / np.maximum(np.diff(t), 1e-300) * 1e3]
    ax.semilogy(t, np.where(inp > 0, inp, np.nan), color="#888", lw=0.8, label="input ‖Δx_d‖/dt")
    ax.semilogy(t, np.where(ach > 0, ach, np.nan), color="#1f77b4", lw=0.8, label="achieved tip")
    ax.set_ylabel("tip speed [mm/s]")
    decorate(ax, t, run, True)
    ax.legend(handles=ax.get_lines() + status_handles(), loc="upper left", bbox_to_anchor=(1.02, 1), fontsize=8,
              frameon=False)


def plot_residual(ax, t, run, label, types, allowance):
    kind = types.get(label, ("?", None))[0]
    scale, unit = (1e3, "mrad") if kind in ANGULAR else (1e6, "µm")
    r = run["res_" + label] * scale
    ax.plot(t, r, color="#1f77b4", lw=1, label=f"r {label}" + (f" ({kind})" if kind != "?" else ""))
    ax.axhline(0, color="k", ls="--", lw=0.8, label="ε (r = 0)")
    if label in allowance:
        rate = float(np.median(np.diff(run["cycle"]) / np.diff(t))) if len(t) > 1 else 1.0
        for i, (first, count, value) in enumerate(allowance[label]):
            ax.hlines(value * scale, first / rate, (first + count) / rate, color="#d62728", ls=":", lw=1.2,
                      label="ε + allowance" if i == 0 else None)
    ax.set_ylabel(f"r = distance − ε [{unit}]")
    decorate(ax, t, run, False)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1), fontsize=8, frameon=False)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--scenario")
    ap.add_argument("--page")
    ap.add_argument("--title")
    a = ap.parse_args(argv)
    header, run = read_run(a.csv)
    labels = [h[4:] for h in header if h.startswith("res_")]
    types = fixture_types(a.scenario)
    allowance = page_allowances(a.page)
    t = run["t"] - run["t"][0]
    # cycles per second (rows may skip cycles: vfix run --every)
    rate = float(np.median(np.diff(run["cycle"]) / np.diff(t))) if len(t) > 1 else 1000.0

    n = len(labels)
    fig = plt.figure(figsize=(12, 4.2 + 1.7 * n), constrained_layout=True)
    grid = fig.add_gridspec(2 + n, 2, height_ratios=[3.2, 0.3] + [1.5] * n, width_ratios=[1, 1.6])
    plot_path(fig.add_subplot(grid[0, 0]), run)
    plot_speed(fig.add_subplot(grid[0, 1]), t, run, rate)
    first = None
    for i, label in enumerate(labels):
        ax = fig.add_subplot(grid[2 + i, :], sharex=first)
        first = first or ax
        plot_residual(ax, t, run, label, types, allowance)
        if i == n - 1:
            ax.set_xlabel("time [s]")
    fig.suptitle(a.title or a.csv, fontsize=11)
    fig.savefig(a.png, dpi=110)
    print(f"plot_run: {a.png}")


if __name__ == "__main__":
    main(sys.argv[1:])
