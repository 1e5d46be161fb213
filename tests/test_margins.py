"""Tests of pinsym.margins against closed forms and brute force.

References (none produced by the code under test):
* one pinned node alone, y' = -c y(t - tau): first crossing pi / (2 c) at omega = c;
* all nodes pinned, tau_r = 0: decoupled modes j w + theta + c e^{-j w tau} = 0, so
  w = sqrt(c^2 - theta^2) and tau = (-arg(-(theta + j w)/c) mod 2 pi) / w for theta < c;
* 2-node path, one end pinned, tau_r = 0: c^2 (z + 1) = z (z + 4), tau = acos(-c/(z + 4))/sqrt(z);
* tau_r > 0: a brute-force scan of count_roots_right_of over a tau_p grid;
* Lambert: W_k(-c tau)/tau for a single node (scipy.special.lambertw).
"""

import networkx as nx
import numpy as np
import pytest
import scipy.special

from pinsym import PinnedNetwork, count_roots_right_of
from pinsym.errors import AssumptionError, ParameterError
from pinsym.margins import (crossing_delays, degree_l_network, exact_delay_margin,
                            gershgorin_margin_table, lambert_engine_comparison)


@pytest.mark.parametrize("c", [0.3, 1.0, 7.0])
def test_single_node_crossing(c):
    net = PinnedNetwork([[0.0]], pinned=[0], c=c)
    (x,) = crossing_delays(net)
    np.testing.assert_allclose([x.tau_p, x.omega], [np.pi / (2 * c), c], rtol=1e-12)  # ref: closed form
    m = exact_delay_margin(net)
    np.testing.assert_allclose(m.value, np.pi / (2 * c), rtol=1e-12)
    assert m.bracket[0] < m.value < m.bracket[1] and m.gap <= 1e-3


def test_all_pinned_decoupled_modes():
    c = 5.0
    net = PinnedNetwork.from_graph(nx.complete_graph(3), pinned=[0, 1, 2], c=c)   # theta = 0, 3, 3
    ref = []
    for th in (0.0, 3.0):
        w = np.sqrt(c * c - th * th)
        ref.append((np.mod(-np.angle(-(th + 1j * w) / c), 2 * np.pi) / w, w))
    ref.sort()
    got = crossing_delays(net)
    # theta = 3 is a double eigenvalue: its crossing may be reported once per eigenvalue of G
    taus = sorted({round(x.tau_p, 10) for x in got})
    np.testing.assert_allclose(taus, [t for t, _ in ref], rtol=1e-9)   # ref: decoupled closed form
    np.testing.assert_allclose(exact_delay_margin(net).value, ref[0][0], rtol=1e-10)


@pytest.mark.parametrize("c", [0.5, 2.0])
def test_two_node_path_matches_secular_equation(c):
    # c^2 (z + 1) = z (z + 4)  <=>  z^2 + (4 - c^2) z - c^2 = 0, the positive root
    z = max(np.roots([1.0, 4 - c * c, -c * c]).real)
    ref = np.arccos(-c / (z + 4)) / np.sqrt(z)
    net = degree_l_network("star", 1, c=c)
    np.testing.assert_allclose(exact_delay_margin(net).value, ref, rtol=1e-10)  # ref: closed form


def test_transmission_delay_against_brute_force_scan():
    net = degree_l_network("star", 2, c=1.0, tau_r=0.7)
    m = exact_delay_margin(net)
    grid = np.linspace(0.0, 1.47 * m.value, 31)     # no grid point on the margin
    unstable = [t for t in grid if count_roots_right_of(net.replace(tau_p=float(t)), 0.0) > 0]
    first = unstable[0]
    step = grid[1] - grid[0]
    assert first - step < m.value <= first     # ref: brute-force count on a grid


def test_degree_l_network():
    star, comp = degree_l_network("star", 4), degree_l_network("complete", 4)
    assert star.n == 5 and star.degrees[0] == 4 and star.pinned == (0,)
    assert comp.n == 5 and set(comp.degrees.tolist()) == {4.0}
    with pytest.raises(ParameterError):
        degree_l_network("ring", 2)
    with pytest.raises(ParameterError):
        degree_l_network("star", 0)


def test_star_and_complete_share_margin_without_transmission_delay():
    # symmetric modes of both obey x' = y - x, y' = l (x - y) - c y(t - tau_p)
    rows = gershgorin_margin_table([("star", 3, 1.0, 0.0), ("complete", 3, 1.0, 0.0)])
    np.testing.assert_allclose(rows[0].exact, rows[1].exact, rtol=1e-10)
    assert all(r.exact > r.H and np.isclose(r.ratio, r.exact / r.H) for r in rows)


def test_margin_errors():
    net = degree_l_network("star", 2)
    with pytest.raises(ParameterError):
        exact_delay_margin(net, parameter="tau_r")
    with pytest.raises(ParameterError):
        exact_delay_margin(net, rtol=0.5)
    with pytest.raises(AssumptionError):
        crossing_delays(net.replace(pinned=[]))


@pytest.mark.parametrize("c, tau, stable", [(1.0, 1.0, True), (2.0, 1.0, False)])
def test_lambert_comparison_single_node(c, tau, stable):
    net = PinnedNetwork([[0.0]], pinned=[0], c=c, tau_r=tau, tau_p=tau)
    r = lambert_engine_comparison(net, k=6)
    assert r.max_distance < 1e-12
    ref = scipy.special.lambertw(-c * tau, 0) / tau          # ref: W_0(-c tau) / tau
    np.testing.assert_allclose(r.rightmost_lambert, ref, rtol=1e-13)
    assert r.lambert_stable == r.engine_stable == stable     # c tau < pi/2 iff stable


def test_lambert_comparison_ring_and_branches():
    net = PinnedNetwork.from_graph(nx.cycle_graph(8), pinned=[0, 4], c=1.0, tau_r=0.5, tau_p=0.5)
    r = lambert_engine_comparison(net, k=8)
    assert r.max_distance < 1e-10 and 0 in r.branch_of
    with pytest.raises(ParameterError):
        lambert_engine_comparison(net, branches=[1, 2])


@pytest.mark.parametrize("make", [
    lambda: degree_l_network("star", 4, c=1.0, tau_r=0.3),
    lambda: degree_l_network("complete", 4, c=10.0, tau_r=1.0),
    lambda: PinnedNetwork.from_graph(nx.path_graph(6), pinned=[0, 3], c=2.0, tau_r=0.3),
    lambda: PinnedNetwork.from_graph(nx.cycle_graph(8), pinned=[0, 1, 5], c=0.7, tau_r=0.5),
    lambda: PinnedNetwork.from_graph(nx.gnp_random_graph(12, 0.4, seed=3), pinned=[2, 7], c=4.0,
                                     tau_r=0.2),
], ids=["star4", "K5-tau_r1", "path6-two-pinned", "ring8-three-pinned", "gnp12"])
def test_sweep_and_march_margins_agree(make):
    # Two independent algorithms (they share only the engine's root count): the frequency
    # sweep + Brent of exact_delay_margin and the march + Newton of charts.delay_margin.
    # Both refine the same crossing to near machine precision (Brent: xtol 1e-15, rtol 1e-14
    # in omega; Newton: relative step <= 4 eps), so 1e-9 relative leaves room for the
    # conditioning of tau = phase / omega and still fails on any other crossing.
    from pinsym import charts

    net = make()
    sweep, march = exact_delay_margin(net), charts.delay_margin(net)
    assert type(sweep) is type(march) is charts.DelayMargin
    assert (sweep.method, march.method) == ("sweep+count", "march+newton")
    assert sweep.is_crossing and march.is_crossing
    np.testing.assert_allclose(march.value, sweep.value, rtol=1e-9)
    np.testing.assert_allclose(march.omega, sweep.omega, rtol=1e-9)
    assert sweep.bracket[0] < march.value < sweep.bracket[1]       # each inside the other's
    assert march.bracket[0] < sweep.value < march.bracket[1]       # certified bracket
