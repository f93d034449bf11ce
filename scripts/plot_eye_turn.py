#!/usr/bin/python3
"""Plots the demo's eye_turn phase from a trajectory CSV: the eye's angle, the shaft's distance
to the moving port (measured against the eye at t + dt, from the CSV's tip, axis and frame
columns) and to where the port was before the eye turned, and the tip's distance from the
vein hold point in the eye's coordinates, beyond its 5 µm tolerance.

    scripts/plot_eye_turn.py TRAJ.csv OUT.png
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PORT = np.array([0.1262, -0.658, -0.0170])
VEIN = np.array([0.1333435, -0.658, -0.0363342])


def rotation(qw, qx, qy, qz):
    return np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                     [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                     [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])


def line_distance(p, tip, axis):
    d = p - tip
    return np.linalg.norm(d - d.dot(axis) * axis)


def main(argv):
    if len(argv) != 3:
        print(__doc__)
        return 2
    t, angle, moving, fixed, vein = [], [], [], [], []
    with open(argv[1], newline="") as f:
        for row in csv.DictReader(f):
            if row["phase"] != "eye_turn":
                continue
            num = lambda *names: np.array([float(row[n]) for n in names])  # noqa: E731
            tip, axis = num("tip_x", "tip_y", "tip_z"), num("axis_x", "axis_y", "axis_z")
            o = num("frame_eye_x", "frame_eye_y", "frame_eye_z")
            r = rotation(*num("frame_eye_qw", "frame_eye_qx", "frame_eye_qy", "frame_eye_qz"))
            t.append(float(row["t"]))
            angle.append(math.degrees(math.atan2(r[0, 2], r[0, 0])))
            moving.append(line_distance(r @ PORT + o, tip, axis) * 1e6)
            fixed.append(line_distance(PORT, tip, axis) * 1e6)
            vein.append((np.linalg.norm(r.T @ (tip - o) - VEIN) - 5e-6) * 1e9)
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    ax[0].plot(t, angle)
    ax[0].set_ylabel("eye angle [°]")
    ax[0].set_title("demo, eye_turn: fixtures in the eye frame, held against the eye at t + dt")
    ax[1].plot(t, moving, label="to the moving port (eye frame at t + dt)")
    ax[1].plot(t, fixed, "--", label="to where the port was before the turn")
    ax[1].axhline(25, color="k", lw=0.8, ls=":", label="ε = 25 µm")
    ax[1].set_yscale("log")
    ax[1].set_ylim(0.3, 3000)
    ax[1].set_ylabel("shaft to port [µm]")
    ax[1].legend(fontsize=8)
    ax[2].plot(t, vein)
    ax[2].axhline(0, color="k", lw=0.8, ls=":", label="the 5 µm ball about the hold point")
    ax[2].set_ylim(-2, 2)
    ax[2].set_ylabel("tip beyond the vein hold's\nε = 5 µm, in the eye [nm]")
    ax[2].set_xlabel("scenario time t [s]")
    ax[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
