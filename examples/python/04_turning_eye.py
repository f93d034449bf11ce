"""The eye turns while the tool is through its port: the port RCM rides on a moving frame, and one
call runs a whole period of the turn without the GIL.

The eye rotates +-5 deg at 0.25 Hz about its centre (vfix.FrameMotion, the scenario format's
`frames: motion:`); CycleSolver.run(motions=) gives each cycle the eye's pose when its step is
reached. The same run again from the poses alone (frame_poses=, as a tracker's log would give
them; the twists then come from their differences). Forward kinematics at the reached joints
measures the shaft against the port carried by each cycle's frame pose. Exits 1 if it left the
port by more than its tolerance + 0.1 um.

    PYTHONPATH=build/python python3 examples/python/04_turning_eye.py
"""
import pathlib
import sys

import numpy as np

import vfix

ROOT = pathlib.Path(__file__).resolve().parents[2]
EPSILON = 2e-6  # the port's tolerance [m]
CYCLES = 4000   # one period at 1 kHz


def main():
    robot = vfix.load_urdf(str(ROOT / "data" / "urdf" / "retinal_robot.urdf"), tip="tool_tip")
    q0 = np.zeros(robot.dof)
    q0[3] = np.radians(-20)
    tip, rot = robot.fk(q0)
    port = tip - 0.008 * rot[:, 2]  # 8 mm up the shaft
    centre = port + 0.012 * (np.cos(np.pi / 6) * rot[:, 2] + np.sin(np.pi / 6) * np.array([0, 1, 0]))
    setup = vfix.FrameSetup(frames=1, fixture_frames=[0])  # the port rides on frame 0, the eye

    def solver():
        return vfix.CycleSolver(robot, [vfix.PortRcm(point=port, epsilon=EPSILON, label="port")],
                                vfix.CycleConfig(mode="exact", dt=1e-3), frames=setup)

    eye = vfix.FrameMotion(kind="rotate", center=centre, axis=[0, 1, 0], amplitude=np.radians(5), frequency=0.25)
    run = solver().run(q0, CYCLES, frame=0, motions=[eye])  # a still hand in the eye frame
    poses = run["frame_poses"]  # (cycles, 1, 4, 4): the eye at (k + 1) dt; run["frame_twists"] (cycles, 1, 6)
    again = solver().run(q0, CYCLES, frame=0, frame_poses=poses)

    def port_distance(q, pose):
        tip, rot = robot.fk(q)
        d = pose[:3, :3] @ port + pose[:3, 3] - tip
        return np.linalg.norm(d - d.dot(rot[:, 2]) * rot[:, 2])

    ok = True
    for name, r in (("motions", run), ("frame_poses", again)):
        worst = max(port_distance(r["q"][k], poses[k, 0]) for k in range(CYCLES))
        held = CYCLES - r["status"].count("ok")
        print(f"{name:12s} {CYCLES} cycles, {held} held, shaft to the moving port <= {worst * 1e6:.4f} um "
              f"(epsilon {EPSILON * 1e6:g} um)")
        ok = ok and held == 0 and worst <= EPSILON + 1e-7
    lag = np.abs(again["frame_twists"] - run["frame_twists"]).max()
    print(f"twists by differences vs the motion's: largest gap {lag:.2e} (rad/s or m/s)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
