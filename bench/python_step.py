"""CycleSolver.step() called from Python against the C++ call it wraps, in one process.

The retinal robot with the port RCM and the eye sphere (exact mode), the same q and operator
input every call, so every cycle solves the same problem. For each call: the wall time of
`cycle.step(q, linear=dx)` seen from Python (perf_counter_ns) and the time of the C++
CycleSolver::step inside it (CycleResult.cycle_time_s, steady clock); their difference is what
the binding costs (argument conversion, the result copy, the Python call).

    PYTHONPATH=build/python python3 bench/python_step.py [calls]
"""
import pathlib
import sys
import time

import numpy as np

import vfix

ROOT = pathlib.Path(__file__).resolve().parents[1]


def percentile(values, p):
    return float(np.percentile(values, p))


def main(argv):
    calls = int(argv[1]) if len(argv) > 1 else 20000
    robot = vfix.load_urdf(str(ROOT / "data" / "urdf" / "retinal_robot.urdf"), tip="tool_tip")
    q = np.zeros(robot.dof)
    q[3] = np.radians(-20)
    config = vfix.CycleConfig(mode="exact", dt=1e-3, orientation_weight=1e-5)
    tip = vfix.CycleSolver(robot, [], config).tool_state(q)
    port = tip.tip - 0.010 * tip.axis
    fixtures = [vfix.PortRcm(point=port, epsilon=25e-6, label="port"),
                vfix.Sphere(center=port + 0.012 * tip.axis, radius=0.012, offset=0.001, epsilon=1e-5, label="eye")]
    cycle = vfix.CycleSolver(robot, fixtures, config)
    dx = np.array([1e-6, 0.0, 0.0])
    for _ in range(1000):  # warm up caches and the solver's warm start
        cycle.step(q, linear=dx)
    wall = np.empty(calls)
    inner = np.empty(calls)
    for k in range(calls):
        t0 = time.perf_counter_ns()
        r = cycle.step(q, linear=dx)
        wall[k] = (time.perf_counter_ns() - t0) * 1e-3
        inner[k] = r.cycle_time_s * 1e6
    assert r.status == "ok", r.status
    overhead = wall - inner
    print(f"{calls} calls of CycleSolver.step (retinal robot, port RCM + sphere, exact mode)")
    print(f"{'':>22} {'median_us':>10} {'p99_us':>10}")
    for name, v in (("C++ CycleSolver::step", inner), ("Python cycle.step()", wall), ("binding overhead", overhead)):
        print(f"{name:>22} {np.median(v):10.2f} {percentile(v, 99):10.2f}")
    print(f"ratio Python/C++ (medians): {np.median(wall) / np.median(inner):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
