"""vfix.solve_qp against solutions known in closed form and the KKT conditions."""
import numpy as np
import pytest

import vfix
from conftest import count


def test_projection_onto_a_half_space(rng):
    # min 1/2|x - c|^2 s.t. a.x <= b: x = c - max(0, a.c - b) a / |a|^2
    for _ in range(count(50)):
        n = int(rng.integers(1, 8))
        c, a = rng.normal(size=n), rng.normal(size=n)
        b = float(rng.normal())
        s = vfix.solve_qp(np.eye(n), -c, A=[a], b=[b])
        assert s.status == "solved"
        expected = c - max(0.0, a @ c - b) * a / (a @ a)
        np.testing.assert_allclose(s.x, expected, rtol=0, atol=1e-10)


def test_box_bounds_clip_the_unconstrained_minimum(rng):
    for _ in range(count(50)):
        n = int(rng.integers(1, 8))
        d = rng.uniform(0.5, 2.0, n)  # diagonal H: the box solution is the clipped minimum
        g = rng.normal(size=n)
        lb, ub = -rng.uniform(0, 1, n), rng.uniform(0, 1, n)
        s = vfix.solve_qp(np.diag(d), g, lb=lb, ub=ub)
        assert s.status == "solved"
        np.testing.assert_allclose(s.x, np.clip(-g / d, lb, ub), rtol=0, atol=1e-10)


def test_equality_constrained_kkt(rng):
    n, p = 5, 2
    M = rng.normal(size=(n, n))
    H = M @ M.T + n * np.eye(n)
    g, E, f = rng.normal(size=n), rng.normal(size=(p, n)), rng.normal(size=p)
    s = vfix.solve_qp(H, g, E=E, f=f)
    kkt = np.block([[H, E.T], [E, np.zeros((p, p))]])
    expected = np.linalg.solve(kkt, np.concatenate([-g, f]))[:n]
    assert s.status == "solved"
    np.testing.assert_allclose(s.x, expected, rtol=0, atol=1e-10)


def test_infeasible_names_the_conflict():
    s = vfix.solve_qp(np.eye(1), [0.0], A=[[1.0], [-1.0]], b=[-1.0, -1.0])
    assert s.status == "infeasible"
    assert sorted(s.conflict) == [("inequality", 0), ("inequality", 1)]


@pytest.mark.parametrize("kwargs, expected", [
    (dict(H=np.ones((2, 3)), g=[0, 0]), "H: expected a square"),
    (dict(H=[[1, 2], [0, 1]], g=[0, 0]), "H: expected a symmetric matrix"),
    (dict(H=np.eye(2), g=[0, 0, 0]), r"g: expected an array of shape \(2,\)"),
    (dict(H=np.eye(2), g=[0, np.nan]), r"g\[1\]: expected a finite number"),
    (dict(H=np.eye(2), g=[0, 0], A=[[1, 0, 0]], b=[1]), r"A: expected an array of shape \(m, 2\)"),
    (dict(H=np.eye(2), g=[0, 0], A=[[1, 0]]), "b: expected together with A"),
    (dict(H=np.eye(2), g=[0, 0], A=[[1, 0]], b=[1, 2]), r"b: expected an array of shape \(1,\)"),
    (dict(H=np.eye(2), g=[0, 0], lb=[0, np.nan]), r"lb\[1\]: expected a number or \+-inf, got nan"),
    (dict(H=np.eye(2), g=[0, 0], lb=[1, 0], ub=[0, 0]), r"lb\[0\]: expected <= ub\[0\]"),
])
def test_bad_qp_input(kwargs, expected):
    with pytest.raises(vfix.Error, match=expected):
        vfix.solve_qp(**kwargs)
