"""Tests of pinsym.boundaries: continuation equals point-by-point margins, in any order of x.

References: the closed form pi / (2 c) of one pinned node (y' = -c y(t - tau)), and
``delay_margin`` point by point (the march, tested against closed forms in test_margins.py).
Tolerances are stated at each assertion.
"""

import math
import os
from concurrent.futures import ThreadPoolExecutor

import networkx as nx
import numpy as np
import pytest

import pinsym as ps
from pinsym.boundaries import StabilityBoundary, stability_boundary
from pinsym.margins import delay_margin


def _one(c):
    return ps.PinnedNetwork([[0.0]], pinned=[0], c=c)


# ----------------------------------------------------------------------------- stability_boundary
def test_boundary_single_node_closed_form():
    cs = np.geomspace(0.5, 8, 6)
    b = stability_boundary(lambda c: ps.PinnedNetwork([[0.0]], pinned=[0], c=c), cs)
    np.testing.assert_allclose(b.values, np.pi / (2 * cs), rtol=1e-13)   # ref: pi / (2 c)
    np.testing.assert_allclose(b.omegas, cs, rtol=1e-13)
    assert b.points[0].method == "march+newton"
    assert all(p.method == "continuation+newton" for p in b.points[1:])


def _tree_net(c):
    return ps.PinnedNetwork.from_graph(nx.random_labeled_tree(20, seed=3), pinned=[2], c=c)


def test_boundary_continuation_equals_point_by_point():
    cs = np.geomspace(6.0, 1.5, 7)
    b = stability_boundary(_tree_net, cs)
    ref = [delay_margin(_tree_net(c)) for c in cs]
    np.testing.assert_allclose(b.values, [r.value for r in ref], rtol=1e-10)
    np.testing.assert_allclose(b.omegas, [r.omega for r in ref], rtol=1e-10)
    assert sum(p.method == "continuation+newton" for p in b.points) >= 5


def test_boundary_thread_pool_identical():
    cs = np.geomspace(6.0, 1.5, 5)
    serial = stability_boundary(_tree_net, cs, executor="serial")
    with ThreadPoolExecutor(max_workers=2) as pool:
        threaded = stability_boundary(_tree_net, cs, executor=pool)
    assert np.array_equal(serial.values, threaded.values)
    assert np.array_equal(serial.omegas, threaded.omegas)
    assert [p.bracket for p in serial.points] == [p.bracket for p in threaded.points]


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="a process pool needs two CPUs")
def test_boundary_process_pool_identical_to_serial():
    # the checks on the spawn pool of executor=None / "processes", whose workers run with
    # pinsym.reproduce.DETERMINISTIC_ENV: same numbers, same order as in this process
    cs = np.geomspace(6.0, 1.5, 7)
    serial = stability_boundary(_tree_net, cs, executor="serial")
    pooled = stability_boundary(_tree_net, cs, executor="processes")
    default = stability_boundary(_tree_net, cs)
    for other in (pooled, default):
        assert np.array_equal(serial.values, other.values)
        assert np.array_equal(serial.omegas, other.omegas)
        assert [(p.bracket, p.evaluations, p.method) for p in serial.points] == \
            [(p.bracket, p.evaluations, p.method) for p in other.points]


def test_boundary_restarts_when_continuation_lands_on_a_later_crossing(capsys):
    # from c = 1.2 the secant prediction at c = 6 lands on a later crossing (w tau = 5 pi / 2);
    # the check finds a root already unstable below it and the point is recomputed by marching
    cs = [1.0, 1.2, 6.0]
    b = stability_boundary(lambda c: ps.PinnedNetwork([[0.0]], pinned=[0], c=c), cs,
                                  progress=True)
    np.testing.assert_allclose(b.values, np.pi / (2 * np.array(cs)), rtol=1e-13)
    assert b.restarts == 1 and b.points[2].method == "march+newton"
    err = capsys.readouterr().err
    assert "restart at c = 6" in err


def test_boundary_quiet_without_progress(capsys):
    stability_boundary(lambda c: ps.PinnedNetwork([[0.0]], pinned=[0], c=c), [1.0, 2.0])
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == ""


def test_boundary_bad_inputs():
    ok = lambda c: ps.PinnedNetwork([[0.0]], pinned=[0], c=c)  # noqa: E731
    with pytest.raises(ps.ParameterError, match="cs"):
        stability_boundary(ok, [])
    with pytest.raises(ps.ParameterError, match="cs"):
        stability_boundary(ok, [[1.0, 2.0]])
    with pytest.raises(ps.ParameterError, match="cs"):
        stability_boundary(ok, [1.0, math.nan])
    with pytest.raises(ps.ParameterError, match="make_net"):
        stability_boundary(lambda c: None, [1.0])
    with pytest.raises(ps.ParameterError, match="make_net"):
        stability_boundary(3.0, [1.0])
    with pytest.raises(ps.ParameterError, match="parameter"):
        stability_boundary(ok, [1.0], parameter="c")


def test_boundary_process_pool_spawn():
    # tasks carry plain data (Laplacian, pinned set, c, delays), so a spawn pool works
    import multiprocessing as mpc
    from concurrent.futures import ProcessPoolExecutor

    cs = [1.0, 2.0, 3.0]
    make = lambda c: ps.PinnedNetwork([[0.0]], pinned=[0], c=c)  # noqa: E731  (not picklable)
    serial = stability_boundary(make, cs)
    with ProcessPoolExecutor(max_workers=2, mp_context=mpc.get_context("spawn")) as pool:
        pooled = stability_boundary(make, cs, executor=pool)
    assert np.array_equal(serial.values, pooled.values)



def test_hypothesis_violation():
    L = np.array([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])   # node 2 unpinned, isolated
    with pytest.raises(ps.HypothesisViolation):
        stability_boundary(lambda c: ps.PinnedNetwork(L, pinned=[0], c=c), [1.0])


# ----------------------------------------------------------------------------- any order of x
@pytest.mark.parametrize("kind", ["reversed", "shuffled"])
def test_any_order_of_x_gives_the_same_curve(kind):
    cs = np.geomspace(1.5, 6.0, 7)
    ref = stability_boundary(_tree_net, cs, executor="serial")
    xs = cs[::-1] if kind == "reversed" else np.random.default_rng(5).permutation(cs)
    got = stability_boundary(_tree_net, xs, executor="serial")
    assert np.array_equal(got.x, xs)                                   # the caller's order
    o = np.argsort(xs)
    np.testing.assert_allclose(got.values[o], ref.values, rtol=1e-10)  # ref: the sorted run
    np.testing.assert_allclose(got.omegas[o], ref.omegas, rtol=1e-10)
    assert [p.value for p in got.points] == list(got.values)
    assert sorted(got.order.tolist()) == list(range(len(xs)))


def test_continuation_order_rule():
    # ascending if xs[0] <= xs[-1], descending otherwise; a sorted input is continued as given
    b = stability_boundary(_one, [4.0, 1.0, 2.0, 8.0])
    assert b.order.tolist() == [1, 2, 0, 3]
    b = stability_boundary(_one, [8.0, 1.0, 4.0, 2.0])
    assert b.order.tolist() == [0, 2, 3, 1]
    np.testing.assert_allclose(b.values, np.pi / (2 * b.x), rtol=1e-13)   # ref: pi / (2 c)
    assert b.points[0].method == "march+newton"


def test_boundary_is_a_dataclass_of_float_arrays():
    b = stability_boundary(_one, [2.0, 1.0])
    assert isinstance(b, StabilityBoundary) and b.cs is b.x
    for a in (b.x, b.values, b.omegas, b.speeds):
        assert isinstance(a, np.ndarray) and a.dtype == float and a.shape == (2,)
    r = repr(b)
    assert r.startswith("StabilityBoundary(parameter='tau_p', points=2, x=[1, 2]") and len(r) < 200


def test_boundary_plot_shortcut():
    b = stability_boundary(_one, [1.0, 2.0, 4.0])
    ax = b.plot(bounds={"half": (b.x, 0.5 * b.values)})
    assert len(ax.collections) == 2 and len(ax.lines) == 2
