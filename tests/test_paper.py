"""Tests of pinsym.paper (the paper's network and the Section V panels) against independent references.

References used (none is produced by the code under test):
* the paper's network drawn here with networkx alone (nx.gnp_random_graph over seeds 0, 1, ...
  until connected; numpy.random.default_rng for the pinned set), and its edge count;
* the individual calls a panel stands for (connected_gnp, pin_random, small_c_estimate,
  lyapunov_exponent, dominant_root on a network built here by hand);
* eq. (approxc1), -(m / n) c / (1 + tau_r d) with d = 2 |E| / n, for the default panel;
* complete graph K_n (mean degree n - 1 gives p = 1), tau_r = tau_p = tau: every L_ii = n - 1,
  so the roots are the Lambert W closed form W_k(mu tau e^{l tau}) / tau - l,
  mu in eig(A - cD) (tests/oracles.py); eq. (approxc1) -f c / (1 + tau_r (n - 1));
* complete graph, large c: (large_c_equ) has A22 = J - I, K2 = (n - 1) I, whose dominant root
  solves mu + (n - 1) - (n - m - 1) e^{-mu tau_r} = 0, i.e.
  mu* = W_0((n - m - 1) tau_r e^{(n - 1) tau_r}) / tau_r - (n - 1);
* the Lyapunov exponent of eq. (LE) against the exact root (tolerance 2 %, the notebooks').
"""

import concurrent.futures as cf
import multiprocessing as mpc
import os

import networkx as nx
import numpy as np
import pytest
from scipy.special import lambertw

from pinsym import (PinnedNetwork, connected_gnp, dominant_root, large_c_limit, lyapunov_exponent,
                    pin_random, small_c_estimate)
from pinsym.errors import AssumptionError, ParameterError
from pinsym.paper import large_c_panel, loglog_slope, network, panels, small_c_panel

from . import oracles


def _by_hand(n, mean_degree, f, c, tau_r, tau_p, seed=0):
    G, s = connected_gnp(n, mean_degree / (n - 1), seed=seed)
    net = PinnedNetwork.from_graph(G, pinned=pin_random(n, f, seed=0), c=c, tau_r=tau_r, tau_p=tau_p)
    return net, s, 2 * G.number_of_edges() / n


def test_network_is_the_documented_construction():
    net, seed = network(40, mean_degree=3.0, f=0.25, c=0.2, tau_r=0.1, tau_p=0.3)
    ref, s, _ = _by_hand(40, 3.0, 0.25, 0.2, 0.1, 0.3)
    assert seed == s
    np.testing.assert_array_equal(net.L, ref.L)
    assert net.pinned == ref.pinned and net.m == 10
    assert (net.c, net.tau_r, net.tau_p) == (0.2, 0.1, 0.3)
    same, s2 = network(40, 3.0 / 39, f=0.25, c=0.2, tau_r=0.1, tau_p=0.3)      # p = d / (n - 1)
    assert s2 == s and np.array_equal(same.L, net.L) and same.pinned == net.pinned


def _first_connected_gnp(n, p):
    """The paper's draw with networkx alone: seeds 0, 1, ... until G(n, p) is connected."""
    for seed in range(10_000):
        G = nx.gnp_random_graph(n, p, seed=seed)
        if nx.is_connected(G):
            return G, seed
    raise AssertionError("no connected draw")


def test_default_network_is_the_papers_first_connected_draw():
    G, seed = _first_connected_gnp(100, 0.03)                   # the paper's text: G(100, 0.03)
    net, s = network()
    assert s == seed == 44 and G.number_of_edges() == 162      # mean degree 2 * 162 / 100 = 3.24
    np.testing.assert_array_equal(net.L, nx.laplacian_matrix(G, nodelist=range(100)).toarray())
    assert net.degrees.mean() == pytest.approx(3.24, rel=1e-15)
    pins = sorted(int(i) for i in np.random.default_rng(0).choice(100, size=30, replace=False))
    assert list(net.pinned) == pins and (net.c, net.tau_r, net.tau_p) == (0.1, 0.1, 0.1)
    # notebook 02 (Fig. single_region) pins the first node of the same graph
    one, s1 = network(pinned=[0], c=4.48, tau_r=0.0, tau_p=0.0)
    assert s1 == seed and one.pinned == (0,) and np.array_equal(one.L, net.L)


def test_default_panels_use_the_papers_network():
    net, seed = network()
    d = 2 * 162 / 100                                            # realised mean degree, 3.24
    p = small_c_panel("c", [0.05, 0.1], lyapunov=False)
    assert p.graph_seed.tolist() == [seed, seed] and p.m.tolist() == [30, 30]
    np.testing.assert_allclose(p.mean_degree, d, rtol=1e-15)
    np.testing.assert_allclose(p.estimate, -0.3 * p.c / (1 + 0.1 * d), rtol=1e-12)   # eq. (approxc1)
    assert p.exact[1] == dominant_root(net).value
    q = large_c_panel([10.0], lyapunov_max_c=0)
    assert (q.graph_seed, q.m, q.mean_degree) == (seed, 30, pytest.approx(d, rel=1e-15))
    assert q.mu_star == large_c_limit(net.replace(c=1.0, tau_p=0.0)).real


@pytest.mark.parametrize("parameter, values", [("f", [0.2, 0.4]), ("mean_degree", [3.0, 5.0])])
def test_small_c_panel_entries_equal_individual_calls(parameter, values):
    panel = small_c_panel(parameter, values, n=24, c=0.2, f=0.25, tau_r=0.2, tau_p=0.1, mean_degree=4.0)
    for i, v in enumerate(values):
        kw = {"mean_degree": 4.0, "f": 0.25, parameter: v}
        net, seed, degree = _by_hand(24, kw["mean_degree"], kw["f"], 0.2, 0.2, 0.1)
        assert panel.graph_seed[i] == seed and panel.m[i] == net.m
        assert panel.mean_degree[i] == pytest.approx(degree, rel=1e-14)
        assert panel.estimate[i] == small_c_estimate(net)
        assert panel.estimate2[i] == small_c_estimate(net, order=2)
        assert panel.lyapunov[i] == lyapunov_exponent(net).value
        assert panel.exact[i] == dominant_root(net).value
    np.testing.assert_array_equal(panel.values, values)


def test_small_c_panel_complete_graph_closed_forms():
    n, f, tau = 8, 0.25, 0.2                     # K_8, m = 2, tau_r = tau_p
    cs = [0.05, 0.2, 1.0, 3.0]
    panel = small_c_panel("c", cs, n=n, f=f, tau_r=tau, tau_p=tau, mean_degree=n - 1)
    G = nx.complete_graph(n)
    for i, c in enumerate(cs):
        net = PinnedNetwork.from_graph(G, pinned=pin_random(n, f, seed=0), c=c, tau_r=tau, tau_p=tau)
        ref = oracles.regular_equal_delays(net.A, n - 1, net.pinned_mask, c, tau)[0]
        np.testing.assert_allclose(panel.exact[i].real, ref.real, rtol=1e-10)  # ref: Lambert W closed form
        np.testing.assert_allclose(abs(panel.exact[i].imag), abs(ref.imag), atol=1e-10)
    np.testing.assert_allclose(panel.mean_degree, n - 1, rtol=0)
    np.testing.assert_allclose(panel.estimate, -f * np.array(cs) / (1 + tau * (n - 1)), rtol=1e-12)  # eq. approxc1
    small = np.array(cs) <= 0.2
    e1 = np.abs(panel.estimate - panel.exact.real)[small]
    e2 = np.abs(panel.estimate2 - panel.exact.real)[small]
    assert np.all(e2 < e1)


def test_lyapunov_column_agrees_with_exact_root():
    panel = small_c_panel("tau_r", [0.0, 0.3], n=30, c=0.3, f=0.3, tau_p=0.1, mean_degree=4.0)
    np.testing.assert_allclose(panel.lyapunov, panel.exact.real, rtol=0.02)   # ref: certified root
    assert np.all(panel.lyapunov_stderr < 1e-3)


def test_small_c_panel_first_order_error_is_quadratic():
    cs = [0.01, 0.02, 0.04]
    panel = small_c_panel("c", cs, n=30, f=0.3, tau_r=0.1, tau_p=0.1, mean_degree=4.0, lyapunov=False)
    p1, _ = loglog_slope(cs, panel.estimate - panel.exact.real)
    p2, _ = loglog_slope(cs, panel.estimate2 - panel.exact.real)
    assert p1 == pytest.approx(2.0, abs=0.1) and p2 == pytest.approx(3.0, abs=0.2)
    assert np.all(np.isnan(panel.lyapunov))
    # the first-order error is lambda_1^2 c^2 to leading order
    np.testing.assert_allclose(panel.estimate2 - panel.estimate, panel.coefficient2 * np.array(cs) ** 2, rtol=1e-12)


def test_large_c_panel_complete_graph_limit_and_roots():
    n, f, tau_r = 6, 0.5, 0.1                     # K_6 with m = 3 pinned
    mu_ref = (lambertw((n - 3 - 1) * tau_r * np.exp((n - 1) * tau_r)) / tau_r - (n - 1)).real
    fixed = large_c_panel([2.0, 5.0], tau_p=tau_r, n=n, f=f, tau_r=tau_r, mean_degree=n - 1,
                          lyapunov_max_c=10.0)
    assert fixed.mu_star == pytest.approx(mu_ref, rel=1e-12)    # ref: Lambert W closed form
    G = nx.complete_graph(n)
    for i, c in enumerate([2.0, 5.0]):
        net = PinnedNetwork.from_graph(G, pinned=pin_random(n, f, seed=0), c=c, tau_r=tau_r, tau_p=tau_r)
        ref = oracles.regular_equal_delays(net.A, n - 1, net.pinned_mask, c, tau_r)[0]
        np.testing.assert_allclose(fixed.exact[i].real, ref.real, rtol=1e-10)
    np.testing.assert_allclose(fixed.lyapunov, fixed.exact.real, rtol=0.02)
    np.testing.assert_allclose(fixed.c_tau_p, [0.2, 0.5])
    assert fixed.prop5.all() and (fixed.n, fixed.m) == (n, 3)

    cs = [10.0, 100.0, 1000.0]
    text = large_c_panel(cs, n=n, f=f, tau_r=tau_r, mean_degree=n - 1, lyapunov_max_c=0)
    err = np.abs(text.exact - text.mu_star)
    assert np.all(np.diff(err) < 0)
    order, _ = loglog_slope(cs, err)
    assert order == pytest.approx(-1.0, abs=0.15)               # lambda(c) = mu* + O(1/c)
    np.testing.assert_allclose(text.tau_p, 1 / np.array(cs), rtol=1e-15)
    assert np.all(np.isnan(text.lyapunov))


def test_large_c_panel_flags_the_caption_delay():
    panel = large_c_panel([10.0, 20.0], tau_p=0.1, n=12, f=0.25, mean_degree=4.0, lyapunov_max_c=0)
    assert panel.prop5.tolist() == [True, False]
    assert panel.exact[1].real > 0 > panel.exact[0].real          # destabilised beyond c tau_p = pi/2


def test_sweeps_run_on_executors():
    kw = dict(n=12, mean_degree=4.0, f=0.25, lyapunov=False)
    serial = small_c_panel("c", [0.1, 0.3], **kw)
    with cf.ThreadPoolExecutor(2) as pool:
        threaded = small_c_panel("c", [0.1, 0.3], executor=pool, **kw)
    with cf.ProcessPoolExecutor(1, mp_context=mpc.get_context("spawn")) as pool:
        spawned = small_c_panel("c", [0.1, 0.3], executor=pool, **kw)
        large = large_c_panel([10.0], n=12, f=0.25, mean_degree=4.0, lyapunov_max_c=0, executor=pool)
    # a spawned worker may run BLAS with another thread count than this process (the test
    # environment pins kernels to one thread): equal up to rounding, 1e-13 relative
    for other in (threaded, spawned):
        np.testing.assert_allclose(other.exact, serial.exact, rtol=1e-13, atol=1e-16)
        np.testing.assert_allclose(other.estimate2, serial.estimate2, rtol=1e-13, atol=1e-16)
    ref = large_c_panel([10.0], n=12, f=0.25, mean_degree=4.0, lyapunov_max_c=0).exact[0]
    assert abs(large.exact[0] - ref) <= 1e-13 * abs(ref)


two_cpus = pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="a process pool needs two CPUs")


@two_cpus
def test_process_pool_gives_the_serial_numbers_in_order():
    # the pool of executor=None / "processes" starts its workers with DETERMINISTIC_ENV (one
    # BLAS thread), so the numbers are bit-for-bit the serial ones, in the order of the values
    values = [0.3, 0.05, 0.2, 0.1, 0.4]                       # not sorted: order must be kept
    kw = dict(n=12, mean_degree=4.0, f=0.25, lyapunov=True)
    panels._CACHE.clear()
    serial = small_c_panel("c", values, executor="serial", **kw)
    panels._CACHE.clear()
    pooled = small_c_panel("c", values, executor="processes", **kw)
    panels._CACHE.clear()
    default = small_c_panel("c", values, **kw)                # fast points: evaluated here
    panels._CACHE.clear()
    for field in ("values", "c", "estimate", "estimate2", "lyapunov", "lyapunov_stderr", "exact",
                  "multiplicity", "graph_seed", "mean_degree"):
        np.testing.assert_array_equal(getattr(pooled, field), getattr(serial, field), err_msg=field)
        np.testing.assert_array_equal(getattr(default, field), getattr(serial, field), err_msg=field)
    np.testing.assert_array_equal(serial.values, values)


@pytest.mark.parametrize("call, match", [
    (lambda: small_c_panel("degree", [1.0]), "parameter"),
    (lambda: small_c_panel("c", []), "values"),
    (lambda: small_c_panel("c", [np.nan]), "values"),
    (lambda: small_c_panel("c", [0.1], n=1), "n"),
    (lambda: small_c_panel("c", [0.1], tau_p=-1.0), "tau_p"),
    (lambda: small_c_panel("c", [0.1], graph_seed=1.5), "graph_seed"),
    (lambda: large_c_panel([0.0]), "cs"),
    (lambda: large_c_panel([10.0], tau_pc=2.0), "tau_pc"),
    (lambda: network(10, mean_degree=12.0), "mean_degree"),
    (lambda: network(p=1.5), "p"),
    (lambda: network(p=0.03, mean_degree=3.0), "mean_degree"),
    (lambda: network(f=0.3, pinned=[0]), "pinned"),
    (lambda: network(graph_seed=-1), "graph_seed"),
    (lambda: small_c_panel("c", [0.1], p=0.1, mean_degree=3.0), "mean_degree"),
    (lambda: loglog_slope([1.0], [1.0]), "x"),
    (lambda: loglog_slope([1.0, 2.0], [0.0, 1.0]), "x"),
])
def test_bad_input_raises_parameter_error(call, match):
    with pytest.raises(ParameterError, match=match):
        call()


def test_no_pinned_node_raises_assumption_error():
    with pytest.raises(AssumptionError, match="pinned"):
        small_c_panel("c", [0.1], n=12, f=0.0, mean_degree=4.0, lyapunov=False)


def test_loglog_slope_recovers_power_law():
    x = np.array([1.0, 10.0, 100.0])
    p, C = loglog_slope(x, 2.5 * x ** -1.5)
    assert p == pytest.approx(-1.5, rel=1e-12) and C == pytest.approx(2.5, rel=1e-12)
