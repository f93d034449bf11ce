"""A hand-written control loop with the port RCM: the tool pivots about a scleral port while the
operator draws a circle with the tip inside the eye.

Each cycle: read q, ask vfix for the step of Eq. (1) under the fixtures, apply it (an ideal
robot: q <- q + dq). The port RCM keeps the shaft within 25 um of the port; the sphere keeps the
tip 1 mm inside the 12 mm eye. Prints the largest residuals; exits 1 if a fixture was violated
beyond what its form allows.

    PYTHONPATH=build/python python3 examples/python/02_port_rcm_loop.py
"""
import pathlib
import sys

import numpy as np

import vfix

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    robot = vfix.load_urdf(str(ROOT / "data" / "urdf" / "retinal_robot.urdf"), tip="tool_tip")
    # SCARA elbow bent (stretched out, the arm cannot move the tip sideways), shaft pitched 20 deg
    q = np.array([0.3, -0.6, 0.0, np.radians(-20), 0.0, 0.0])
    config = vfix.CycleConfig(mode="exact", dt=1e-3, orientation_weight=1e-5)  # pivoting needs rotation
    tip = vfix.CycleSolver(robot, [], config).tool_state(q)
    port = tip.tip - 0.010 * tip.axis            # the port 10 mm up the shaft (the robot's own RCM is at 15 mm)
    eye = port + 0.012 * tip.axis                # a 12 mm eye whose wall passes through the port
    fixtures = [vfix.PortRcm(point=port, epsilon=25e-6, label="port"),
                vfix.Sphere(center=eye, radius=0.012, offset=0.001, epsilon=1e-5, label="eye")]
    cycle = vfix.CycleSolver(robot, fixtures, config)

    # The operator: the tip around a 1.5 mm circle about its start, in the plane normal to the
    # shaft, one turn in 8 s (1.2 mm/s); the wanted step each cycle is the circle point minus the tip.
    u = np.cross(tip.axis, [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(tip.axis, u)
    centre, radius, period = tip.tip, 1.5e-3, 8.0
    worst = {label: -np.inf for label in cycle.labels}
    path_error = 0.0
    x = tip.tip
    cycles = int(period / config.dt)
    for k in range(cycles):
        theta = 2 * np.pi * (k + 1) * config.dt / period
        goal = centre + radius * ((np.cos(theta) - 1) * u + np.sin(theta) * v)
        r = cycle.step(q, linear=goal - x)
        if not r.ok and r.status != "dead_band":
            print(f"cycle {k}: {r.status} {r.conflicting}")
            return 1
        q = q + r.dq
        x = r.after.tip
        for label, value in r.residuals.items():
            worst[label] = max(worst[label], value)
        path_error = max(path_error, np.linalg.norm(goal - x))
    failed = False
    for f in fixtures:
        allowed = cycle.allowance(f.label, q) + config.verify_tolerance + config.second_order_tolerance
        print(f"{f.label:>5}: largest residual {worst[f.label] * 1e6:+.3f} um (<= 0 satisfied; "
              f"eps {f.epsilon * 1e6:.1f} um, allowance {allowed * 1e6:.3g} um)")
        failed |= worst[f.label] > allowed
    print(f"tip: {cycles} cycles around a {radius * 1e3:.1f} mm circle, largest distance from the wanted "
          f"point {path_error * 1e6:.1f} um")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
