"""Every fixture class: constructed with the scenario's keywords, its geometry read back, and
stepped in a CycleSolver while the operator pushes against it (the fixture must hold)."""
import numpy as np
import pytest

import vfix

S = np.sin(0.2)
C = np.cos(0.2)
# type, constructor keywords, operator input per cycle (pushes out of the fixture), read-back checks
CASES = [
    (vfix.Dot, dict(point=[0, 0, 0], epsilon=1e-4), dict(linear=[1e-5, 0, 0]), dict(point=[0, 0, 0])),
    (vfix.Direction, dict(direction=[0, 0, 2], epsilon=0.05), dict(angular=[1e-3, 0, 0]), dict(direction=[0, 0, 1])),
    (vfix.Line, dict(point=[0, 0, 0], direction=[0, 0, 1], epsilon=1e-4), dict(linear=[1e-5, 0, 1e-5]),
     dict(direction=[0, 0, 1])),
    (vfix.Spin, dict(direction=[1, 0, 0], epsilon=0.05), dict(angular=[1e-3, 1e-3, 0]), dict(direction=[1, 0, 0])),
    (vfix.Plane, dict(point=[0, 0, 1e-3], normal=[0, 0, 1], epsilon=1e-4, side="below"), dict(linear=[0, 0, 1e-5]),
     dict(normal=[0, 0, 1], side="below")),
    (vfix.Sphere, dict(center=[0, 0, 0], radius=0.005, epsilon=1e-5, mode="inside", offset=0.0),
     dict(linear=[1e-4, 0, 0]), dict(radius=0.005, mode="inside")),
    (vfix.RcmCone, dict(apex=[0, 0, 0], axis=[S, 0, C], half_angle=0.2, angle_epsilon=0.05, epsilon=1e-4),
     dict(linear=[1e-5, 0, 0], angular=[0, 1e-3, 0]), dict(half_angle=0.2, angle_epsilon=0.05)),
    (vfix.PortRcm, dict(point=[0, 0, -0.01], epsilon=1e-4), dict(linear=[1e-5, 0, 0]), dict(point=[0, 0, -0.01])),
]
TYPES = ["dot", "direction", "line", "spin", "plane", "sphere", "rcm_cone", "port_rcm"]


@pytest.mark.parametrize("case, type_name", zip(CASES, TYPES), ids=TYPES)
@pytest.mark.parametrize("mode", ["linear", "exact", "nonlinear"])
def test_fixture_holds_against_the_operator(cartesian, case, type_name, mode):
    cls, kwargs, push, readback = case
    form = "nonlinear" if mode == "nonlinear" else "linear"
    fixture = cls(**kwargs, label="f", form=form)
    assert fixture.type == type_name and fixture.label == "f" and fixture.form == form
    assert fixture.epsilon == kwargs["epsilon"]
    for key, value in readback.items():
        got = getattr(fixture, key)
        if isinstance(value, str):
            assert got == value
        else:
            np.testing.assert_allclose(got, value, rtol=0, atol=1e-15)
    cycle = vfix.CycleSolver(cartesian, [fixture], vfix.CycleConfig(mode=mode, dt=1e-3, orientation_weight=1e-5))
    q = np.zeros(cartesian.dof)
    assert cycle.step(q).residuals["f"] <= 0.0  # satisfied at the start
    # allowance of the form (docs/cycle.md): the polyhedron's eps/cos(coverage) - eps in linear
    # mode, the cutting planes' relative 1e-6 in exact mode, SLSQP's feasibility in nonlinear mode
    coverage = getattr(fixture, "coverage_angle", 0.0)
    allowance = {"linear": fixture.epsilon * (1 / np.cos(coverage) - 1), "exact": 1e-6 * fixture.epsilon,
                 "nonlinear": 1e-9}[mode] + 1e-9
    worst = -np.inf
    for _ in range(200):
        r = cycle.step(q, **push)
        assert r.status in ("ok", "dead_band"), r.status
        q = q + r.dq
        worst = max(worst, r.residuals["f"])
    assert worst <= allowance
    assert worst > -fixture.epsilon  # the push reached the boundary: the fixture was active


def test_soft_role_weight_and_options_round_trip():
    f = vfix.Dot(point=[1, 2, 3], epsilon=1e-3, label="soft_dot", role="soft", weight=2.5, facets=[8, 6],
                 conservative=True, recovery_step=1e-4)
    assert (f.role, f.weight, f.facets, f.conservative, f.recovery_step) == ("soft", 2.5, [8, 6], True, 1e-4)
    assert vfix.Line(point=[0, 0, 0], direction=[1, 0, 0], epsilon=1, facets=[16]).facets == [16]
    assert vfix.Dot(point=[0, 0, 0], epsilon=1).label == "dot"  # default label: the type, as in a scenario


@pytest.mark.parametrize("make, expected", [
    (lambda: vfix.Dot(point=[0, 0], epsilon=1), r"dot: point: expected an array of shape \(3,\)"),
    (lambda: vfix.Dot(point=[0, 0, np.nan], epsilon=1), r"dot: point\[2\]: expected a finite number, got nan"),
    (lambda: vfix.Dot(point=[0, 0, 0], epsilon=-1), "dot fixture 'dot': epsilon must be a positive finite number"),
    (lambda: vfix.Dot(point=[0, 0, 0], epsilon=np.nan, label="tip"), "dot fixture 'tip': epsilon"),
    (lambda: vfix.Dot(point=[0, 0, 0], epsilon="1e-5"), "dot: epsilon: expected a number, got '1e-5'"),
    (lambda: vfix.Dot(point=[0, 0, 0], epsilon=1, form="polygon"), 'dot: form: expected one of "linear", "nonlinear"'),
    (lambda: vfix.Dot(point=[0, 0, 0], epsilon=1, role="firm"), 'dot: role: expected one of "hard", "soft"'),
    (lambda: vfix.Dot(point=[0, 0, 0], epsilon=1, facets=[12]), r"dot: facets: expected \[n, m\]"),
    (lambda: vfix.Dot(point=[0, 0, 0], epsilon=1, facets=[12, 2.5]), r"dot: facets\[1\]: expected an integer"),
    (lambda: vfix.Dot(point=[0, 0, 0], epsilon=1, facets=[2, 12]), "facets"),
    (lambda: vfix.Line(point=[0, 0, 0], direction=[0, 0, 0], epsilon=1), "line fixture 'line': direction"),
    (lambda: vfix.Plane(point=[0, 0, 0], normal=[0, 0, 1], epsilon=1, facets=[4]),
     "plane: facets: not used by a plane fixture"),
    (lambda: vfix.Plane(point=[0, 0, 0], normal=[0, 0, 1], epsilon=1, side="above"), 'plane: side: expected one of'),
    (lambda: vfix.Sphere(center=[0, 0, 0], radius=0.01, epsilon=1e-5, mode="outside"), "sphere: mode"),
    (lambda: vfix.Sphere(center=[0, 0, 0], radius=0.01, epsilon=1e-5, offset=0.02), "sphere fixture 'sphere': offset"),
    (lambda: vfix.Spin(direction=[0, 0, 1], epsilon=2.0), "spin fixture 'spin': epsilon"),
    (lambda: vfix.Dot(point=[0, 0, 0], epsilon=1, conservative=1), "dot: conservative: expected True or False"),
])
def test_bad_fixture_arguments_raise_naming_the_culprit(make, expected):
    with pytest.raises(vfix.Error, match=expected):
        make()


def test_cycle_solver_rejects_duplicate_labels_and_non_fixtures(cartesian):
    a = vfix.Dot(point=[0, 0, 0], epsilon=1e-3)
    b = vfix.Dot(point=[0, 0, 0], epsilon=2e-3)
    with pytest.raises(vfix.Error, match=r"fixtures\[1\]: label 'dot' is used by fixtures\[0\] too"):
        vfix.CycleSolver(cartesian, [a, b])
    with pytest.raises(vfix.Error, match=r"fixtures\[1\]: expected a vfix fixture"):
        vfix.CycleSolver(cartesian, [a, "dot"])
    with pytest.raises(vfix.Error, match="fixtures: expected a list of vfix fixtures"):
        vfix.CycleSolver(cartesian, 3)


def test_one_fixture_object_serves_several_solvers(cartesian):
    f = vfix.Dot(point=[0, 0, 0], epsilon=1e-4)
    one = vfix.CycleSolver(cartesian, [f])
    two = vfix.CycleSolver(cartesian, [f], vfix.CycleConfig(mode="exact"))
    q = np.zeros(6)
    assert one.step(q, linear=[1e-3, 0, 0]).residuals["dot"] <= 1e-4
    assert two.step(q, linear=[1e-3, 0, 0]).residuals["dot"] <= 1e-9
