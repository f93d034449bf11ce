"""The long loops release the GIL (other Python threads run meanwhile), and a second call on the
same object from another thread during such a loop is a vfix.Error, not a data race."""
import threading

import numpy as np
import pytest

import vfix


def test_run_releases_the_gil_and_guards_the_solver(cartesian):
    cycle = vfix.CycleSolver(cartesian, [vfix.Dot(point=[0, 0, 0], epsilon=1e-4)], vfix.CycleConfig(mode="exact"))
    done = threading.Event()
    result = {}

    def loop():
        result["run"] = cycle.run(np.zeros(6), 300000, linear=[1e-6, 0, 0])
        done.set()

    worker = threading.Thread(target=loop)
    worker.start()
    refused = 0
    other = vfix.CycleSolver(cartesian, [])
    while not done.is_set():
        other.step(np.zeros(6))  # this thread runs while the loop does: the GIL is free
        try:
            cycle.step(np.zeros(6))
        except vfix.Error as e:
            assert "CycleSolver: in use by a call in another thread" in str(e)
            refused += 1
    worker.join()
    assert refused > 0
    assert len(result["run"]["status"]) == 300000
    assert cycle.step(np.zeros(6)).status in ("ok", "dead_band")  # free again afterwards


def test_numpy_scalars_are_numbers():
    f = vfix.Dot(point=np.zeros(3), epsilon=np.float32(0.5), facets=[np.int64(8), np.int32(6)])
    assert f.epsilon == 0.5 and f.facets == [8, 6]
    with pytest.raises(vfix.Error, match="dot: epsilon: expected a number"):
        vfix.Dot(point=np.zeros(3), epsilon=np.array([1e-4, 2e-4]))
    with pytest.raises(vfix.Error, match="dot: epsilon: expected a number, got True"):
        vfix.Dot(point=np.zeros(3), epsilon=True)
    with pytest.raises(vfix.Error, match=r"dot: facets\[0\]: expected an integer, got 8.0"):
        vfix.Dot(point=np.zeros(3), epsilon=1.0, facets=[8.0, 6])
