"""pinsym.paper.charts (notebook 06) against references it does not compute itself.

Oracles and tolerances:

* one pinned node alone, ``y' = -c y(t - tau_p)``: ``tau_p^* = tau_p^M = pi / (2 c)`` and the
  exact first crossing is ``pi / (2 c)`` too (closed form), so every ratio is 1; to 1e-9, the
  Newton tolerance of :func:`pinsym.stability_boundary` (its points converge to ~1e-12);
* the exact margins of :func:`bound_gaps` against :func:`pinsym.delay_margin` on each network
  separately (march and Newton from zero delay, not continued along ``c``): 1e-9, both solve
  ``Delta(j omega) v = 0`` by Newton to rounding;
* ``tau_p^*`` against ``H(c, L_qq)`` of :func:`pinsym.gershgorin_delay_bound` at its default 30
  digits (the module uses 15): 1e-12;
* the runs of :func:`switches` against the certified count :func:`pinsym.count_roots_right_of`
  at each run's midpoint (exact integers), and their ends against every crossing delay
  ``tau + 2 pi k / omega`` of :func:`pinsym.margins.crossing_delays` (a frequency sweep, not the
  chart's continuation): 2e-3, the linear interpolation between traced points that lie up to
  2.5 % of the window apart (the module's documented accuracy, about 1e-3);
* the first crossing read off a chart (``bound_gaps(chart=)``) against ``tau_p^M`` of one pinned
  node of an undirected graph, which is the exact first crossing: 2e-3 likewise;
* the directed network: (H), its ring, its weights and its pinned set read back from ``L``.
"""

import math

import networkx as nx
import numpy as np
import pytest

import pinsym as ps
from pinsym.errors import AssumptionError, ParameterError
from pinsym.margins import crossing_delays
from pinsym.paper import charts as pc

ALONE = ps.PinnedNetwork([[0.0]], pinned=[0], c=1.0)
PATH4 = ps.PinnedNetwork.from_graph(nx.path_graph(4), pinned=[0], c=1.0)          # node 0: degree 1, tau_r = 0
PATH2 = ps.PinnedNetwork.from_graph(nx.path_graph(2), pinned=[0], c=2.0, tau_r=0.5, tau_p=0.5)
TWO_PINS = ps.PinnedNetwork.from_graph(nx.path_graph(4), pinned=[0, 3], c=1.0)


# ------------------------------------------------------------------------------ bound_gaps
def test_one_node_alone_every_ratio_is_one():
    cs = [0.5, 1.0, 2.0, 4.0]
    g = pc.bound_gaps(ALONE, cs)
    ref = np.pi / (2 * np.asarray(cs))                          # ref: closed form pi / (2 c)
    np.testing.assert_allclose(g.exact, ref, rtol=1e-9)
    np.testing.assert_allclose(g.tau_p_star, ref, rtol=1e-12)
    np.testing.assert_allclose(g.tau_p_M, ref, rtol=1e-12)
    np.testing.assert_allclose(g.ratio_star, 1.0, rtol=1e-9)
    np.testing.assert_allclose(g.ratio_M, 1.0, rtol=1e-9)
    np.testing.assert_allclose(g.omega, cs, rtol=1e-9)           # ref: the root j c
    assert g.status == ("crossing",) * 4 and g.source == "boundary" and g.pinned == (0,)


def test_exact_margins_equal_delay_margin_point_by_point():
    cs = [0.7, 1.5, 3.0]
    g = pc.bound_gaps(PATH4, cs, executor="serial")
    ref = [ps.delay_margin(PATH4.replace(c=c)).value for c in cs]   # each point on its own
    np.testing.assert_allclose(g.exact, ref, rtol=1e-9)
    # one pinned node of an undirected graph at tau_r = 0: the derived tau_p^M is the first crossing
    np.testing.assert_allclose(g.ratio_M, 1.0, rtol=1e-8)
    # Prop. 1: tau_p^* = H(c, L_00), L_00 = 1, computed at the default 30 digits
    np.testing.assert_allclose(g.tau_p_star, [ps.gershgorin_delay_bound(c, 1.0) for c in cs], rtol=1e-12)
    assert np.all(g.ratio_star > 1)
    assert "BoundGaps(" in repr(g) and len(repr(g)) < 600


def test_two_pinned_nodes_have_no_single_pin_bound():
    g = pc.bound_gaps(TWO_PINS, [1.0, 2.0], executor="serial")
    assert g.tau_p_M is None and g.ratio_M is None
    np.testing.assert_allclose(g.exact, [ps.delay_margin(TWO_PINS.replace(c=c)).value for c in (1.0, 2.0)],
                               rtol=1e-9)
    with pytest.raises(AssumptionError, match="exactly one pinned node"):
        pc.bound_gaps(TWO_PINS, [1.0], single_pin=True)


def test_first_crossing_read_off_a_chart():
    ch = ps.stability_chart(PATH4, x=("c", 1.0, 4.0), y=("tau_p", 0.0, 3.0), resolution=(30, 40))
    g = pc.bound_gaps(PATH4, [1.0, 2.0, 3.0, 4.0], chart=ch)
    assert g.source == "chart"
    j = [int(np.argmin(np.abs(ch.xs - c))) for c in (1.0, 2.0, 3.0, 4.0)]
    np.testing.assert_allclose(g.c, ch.xs[j], rtol=0)              # the columns' centres
    crossing = np.array([s == "crossing" for s in g.status])
    assert crossing.sum() >= 3
    # tau_p^M (secular equation) is the exact first crossing here; the chart's is interpolated
    np.testing.assert_allclose(g.exact[crossing], g.tau_p_M[crossing], rtol=2e-3)
    # above the window: inf, and the ratio is a lower bound only
    above = ~crossing
    assert np.all(np.isinf(g.exact[above])) and all(s == "stable in window" for s in np.array(g.status)[above])
    assert np.all(g.tau_p_M[above] > 3.0)
    ax = g.plot()
    assert len(ax.get_lines()) == 3                                # ratio = 1, and the two ratios


@pytest.mark.parametrize("kwargs, error, match", [
    ({"cs": []}, ParameterError, "cs"),
    ({"cs": [1.0, -1.0]}, ParameterError, "cs"),
    ({"cs": [[1.0]]}, ParameterError, "cs"),
    ({"cs": ["a"]}, ParameterError, "cs"),
    ({"cs": [1.0, math.inf]}, ParameterError, "cs"),
    ({"single_pin": "yes"}, ParameterError, "single_pin"),
    ({"net": "not a network"}, ParameterError, "net"),
    ({"net": ps.PinnedNetwork([[1.0, -1.0], [-1.0, 1.0]], pinned=[])}, AssumptionError, "pinned"),
    ({"net": ps.PinnedNetwork([[0.0, 0.0], [0.0, 0.0]], pinned=[0])}, AssumptionError, "hypothesis"),
])
def test_bound_gaps_bad_input(kwargs, error, match):
    args = {"net": PATH4, "cs": [1.0], **kwargs}
    with pytest.raises(error, match=match):
        pc.bound_gaps(args["net"], args["cs"], single_pin=args.get("single_pin"))


def test_bound_gaps_chart_must_be_a_c_tau_p_chart_from_zero():
    ch = ps.stability_chart(ALONE, x=("tau_p", 0.0, 3.0), y=("c", 0.5, 2.0), resolution=(10, 10))
    with pytest.raises(ParameterError, match="plane"):
        pc.bound_gaps(ALONE, [1.0], chart=ch)
    ch = ps.stability_chart(ALONE, x=("c", 0.5, 2.0), y=("tau_p", 0.5, 3.0), resolution=(10, 10))
    with pytest.raises(ParameterError, match="tau_p = 0"):
        pc.bound_gaps(ALONE, [1.0], chart=ch)
    ch = ps.stability_chart(ALONE, x=("c", 0.5, 2.0), y=("tau_p", 0.0, 3.0), resolution=(10, 10))
    with pytest.raises(ParameterError, match="inside the chart's window"):
        pc.bound_gaps(ALONE, [3.0], chart=ch)
    with pytest.raises(ParameterError, match="StabilityChart"):
        pc.bound_gaps(ALONE, [1.0], chart="chart")


# ------------------------------------------------------------------------------ switches
@pytest.fixture(scope="module")
def path2_chart():
    return ps.stability_chart(PATH2, x=("tau_r", 0.0, 6.0), y=("tau_p", 0.0, 6.0), resolution=(60, 60))


def test_stability_switch_on_the_two_node_path(path2_chart):
    ch = path2_chart
    runs = pc.switches(ch, 1.5)
    x = float(ch.xs[np.argmin(np.abs(ch.xs - 1.5))])              # the column switches() reads
    assert [k for _, _, k in runs][:4] == [0, 2, 0, 2], runs       # stable, unstable, stable again, unstable
    assert runs[0][0] == 0.0 and runs[-1][1] == 6.0
    assert all(a[1] == b[0] for a, b in zip(runs, runs[1:]))       # contiguous
    for lo, hi, k in runs:                                         # ref: the certified count at the midpoint
        assert ps.count_roots_right_of(PATH2.replace(tau_r=x, tau_p=0.5 * (lo + hi))) == k, (lo, hi, k)
    # ref: every crossing delay tau + 2 pi k / omega of the frequency sweep on this line
    line = PATH2.replace(tau_r=x)
    delays = sorted(cr.tau + 2 * np.pi * k / cr.omega for cr in crossing_delays(line)
                    for k in range(20) if cr.tau + 2 * np.pi * k / cr.omega < 6.0)
    ends = [hi for _, hi, _ in runs[:-1]]
    assert len(ends) == len(delays), (ends, delays)
    np.testing.assert_allclose(ends, delays, rtol=2e-3)
    assert ends[0] == pytest.approx(ps.delay_margin(line).value, rel=2e-3)   # the first one: the margin
    assert pc.regained(runs)[0] == runs[2]


def test_switches_of_one_node_alone():
    ch = ps.stability_chart(ALONE, x=("c", 0.5, 1.5), y=("tau_p", 0.0, 9.0), resolution=(5, 90))
    runs = pc.switches(ch, 1.0)                                    # column centre 1.0 exactly
    assert [k for _, _, k in runs] == [0, 2, 4]
    # ref: c tau_p = pi/2 + 2 pi k (closed form), at c = 1
    np.testing.assert_allclose([runs[0][1], runs[1][1]], [np.pi / 2, 2.5 * np.pi], rtol=2e-3)
    assert pc.regained(runs) == ()


def test_switches_bad_input(path2_chart):
    with pytest.raises(ParameterError, match="StabilityChart"):
        pc.switches(object(), 1.0)
    with pytest.raises(ParameterError, match="window"):
        pc.switches(path2_chart, 7.0)
    with pytest.raises(ParameterError, match="x"):
        pc.switches(path2_chart, math.nan)


def test_regained():
    runs = [(0.0, 1.0, 0), (1.0, 2.0, 2), (2.0, 3.0, 0), (3.0, 4.0, 4), (4.0, 5.0, 0)]
    assert pc.regained(runs) == ((2.0, 3.0, 0), (4.0, 5.0, 0))
    assert pc.regained([(0.0, 1.0, 2), (1.0, 2.0, 0)]) == ((1.0, 2.0, 0),)   # unstable first, then stable
    assert pc.regained([]) == ()
    for bad in ([(0.0, 1.0)], [(1.0, 0.0, 0)], [(0.0, 1.0, -2)], [(0.0, 1.0, 1.5)]):
        with pytest.raises(ParameterError, match="runs"):
            pc.regained(bad)


# ------------------------------------------------------------------------------ chart_bounds
def test_bounds_in_the_c_tau_p_plane():
    b = pc.chart_bounds(PATH4, ("c", 1.0, 4.0), ("tau_p", 0.0, 3.0), points=5)
    assert set(b) == {pc.LABEL_STAR, pc.LABEL_M}
    cs, star = b[pc.LABEL_STAR]
    np.testing.assert_allclose(cs, np.linspace(1.0, 4.0, 5), rtol=0)
    np.testing.assert_allclose(star, [ps.gershgorin_delay_bound(c, 1.0) for c in cs], rtol=1e-12)
    cm, tm = b[pc.LABEL_M]                                          # ref: the exact first crossing
    np.testing.assert_allclose(tm, [ps.delay_margin(PATH4.replace(c=c)).value for c in cm], rtol=1e-8)
    # swapped axes: the same curves, transposed; log spacing
    s = pc.chart_bounds(PATH4, ("tau_p", 0.0, 3.0), ("c", 1.0, 4.0), points=5, xscale="log")
    np.testing.assert_allclose(s[pc.LABEL_STAR][1], np.geomspace(1.0, 4.0, 5), rtol=0)
    np.testing.assert_allclose(s[pc.LABEL_STAR][0], [ps.gershgorin_delay_bound(c, 1.0) for c in np.geomspace(1, 4, 5)],
                               rtol=1e-12)
    # tau_p^M only where Prop. single_pin_thm1 applies
    assert set(pc.chart_bounds(TWO_PINS, ("c", 1.0, 4.0), ("tau_p", 0.0, 3.0), points=3)) == {pc.LABEL_STAR}
    assert set(pc.chart_bounds(PATH4.replace(tau_r=0.1), ("c", 1.0, 4.0), ("tau_p", 0.0, 3.0), points=3)) == {
        pc.LABEL_STAR}
    assert set(pc.chart_bounds(PATH4, ("c", 1.0, 4.0), ("tau_p", 0.0, 3.0), points=3, single_pin=False)) == {
        pc.LABEL_STAR}


def test_bounds_in_the_delay_planes():
    net = PATH4.replace(c=2.0, tau_p=0.3)
    b = pc.chart_bounds(net, ("tau_r", 0.0, 2.0), ("tau_p", 0.0, 1.0))
    xs, ys = b[pc.LABEL_STAR]
    np.testing.assert_allclose(xs, [0.0, 2.0], rtol=0)             # Prop. 1 holds for every tau_r
    np.testing.assert_allclose(ys, ps.gershgorin_delay_bound(2.0, 1.0), rtol=1e-12)
    # (c, tau_r): the vertical line where tau_p^*(c) = tau_p; one node alone: c* = pi / (2 tau_p)
    xs, ys = pc.chart_bounds(ALONE.replace(tau_p=0.5), ("c", 1.0, 4.0), ("tau_r", 0.0, 2.0))[pc.LABEL_STAR]
    np.testing.assert_allclose(xs, np.pi, rtol=1e-9)               # ref: closed form
    np.testing.assert_allclose(ys, [0.0, 2.0], rtol=0)
    xs, ys = pc.chart_bounds(ALONE.replace(tau_p=0.5), ("tau_r", 0.0, 2.0), ("c", 1.0, 4.0))[pc.LABEL_STAR]
    np.testing.assert_allclose(ys, np.pi, rtol=1e-9)
    # the whole window guaranteed (c tau_p < pi/2 everywhere), or none of it: no line
    assert pc.chart_bounds(ALONE.replace(tau_p=0.1), ("c", 1.0, 4.0), ("tau_r", 0.0, 2.0)) == {}
    assert pc.chart_bounds(ALONE.replace(tau_p=5.0), ("c", 1.0, 4.0), ("tau_r", 0.0, 2.0)) == {}


@pytest.mark.parametrize("kwargs, error, match", [
    ({"x": ("c", 1.0, 4.0), "y": ("c", 0.1, 1.0)}, ParameterError, "planes"),
    ({"x": ("k", 1.0, 4.0)}, ParameterError, "x"),
    ({"x": ("c", 4.0, 1.0)}, ParameterError, "lo < hi"),
    ({"x": ("c", 0.0, 1.0)}, ParameterError, "c"),
    ({"x": "c"}, ParameterError, "parameter, lo, hi"),
    ({"points": 1}, ParameterError, "points"),
    ({"xscale": "cubic"}, ParameterError, "xscale"),
    ({"single_pin": 1}, ParameterError, "single_pin"),
    ({"net": TWO_PINS, "single_pin": True}, AssumptionError, "exactly one pinned node"),
    ({"net": PATH4.replace(tau_r=0.1), "single_pin": True}, AssumptionError, "tau_r = 0"),
    ({"x": ("tau_r", 0.0, 1.0), "single_pin": True}, AssumptionError, "tau_r = 0"),
    ({"net": ps.PinnedNetwork([[1.0, -1.0], [-1.0, 1.0]], pinned=[])}, AssumptionError, "pinned"),
])
def test_chart_bounds_bad_input(kwargs, error, match):
    args = {"net": PATH4, "x": ("c", 1.0, 4.0), "y": ("tau_p", 0.0, 3.0), **kwargs}
    with pytest.raises(error, match=match):
        pc.chart_bounds(args["net"], args["x"], args["y"], points=args.get("points", 3),
                        xscale=args.get("xscale", "linear"), single_pin=args.get("single_pin"))


def test_single_pin_bound_is_left_out_for_a_directed_network():
    net = pc.directed_network(n=6, chords=3, pins=1, seed=1)
    assert not np.isreal(np.linalg.eigvals(net.L)).all()          # complex spectrum: Prop. single_pin_thm1 fails
    assert set(pc.chart_bounds(net.replace(tau_r=0.0), ("c", 1.0, 2.0), ("tau_p", 0.0, 1.0), points=2)) == {
        pc.LABEL_STAR}
    with pytest.raises(AssumptionError):
        pc.chart_bounds(net.replace(tau_r=0.0), ("c", 1.0, 2.0), ("tau_p", 0.0, 1.0), points=2, single_pin=True)


# ------------------------------------------------------------------------------ directed_network
def test_directed_network():
    net = pc.directed_network()
    n, chords, pins = 20, 20, 3
    assert net.n == n and net.m == pins and (net.c, net.tau_r, net.tau_p) == (3.6, 0.5, 0.5)
    net.check_H()                                                  # (H): no HypothesisViolation
    assert net.source_components() == [list(range(n))]             # strongly connected: one source, all nodes
    L = np.asarray(net.L)
    W = -(L - np.diag(np.diag(L)))                                 # W[v, u]: weight of the link u -> v
    assert (W != W.T).any()                                        # directed
    assert np.count_nonzero(W) == n + chords
    assert all(W[(i + 1) % n, i] > 0 for i in range(n))            # the ring 0 -> 1 -> ... -> n-1 -> 0
    weights = W[W > 0]
    assert weights.min() >= 0.5 and weights.max() <= 2.0
    out_strength = W.sum(axis=0)                                   # ref: read back from L
    assert list(net.pinned) == sorted(np.argsort(-out_strength, kind="stable")[:pins].tolist())
    assert np.abs(np.linalg.eigvals(L).imag).max() > 0.1           # complex spectrum
    again = pc.directed_network()
    assert np.array_equal(again.L, net.L) and again.pinned == net.pinned   # seeded
    assert not np.array_equal(pc.directed_network(seed=1).L, net.L)
    small = pc.directed_network(n=5, chords=0, pins=1, c=1.0, tau_r=0.0, tau_p=0.2)
    assert np.count_nonzero(np.asarray(small.L) - np.diag(np.diag(small.L))) == 5 and small.tau_p == 0.2


@pytest.mark.parametrize("kwargs, match", [
    ({"n": 2}, "n"), ({"n": 4.0}, "n"), ({"chords": -1}, "chords"), ({"n": 4, "chords": 9}, "chords"),
    ({"pins": 0}, "pins"), ({"n": 4, "chords": 0, "pins": 5}, "pins"), ({"seed": -1}, "seed"), ({"c": -1.0}, "c"),
    ({"tau_p": math.nan}, "tau_p"),
])
def test_directed_network_bad_input(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        pc.directed_network(**kwargs)


def test_a_crossing_below_the_lowest_cell_is_not_read_as_a_margin():
    # c tau_p = pi/2 below the lowest cell centre 0.375 for c > 4.19: the first run is already unstable
    ch = ps.stability_chart(ALONE, x=("c", 4.5, 6.0), y=("tau_p", 0.0, 3.0), resolution=(4, 4))
    g = pc.bound_gaps(ALONE, [5.0], chart=ch, single_pin=False)
    assert g.status == ("below the grid",) and np.isnan(g.exact).all() and np.isnan(g.ratio_star).all()
    assert g.tau_p_M is None
