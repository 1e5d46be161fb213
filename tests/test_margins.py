"""Tests of pinsym.margins against closed forms, brute force and Proposition single_pin_thm1.

References are independent of the code under test: closed forms derived below (evaluated
with mpmath at 30 digits), a scalar root-finder on a decoupled mode equation, a brute-force
scan of ``count_roots_right_of`` over a delay grid, and ``ps.single_pin_delay_bound``
(criteria.py: secular equation of the modal expansion, a different method).  The two methods
of ``delay_margin`` are compared with each other (they share only the engine's root count).
Tolerances are stated at each assertion.

* one pinned node alone, y' = -c y(t - tau): first crossing pi / (2 c) at omega = c;
* all nodes pinned, tau_r = 0: decoupled modes j w + theta + c e^{-j w tau} = 0, so
  w = sqrt(c^2 - theta^2) and tau = (-arg(-(theta + j w)/c) mod 2 pi) / w for theta < c;
* 2-node path, one end pinned, tau_r = 0: c^2 (z + 1) = z (z + 4), tau = acos(-c/(z + 4))/sqrt(z);
* tau_r > 0: a brute-force scan of count_roots_right_of over a tau_p grid.
"""

import math

import mpmath as mp
import networkx as nx
import numpy as np
import pytest
import scipy.optimize as so

import pinsym as ps
from pinsym import PinnedNetwork, boundaries, count_roots_right_of, margins
from pinsym._delta import CharacteristicMatrix
from pinsym.errors import AssumptionError, ParameterError
from pinsym.margins import (AUTO_METHOD, PARAMETERS, DelayMargin, crossing_delays, delay_margin,
                            solve_crossing)
from pinsym.paper.tables import degree_l_network


# ----------------------------------------------------------------------------- references
def single_node_margin(c):
    """``y' = -c y(t - tau)``: ``j w + c e^{-j w tau} = 0`` gives ``w = c``, ``w tau = pi/2``."""
    return math.pi / (2 * c), float(c)


def complete_graph_margin(n, c):
    """One pinned node of ``K_n`` (``tau_r = 0``), closed form.

    ``u_q^T (lam I + L)^{-1} u_q = (1/n) / lam + ((n - 1)/n) / (lam + n) = (lam + 1) / (lam (lam + n))``,
    so a crossing ``1 + c e^{-lam tau} g(lam) = 0`` at ``lam = j w`` needs ``|g| = 1/c``:
    ``c**2 (z + 1) = z (z + n**2)`` with ``z = w**2``, i.e.
    ``z = ((c**2 - n**2) + sqrt((c**2 - n**2)**2 + 4 c**2)) / 2`` (the only positive root),
    and then ``e^{-j w tau} = -1 / (c g(j w))`` fixes ``w tau`` in ``(0, 2 pi]``.
    """
    with mp.workdps(30):
        c, n = mp.mpf(c), mp.mpf(n)
        z = ((c ** 2 - n ** 2) + mp.sqrt((c ** 2 - n ** 2) ** 2 + 4 * c ** 2)) / 2
        w = mp.sqrt(z)
        lam = mp.mpc(0, w)
        g = (lam + 1) / (lam * (lam + n))
        phase = -mp.arg(-1 / (c * g))          # w tau = -arg(e^{-j w tau}) mod 2 pi
        if phase <= 0:
            phase += 2 * mp.pi
        return float(phase / w), float(w)


def all_pinned_mode_margin(theta, c):
    """All nodes pinned, ``tau_r = 0``: mode ``theta`` of ``L`` gives ``lam + theta + c e^{-lam tau} = 0``.

    At ``lam = j w``: ``c e^{-j w tau} = -theta - j w``, so ``w = sqrt(c**2 - theta**2)`` (a
    crossing needs ``theta < c``), ``cos(w tau) = -theta / c``, ``sin(w tau) = w / c > 0``:
    ``tau = acos(-theta / c) / w``.  It increases with ``theta``, so the margin of the network is
    that of ``theta = 0``: ``pi / (2 c)``, ``w = c``.
    """
    if theta >= c:
        return math.inf, math.nan
    w = math.sqrt(c * c - theta * theta)
    return math.acos(-theta / c) / w, w


def ring_all_pinned_tau_r_margin(n, c, tau_p):
    """Ring ``C_n``, all pinned, ``tau_p`` fixed: the ``tau_r`` margin by a scalar root-finder.

    ``Delta = (lam + 2 + c e^{-lam tau_p}) I - A e^{-lam tau_r}`` decouples over the eigenvalues
    ``mu_k = 2 cos(2 pi k / n)`` of ``A``: ``lam + 2 + c e^{-lam tau_p} = mu e^{-lam tau_r}``.  At
    ``lam = j w``, ``|j w + 2 + c e^{-j w tau_p}| = |mu|`` (sign changes on a fine grid of
    ``0 < w <= 2 + c + 2``, polished by brentq) and ``tau_r = -arg(h / mu) / w mod 2 pi / w``.
    """
    best = (math.inf, math.nan)
    for mu in {round(2 * math.cos(2 * math.pi * k / n), 14) for k in range(n)}:
        if mu == 0:
            continue
        f = lambda w: abs(1j * w + 2 + c * np.exp(-1j * w * tau_p)) - abs(mu)  # noqa: E731
        ws = np.linspace(1e-6, 2 + c + 2, 20001)
        fs = np.array([f(w) for w in ws])
        for i in np.flatnonzero(np.sign(fs[1:]) != np.sign(fs[:-1])):
            w = so.brentq(f, ws[i], ws[i + 1], xtol=1e-15, rtol=1e-15)
            h = 1j * w + 2 + c * np.exp(-1j * w * tau_p)
            ph = -np.angle(h / mu)                 # e^{-j w tau_r} = h / mu
            if ph <= 0:
                ph += 2 * math.pi
            if ph / w < best[0]:
                best = (ph / w, w)
    return best


@pytest.fixture(scope="module")
def er_net():
    G, seed = ps.connected_gnp(100, 0.03, seed=0)
    return ps.PinnedNetwork.from_graph(G, pinned=[0], c=4.48)


# ----------------------------------------------------------------------------- delay_margin
@pytest.mark.parametrize("c", [0.3, 1.0, 4.48, 25.0])
def test_single_node_margin_is_pi_over_2c(c):
    m = delay_margin(ps.PinnedNetwork([[0.0]], pinned=[0], c=c))
    tau, w = single_node_margin(c)
    assert m.status == "crossing" and m.parameter == "tau_p"
    np.testing.assert_allclose(m.value, tau, rtol=1e-13)   # ref: closed form pi / (2 c)
    np.testing.assert_allclose(m.omega, w, rtol=1e-13)     # ref: omega = c
    assert m.bracket[0] < m.value < m.bracket[1]
    assert m.speed > 0 and m.residual < 1e-14


def test_single_node_crossing_speed():
    # dlam/dtau = -lam^2 / (1 + lam tau) at lam = j c, tau = pi / (2c) (implicit differentiation
    # of lam + c e^{-lam tau} = 0, using c e^{-lam tau} = -lam)
    c = 2.0
    m = delay_margin(ps.PinnedNetwork([[0.0]], pinned=[0], c=c))
    lam, tau = 1j * c, math.pi / (2 * c)
    ref = -lam ** 2 / (1 + lam * tau)
    np.testing.assert_allclose(m.speed, ref.real, rtol=1e-12)


@pytest.mark.parametrize("n, c", [(2, 1.0), (2, 2.0), (5, 0.7), (5, 3.0), (8, 10.0)])
def test_complete_graph_closed_form(n, c):
    net = ps.PinnedNetwork.from_graph(nx.complete_graph(n), pinned=[0], c=c)
    m = delay_margin(net)
    tau, w = complete_graph_margin(n, c)
    np.testing.assert_allclose(m.value, tau, rtol=1e-12)   # ref: closed form of K_n (docstring)
    np.testing.assert_allclose(m.omega, w, rtol=1e-12)


@pytest.mark.parametrize("c", [0.5, 3.0])
def test_all_pinned_regular_graph_decouples(c):
    # ring C_8, all pinned, tau_r = 0: Delta = lam I + L + c I e^{-lam tau} has the modes
    # lam + theta + c e^{-lam tau} = 0, theta = 2 - 2 cos(2 pi k / 8)
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(8), pinned=range(8), c=c)
    m = delay_margin(net)
    thetas = np.linalg.eigvalsh(np.asarray(net.L))
    per_mode = [all_pinned_mode_margin(max(t, 0.0), c) for t in thetas]
    tau, w = min(per_mode)
    assert tau == math.pi / (2 * c)                            # the theta = 0 mode is the first
    np.testing.assert_allclose(m.value, tau, rtol=1e-13)   # ref: min over modes of acos(-theta/c)/w
    np.testing.assert_allclose(m.omega, w, rtol=1e-13)


def test_tau_r_margin_against_mode_equation():
    n, c, tau_p = 6, 1.0, 1.2
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(n), pinned=range(n), c=c, tau_p=tau_p)
    m = delay_margin(net, "tau_r")
    tau, w = ring_all_pinned_tau_r_margin(n, c, tau_p)
    assert m.parameter == "tau_r" and m.status == "crossing"
    np.testing.assert_allclose(m.value, tau, rtol=1e-11)   # ref: brentq on the decoupled mode equation
    np.testing.assert_allclose(m.omega, w, rtol=1e-11)


def _path():
    return ps.PinnedNetwork.from_graph(nx.path_graph(12), pinned=[3], c=2.0)


def _tree():
    T = nx.random_labeled_tree(30, seed=7)
    return ps.PinnedNetwork.from_graph(T, pinned=[5], c=1.5)


@pytest.mark.parametrize("make", [_path, _tree], ids=["path12", "tree30"])
def test_matches_single_pin_bound_small(make):
    net = make()
    m = delay_margin(net)
    b = ps.single_pin_delay_bound(net)                     # Prop. single_pin_thm1 ("derived")
    np.testing.assert_allclose(m.value, float(b.tau_p), rtol=1e-9)
    np.testing.assert_allclose(m.omega, float(b.omega), rtol=1e-9)


def test_matches_single_pin_bound_er(er_net):
    m = delay_margin(er_net)
    b = ps.single_pin_delay_bound(er_net)
    np.testing.assert_allclose(m.value, float(b.tau_p), rtol=1e-9)   # ref: Prop. single_pin_thm1
    np.testing.assert_allclose(m.omega, float(b.omega), rtol=1e-9)
    # the engine's own view on both sides, 1 -+ 1e-6
    below = ps.dominant_root(er_net.replace(tau_p=m.value * (1 - 1e-6)))
    above = ps.dominant_root(er_net.replace(tau_p=m.value * (1 + 1e-6)))
    assert below.value.real < 0 < above.value.real
    np.testing.assert_allclose(above.value.imag, m.omega, rtol=1e-5)


def test_printed_weights_are_not_the_margin():
    # the printed reading (weights 1/n) of (eqnx11) is not the crossing of (chpintransdelay);
    # on this path it is above the true margin, i.e. it would call an unstable point stable
    net = ps.PinnedNetwork.from_graph(nx.path_graph(12), pinned=[0], c=2.0)
    m = delay_margin(net)
    printed = float(ps.single_pin_delay_bound(net, reading="printed").tau_p)
    assert abs(printed / m.value - 1) > 1e-3
    if printed > m.value:
        assert ps.count_roots_right_of(net.replace(tau_p=0.5 * (printed + m.value))) > 0


def test_solve_crossing_from_a_rough_seed():
    x = solve_crossing(ps.PinnedNetwork([[0.0]], pinned=[0], c=3.0), omega=2.5, tau=0.6)
    np.testing.assert_allclose([x.omega, x.tau], [3.0, math.pi / 6], rtol=1e-14)


def test_sparse_network_same_margin():
    G = nx.path_graph(12)
    dense = ps.PinnedNetwork.from_graph(G, pinned=[3], c=2.0)
    sparse = ps.PinnedNetwork.from_graph(G, pinned=[3], c=2.0, sparse=True)
    m1, m2 = delay_margin(dense), delay_margin(sparse)
    np.testing.assert_allclose([m1.omega, m1.value], [m2.omega, m2.value], rtol=1e-12)
    x = solve_crossing(sparse, m1.omega * 1.01, m1.value * 0.98)
    np.testing.assert_allclose([x.omega, x.tau], [m1.omega, m1.value], rtol=1e-12)


def test_kit_derivatives_used_by_newton_match_the_engine_matrix():
    # the Newton on (omega, tau) is built from the kit: Delta, Delta' and dDelta/dtau at the
    # delay being varied (kit.with_delay) against central differences of the engine's matrix
    net = ps.PinnedNetwork.from_graph(nx.path_graph(5), pinned=[0, 3], c=1.7, tau_r=0.3, tau_p=0.9)
    kit = CharacteristicMatrix.from_network(net)
    for parameter in PARAMETERS:
        tau = getattr(net, parameter)
        k = kit.with_delay(parameter, tau)
        lam = 0.2 + 1.3j
        np.testing.assert_allclose(k.matrix(lam), ps.characteristic_matrix(net, lam), rtol=0, atol=1e-15)
        v = np.arange(1, 6) + 1j
        h = 1e-6
        dl = (ps.characteristic_matrix(net, lam + h) - ps.characteristic_matrix(net, lam - h)) / (2 * h)
        np.testing.assert_allclose(k.d_lam(lam, v), dl @ v, rtol=1e-8)
        up = ps.characteristic_matrix(net.replace(**{parameter: tau + h}), lam)
        dn = ps.characteristic_matrix(net.replace(**{parameter: tau - h}), lam)
        np.testing.assert_allclose(k.d_delay(lam, parameter, v), ((up - dn) / (2 * h)) @ v, rtol=1e-8)


def test_unstable_at_zero():
    # one node with c tau_p = 2 > pi / 2: unstable whatever tau_r
    m = delay_margin(ps.PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=2.0), "tau_r")
    assert (m.value, m.status, m.method) == (0.0, "unstable_at_zero", "engine")
    assert math.isnan(m.omega) and not m.is_crossing


def test_stable_for_all_transmission_delays():
    # tau_p = 0: stable for every tau_r (proof of Prop. 1); reported as a lower bound only
    net = ps.PinnedNetwork.from_graph(nx.path_graph(4), pinned=[1], c=0.5)
    m = delay_margin(net, "tau_r", upper=40.0)
    assert m.value == math.inf and m.status == "stable_up_to_upper"
    assert m.bracket == (40.0, math.inf) and m.upper == 40.0



# ----------------------------------------------------------------------------- errors
def test_bad_inputs():
    one = ps.PinnedNetwork([[0.0]], pinned=[0], c=1.0)
    with pytest.raises(ps.ParameterError, match="parameter.*'tau_x'"):
        delay_margin(one, "tau_x")
    with pytest.raises(ps.ParameterError, match="upper.*-1"):
        delay_margin(one, upper=-1.0)
    with pytest.raises(ps.ParameterError, match="upper"):
        delay_margin(one, upper=math.inf)
    with pytest.raises(ps.ParameterError, match="start"):
        delay_margin(one, upper=1.0, start=2.0)
    with pytest.raises(ps.ParameterError, match="delta"):
        delay_margin(one, delta=0.5)
    with pytest.raises(ps.ParameterError, match="net: expected a PinnedNetwork"):
        delay_margin([[0.0]])
    with pytest.raises(ps.ParameterError, match="c: .* got 0.0"):
        delay_margin(one.replace(c=0.0))
    with pytest.raises(ps.ParameterError, match="tau"):
        solve_crossing(one, 1.0, -1.0)



def test_hypothesis_violation():
    L = np.array([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])   # node 2 unpinned, isolated
    with pytest.raises(ps.HypothesisViolation, match=r"\[\[2\]\]"):
        delay_margin(ps.PinnedNetwork(L, pinned=[0], c=1.0))


# ----------------------------------------------------------------------------- method="sweep"
@pytest.mark.parametrize("c", [0.3, 1.0, 7.0])
def test_single_node_crossing(c):
    net = PinnedNetwork([[0.0]], pinned=[0], c=c)
    (x,) = crossing_delays(net)
    np.testing.assert_allclose([x.tau_p, x.omega], [np.pi / (2 * c), c], rtol=1e-12)  # ref: closed form
    m = delay_margin(net, method="sweep")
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
    np.testing.assert_allclose(delay_margin(net, method="sweep").value, ref[0][0], rtol=1e-10)


@pytest.mark.parametrize("c", [0.5, 2.0])
def test_two_node_path_matches_secular_equation(c):
    # c^2 (z + 1) = z (z + 4)  <=>  z^2 + (4 - c^2) z - c^2 = 0, the positive root
    z = max(np.roots([1.0, 4 - c * c, -c * c]).real)
    ref = np.arccos(-c / (z + 4)) / np.sqrt(z)
    net = degree_l_network("star", 1, c=c)
    np.testing.assert_allclose(delay_margin(net, method="sweep").value, ref, rtol=1e-10)  # ref: closed form


def test_transmission_delay_against_brute_force_scan():
    net = degree_l_network("star", 2, c=1.0, tau_r=0.7)
    m = delay_margin(net, method="sweep")
    grid = np.linspace(0.0, 1.47 * m.value, 31)     # no grid point on the margin
    unstable = [t for t in grid if count_roots_right_of(net.replace(tau_p=float(t)), 0.0) > 0]
    first = unstable[0]
    step = grid[1] - grid[0]
    assert first - step < m.value <= first     # ref: brute-force count on a grid


def test_margin_errors():
    net = degree_l_network("star", 2)
    with pytest.raises(ParameterError, match="method"):
        delay_margin(net, method="best")
    with pytest.raises(ParameterError, match="upper: not an option of method='sweep'"):
        delay_margin(net, method="sweep", upper=1.0)
    with pytest.raises(ParameterError, match="rtol: not an option of method='march'"):
        delay_margin(net, rtol=1e-3)
    with pytest.raises(ParameterError, match="rtol"):
        delay_margin(net, method="sweep", rtol=0.5)
    with pytest.raises(AssumptionError):
        crossing_delays(net.replace(pinned=[]))


def test_sweep_crossings_carry_null_vectors_and_speed():
    # y' = -c y(t - tau): dlam/dtau = -lam^2 / (1 + lam tau) at lam = j c, tau = pi / (2 c)
    c = 2.0
    (x,) = crossing_delays(PinnedNetwork([[0.0]], pinned=[0], c=c))
    lam, tau = 1j * c, np.pi / (2 * c)
    np.testing.assert_allclose(x.speed, (-lam ** 2 / (1 + lam * tau)).real, rtol=1e-10)
    assert x.parameter == "tau_p" and x.tau_p == x.tau and x.residual < 1e-12
    assert x.v.shape == x.w.shape == (1,)


# ----------------------------------------------------------------------------- march vs sweep
def _directed():
    # a directed 5-cycle with one chord, node 0 pinned: L is not symmetric
    G = nx.DiGraph([(0, 1), (1, 2), (2, 3), (3, 4), (4, 0), (0, 3)])
    return PinnedNetwork.from_graph(G, pinned=[0], c=1.5, tau_r=0.2)


CROSS_CHECKS = {  # name: (network, parameter, closed form or None)
    "single-node": (lambda: PinnedNetwork([[0.0]], pinned=[0], c=2.0), "tau_p", np.pi / 4),
    "star4": (lambda: degree_l_network("star", 4, c=4.0, tau_r=0.3), "tau_p", None),   # c = 1: margin 12.5, minutes of root counts
    "K5-tau_r1": (lambda: degree_l_network("complete", 4, c=10.0, tau_r=1.0), "tau_p", None),
    "path6-two-pinned": (lambda: PinnedNetwork.from_graph(nx.path_graph(6), pinned=[0, 3], c=2.0,
                                                          tau_r=0.3), "tau_p", None),
    "ring8-three-pinned": (lambda: PinnedNetwork.from_graph(nx.cycle_graph(8), pinned=[0, 1, 5],
                                                            c=0.7, tau_r=0.5), "tau_p", None),
    "gnp12": (lambda: PinnedNetwork.from_graph(nx.gnp_random_graph(12, 0.4, seed=3), pinned=[2, 7],
                                               c=4.0, tau_r=0.2), "tau_p", None),
    "directed5": (_directed, "tau_p", None),
    "ring6-all-pinned-tau_r": (lambda: PinnedNetwork.from_graph(nx.cycle_graph(6), pinned=range(6),
                                                                c=1.0, tau_p=1.2), "tau_r",
                               ring_all_pinned_tau_r_margin(6, 1.0, 1.2)[0]),
}


@pytest.mark.parametrize("name", list(CROSS_CHECKS))
def test_sweep_and_march_margins_agree(name):
    # Two independent algorithms (they share only the engine's root count): the frequency
    # sweep + Brent (method="sweep") and the march + Newton (method="march").
    # Both refine the same crossing to near machine precision (Brent: xtol 1e-15, rtol 1e-14
    # in omega; Newton: relative step <= 4 eps), so 1e-9 relative leaves room for the
    # conditioning of tau = phase / omega and still fails on any other crossing.
    make, parameter, closed = CROSS_CHECKS[name]
    net = make()
    sweep, march = (delay_margin(net, parameter, method=m) for m in ("sweep", "march"))
    assert type(sweep) is type(march) is DelayMargin
    assert (sweep.method, march.method) == ("sweep+count", "march+newton")
    assert sweep.is_crossing and march.is_crossing
    assert sweep.parameter == march.parameter == parameter
    np.testing.assert_allclose(march.value, sweep.value, rtol=1e-9)
    np.testing.assert_allclose(march.omega, sweep.omega, rtol=1e-9)
    np.testing.assert_allclose(march.speed, sweep.speed, rtol=1e-8)   # same root, two vectors
    assert sweep.bracket[0] < march.value < sweep.bracket[1]       # each inside the other's
    assert march.bracket[0] < sweep.value < march.bracket[1]       # certified bracket
    if closed is not None:   # ref: pi / (2 c), resp. brentq on the decoupled mode equation
        np.testing.assert_allclose([march.value, sweep.value], closed, rtol=1e-11)


def test_march_finds_a_window_between_two_steps():
    # The directed 5-cycle with a chord, all pinned, c = 1, tau_p = 1.2 loses stability at
    # tau_r = 0.9095 and regains it at 1.2576 (the first two crossings of the sweep); the march
    # samples tau_r = 0.8, 1.6 (both stable) and reported the next crossing, 2.98, until it
    # followed the complex dominant root at 0.8 to its crossing before the next step
    # (_March.predicted), confirmed there by the certified counts.  1e-9 as in the cross-checks.
    net = _directed().replace(pinned=range(5), c=1.0, tau_p=1.2)
    sweep, march = (delay_margin(net, "tau_r", method=m) for m in ("sweep", "march"))
    first, second = crossing_delays(net, "tau_r")[:2]
    assert sweep.value == first.tau and first.speed > 0 > second.speed
    assert count_roots_right_of(net.replace(tau_r=0.5 * (first.tau + second.tau))) > 0
    assert count_roots_right_of(net.replace(tau_r=0.5 * (second.tau + 1.6))) == 0
    assert count_roots_right_of(net.replace(tau_r=0.8)) == 0 == count_roots_right_of(net.replace(tau_r=1.6))
    assert march.certified and march.method == "march+newton"
    np.testing.assert_allclose(march.value, sweep.value, rtol=1e-9)


def test_auto_is_march():
    net = PinnedNetwork.from_graph(nx.path_graph(4), pinned=[1], c=1.0)
    assert AUTO_METHOD == "march"
    auto, march = delay_margin(net), delay_margin(net, method="march")
    assert auto == march and auto.method == "march+newton"


# ----------------------------------------------------------------------------- deprecation shims
@pytest.mark.parametrize("name, home", [
    ("delay_margin", margins), ("solve_crossing", margins), ("Crossing", margins),
    ("DelayMargin", margins), ("PARAMETERS", margins), ("VERIFY_DELTA", margins),
    ("UPPER_SCALE", margins), ("stability_boundary", boundaries), ("StabilityBoundary", boundaries)])
def test_charts_names_warn_and_are_the_same_objects(name, home):
    from pinsym import charts

    with pytest.warns(DeprecationWarning, match=rf"pinsym\.charts\.{name} is deprecated"):
        old = getattr(charts, name)
    assert old is getattr(home, name)


def test_charts_from_import_warns():
    with pytest.warns(DeprecationWarning):
        from pinsym.charts import delay_margin as old
    assert old is delay_margin
    from pinsym import charts

    with pytest.raises(AttributeError):
        charts.no_such_name


def test_exact_delay_margin_is_a_deprecated_alias():
    net = degree_l_network("star", 1, c=1.0)
    with pytest.warns(DeprecationWarning, match="method='sweep'"):
        old = margins.exact_delay_margin(net)
    new = delay_margin(net, method="sweep")
    assert isinstance(old, DelayMargin) and old == new
    # what its callers read (gershgorin_margin_table, notebooks 01/03, the tests)
    assert (old.method, old.status, old.parameter, old.is_crossing) == ("sweep+count", "crossing",
                                                                       "tau_p", True)
    assert old.bracket[0] < old.value < old.bracket[1] and old.gap <= 1e-3 and old.omega > 0
    assert old.evaluations >= 4


def test_import_pinsym_does_not_warn():
    import subprocess
    import sys

    code = "import pinsym, pinsym.charts, pinsym.margins; pinsym.charts.__doc__; pinsym.margins.delay_margin"
    r = subprocess.run([sys.executable, "-W", "error::DeprecationWarning", "-c", code],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
