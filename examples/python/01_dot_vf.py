"""The paper's dot VF (section 4.1.1, Figs. 6-7) in Python: the same numbers as examples/01_dot_vf.cpp.

The retinal robot at 1 kHz with its URDF velocity limits; target: the tip at a mid-range pose;
eight starts 0.5 ... 7 mm from it in eight directions; eps = 1e-7 m (the paper's 1e-4 mm).
Phase 1 (approach, 3000 cycles): no operator motion, the violated fixture brings the tip back as
fast as the increment limits allow. Phase 2 (hold, 300 cycles): the operator pushes outward at
1 mm/s, so the tip rests on the boundary of the fixture's form.

    PYTHONPATH=build/python python3 examples/python/01_dot_vf.py
"""
import pathlib
import sys

import numpy as np

import vfix

ROOT = pathlib.Path(__file__).resolve().parents[2]


def position_ik(robot, q, target, tol=1e-12):
    """Damped Newton position IK near q (the start poses only), as the C++ example's."""
    for _ in range(200):
        x, _ = robot.fk(q)
        e = target - x
        if np.linalg.norm(e) < tol:
            return q
        J = robot.jacobian(q)[:3]
        q = np.clip(q + J.T @ np.linalg.solve(J @ J.T + 1e-12 * np.eye(3), e), robot.lower, robot.upper)
    raise RuntimeError("position_ik: no convergence")


def main():
    robot = vfix.load_urdf(str(ROOT / "data" / "urdf" / "retinal_robot.urdf"), tip="tool_tip", base="base_link")
    q_nom = np.array([0.3, -0.6, 0.0, 0.1, 0.1, 0.0])
    target, _ = robot.fk(q_nom)
    eps, starts_mm = 1e-7, [0.5, 1, 2, 3, 4, 5, 6, 7]
    approach_cycles, hold_cycles = 3000, 300
    print(f"dot VF on the retinal robot, eps = {eps:.0e} m, 1 kHz; facets 12x12 (linear)")
    print(f"{'mode':<9} {'start_mm':>8} {'cycles':>8} {'arrival_err_mm':>14} {'pushed_err_mm':>14} "
          f"{'solve_us':>10} {'cycle_us':>10}")
    failures = 0
    for mode in ("nonlinear", "linear", "exact"):
        for i, start in enumerate(starts_mm):
            # start direction: a Fibonacci spiral over the sphere, one per start
            z, phi = 1.0 - (2.0 * i + 1.0) / 8.0, i * 2.399963229728653
            u = np.array([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z])
            q0 = position_ik(robot, q_nom, target + start * 1e-3 * u)
            dot = vfix.Dot(point=target, epsilon=eps, label="dot")
            cycle = vfix.CycleSolver(robot, [dot], vfix.CycleConfig(mode=mode))
            a = cycle.run(q0, approach_cycles)
            # arrived: within the form's own accuracy
            form_err = {"linear": eps / np.cos(dot.coverage_angle) - eps, "exact": 1e-6 * eps, "nonlinear": 1e-10}[mode]
            inside = np.nonzero(a["residuals"]["dot"] <= form_err + 1e-12)[0]
            arrive = int(inside[0]) + 1 if inside.size else -1
            h = cycle.run(a["q"][-1], hold_cycles, linear=1e-3 * cycle.config.dt * u)  # 1 mm/s outward
            pushed = np.max(np.linalg.norm(h["tip"] - target, axis=1))
            arrival_err = np.linalg.norm(a["tip"][-1] - target)
            holds = sum(s not in ("ok", "dead_band") for s in a["status"] + h["status"])
            solve_us = np.median(np.concatenate([a["solve_time_s"], h["solve_time_s"]])) * 1e6
            cycle_us = np.median(np.concatenate([a["cycle_time_s"], h["cycle_time_s"]])) * 1e6
            failures += arrive < 0 or holds > 0
            print(f"{mode:<9} {start:8.1f} {arrive:8d} {arrival_err * 1e3:14.3e} {pushed * 1e3:14.3e} "
                  f"{solve_us:10.2f} {cycle_us:10.2f}{'  (holds!)' if holds else ''}")
    print("paper: nonlinear every final error < 1e-4 mm; linear (12x12) < 0.2 mm")
    return 0 if failures == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
