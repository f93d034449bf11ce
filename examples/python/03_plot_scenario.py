"""Runs a scenario with vfix.run_scenario and plots it with matplotlib into a PNG: the wanted
tip motion against the tip's path, each fixture's residual against its epsilon and allowance,
and the status of every cycle as coloured bands with the phases marked.

    PYTHONPATH=build/python python3 examples/python/03_plot_scenario.py \
        [data/scenarios/retinal_vein_cannulation.yaml] [results/03_plot_scenario.png]
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import vfix  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
STATUS_COLOURS = {"ok": "#4caf50", "dead_band": "#a5d6a7", "hold": "#ffb74d", "infeasible": "#e53935",
                  "verification_failed": "#8e24aa", "solver_failure": "#000000", "invalid_input": "#795548",
                  "rejected": "#f06292", "fault": "#b71c1c", "inactive": "#9e9e9e"}


def runs_of(values):
    """(start, end, value) of each run of equal consecutive values."""
    edges = [0] + [i for i in range(1, len(values)) if values[i] != values[i - 1]] + [len(values)]
    return [(edges[j], edges[j + 1], values[edges[j]]) for j in range(len(edges) - 1)]


def plot_paths(ax, traj):
    tip = np.column_stack([traj["tip_x"], traj["tip_y"], traj["tip_z"]])
    wanted = np.vstack([tip[:1], tip[:-1]]) + np.column_stack([traj["in_dx"], traj["in_dy"], traj["in_dz"]])
    a, b = np.argsort(np.ptp(tip, axis=0))[::-1][:2]  # the two axes the tip moves most along
    names = "xyz"
    ax.plot(wanted[:, a] * 1e3, wanted[:, b] * 1e3, color="#90caf9", lw=2.5, label="wanted (tip + operator input)")
    ax.plot(tip[:, a] * 1e3, tip[:, b] * 1e3, color="#0d47a1", lw=1.0, label="tip")
    ax.set_xlabel(f"{names[a]} [mm]")
    ax.set_ylabel(f"{names[b]} [mm]")
    ax.set_title("operator input vs tool-tip path")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize=8)


def plot_residuals(ax, traj, scenario, run):
    t = traj["t"]
    labels = [c[4:] for c in traj if c.startswith("res_")]  # CSV order: first appearance
    for p, phase in enumerate(run.phases):
        rows = traj["phase"] == phase["name"]
        for f in scenario.fixtures(p):
            report = next(x for x in phase["fixtures"] if x["label"] == f.label)
            colour = f"C{labels.index(f.label) % 10}"
            ratio = 1.0 + traj["res_" + f.label][rows] / f.epsilon  # distance / epsilon
            ax.plot(t[rows], ratio, color=colour, lw=0.7, label=f"{f.label} ({phase['name']})")
            ax.hlines(1.0 + report["allowance"] / f.epsilon, t[rows][0], t[rows][-1], colors=colour, linestyles=":")
    for start, _, _ in runs_of(list(traj["phase"])):
        ax.axvline(t[start], color="0.6", lw=0.6)
    ax.axhline(1.0, color="k", lw=1, ls="--", label="epsilon")
    ax.set_ylim(0, 1.25)
    ax.set_xlim(t[0], t[-1])
    ax.set_ylabel("(residual + eps) / eps")
    ax.set_title("fixture residuals: distance / epsilon (0 = the ideal set; dashed: epsilon; dotted: epsilon + the "
                 "form's allowance)", fontsize=10)
    ax.legend(loc="lower right", fontsize=6, ncol=3)


def plot_status(ax, traj):
    t, dt = traj["t"], traj["t"][1] - traj["t"][0] if len(traj["t"]) > 1 else 1e-3
    for start, end, status in runs_of(list(traj["status"])):
        ax.axvspan(t[start], t[end - 1] + dt, color=STATUS_COLOURS.get(status, "#607d8b"), lw=0)
    for start, _, phase in runs_of(list(traj["phase"])):
        ax.axvline(t[start], color="k", lw=0.8)
        ax.text(t[start], 0.5, " " + phase, rotation=90, va="center", fontsize=7)
    seen = sorted(set(traj["status"]))
    ax.legend(handles=[plt.Rectangle((0, 0), 1, 1, color=STATUS_COLOURS.get(s, "#607d8b")) for s in seen],
              labels=seen, loc="upper right", fontsize=7, ncol=len(seen))
    ax.set_yticks([])
    ax.set_xlim(t[0], t[-1] + dt)
    ax.set_xlabel("t [s]")
    ax.set_title("cycle status")


def main(argv):
    path = argv[1] if len(argv) > 1 else str(ROOT / "data" / "scenarios" / "retinal_vein_cannulation.yaml")
    out = pathlib.Path(argv[2] if len(argv) > 2 else "results/03_plot_scenario.png")
    scenario = vfix.load_scenario(path)
    run = vfix.run_scenario(scenario)
    traj = run.trajectory
    fig = plt.figure(figsize=(11, 12))
    grid = fig.add_gridspec(3, 1, height_ratios=[3, 2, 0.6])
    plot_paths(fig.add_subplot(grid[0]), traj)
    plot_residuals(fig.add_subplot(grid[1]), traj, scenario, run)
    plot_status(fig.add_subplot(grid[2]), traj)
    fig.suptitle(f"{pathlib.Path(path).name}: {run.summary['cycles']} cycles, "
                 f"{run.summary['hard_violations']} hard violations")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")
    return 0 if run.ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
