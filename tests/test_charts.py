"""Exact stability charts (:mod:`pinsym.charts`) against closed forms, the engine and a second
method.

Oracles, none computed by the chart code:

* one pinned node, ``lam + c e^{-lam tau_p} = 0``: a root ``j omega`` iff ``omega = c`` and
  ``c tau_p = pi/2 + 2 pi k``; the root count right of the axis is ``2 #{k >= 0: c tau_p >
  pi/2 + 2 pi k}``;
* two pinned nodes joined by an edge: the modes ``lam + c e^{-lam tau_p}`` and
  ``lam + 2 + c e^{-lam tau_p}`` (two crossing frequencies, ``c`` and ``sqrt(c^2 - 4)``);
* a star whose pinned leaves are twins: the mode ``lam + 1 + c e^{-lam tau_p}`` twice;
* the engine: certified root counts (:func:`pinsym.count_roots_right_of`) at random points of
  every region, bisection on the dominant root across the boundary, and the delay margin of
  the march (:func:`pinsym.delay_margin`) on single lines.
"""

import math
from concurrent.futures import ThreadPoolExecutor

import matplotlib
import mpmath

matplotlib.use("Agg")

import networkx as nx
import numpy as np
import pytest
import scipy.optimize as so

import pinsym as ps
from pinsym import charts, plotting
from pinsym.charts import ChartInconsistency, crossing_curves, stability_chart

ONE = ps.PinnedNetwork([[0.0]], pinned=[0], c=1.0)
PAIR = ps.PinnedNetwork([[1.0, -1.0], [-1.0, 1.0]], pinned=[0, 1], c=1.0)
PATH2 = ps.PinnedNetwork.from_graph(nx.path_graph(2), pinned=[0], c=2.0, tau_r=0.5, tau_p=0.5)


def one_count(c, tau):
    """Roots right of the axis of ``lam + c e^{-lam tau}``: two per crossing passed."""
    k = np.arange(0, 200)
    return int(2 * np.count_nonzero(c * tau > np.pi / 2 + 2 * np.pi * k))


def mode_count(a, c, tau):
    """Roots right of the axis of ``lam + a + c e^{-lam tau}`` (a >= 0): its crossings are at
    ``omega = sqrt(c^2 - a^2)``, ``omega tau = theta + 2 pi k`` with ``e^{-j theta} =
    -(a + j omega) / c``, always to the right."""
    if c <= a:
        return 0
    w = math.sqrt(c * c - a * a)
    theta = float(np.mod(-np.angle(-(a + 1j * w) / c), 2 * np.pi))
    k = np.arange(0, 200)
    return int(2 * np.count_nonzero(w * tau > theta + 2 * np.pi * k))


def random_points(chart, rng, per_region=2):
    """Random cell centres of every region (at most ``per_region`` each)."""
    out = []
    for r in range(len(chart.counts)):
        ii, jj = np.nonzero(chart.region == r)
        for q in rng.choice(ii.size, size=min(per_region, ii.size), replace=False):
            out.append((r, chart.xs[jj[q]], chart.ys[ii[q]]))
    return out


# ------------------------------------------------------------------------------ closed forms
def test_one_pinned_node_curves_are_the_closed_form():
    cc = crossing_curves(ONE, x=("c", 0.5, 4.0), y=("tau_p", 0.0, 8.0))
    assert len(cc) == 5                         # c tau_p = pi/2 + 2 pi k <= 32: k = 0..4
    for b in cc:
        k = b.branch
        # every point on its curve to rounding: the continuation's points are Newton-solved
        np.testing.assert_allclose(b.x * b.y, np.pi / 2 + 2 * np.pi * k, rtol=1e-12)
        np.testing.assert_allclose(b.omega, b.x, rtol=1e-12)
        assert (b.dx > 0).all() and (b.dy > 0).all()      # always into the right half-plane
        assert b.residual < 1e-9
        # the speed against the closed form: f = lam + c e^{-lam tau}, with c e^{-lam tau} = -lam
        # on the root, f_tau = lam^2 and f_lam = 1 + lam tau, so d lam / d tau = -lam^2 / (1 + lam tau)
        lam = 1j * b.omega
        np.testing.assert_allclose(b.dy, (-lam * lam / (1 + lam * b.y)).real, rtol=1e-9)
    ends = {b.ends for b in cc}
    assert ends <= {("x=hi", "x=lo"), ("x=hi", "y=hi"), ("x=lo", "x=hi"), ("y=hi", "x=hi")}


def test_one_pinned_node_chart_counts_at_random_points():
    ch = stability_chart(ONE, x=("c", 0.5, 4.0), y=("tau_p", 0.0, 4.0), resolution=(50, 40))
    assert ch.counts == tuple(sorted(ch.counts)) and ch.counts[0] == 0
    assert all(ch.confirmed)
    rng = np.random.default_rng(1)
    for r, x, y in random_points(ch, rng):
        if abs(x * y - (np.pi / 2 + 2 * np.pi * round((x * y - np.pi / 2) / (2 * np.pi)))) < 0.05:
            continue                            # a cell cut by a curve: its centre may be across
        assert ch.counts[r] == one_count(x, y) == ps.count_roots_right_of(ONE.replace(c=x, tau_p=y))


def test_two_crossing_frequencies():
    cc = crossing_curves(PAIR, x=("c", 1.0, 4.0), y=("tau_p", 0.0, 3.0))
    fast = [b for b in cc if np.allclose(b.omega, b.x, rtol=1e-12)]
    slow = [b for b in cc if np.allclose(b.omega ** 2, b.x ** 2 - 4, rtol=1e-9, atol=1e-12)]
    assert len(fast) == 2 and len(slow) == 2 and len(cc) == 4
    for b in slow:                              # c > 2 and the phase of -(2 + j omega) / c
        assert b.x.min() > 2
        theta = np.mod(-np.angle(-(2 + 1j * b.omega) / b.x), 2 * np.pi)
        np.testing.assert_allclose(b.omega * b.y, theta + 2 * np.pi * b.branch, rtol=1e-10)
    ch = stability_chart(PAIR, x=("c", 1.0, 4.0), y=("tau_p", 0.0, 3.0), resolution=(60, 45), curves=cc)
    rng = np.random.default_rng(2)
    for r, x, y in random_points(ch, rng, per_region=3):
        expected = mode_count(0.0, x, y) + mode_count(2.0, x, y)
        near = min(np.abs(np.hypot(b.x - x, b.y - y)).min() for b in cc)
        if near < 0.05:
            continue
        assert ch.counts[r] == expected


def test_twins_cross_with_multiplicity_two():
    star = ps.PinnedNetwork.from_graph(nx.star_graph(3), pinned=[1, 2, 3], c=1.0)
    ch = stability_chart(star, x=("c", 0.5, 3.0), y=("tau_p", 0.0, 2.0), resolution=(50, 40))
    twin = [b for b in ch.curves if b.multiplicity == 2]
    assert twin, "the leaves' mode lam + 1 + c e^{-lam tau} is a double root"
    for b in twin:
        np.testing.assert_allclose(b.omega ** 2, b.x ** 2 - 1, rtol=1e-9)
    rng = np.random.default_rng(3)
    for r, x, y in random_points(ch, rng):
        near = min(np.abs(np.hypot(b.x - x, b.y - y)).min() for b in ch.curves)
        if near < 0.05:
            continue
        assert ch.counts[r] == ps.count_roots_right_of(star.replace(c=x, tau_p=y))


# ------------------------------------------------------------------------------ the engine
def test_boundary_agrees_with_bisection_on_the_dominant_root():
    net = ps.PinnedNetwork.from_graph(nx.path_graph(5), pinned=[0, 3], c=1.0, tau_r=0.2)
    cc = crossing_curves(net, x=("c", 0.5, 5.0), y=("tau_p", 0.0, 2.0))
    first = min(cc, key=lambda b: b.y.min())
    for k in np.linspace(0, first.x.size - 1, 4)[1:-1].astype(int):
        c, tau = float(first.x[k]), float(first.y[k])

        def re(t):
            return ps.dominant_root(net.replace(c=c, tau_p=t)).real

        star = so.brentq(re, tau * (1 - 1e-3), tau * (1 + 1e-3), xtol=1e-14, rtol=1e-13)
        # the bisection's own error is ~1e-13; the dominant root's real part near the axis
        # is accurate to ~1e-12, i.e. ~1e-11 in tau: 1e-8 is the standard with room
        assert abs(star - tau) <= 1e-8 * tau


def test_directed_graph_first_crossing_equals_the_delay_margin():
    G = nx.DiGraph()
    G.add_weighted_edges_from([(0, 1, 1.0), (1, 2, 2.0), (2, 0, 0.5), (2, 3, 1.5), (3, 4, 1.0)])
    net = ps.PinnedNetwork.from_graph(G, pinned=[0], c=1.0, tau_r=0.5)
    cc = crossing_curves(net, x=("c", 0.5, 3.0), y=("tau_p", 0.0, 4.0), lines=7)
    assert len(cc) > 0 and max(b.residual for b in cc) < 1e-9
    for c in (1.5, 2.5):                        # (at c = 1 the margin, 4.22, is above the window)
        # lowest tau_p of any curve on the line c (interpolated along each polyline)
        lows = []
        for b in cc:
            s = b.x - c
            for i in np.flatnonzero(s[:-1] * s[1:] <= 0):
                f = s[i] / (s[i] - s[i + 1]) if s[i] != s[i + 1] else 0.0
                lows.append(b.y[i] + f * (b.y[i + 1] - b.y[i]))
        m = ps.delay_margin(net.replace(c=c), parameter="tau_p")
        assert m.is_crossing
        # linear interpolation between points spaced <= 2.5 % of the window: error ~1e-3
        assert min(lows) == pytest.approx(m.value, rel=2e-3)


def test_stability_switch_in_the_delay_plane():
    ch = stability_chart(PATH2, x=("tau_r", 0.0, 6.0), y=("tau_p", 0.0, 6.0), resolution=(60, 60))
    j = int(np.argmin(np.abs(ch.xs - 1.5)))
    col = [ch.counts[r] for r in ch.region[:, j]]
    runs = [(col[0], 0)] + [(b, i + 1) for i, (a, b) in enumerate(zip(col, col[1:])) if a != b]
    seq = [v for v, _ in runs]
    assert seq[:4] == [0, 2, 0, 2], seq       # stable, unstable, stable again, unstable
    for (v, i0), (_, i1) in zip(runs, runs[1:] + [(None, len(col))]):
        mid = ch.ys[(i0 + i1 - 1) // 2]
        assert ps.count_roots_right_of(PATH2.replace(tau_r=float(ch.xs[j]), tau_p=float(mid))) == v


def test_swapped_axes_give_the_same_curves():
    a = crossing_curves(ONE, x=("c", 0.5, 4.0), y=("tau_p", 0.0, 4.0))
    b = crossing_curves(ONE, x=("tau_p", 0.0, 4.0), y=("c", 0.5, 4.0))
    assert len(a) == len(b)
    for p, q in zip(sorted(a, key=lambda z: z.branch), sorted(b, key=lambda z: z.branch)):
        np.testing.assert_allclose(p.x * p.y, q.x * q.y, rtol=1e-12)
        assert (q.dx > 0).all() and (q.dy > 0).all()
        assert q.x_name == "tau_p" and q.y_name == "c"


def test_a_missing_curve_is_an_error_never_a_silent_chart():
    cc = crossing_curves(PAIR, x=("c", 1.0, 4.0), y=("tau_p", 0.0, 3.0))
    drop = [b for b in cc if b.x.min() > 2][0]           # a curve ending on two edges
    broken = charts.CrossingCurves(x=cc.x, y=cc.y, curves=tuple(b for b in cc if b is not drop),
                                   traced=cc.traced, seeds=cc.seeds, lines=cc.lines)
    with pytest.raises(ChartInconsistency):
        stability_chart(PAIR, x=("c", 1.0, 4.0), y=("tau_p", 0.0, 3.0), resolution=(40, 30),
                        curves=broken, min_cells=1)


def test_executor_does_not_change_the_chart():
    a = stability_chart(PAIR, x=("c", 1.0, 4.0), y=("tau_p", 0.0, 3.0), resolution=(30, 20),
                        executor="serial", decay=(4, 3))
    with ThreadPoolExecutor(2) as pool:
        b = stability_chart(PAIR, x=("c", 1.0, 4.0), y=("tau_p", 0.0, 3.0), resolution=(30, 20),
                            executor=pool, decay=(4, 3))
    assert a.counts == b.counts and np.array_equal(a.region, b.region)
    np.testing.assert_array_equal(a.decay, b.decay)
    # the decay grid: Re of the dominant root, negative exactly in the stable region
    for i, y in enumerate(a.decay_ys):
        for j, x in enumerate(a.decay_xs):
            n = mode_count(0.0, x, y) + mode_count(2.0, x, y)
            if abs(a.decay[i, j]) > 1e-6:
                assert (a.decay[i, j] < 0) == (n == 0)
    # ... and equal to the closed form: the rightmost root of lam + a + c e^{-lam tau} is
    # -a + W_0(-c tau e^{a tau}) / tau (tau > 0), -a - c at tau = 0; 1e-9 relative to the
    # scale 1 + c covers the engine's polish (backward error ~1e-16, condition ~1e2)
    def closed(x, y):
        if y == 0:
            return -x
        return max(float((-a + mpmath.lambertw(-x * y * mpmath.exp(a * y)) / y).real) for a in (0.0, 2.0))
    want = np.array([[closed(x, y) for x in a.decay_xs] for y in a.decay_ys])
    np.testing.assert_allclose(a.decay, want, rtol=0, atol=1e-9 * 5)
    assert a.decay_certified.all()
    # the search alone (decay_verify=False) gives the same grid, marked uncertified where
    # there is a delay (at tau_p = 0 the roots are eigenvalues, exact either way)
    c = stability_chart(PAIR, x=("c", 1.0, 4.0), y=("tau_p", 0.0, 3.0), resolution=(30, 20),
                        curves=a.curves, decay=(4, 3), decay_verify=False)
    np.testing.assert_allclose(c.decay, want, rtol=0, atol=1e-9 * 5)
    assert not c.decay_certified[c.decay_ys > 0].any() and c.decay_certified[c.decay_ys == 0].all()


# ------------------------------------------------------------------------------ errors
@pytest.mark.parametrize("x, y, match", [
    (("k", 0, 1), ("tau_p", 0, 1), "x\\[0\\]"),
    (("c", 0, 1), ("tau_p", 0, 1), "lo"),
    (("c", 1, 1), ("tau_p", 0, 1), "lo < hi"),
    (("c", 1, 2), ("c", 2, 3), "different"),
    (("tau_p", 0, 1), ("tau_p", 0, 2), "different"),
    (("c", 1, 2), ("tau_p", -1, 2), "lo"),
    ("c", ("tau_p", 0, 1), "expected \\(parameter, lo, hi\\)"),
])
def test_bad_windows_are_named(x, y, match):
    with pytest.raises(ps.ParameterError, match=match):
        crossing_curves(ONE, x=x, y=y)


def test_bad_arguments_are_named():
    with pytest.raises(ps.AssumptionError, match="pinned"):
        crossing_curves(ps.PinnedNetwork([[1.0, -1.0], [-1.0, 1.0]], pinned=[], c=1.0))
    G = nx.DiGraph([(0, 1), (2, 1)])
    with pytest.raises(ps.HypothesisViolation):
        crossing_curves(ps.PinnedNetwork.from_graph(G, pinned=[0], c=1.0))
    with pytest.raises(ps.ParameterError, match="step"):
        crossing_curves(ONE, step=0.5)
    with pytest.raises(ps.ParameterError, match="lines"):
        crossing_curves(ONE, lines=1)
    with pytest.raises(ps.ParameterError, match="resolution"):
        stability_chart(ONE, resolution=(2, 100))
    with pytest.raises(ps.ParameterError, match="xscale"):
        stability_chart(ONE, x=("c", 0.5, 2.0), y=("tau_p", 0.0, 1.0), xscale="cubic")
    with pytest.raises(ps.ParameterError, match="yscale"):
        stability_chart(ONE, x=("c", 0.5, 2.0), y=("tau_p", 0.0, 1.0), yscale="log")
    cc = crossing_curves(ONE, x=("c", 0.5, 2.0), y=("tau_p", 0.0, 1.0))
    with pytest.raises(ps.ParameterError, match="curves"):
        stability_chart(ONE, x=("c", 0.5, 3.0), y=("tau_p", 0.0, 1.0), curves=cc)
    with pytest.raises(ps.ParameterError):
        crossing_curves("not a network")


# ------------------------------------------------------------------------------ plotting
def test_plotting_draws_regions_curves_and_labels():
    ch = stability_chart(PAIR, x=("c", 1.0, 4.0), y=("tau_p", 0.0, 3.0), resolution=(40, 30))
    ax = plotting.stability_chart(ch, {"bound": (np.array([1.0, 4.0]), np.array([0.5, 0.2]))})
    labels = {t.get_text() for t in ax.texts}
    assert "0" in labels and "2" in labels
    assert len(ax.lines) >= len(ch.curves) + 1
    assert ax.get_xlabel().startswith("pinning strength")
    import matplotlib.pyplot as plt

    plt.close(ax.figure)


def test_repr_and_lookup():
    ch = stability_chart(ONE, x=("c", 0.5, 4.0), y=("tau_p", 0.0, 2.5), resolution=(30, 20))
    assert "3 regions" in repr(ch) and "CrossingCurve(" in repr(ch.curves.curves[0])
    assert ch.count_at(1.0, 1.0) == 0 and ch.count_at(1.0, 2.0) == 2
    assert ch.stable.shape == (20, 30) and ch.stable[0, 0]


# ------------------------------------------------------------------------------ command line
def _cli(*args):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "pinsym.cli", "chart", *args], capture_output=True,
                          text=True, timeout=300)


def test_cli_chart_text_json_and_figure(tmp_path):
    out = tmp_path / "chart.png"
    res = _cli("--graph", "path:5", "--pinned", "0,3", "--tau-r", "0.2", "--x", "c:0.5:5", "--y", "tau_p:0:2",
               "--resolution", "60x40", "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert "crossing curves:" in res.stdout and "certified by a root count" in res.stdout
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    res = _cli("--graph", "path:5", "--pinned", "0,3", "--tau-r", "0.2", "--x", "c:0.5:5", "--y", "tau_p:0:2",
               "--resolution", "60x40", "--json")
    import json

    data = json.loads(res.stdout)
    api = stability_chart(ps.PinnedNetwork.from_graph(nx.path_graph(5), pinned=[0, 3], c=1.0, tau_r=0.2),
                          x=("c", 0.5, 5.0), y=("tau_p", 0.0, 2.0), resolution=(60, 40))
    assert [r["count"] for r in data["regions"]] == list(api.counts)
    assert [r["certified"] for r in data["regions"]] == list(api.confirmed)
    assert len(data["curves"]) == len(api.curves)


@pytest.mark.parametrize("args, match", [
    (("--x", "c:0:5", "--y", "tau_p:0:2"), "lo"),
    (("--x", "c:a:5", "--y", "tau_p:0:2"), "numbers"),
    (("--x", "c:1", "--y", "tau_p:0:2"), "NAME:LO:HI"),
    (("--x", "c:1:2", "--y", "tau_p:0:2", "--resolution", "big"), "NXxNY"),
    (("--x", "c:1:2", "--y", "tau_p:0:2", "--out", "chart.svg"), ".png or .pdf"),
    (("--x", "k:1:2", "--y", "tau_p:0:2"), "x\\[0\\]"),
])
def test_cli_chart_errors_are_one_line(args, match, cli_here):
    import re

    res = cli_here("chart", "--graph", "path:4", "--pinned", "0", *args)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert re.search(match, res.stderr), res.stderr


def test_two_close_curves_that_cross_one_seed_line_are_both_traced():
    # a 6 x 6 grid pinned at two opposite corners: two modes cross the edge tau_r = 0 at
    # frequencies 1 % apart (one frequency cell of the sweep) and leave through the top
    # before the next seed line; a curve's start on the edge is also its edge point, which
    # must not count as a second crossing there
    G = nx.convert_node_labels_to_integers(nx.grid_2d_graph(6, 6))
    g = ps.PinnedNetwork.from_graph(G, pinned=[0, 35], c=2.0, tau_r=0.1)
    cc = crossing_curves(g, x=("tau_r", 0.0, 3.0), y=("tau_p", 0.0, 3.0))
    low = [b for b in cc if b.x.max() < 0.2]
    assert len(low) == 2
    ch = stability_chart(g, x=("tau_r", 0.0, 3.0), y=("tau_p", 0.0, 3.0), resolution=(60, 45), curves=cc)
    assert ch.count_at(0.05, 2.95) == ps.count_roots_right_of(g.replace(tau_r=0.05, tau_p=2.95)) == 4


def test_a_curve_missed_between_seed_lines_is_found_by_the_retry(monkeypatch):
    # the directed network's closed curve in (c, tau_r) spans only c in (3.33, 3.64): seed
    # lines at c = 3 and 4 (and then 3, 3.5, 4 at the coarse sweep) miss it, and the counts
    # derived without it disagree with the certified ones; the retry's added seed lines
    # find it.  The counts are checked against the engine at random points of every region.
    net = ps.paper.charts.directed_network(c=1.0)
    win = dict(x=("c", 3.0, 4.0), y=("tau_r", 0.0, 3.0), resolution=(40, 30), n_omega=200)
    ch = stability_chart(net, lines=2, **win)
    assert len(ch.curves.lines) > 2
    rng = np.random.default_rng(3)
    for r in range(len(ch.counts)):
        cells = np.argwhere(ch.region == r)
        i, j = cells[rng.integers(len(cells))]
        x, y = ch.xs[j], ch.ys[i]
        assert ch.counts[r] == ps.count_roots_right_of(net.replace(c=x, tau_r=y)), (x, y)
    # without the retry the same window is an error, never a silent chart
    monkeypatch.setattr(charts, "RETRIES", 0)
    with pytest.raises(ChartInconsistency):
        stability_chart(net, lines=2, **win)
    # and given curves are not traced again
    monkeypatch.setattr(charts, "RETRIES", 2)
    cc = crossing_curves(net, x=win["x"], y=win["y"], lines=2, n_omega=200)
    with pytest.raises(ChartInconsistency):
        stability_chart(net, x=win["x"], y=win["y"], resolution=(40, 30), curves=cc)
