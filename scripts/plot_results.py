#!/usr/bin/python3
"""The figures of docs/results.md from the CSVs of the paper-reproduction examples
(examples/NN_*.cpp): one figure per primitive. Where the linear, exact and nonlinear modes
give the same curve, the exact one is drawn and the others' difference from it is drawn on
its own axis beside it (with its largest value in the title), instead of three lines on top of
each other. Legends sit outside the data; every axis names its quantity and unit.

    scripts/plot_results.py CSV_DIR OUT_DIR

Uses Debian's python3-matplotlib (hence /usr/bin/python3).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

MODES = ("linear", "exact", "nonlinear")
MODE_STYLE = {"linear": dict(color="#d62728", lw=1.2), "exact": dict(color="#1f77b4", lw=1.2),
              "nonlinear": dict(color="#2ca02c", lw=1.2, ls="--")}
TEXT = {"mode", "phase", "side", "robot", "status"}


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([r[k] for r in rows]) if k in TEXT else np.array([float(r[k]) for r in rows])
            for k in rows[0]}


def select(d, **where):
    m = np.ones(len(next(iter(d.values()))), bool)
    for k, v in where.items():
        m &= d[k] == (v if k in TEXT else float(v))
    return {k: v[m] for k, v in d.items()}


def outside_legend(ax, **kw):
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1), fontsize=8, frameon=False, **kw)


def mode_differences(ax, d, x, y, scale, unit, quantity, **where):
    """Each mode minus exact along x: the check that they coincide. Returns {mode: max |Δ|}."""
    ref = select(d, mode="exact", **where)
    worst = {}
    for mode in ("linear", "nonlinear"):
        m = select(d, mode=mode, **where)
        n = min(len(m[x]), len(ref[x]))
        delta = (m[y][:n] - ref[y][:n]) * scale
        worst[mode] = float(np.max(np.abs(delta))) if n else 0.0
        ax.plot(ref[x][:n], delta, label=f"{mode} − exact", **{**MODE_STYLE[mode], "lw": 0.7})
    ax.axhline(0, color="k", lw=0.6)
    ax.set_ylabel(f"Δ {quantity} [{unit}]")
    ax.set_title("difference from exact\n" + ", ".join(f"{k}: max |Δ| = {v:.3g} {unit}" for k, v in worst.items()),
                 fontsize=9)
    outside_legend(ax)
    return worst


def figure(title, ncols=3, width=16):
    fig, axes = plt.subplots(1, ncols, figsize=(width, 4.4), constrained_layout=True)
    fig.suptitle(title, fontsize=11)
    return fig, axes


def approach_figure(d, start_key, start_unit, err_key, to_display, unit, eps, title, out):
    """01 and 02: the approach from several starts (exact), the modes' difference, and the pushed phase."""
    fig, (a, b, c) = figure(title)
    starts = sorted(set(d[start_key]))
    for s in starts:
        m = select(d, mode="exact", phase="1", **{start_key: s})
        a.semilogy(m["cycle"], m[err_key], lw=1.2, label=f"start {s:g} {start_unit}")
    a.set_xlabel("cycle (1 kHz)")
    a.set_ylabel(f"error to the target [{'mm' if start_unit == 'mm' else '°'}]")
    outside_legend(a)
    ref = select(d, mode="exact", phase="1")
    worst = {}
    for mode in ("linear", "nonlinear"):
        m = select(d, mode=mode, phase="1")
        delta = np.abs(m[err_key] - ref[err_key]) * to_display
        per_cycle = np.zeros(int(ref["cycle"].max()) + 1)
        np.maximum.at(per_cycle, ref["cycle"].astype(int), delta)
        worst[mode] = float(per_cycle.max())
        b.semilogy(np.arange(len(per_cycle)), np.where(per_cycle > 0, per_cycle, np.nan), label=f"|{mode} − exact|",
                   **MODE_STYLE[mode])
    b.set_xlabel("cycle (1 kHz)")
    b.set_ylabel(f"largest |Δ error| over the starts [{unit}]")
    a.set_title("approach (exact; linear and nonlinear lie within "
                f"{max(worst.values()):.2g} {unit} of it, middle)", fontsize=9)
    b.set_title("approach: difference of the modes from exact", fontsize=9)
    outside_legend(b)
    for mode in MODES:
        m = select(d, mode=mode, phase="2", **{start_key: starts[0]})
        c.plot(m["cycle"], m[err_key] * to_display, label=mode, **MODE_STYLE[mode])
    c.axhline(eps, color="k", ls=":", lw=1, label="ε")
    c.set_xlabel("cycle (1 kHz)")
    c.set_ylabel(f"error to the target [{unit}]")
    c.set_title("pushed away (phase 2): resting on each form's boundary", fontsize=9)
    outside_legend(c)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def fig03(d, out):
    fig, (a, b, c) = figure("03 line VF, planar three-link arm, ε = 10 µm, input 20 mm/s at 45° (paper Fig. 11)")
    m = select(d, mode="exact")
    a.plot(m["x_mm"], m["y_mm"], lw=2, label="tip (exact)")
    xs = np.linspace(m["x_mm"].min(), m["x_mm"].max(), 2)
    a.plot(xs, 150 - 0.5 * (xs - 450), "k--", lw=1, label="the line")
    a.set_aspect("equal", adjustable="datalim")
    a.set_xlabel("x [mm]"), a.set_ylabel("y [mm]"), a.set_title("tip path", fontsize=9)
    outside_legend(a)
    b.plot(m["cycle"], m["dist_um"], label="exact", **MODE_STYLE["exact"])
    b.axhline(10, color="k", ls=":", lw=1, label="ε")
    b.set_xlabel("cycle (1 kHz)"), b.set_ylabel("distance from the line [µm]")
    b.set_ylim(0, 15)
    b.set_title(f"distance from the line (exact; starts at {m['dist_um'][0]:.0f} µm, off the scale)", fontsize=9)
    outside_legend(b)
    mode_differences(c, d, "cycle", "dist_um", 1.0, "µm", "distance")
    c.set_xlabel("cycle (1 kHz)")
    fig.savefig(out, dpi=110)
    plt.close(fig)


def fig04(d, out):
    fig, (a, b, c) = figure("04 spin VF, l_d = z, ε = 1e-3 rad, input 2° per cycle about l_d (paper Fig. 12)")
    m = select(d, mode="exact")
    a.plot(m["cycle"], m["out_of_plane_deg"], label="exact", **MODE_STYLE["exact"])
    a.axhline(np.degrees(1e-3), color="k", ls=":", lw=1, label="ε")
    a.set_xlabel("cycle (1 kHz)"), a.set_ylabel("axis out of the plane ⊥ l_d [°]")
    a.set_title("from 20° off-perpendicular (exact)", fontsize=9)
    outside_legend(a)
    mode_differences(b, d, "cycle", "out_of_plane_deg", 1.0, "°", "angle")
    b.set_xlabel("cycle (1 kHz)")
    c.plot(m["axis_x"], m["axis_y"], ".-", ms=2, lw=0.6, label="axis (exact)")
    c.set_aspect("equal", adjustable="datalim")
    c.set_xlabel("axis x [–]"), c.set_ylabel("axis y [–]"), c.set_title("the unit axis, x–y components", fontsize=9)
    outside_legend(c)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def fig05(d, out):
    fig, (a, b, c) = figure("05 plane VF, retinal robot, n = (0,1,1)/√2, ε = 10 µm, input [1,1,0] (paper Fig. 14)")
    for side, ls in (("on", "-"), ("below", "--")):
        m = select(d, mode="exact", side=side)
        a.plot(m["cycle"], m["normal_um"], ls=ls, lw=1.2, label=f"side {side} (exact)")
        c.plot(m["cycle"], m["travel_mm"], ls=ls, lw=1.2, label=f"side {side} (exact)")
    a.axhline(10, color="k", ls=":", lw=1, label="ε")
    a.set_xlabel("cycle (1 kHz)"), a.set_ylabel("n·(x − p₀) [µm]"), a.set_title("offset along the normal", fontsize=9)
    outside_legend(a)
    mode_differences(b, d, "cycle", "normal_um", 1.0, "µm", "offset", side="on")
    b.set_xlabel("cycle (1 kHz)")
    c.set_xlabel("cycle (1 kHz)"), c.set_ylabel("travel in the plane [mm]")
    c.set_title("travel along the in-plane part of the input", fontsize=9)
    outside_legend(c)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def fig06(d, out):
    fig, (a, b, c) = figure("06 sphere VF on the surface (ε₆ = 0), retinal robot, R = 12 mm, ε = 10 µm (paper Fig. 15)")
    for mode in ("linear", "exact"):
        m = select(d, mode=mode)
        a.plot(m["cycle"], m["surface_err_um"], label=mode + (" (tangent band)" if mode == "linear" else ""),
               **MODE_STYLE[mode])
    a.axhline(10, color="k", ls=":", lw=1, label="±ε")
    a.axhline(-10, color="k", ls=":", lw=1)
    a.set_xlabel("cycle (1 kHz)"), a.set_ylabel("‖x − c‖ − R [µm]"), a.set_title("distance from the surface", fontsize=9)
    outside_legend(a)
    mode_differences(b, d, "cycle", "surface_err_um", 1.0, "µm", "distance")
    b.set_xlabel("cycle (1 kHz)")
    m = select(d, mode="exact")
    c.plot(m["x_mm"] - m["x_mm"][0], m["z_mm"] - m["z_mm"][0], lw=2.5, label="tip (exact)")
    t = np.linspace(-0.8, 0.1, 200)
    c.plot(12 * np.sin(-t), 12 - 12 * np.cos(t), "k--", lw=1, label="sphere, R = 12 mm")
    c.set_aspect("equal", adjustable="datalim")
    c.set_xlabel("x − x₀ [mm]"), c.set_ylabel("z − z₀ [mm]"), c.set_title("tip path in the x–z plane", fontsize=9)
    outside_legend(c)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def fig07(d, out):
    fig, (a, b, c) = figure("07 RCM VF: tip at the apex (ε = 1 µm), axis on the cone (δ = 1e-3 rad) (paper Fig. 16)")
    m = select(d, robot="retinal", mode="exact")
    a.plot(m["cycle"], m["apex_err_um"], label="exact", **MODE_STYLE["exact"])
    a.axhline(1, color="k", ls=":", lw=1, label="ε")
    a.set_xlabel("cycle (1 kHz)"), a.set_ylabel("tip distance from the apex [µm]")
    a.set_title("retinal robot, γ = 15°, quarter sweep at 0.2 rad/s", fontsize=9)
    outside_legend(a)
    mode_differences(b, d, "cycle", "apex_err_um", 1.0, "µm", "distance", robot="retinal")
    b.set_xlabel("cycle (1 kHz)")
    m = select(d, robot="cartesian", mode="exact")
    c.plot(m["axis_x"], m["axis_y"], ".-", ms=3, lw=0.6, label="axis (exact)")
    c.set_aspect("equal", adjustable="datalim")
    c.set_xlabel("axis x [–]"), c.set_ylabel("axis y [–]")
    c.set_title("Cartesian tool, γ = 30°, 2° per cycle: the axis sweeps the cone", fontsize=9)
    outside_legend(c)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(csv_dir, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    path = lambda n: os.path.join(csv_dir, n + ".csv")  # noqa: E731
    png = lambda n: os.path.join(out_dir, n + ".png")  # noqa: E731
    approach_figure(load(path("01_dot_vf")), "start_mm", "mm", "err_mm", 1e3, "µm", 0.1,
                    "01 dot VF, retinal robot, ε = 0.1 µm (paper Figs. 6-7)", png("01_dot_vf"))
    approach_figure(load(path("02_direction_vf")), "start_deg", "°", "err_deg", 1e3, "10⁻³ °", np.degrees(1e-4) * 1e3,
                    "02 direction VF, Cartesian tool, target (1,1,0)/√2, ε = 1e-4 rad (paper Figs. 9-10)",
                    png("02_direction_vf"))
    for name, fn in (("03_line_vf", fig03), ("04_spin_vf", fig04), ("05_plane_vf", fig05), ("06_sphere_vf", fig06),
                     ("07_rcm_vf", fig07)):
        fn(load(path(name)), png(name))
    print(f"plot_results: figures in {out_dir}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
