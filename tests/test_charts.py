"""Tests of pinsym.charts against closed forms and against Proposition single_pin_thm1.

References are independent of the code under test: closed forms derived below (evaluated
with mpmath at 30 digits), a scalar root-finder on a decoupled mode equation, and
``ps.single_pin_delay_bound`` (criteria.py: secular equation of the modal expansion, a
different method).  Tolerances are stated at each assertion.
"""

import math
import os
from concurrent.futures import ThreadPoolExecutor

import mpmath as mp
import networkx as nx
import numpy as np
import pytest
import scipy.optimize as so

import pinsym as ps
from pinsym import charts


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
    m = charts.delay_margin(ps.PinnedNetwork([[0.0]], pinned=[0], c=c))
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
    m = charts.delay_margin(ps.PinnedNetwork([[0.0]], pinned=[0], c=c))
    lam, tau = 1j * c, math.pi / (2 * c)
    ref = -lam ** 2 / (1 + lam * tau)
    np.testing.assert_allclose(m.speed, ref.real, rtol=1e-12)


@pytest.mark.parametrize("n, c", [(2, 1.0), (2, 2.0), (5, 0.7), (5, 3.0), (8, 10.0)])
def test_complete_graph_closed_form(n, c):
    net = ps.PinnedNetwork.from_graph(nx.complete_graph(n), pinned=[0], c=c)
    m = charts.delay_margin(net)
    tau, w = complete_graph_margin(n, c)
    np.testing.assert_allclose(m.value, tau, rtol=1e-12)   # ref: closed form of K_n (docstring)
    np.testing.assert_allclose(m.omega, w, rtol=1e-12)


@pytest.mark.parametrize("c", [0.5, 3.0])
def test_all_pinned_regular_graph_decouples(c):
    # ring C_8, all pinned, tau_r = 0: Delta = lam I + L + c I e^{-lam tau} has the modes
    # lam + theta + c e^{-lam tau} = 0, theta = 2 - 2 cos(2 pi k / 8)
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(8), pinned=range(8), c=c)
    m = charts.delay_margin(net)
    thetas = np.linalg.eigvalsh(np.asarray(net.L))
    per_mode = [all_pinned_mode_margin(max(t, 0.0), c) for t in thetas]
    tau, w = min(per_mode)
    assert tau == math.pi / (2 * c)                            # the theta = 0 mode is the first
    np.testing.assert_allclose(m.value, tau, rtol=1e-13)   # ref: min over modes of acos(-theta/c)/w
    np.testing.assert_allclose(m.omega, w, rtol=1e-13)


def test_tau_r_margin_against_mode_equation():
    n, c, tau_p = 6, 1.0, 1.2
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(n), pinned=range(n), c=c, tau_p=tau_p)
    m = charts.delay_margin(net, "tau_r")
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
    m = charts.delay_margin(net)
    b = ps.single_pin_delay_bound(net)                     # Prop. single_pin_thm1 ("derived")
    np.testing.assert_allclose(m.value, float(b.tau_p), rtol=1e-9)
    np.testing.assert_allclose(m.omega, float(b.omega), rtol=1e-9)


def test_matches_single_pin_bound_er(er_net):
    m = charts.delay_margin(er_net)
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
    m = charts.delay_margin(net)
    printed = float(ps.single_pin_delay_bound(net, reading="printed").tau_p)
    assert abs(printed / m.value - 1) > 1e-3
    if printed > m.value:
        assert ps.count_roots_right_of(net.replace(tau_p=0.5 * (printed + m.value))) > 0


def test_solve_crossing_from_a_rough_seed():
    x = charts.solve_crossing(ps.PinnedNetwork([[0.0]], pinned=[0], c=3.0), omega=2.5, tau=0.6)
    np.testing.assert_allclose([x.omega, x.tau], [3.0, math.pi / 6], rtol=1e-14)


def test_sparse_network_same_margin():
    G = nx.path_graph(12)
    dense = ps.PinnedNetwork.from_graph(G, pinned=[3], c=2.0)
    sparse = ps.PinnedNetwork.from_graph(G, pinned=[3], c=2.0, sparse=True)
    m1, m2 = charts.delay_margin(dense), charts.delay_margin(sparse)
    np.testing.assert_allclose([m1.omega, m1.value], [m2.omega, m2.value], rtol=1e-12)
    x = charts.solve_crossing(sparse, m1.omega * 1.01, m1.value * 0.98)
    np.testing.assert_allclose([x.omega, x.tau], [m1.omega, m1.value], rtol=1e-12)


def test_own_matrix_equals_engine_matrix():
    net = ps.PinnedNetwork.from_graph(nx.path_graph(5), pinned=[0, 3], c=1.7, tau_r=0.3, tau_p=0.9)
    for parameter in charts.PARAMETERS:
        s = charts._System(net, parameter)
        tau = getattr(net, parameter)
        lam = 0.2 + 1.3j
        np.testing.assert_allclose(s.matrix(lam, tau), ps.characteristic_matrix(net, lam), rtol=0, atol=1e-15)
        # derivatives against central differences of the engine's matrix
        v = np.arange(1, 6) + 1j
        h = 1e-6
        dl = (ps.characteristic_matrix(net, lam + h) - ps.characteristic_matrix(net, lam - h)) / (2 * h)
        np.testing.assert_allclose(s.d_lam(lam, tau, v), dl @ v, rtol=1e-8)
        up = ps.characteristic_matrix(net.replace(**{parameter: tau + h}), lam)
        dn = ps.characteristic_matrix(net.replace(**{parameter: tau - h}), lam)
        np.testing.assert_allclose(s.d_tau(lam, tau, v), ((up - dn) / (2 * h)) @ v, rtol=1e-8)


def test_unstable_at_zero():
    # one node with c tau_p = 2 > pi / 2: unstable whatever tau_r
    m = charts.delay_margin(ps.PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=2.0), "tau_r")
    assert (m.value, m.status, m.method) == (0.0, "unstable_at_zero", "engine")
    assert math.isnan(m.omega) and not m.is_crossing


def test_stable_for_all_transmission_delays():
    # tau_p = 0: stable for every tau_r (proof of Prop. 1); reported as a lower bound only
    net = ps.PinnedNetwork.from_graph(nx.path_graph(4), pinned=[1], c=0.5)
    m = charts.delay_margin(net, "tau_r", upper=40.0)
    assert m.value == math.inf and m.status == "stable_up_to_upper"
    assert m.bracket == (40.0, math.inf) and m.upper == 40.0


# ----------------------------------------------------------------------------- stability_boundary
def test_boundary_single_node_closed_form():
    cs = np.geomspace(0.5, 8, 6)
    b = charts.stability_boundary(lambda c: ps.PinnedNetwork([[0.0]], pinned=[0], c=c), cs)
    np.testing.assert_allclose(b.values, np.pi / (2 * cs), rtol=1e-13)   # ref: pi / (2 c)
    np.testing.assert_allclose(b.omegas, cs, rtol=1e-13)
    assert b.points[0].method == "march+newton"
    assert all(p.method == "continuation+newton" for p in b.points[1:])


def _tree_net(c):
    return ps.PinnedNetwork.from_graph(nx.random_labeled_tree(20, seed=3), pinned=[2], c=c)


def test_boundary_continuation_equals_point_by_point():
    cs = np.geomspace(6.0, 1.5, 7)
    b = charts.stability_boundary(_tree_net, cs)
    ref = [charts.delay_margin(_tree_net(c)) for c in cs]
    np.testing.assert_allclose(b.values, [r.value for r in ref], rtol=1e-10)
    np.testing.assert_allclose(b.omegas, [r.omega for r in ref], rtol=1e-10)
    assert sum(p.method == "continuation+newton" for p in b.points) >= 5


def test_boundary_thread_pool_identical():
    cs = np.geomspace(6.0, 1.5, 5)
    serial = charts.stability_boundary(_tree_net, cs, executor="serial")
    with ThreadPoolExecutor(max_workers=2) as pool:
        threaded = charts.stability_boundary(_tree_net, cs, executor=pool)
    assert np.array_equal(serial.values, threaded.values)
    assert np.array_equal(serial.omegas, threaded.omegas)
    assert [p.bracket for p in serial.points] == [p.bracket for p in threaded.points]


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="a process pool needs two CPUs")
def test_boundary_process_pool_identical_to_serial():
    # the checks on the spawn pool of executor=None / "processes", whose workers run with
    # pinsym.reproduce.DETERMINISTIC_ENV: same numbers, same order as in this process
    cs = np.geomspace(6.0, 1.5, 7)
    serial = charts.stability_boundary(_tree_net, cs, executor="serial")
    pooled = charts.stability_boundary(_tree_net, cs, executor="processes")
    default = charts.stability_boundary(_tree_net, cs)
    for other in (pooled, default):
        assert np.array_equal(serial.values, other.values)
        assert np.array_equal(serial.omegas, other.omegas)
        assert [(p.bracket, p.evaluations, p.method) for p in serial.points] == \
            [(p.bracket, p.evaluations, p.method) for p in other.points]


def test_boundary_restarts_when_continuation_lands_on_a_later_crossing(capsys):
    # from c = 1.2 the secant prediction at c = 6 lands on a later crossing (w tau = 5 pi / 2);
    # the check finds a root already unstable below it and the point is recomputed by marching
    cs = [1.0, 1.2, 6.0]
    b = charts.stability_boundary(lambda c: ps.PinnedNetwork([[0.0]], pinned=[0], c=c), cs,
                                  progress=True)
    np.testing.assert_allclose(b.values, np.pi / (2 * np.array(cs)), rtol=1e-13)
    assert b.restarts == 1 and b.points[2].method == "march+newton"
    err = capsys.readouterr().err
    assert "restart at c = 6" in err


def test_boundary_quiet_without_progress(capsys):
    charts.stability_boundary(lambda c: ps.PinnedNetwork([[0.0]], pinned=[0], c=c), [1.0, 2.0])
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == ""


# ----------------------------------------------------------------------------- errors
def test_bad_inputs():
    one = ps.PinnedNetwork([[0.0]], pinned=[0], c=1.0)
    with pytest.raises(ps.ParameterError, match="parameter.*'tau_x'"):
        charts.delay_margin(one, "tau_x")
    with pytest.raises(ps.ParameterError, match="upper.*-1"):
        charts.delay_margin(one, upper=-1.0)
    with pytest.raises(ps.ParameterError, match="upper"):
        charts.delay_margin(one, upper=math.inf)
    with pytest.raises(ps.ParameterError, match="start"):
        charts.delay_margin(one, upper=1.0, start=2.0)
    with pytest.raises(ps.ParameterError, match="delta"):
        charts.delay_margin(one, delta=0.5)
    with pytest.raises(ps.ParameterError, match="net: expected a PinnedNetwork"):
        charts.delay_margin([[0.0]])
    with pytest.raises(ps.ParameterError, match="c: .* got 0.0"):
        charts.delay_margin(one.replace(c=0.0))
    with pytest.raises(ps.ParameterError, match="tau"):
        charts.solve_crossing(one, 1.0, -1.0)


def test_hypothesis_violation():
    L = np.array([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])   # node 2 unpinned, isolated
    with pytest.raises(ps.HypothesisViolation, match=r"\[\[2\]\]"):
        charts.delay_margin(ps.PinnedNetwork(L, pinned=[0], c=1.0))
    with pytest.raises(ps.HypothesisViolation):
        charts.stability_boundary(lambda c: ps.PinnedNetwork(L, pinned=[0], c=c), [1.0])


def test_boundary_bad_inputs():
    ok = lambda c: ps.PinnedNetwork([[0.0]], pinned=[0], c=c)  # noqa: E731
    with pytest.raises(ps.ParameterError, match="cs"):
        charts.stability_boundary(ok, [])
    with pytest.raises(ps.ParameterError, match="cs"):
        charts.stability_boundary(ok, [[1.0, 2.0]])
    with pytest.raises(ps.ParameterError, match="cs"):
        charts.stability_boundary(ok, [1.0, math.nan])
    with pytest.raises(ps.ParameterError, match="make_net"):
        charts.stability_boundary(lambda c: None, [1.0])
    with pytest.raises(ps.ParameterError, match="make_net"):
        charts.stability_boundary(3.0, [1.0])
    with pytest.raises(ps.ParameterError, match="parameter"):
        charts.stability_boundary(ok, [1.0], parameter="c")


def test_boundary_process_pool_spawn():
    # tasks carry plain data (Laplacian, pinned set, c, delays), so a spawn pool works
    import multiprocessing as mpc
    from concurrent.futures import ProcessPoolExecutor

    cs = [1.0, 2.0, 3.0]
    make = lambda c: ps.PinnedNetwork([[0.0]], pinned=[0], c=c)  # noqa: E731  (not picklable)
    serial = charts.stability_boundary(make, cs)
    with ProcessPoolExecutor(max_workers=2, mp_context=mpc.get_context("spawn")) as pool:
        pooled = charts.stability_boundary(make, cs, executor=pool)
    assert np.array_equal(serial.values, pooled.values)
