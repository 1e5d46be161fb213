"""Tests of pinsym.simulate against independent references.

References used (none of them produced by the code under test):

* the method-of-steps closed form of ``y' = -c y(t - tau)`` with constant history;
* the exponential solution ``exp(lam t)``, ``lam = W_0(-c tau) / tau``, of the same equation;
* ``scipy.linalg.expm`` for the undelayed system ``y' = -(L + cD) y``;
* scipy ``solve_ivp`` (DOP853, tight tolerances) run interval by interval between the
  breakpoints of a two-delay system;
* Lambert-W roots ``W_k(mu tau e^{l tau}) / tau - l``, ``mu in eig(A - cD)``, for regular
  graphs with ``tau_r = tau_p = tau``; ``-theta_i + W_k(-c tau e^{theta_i tau}) / tau`` when
  every node is pinned and ``tau_r = 0``;
* the largest real zero of ``lambda_min(Delta(lambda))`` for a symmetric network.
"""

import math

import networkx as nx
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from scipy.optimize import brentq
from scipy.special import lambertw

from pinsym.errors import ConvergenceError, ParameterError, PinsymError
from pinsym.model import PinnedNetwork
from pinsym.simulate import (LyapunovEstimate, Trajectory, default_dt, lyapunov_exponent,
                             simulate)


# ---------------------------------------------------------------------- references
def scalar_closed_form(t, c, tau):
    """Method of steps for y' = -c y(t - tau), y = 1 on [-tau, 0]."""
    t = np.asarray(t, dtype=float)
    y = np.zeros_like(t)
    for k in range(int(t.max() / tau) + 3):
        on = t >= (k - 1) * tau
        y[on] += (-c) ** k * (t[on] - (k - 1) * tau) ** k / math.factorial(k)
    return y


def lambert_dominant(net, branches=range(-5, 6)):
    """max Re of W_k(mu tau e^{l tau}) / tau - l over mu in eig(A - cD), for L_ii = l, tau_r = tau_p."""
    l = float(net.degrees[0])
    assert np.allclose(net.degrees, l) and net.tau_r == net.tau_p
    tau = net.tau_r
    mus = np.linalg.eigvals(np.asarray(net.A) - net.c * np.asarray(net.D))
    return max((lambertw(mu * tau * np.exp(l * tau), k) / tau - l).real for mu in mus for k in branches)


def fitted_order(dts, errors):
    slope, _ = np.polyfit(np.log(dts), np.log(errors), 1)
    return slope


def decay_rate(traj, t_from):
    """Least-squares slope of log ||x(t) - s|| over t >= t_from."""
    on = traj.t >= t_from
    slope, _ = np.polyfit(traj.t[on], np.log(traj.norm()[on]), 1)
    return slope


def single_node(c, tau):
    return PinnedNetwork(np.array([[0.0]]), pinned=[0], c=c, tau_r=0.0, tau_p=tau)


def ring(n, pinned, c, tau_r, tau_p, directed=False):
    G = nx.cycle_graph(n, create_using=nx.DiGraph if directed else nx.Graph)
    return PinnedNetwork.from_graph(G, pinned=pinned, c=c, tau_r=tau_r, tau_p=tau_p)


# ---------------------------------------------------------------------- accuracy
def test_scalar_delay_matches_closed_form():
    c, tau = 1.0, 1.0
    traj = simulate(single_node(c, tau), t_end=5 * tau, dt=1e-3, history=1.0)
    assert isinstance(traj, Trajectory) and traj.x.shape == (5001, 1)
    # ref: method-of-steps polynomials; RK4 error at dt=1e-3 is ~1e-15 (measured), 1e-8 is the brief's bound
    np.testing.assert_allclose(traj.x[:, 0], scalar_closed_form(traj.t, c, tau), rtol=0, atol=1e-8)


def test_fourth_order_when_dt_divides_the_delay():
    c, tau = 1.0, 1.0
    dts = [0.1, 0.05, 0.025, 0.0125]
    errs = []
    for dt in dts:
        traj = simulate(single_node(c, tau), t_end=5.0, dt=dt, history=1.0)
        errs.append(np.abs(traj.x[:, 0] - scalar_closed_form(traj.t, c, tau)).max())
    # measured order 4.00 (error ratios 16.0); window [3.7, 4.3] leaves room for roundoff at the finest dt
    assert 3.7 <= fitted_order(dts, errs) <= 4.3
    assert errs[-1] < 1e-10


def test_fourth_order_off_grid_with_smooth_history():
    # the history exp(lam t) joins the solution exp(lam t) smoothly: no breakpoints, so the
    # Hermite interpolation between grid points is what is tested
    c, tau = 0.2, 1.0
    lam = lambertw(-c * tau).real / tau
    net = single_node(c, tau)
    dts = [1 / 4.37, 1 / 8.37, 1 / 16.37, 1 / 32.37]          # tau / dt is never an integer
    errs = []
    for dt in dts:
        traj = simulate(net, t_end=5.0, dt=dt, history=lambda t: np.array([math.exp(lam * t)]))
        errs.append(np.abs(traj.x[:, 0] - np.exp(lam * traj.t)).max())
    # measured order 4.00 (dt ratios are 1.9-2.0, not 2); same window [3.7, 4.3] as on the grid
    assert 3.7 <= fitted_order(dts, errs) <= 4.3


def test_off_grid_constant_history_is_second_order():
    # documented limitation: with a kink of y at t=0 and tau/dt not an integer the step across
    # the breakpoint t = tau is only O(dt^2) accurate (see the Notes of simulate)
    c, tau = 1.0, 1.0
    dts = [1 / 9.37, 1 / 18.37, 1 / 36.37]
    errs = []
    for dt in dts:
        traj = simulate(single_node(c, tau), t_end=5.0, dt=dt, history=1.0)
        errs.append(np.abs(traj.x[:, 0] - scalar_closed_form(traj.t, c, tau)).max())
    # measured order 2.03 (ratios 3.9-4.0) with a small constant: 8e-5 at dt ~ 0.1
    assert 1.8 <= fitted_order(dts, errs) <= 2.2
    assert errs[0] < 1e-4


@pytest.mark.parametrize("sparse", [False, True])
def test_zero_delays_match_expm(sparse):
    G = nx.path_graph(6)
    G.add_edge(0, 3)
    net = PinnedNetwork.from_graph(G, pinned=[1, 4], c=1.5, tau_r=0.0, tau_p=0.0, sparse=sparse)
    x0 = np.array([1.0, -2.0, 0.5, 3.0, 0.0, 1.5])
    s = 0.7
    traj = simulate(net, t_end=2.0, dt=1e-3, history=x0, s=s, store_every=100)
    M = np.asarray(net.K.todense() if sparse else net.K) - np.asarray(net.A.todense() if sparse else net.A) \
        + net.c * np.diag(net.pinned_mask)
    ref = np.array([expm(-M * t) @ (x0 - s) + s for t in traj.t])
    # ref: matrix exponential; RK4 error ~ (dt * 5)^4 / 120 * t ~ 1e-11 for |eig| <= 5 (measured
    # 1.9e-12); 1e-9 allows 100x
    np.testing.assert_allclose(traj.x, ref, rtol=0, atol=1e-9)


def _dde_reference(net, history, t_end):
    """Method of steps with solve_ivp between the breakpoints a tau_r + b tau_p (smooth pieces)."""
    tr, tp = net.tau_r, net.tau_p
    bps = sorted({round(a * tr + b * tp, 12) for a in range(int(t_end / tr) + 2)
                  for b in range(int(t_end / tp) + 2) if a * tr + b * tp <= t_end} | {t_end})
    K, A = np.asarray(net.K), np.asarray(net.A)
    d = np.asarray(net.pinned_mask)
    pieces = []

    def y_at(t):
        if t <= 0:
            return history
        for t0, t1, sol in pieces:
            if t <= t1 + 1e-14:
                return sol(t)
        raise AssertionError(t)

    def rhs(t, y):
        return -K @ y + A @ y_at(t - tr) - net.c * d * y_at(t - tp)

    y = history.copy()
    for t0, t1 in zip(bps[:-1], bps[1:]):
        sol = solve_ivp(rhs, (t0, t1), y, method="DOP853", rtol=1e-13, atol=1e-14, dense_output=True)
        pieces.append((t0, t1, sol.sol))
        y = sol.y[:, -1]
    return y_at


def test_two_distinct_delays_match_solve_ivp_reference():
    G = nx.path_graph(4)
    net = PinnedNetwork.from_graph(G, pinned=[0, 2], c=1.5, tau_r=0.3, tau_p=0.5)
    x0 = np.array([1.0, -0.5, 2.0, 0.25])
    traj = simulate(net, t_end=3.0, dt=0.01, history=x0, store_every=10)
    ref_at = _dde_reference(net, x0, 3.0)
    ref = np.array([ref_at(t) for t in traj.t])
    # ref: DOP853 at rtol 1e-13 between breakpoints (simulate at dt=1e-3 agrees with it to 3e-13);
    # RK4 at dt=0.01 has error 2.8e-9 (measured, shrinks 1e4-fold at dt=1e-3); 1e-8 leaves 3.6x
    np.testing.assert_allclose(traj.x, ref, rtol=0, atol=1e-8)


# ---------------------------------------------------------------------- structure
@pytest.mark.parametrize("tau_r, tau_p", [(0.2, 0.2), (0.1, 0.35), (0.0, 0.3), (0.25, 0.0), (0.0, 0.0)])
def test_sparse_and_dense_give_the_same_trajectory(tau_r, tau_p):
    G = nx.gnp_random_graph(30, 0.15, seed=4)
    dense = PinnedNetwork.from_graph(G, pinned=[0, 5, 9], c=1.2, tau_r=tau_r, tau_p=tau_p, sparse=False)
    spar = PinnedNetwork.from_graph(G, pinned=[0, 5, 9], c=1.2, tau_r=tau_r, tau_p=tau_p, sparse=True)
    assert spar.is_sparse and not dense.is_sparse
    x0 = np.random.default_rng(1).standard_normal(30)
    a = simulate(dense, t_end=5.0, dt=0.005, history=x0)
    b = simulate(spar, t_end=5.0, dt=0.005, history=x0)
    # same arithmetic up to summation order (and, for tau_r = 0, precomputed RK4 matrices vs stages)
    np.testing.assert_allclose(a.x, b.x, rtol=0, atol=1e-12)


def test_store_every_subsamples_and_keeps_the_last_step():
    net = ring(6, [0], 1.0, 0.1, 0.2)
    full = simulate(net, t_end=1.05, dt=0.01, history=2.0)
    part = simulate(net, t_end=1.05, dt=0.01, history=2.0, store_every=20)
    assert full.t.size == 106
    np.testing.assert_array_equal(part.t, np.append(np.arange(0, 106, 20), 105) * 0.01)
    idx = np.append(np.arange(0, 106, 20), 105)
    np.testing.assert_array_equal(part.x, full.x[idx])     # identical arithmetic


def test_callable_history_equals_constant_history():
    net = ring(5, [1], 2.0, 0.3, 0.7)
    x0 = np.array([1.0, 2.0, -1.0, 0.5, 0.0])
    a = simulate(net, t_end=3.0, dt=0.01, history=x0, s=0.3)
    b = simulate(net, t_end=3.0, dt=0.01, history=lambda t: x0, s=0.3)
    # the callable is evaluated at off-grid delayed times, the constant is interpolated: rounding only
    np.testing.assert_allclose(a.x, b.x, rtol=0, atol=1e-13)


@pytest.mark.parametrize("tau_r, tau_p, dt", [(0.37, 0.1, 0.013), (0.0, 0.0, 0.01), (0.3, 0.3, 0.01)])
def test_history_is_called_only_on_its_interval(tau_r, tau_p, dt):
    net = ring(4, [0], 1.0, tau_r, tau_p)
    seen = []

    def phi(t):
        seen.append(t)
        assert -net.max_delay <= t <= 0, t
        return np.cos(np.arange(4) + t)

    simulate(net, t_end=1.0, dt=dt, history=phi)
    assert min(seen) >= -net.max_delay and 0.0 in seen


def test_consensus_without_pinning_is_invariant():
    # x = const solves the unpinned model exactly (A 1 = K 1), whatever the delays
    net = ring(7, [0], 0.0, 0.4, 0.9)
    traj = simulate(net, t_end=4.0, history=2.5, s=1.0)
    np.testing.assert_allclose(traj.x, 2.5, rtol=0, atol=1e-13)   # rounding only


def test_pinned_network_converges_to_target():
    net = ring(8, [0, 4], 1.0, 0.1, 0.1)
    traj = simulate(net, t_end=60.0, history=np.linspace(-1, 3, 8), s=0.5, store_every=500)
    assert np.abs(traj.x[-1] - 0.5).max() < 1e-2 * np.abs(traj.x[0] - 0.5).max()


def test_default_dt_divides_the_delays():
    net = ring(5, [0], 1.0, 0.1, 0.25)
    dt = default_dt(net)
    for tau in (0.1, 0.25):
        assert abs(tau / dt - round(tau / dt)) < 1e-9
    assert dt <= 0.1 / (2 + 1.0) and dt <= 0.1 / 10
    assert default_dt(ring(5, [0], 1.0, 0.0, 0.0)) == pytest.approx(0.1 / 3.0)


# ---------------------------------------------------------------------- decay and growth rates
def test_lyapunov_single_pinned_node():
    c, tau = 1.0, 1.0
    est = lyapunov_exponent(single_node(c, tau))
    assert isinstance(est, LyapunovEstimate) and est.converged
    assert est.running.shape == (est.segments,) and est.log_growth.shape == (est.segments,)
    # ref: Re W_0(-c tau) / tau (complex pair); tolerance 2% as for every LE check
    assert est.value == pytest.approx(lambertw(-c * tau).real / tau, rel=0.02)


def test_lyapunov_lambert_stable_ring():
    net = ring(8, [0, 4], 1.0, 0.2, 0.2)
    ref = lambert_dominant(net)
    assert ref < 0
    est = lyapunov_exponent(net)
    assert est.value == pytest.approx(ref, rel=0.02)      # ref: Lambert W over eig(A - cD)
    assert abs(est.value - ref) < 5 * est.stderr + 1e-4   # and the stated error is honest


def test_lyapunov_lambert_directed_ring():
    net = ring(6, [0], 0.5, 0.3, 0.3, directed=True)
    mus = np.linalg.eigvals(np.asarray(net.A) - net.c * np.asarray(net.D))
    assert np.abs(mus.imag).max() > 0.1                   # complex mu: the directed case
    ref = lambert_dominant(net)
    est = lyapunov_exponent(net)
    assert est.value == pytest.approx(ref, rel=0.02)      # ref: Lambert W over eig(A - cD)


def test_lyapunov_lambert_unstable_ring_positive_exponent():
    net = ring(6, [0, 3], 3.0, 1.0, 1.0)
    ref = lambert_dominant(net)
    assert ref > 0.1
    est = lyapunov_exponent(net)
    assert est.value == pytest.approx(ref, rel=0.02)      # ref: Lambert W over eig(A - cD)


def test_lyapunov_renormalisation_survives_strong_growth():
    # e^{0.66 * 2000} overflows a double by far; renormalising each segment must keep it finite
    net = ring(6, list(range(6)), 5.0, 1.0, 1.0)
    ref = lambert_dominant(net)
    est = lyapunov_exponent(net, t_end=2000.0, dt=0.02, strict=False)
    assert np.all(np.isfinite(est.running))
    assert est.value == pytest.approx(ref, rel=0.02)      # ref: Lambert W over eig(A - cD)


def test_lyapunov_all_pinned_without_transmission_delay():
    # tau_r = 0 and D = I decouple into y_i' = -theta_i y_i - c y_i(t - tau_p)
    net = PinnedNetwork.from_graph(nx.star_graph(4), pinned=range(5), c=2.0, tau_r=0.0, tau_p=0.4)
    thetas = np.linalg.eigvalsh(np.asarray(net.L))
    ref = max((-th + lambertw(-net.c * 0.4 * np.exp(th * 0.4), k) / 0.4).real
              for th in thetas for k in range(-5, 6))
    est = lyapunov_exponent(net)
    assert est.value == pytest.approx(ref, rel=0.02)      # ref: decoupled Lambert W roots


def test_lyapunov_paper_network():
    # the paper's setting: E-R graph n=100 (largest component), 30 pinned, c=0.1, tau_r=tau_p=0.1
    G = nx.gnp_random_graph(100, 0.034, seed=1)
    G = G.subgraph(max(nx.connected_components(G), key=len)).copy()
    pins = np.random.default_rng(1).choice(sorted(G), 30, replace=False).tolist()
    net = PinnedNetwork.from_graph(G, pinned=pins, c=0.1, tau_r=0.1, tau_p=0.1)
    K, A, D = (np.asarray(M) for M in (net.K, net.A, net.D))

    def lam_min(lam):                                     # Delta(lam) is symmetric for real lam
        return np.linalg.eigvalsh(lam * np.eye(net.n) + K - (A - 0.1 * D) * np.exp(-0.1 * lam))[0]

    grid = np.arange(0.2, -0.2, -0.002)
    vals = np.array([lam_min(x) for x in grid])
    i = int(np.flatnonzero(vals < 0)[0])
    ref = brentq(lam_min, grid[i], grid[i - 1], xtol=1e-14)   # largest real characteristic root
    assert -0.03 < ref < -0.02
    est = lyapunov_exponent(net)
    assert est.converged and est.value == pytest.approx(ref, rel=0.02)


def test_simulated_decay_rate_matches_dominant_root():
    # complete graph, all pinned: dominant root from mu = n - 1 - c is real, the next ones far left
    net = PinnedNetwork.from_graph(nx.complete_graph(5), pinned=range(5), c=1.0, tau_r=0.5, tau_p=0.5)
    ref = lambert_dominant(net)
    x0 = np.random.default_rng(2).standard_normal(5)
    traj = simulate(net, t_end=40.0, history=x0, store_every=10)
    # time-domain fit over t in [10, 40] (norm ~1e-5 at the end, far above rounding); 2% as above
    assert decay_rate(traj, 10.0) == pytest.approx(ref, rel=0.02)


@pytest.mark.parametrize("tau_p, grows", [(0.05, False), (1.0, True)])
def test_single_pin_instability_with_large_pinning_delay(tau_p, grows):
    # ring, one pinned node, no transmission delay: the pinned node alone, y' = -2y - 5 y(t - tau_p),
    # loses stability near tau_p = 0.43; the network does too (fitted rates -0.084 at 0.05, +0.406 at 1.0,
    # equal to the LE to 1e-5); thresholds -0.02 / +0.05 are far from both
    net = ring(10, [0], 5.0, 0.0, tau_p)
    x0 = np.random.default_rng(3).standard_normal(10)
    traj = simulate(net, t_end=60.0, history=x0, store_every=10)
    rate = decay_rate(traj, 20.0)
    assert (rate > 0.05) if grows else (rate < -0.02)


# ---------------------------------------------------------------------- bad input
NET = ring(4, [0], 1.0, 0.1, 0.2)


@pytest.mark.parametrize("t_end", [0.0, -1.0, float("nan"), float("inf"), "10", True])
def test_bad_t_end(t_end):
    with pytest.raises(ParameterError, match="t_end"):
        simulate(NET, t_end)


@pytest.mark.parametrize("dt", [0.0, -0.01, float("nan"), float("inf"), "0.1"])
def test_bad_dt(dt):
    with pytest.raises(ParameterError, match="dt"):
        simulate(NET, 1.0, dt=dt)


def test_dt_larger_than_a_delay():
    with pytest.raises(ParameterError, match=r"dt: 0\.15 exceeds the smallest positive delay 0\.1"):
        simulate(NET, 1.0, dt=0.15)


@pytest.mark.parametrize("history", [np.ones(3), np.ones((4, 1)), [1.0, np.nan, 0.0, 0.0], np.inf, "x"])
def test_bad_constant_history(history):
    with pytest.raises(ParameterError, match="history"):
        simulate(NET, 1.0, history=history)


@pytest.mark.parametrize("phi", [lambda t: np.ones(3), lambda t: np.full(4, np.nan), lambda t: "a"])
def test_bad_callable_history(phi):
    with pytest.raises(ParameterError, match=r"history: phi\("):
        simulate(NET, 1.0, history=phi)


@pytest.mark.parametrize("store_every", [0, -2, 1.5, True])
def test_bad_store_every(store_every):
    with pytest.raises(ParameterError, match="store_every"):
        simulate(NET, 1.0, store_every=store_every)


def test_bad_s():
    with pytest.raises(ParameterError, match="s: "):
        simulate(NET, 1.0, s=float("nan"))


def test_bad_net():
    with pytest.raises(ParameterError, match="net: expected a PinnedNetwork, got ndarray"):
        simulate(np.eye(2), 1.0)
    with pytest.raises(ParameterError, match="net: "):
        lyapunov_exponent(nx.path_graph(3))


def test_errors_are_pinsym_errors():
    with pytest.raises(PinsymError):
        simulate(NET, -1.0)
    with pytest.raises(ValueError):
        lyapunov_exponent(NET, t_end=-1.0)


@pytest.mark.parametrize("kw, name", [({"t_end": 0.0}, "t_end"), ({"dt": -1.0}, "dt"), ({"discard": 1.0}, "discard"),
                                      ({"batches": 1}, "batches"), ({"rtol": -1.0}, "rtol"),
                                      ({"max_steps": 0}, "max_steps")])
def test_lyapunov_bad_input(kw, name):
    with pytest.raises(ParameterError, match=name):
        lyapunov_exponent(NET, **kw)


def test_lyapunov_not_converged_raises_with_diagnostics():
    net = ring(6, [0, 3], 3.0, 1.0, 1.0)                  # complex dominant pair: oscillating growth
    with pytest.raises(ConvergenceError) as info:
        lyapunov_exponent(net, t_end=20.0, rtol=0.0, atol=1e-9)
    assert "stderr" in info.value.diagnostics
    est = lyapunov_exponent(net, t_end=20.0, rtol=0.0, atol=1e-9, strict=False)
    assert not est.converged and est.segments == 20


def test_lyapunov_without_delays_is_the_largest_eigenvalue():
    net = PinnedNetwork.from_graph(nx.path_graph(5), pinned=[0], c=0.8)
    ref = np.linalg.eigvalsh(-(np.asarray(net.L) + 0.8 * np.asarray(net.D))).max()
    est = lyapunov_exponent(net)
    assert est.segment_length == pytest.approx(1 / (2 + 0.8), rel=0.02)   # the documented fallback
    assert est.value == pytest.approx(ref, rel=0.02)      # ref: eigenvalues of -(L + cD)


def test_memory_does_not_grow_with_t_end():
    import tracemalloc

    G = nx.fast_gnp_random_graph(2000, 3.4 / 1999, seed=5)
    net = PinnedNetwork.from_graph(G, pinned=range(0, 2000, 3), c=0.5, tau_r=0.1, tau_p=0.2, sparse=True)
    peaks = []
    for t_end in (2.0, 20.0):
        tracemalloc.start()
        simulate(net, t_end, dt=0.01, history=1.0, store_every=10_000)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    # ten times the steps, same window: the peak may differ only by allocator noise (allow 20 %)
    assert peaks[1] < 1.2 * peaks[0]


# ---------------------------------------------------------------------------- against the engine
# The spectrum engine (collocation + Newton + argument-principle certificate) is a method
# independent of the time integration; eq. (LE) must reproduce Re of its dominant root.
# Tolerance 2 %: the LE's statistical and transient error at its default tolerances is ~0.1-0.5 %.
def _engine_cases():
    import pinsym as ps
    import networkx as nx

    G, _ = ps.connected_gnp(100, 0.03, seed=0)
    er = ps.PinnedNetwork.from_graph(G, pinned=ps.pin_random(100, 0.3, seed=0), c=0.1, tau_r=0.1, tau_p=0.1)
    D = nx.DiGraph()
    rng = np.random.default_rng(3)
    for u, v in [(0, 1), (1, 2), (2, 3), (3, 4), (4, 0), (1, 3), (3, 0), (2, 4)]:
        D.add_edge(u, v, weight=float(rng.uniform(0.5, 2.0)))
    directed = ps.PinnedNetwork.from_graph(D, pinned=[1], c=1.0, tau_r=0.2, tau_p=0.4)
    unstable = ps.PinnedNetwork.from_graph(nx.cycle_graph(6), pinned=[0], c=3.0, tau_r=0.0, tau_p=2.0)
    return {"paper-er": er, "directed": directed, "unstable": unstable}


@pytest.mark.parametrize("case", ["paper-er", "directed", "unstable"])
def test_lyapunov_exponent_equals_the_engines_dominant_root(case):
    import pinsym as ps

    net = _engine_cases()[case]
    exact = ps.dominant_root(net).value.real
    est = ps.lyapunov_exponent(net)
    assert est.converged
    if case == "unstable":
        assert exact > 0 and est.value > 0
    assert abs(est.value - exact) <= 0.02 * abs(exact), (est.value, exact)
