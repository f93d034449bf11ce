"""vfix.Controller on a vfix.LoopbackDriver: the loop, its watchdog and fault latch, settings."""
import numpy as np
import pytest

import vfix


def make_loop(robot, settings=None, driver_settings=None, fixtures=None):
    cycle = vfix.CycleSolver(robot, fixtures or [], vfix.CycleConfig(dt=1e-3))
    driver = vfix.LoopbackDriver(np.zeros(robot.dof), driver_settings)
    return cycle, driver, vfix.Controller(driver, cycle, settings)


def test_ideal_loop_moves_the_tip_and_keeps_the_fixture(cartesian):
    dot = vfix.Dot(point=[0, 0, 0], epsilon=1e-4, label="target")
    cycle, driver, ctl = make_loop(cartesian, fixtures=[dot])
    assert ctl.settings.period_s == 1e-3  # defaults to the cycle's dt
    ctl.start()
    rec = ctl.run(300, linear=[1e-5, 0, 0])
    assert rec["status"] == ["ok"] * 300
    assert rec["measured"].shape == (300, 6) and rec["command"].shape == (300, 6)
    np.testing.assert_allclose(np.diff(rec["t"]), 1e-3, rtol=0, atol=1e-12)  # simulated clock
    # ideal loopback: the command of cycle k is the measurement of cycle k + 1
    np.testing.assert_array_equal(rec["command"][:-1], rec["measured"][1:])
    assert np.max(rec["residuals"]["target"]) <= 1e-4 * (1 / np.cos(dot.coverage_angle) - 1) + 1e-9
    x, _ = cartesian.fk(driver.actual_position)
    assert x[0] > 0.9e-4  # it moved up to the boundary of the dot
    assert ctl.counters["motion"] == 300 and ctl.counters["cycles"] == 300
    t = ctl.cycle(linear=[0, 0, 0])
    assert t.status == "ok" and t.cycle == 300 and set(t.residuals) == {"target"}


def test_read_error_latches_no_command_until_reactivation(cartesian):
    faults = vfix.LoopbackSettings(faults=[{"at": 0.0495, "kind": "read_error"}])
    _, driver, ctl = make_loop(cartesian, driver_settings=faults)
    ctl.start()
    rec = ctl.run(100, linear=[1e-6, 0, 0])
    first = rec["status"].index("fault")
    assert first == 50 and set(rec["status"][first:]) == {"fault"}
    assert ctl.faulted and driver.read_errors == 1
    writes = driver.commands_received
    ctl.run(10)
    assert driver.commands_received == writes  # nothing written while latched
    assert ctl.reactivate() and not ctl.faulted


def test_stale_input_holds(cartesian):
    _, _, ctl = make_loop(cartesian, settings=vfix.ControllerSettings(period_s=1e-3, input_timeout_s=0.01))
    ctl.start()
    ctl.cycle(linear=[1e-6, 0, 0])
    t = ctl.cycle(linear=[1e-6, 0, 0], input_time=-1.0)  # an input far older than the timeout
    assert t.status == "hold" and t.stale_input


def test_settings_errors(cartesian):
    cycle = vfix.CycleSolver(cartesian, [], vfix.CycleConfig(dt=1e-3))
    driver = vfix.LoopbackDriver(np.zeros(6))
    with pytest.raises(vfix.Error, match="period"):
        vfix.Controller(driver, cycle, vfix.ControllerSettings(period_s=2e-3))
    with pytest.raises(vfix.Error, match=r"LoopbackSettings.faults\[0\].kind: expected one of"):
        vfix.LoopbackSettings(faults=[{"at": 0.0, "kind": "explode"}])
    with pytest.raises(vfix.Error, match=r"LoopbackSettings.faults\[0\]: unknown key 'when'"):
        vfix.LoopbackSettings(faults=[{"when": 0.0, "kind": "drop"}])
    with pytest.raises(vfix.Error, match="noise"):
        vfix.LoopbackDriver(np.zeros(6), vfix.LoopbackSettings(noise=-1.0))
    with pytest.raises(vfix.Error, match=r"initial\[2\]: expected a finite number"):
        vfix.LoopbackDriver([0, 0, np.nan])
    with pytest.raises(vfix.Error, match="ControllerSettings: unknown keyword 'period'"):
        vfix.ControllerSettings(period=1e-3)
