"""The engine on users' networks: regression tests of the wrong answers, hangs and tracebacks
found by an adversarial search, each against an independent reference.

References: Lambert-W closed forms (one node, triangular networks whose determinant factors
into scalar delay equations, fully pinned regular networks with equal delays), dense
eigenvalues of the delay-free matrix, and values printed by an independent collocation +
Newton + mpmath computation.  Each tolerance is stated where it is used.
"""

import os

import networkx as nx
import numpy as np
import pytest
from scipy.special import lambertw

import pinsym as ps
from pinsym import _run
from pinsym._delta import CharacteristicMatrix
from pinsym.spectrum.collocation import Collocation


def _lambert_roots(a, tau, shift=0.0, branches=range(-40, 41)):
    """Roots of ``lam + shift + a e^{-lam tau} = 0``: ``-shift + W_k(-a tau e^{shift tau}) / tau``."""
    return np.array([-shift + complex(lambertw(-a * tau * np.exp(shift * tau), k)) / tau for k in branches])


# ---------------------------------------------------------------------------- wrong verdicts
def test_unstable_star_is_not_reported_stable():
    # the search alone stops at a stable pair (-0.025 + 0.043j); the true dominant pair is
    # unstable.  Reference value printed by an independent collocation + Newton + mpmath run
    # (10 decimals): tolerance 1e-9.
    net = ps.PinnedNetwork.from_graph(nx.star_graph(5), pinned=[0], c=1.5, tau_r=5, tau_p=30)
    assert ps.is_stable(net) is False
    assert ps.count_roots_right_of(net, 0.0) == 2
    r = ps.dominant_root(net)
    assert r.certified
    assert abs(r.value - (0.0043264802 + 0.5456311282j)) < 1e-9


def test_strong_links_long_delay_count_is_not_lost_to_overflow():
    # L_ii tau_r = 1000 > 709: exp overflowed in the closed-form zeros of the low-rank count,
    # which then counted 0.  Second method: the eigenvalues of a fine dense collocation
    # (N = 48; its rightmost eigenvalues agree with the polished roots to 1e-8, far inside the
    # 1e-4 margins used here) right of 1e-4.
    G = nx.cycle_graph(10)
    nx.set_edge_attributes(G, 100.0, "weight")
    net = ps.PinnedNetwork.from_graph(G, pinned=[0, 5], c=1, tau_r=5, tau_p=5)
    ev = np.linalg.eigvals(Collocation(CharacteristicMatrix.from_network(net), 48).dense_matrix())
    near = ev[np.abs(ev) < 20]  # the box right of 1e-4 has |Im| <= 201; the crowded roots are low
    right = int(np.count_nonzero(near.real > 1e-4))
    assert right == ps.count_roots_right_of(net, 1e-4) == 10
    r = ps.dominant_root(net)
    assert r.certified and abs(r.value - (1.995170065e-4 + 0.6276908426j)) < 1e-9


@pytest.mark.parametrize("tau", [(0.0, 0.0), (0.0, 1e-3), (1e-5, 1e-5)])
def test_close_distinct_roots_are_not_merged(tau):
    # weights 1e4 and 1e-4 in one graph: the two slow roots are 2.2e-4 apart, 1e-8 of the
    # scale (2e4).  Reference: dense eigenvalues of -(L + cD) (the delays move these slow roots
    # by less than 1e-9: |lam tau| < 3e-7); tolerance 1e-9 absolute.
    G = nx.Graph()
    G.add_weighted_edges_from([(0, 1, 1e4), (1, 2, 1e4), (2, 3, 1e-4), (3, 4, 1e-4)])
    net = ps.PinnedNetwork.from_graph(G, pinned=[0], c=1, tau_r=tau[0], tau_p=tau[1])
    ev = np.sort(np.linalg.eigvals(-(net.L + np.diag(net.pinned_mask))).real)[::-1]
    roots = ps.rightmost_roots(net, 2, verify=True)
    assert [r.multiplicity for r in roots] == [1, 1]
    assert all(r.certified for r in roots)
    np.testing.assert_allclose([r.value.real for r in roots], ev[:2], rtol=0, atol=1e-9)


def test_k_roots_are_returned_or_an_error_says_why():
    # one node y' = -y(t - 1): roots W_k(-1), k = 0, -1, 1, ... (closed form); relative 1e-12
    net = ps.PinnedNetwork([[0.0]], [0], c=1.0, tau_p=1.0)
    roots = ps.rightmost_roots(net, 5)
    assert sum(r.multiplicity for r in roots) >= 5
    ref = _lambert_roots(1.0, 1.0)
    for r in roots:
        assert np.min(np.abs(ref - r.value)) < 1e-12 * abs(r.value)
    refs = sorted(ref, key=lambda z: -z.real)[:5]
    assert max(r.value.real for r in roots[4:]) <= refs[4].real + 1e-12


def test_jordan_chain_of_a_directed_path():
    # 0 -> 1 -> 2, node 0 pinned: Delta is triangular, det = (lam + 10 e^{-0.01 lam}) (lam + 1)^2,
    # so -1 is a double root (a Jordan chain: A couples the two copies) and W_0(-0.1) / 0.01 the
    # next one.  k = 3 counts the double root twice.  Tolerances: 1e-7 for the defective root
    # (computed to ~sqrt(eps)), 1e-12 relative for the simple one.
    net = ps.PinnedNetwork.from_graph(nx.DiGraph([(0, 1), (1, 2)]), pinned=[0], c=10, tau_r=0.5, tau_p=0.01)
    roots = ps.rightmost_roots(net, 3, max_seconds=120)
    assert abs(roots[0].value + 1) < 1e-7 and roots[0].multiplicity == 2
    w0 = complex(lambertw(-0.1, 0)) / 0.01
    assert abs(roots[1].value - w0) < 1e-12 * abs(w0)
    assert ps.count_roots_right_of(net, -5.0) == 2
    assert ps.count_roots_right_of(net, -12.0) == 3


@pytest.mark.parametrize("c", [10.0, 1e2, 1e3, 1e4])
def test_large_c_near_the_pi_over_2_limit(c):
    # c tau_p = 0.99 pi / 2: one node's roots W_k(-c tau) / tau; relative 1e-12
    tau = 0.99 * np.pi / 2 / c
    net = ps.PinnedNetwork([[0.0]], [0], c=c, tau_p=tau)
    ref = _lambert_roots(c, tau)
    roots = ps.rightmost_roots(net, 5)
    for r in roots:
        assert np.min(np.abs(ref - r.value)) < 1e-12 * abs(r.value)
    assert ps.is_stable(net)


# ---------------------------------------------------------------------------- far-left counts
def test_far_left_count_beyond_floating_range_is_a_named_error():
    net = ps.PinnedNetwork.from_graph(nx.path_graph(4), pinned=[0], c=1, tau_p=50)
    with pytest.raises(ps.CertificateTooCostly, match="beyond floating-point range"):
        ps.count_roots_right_of(net, -20)


def test_far_left_count_of_a_regular_network_against_lambert_w():
    # a fully pinned 10-ring with tau_r = tau_p = 10: Delta = (lam + 2) I - (A - c I) e^{-lam tau}
    # decouples over the eigenvalues mu of A into lam + 2 - (mu - c) e^{-lam tau} = 0, whose roots
    # right of -0.5 are enumerated over the Lambert W branches (thousands of them)
    n, c, tau, alpha = 10, 1.0, 10.0, -0.5
    G = nx.cycle_graph(n)
    net = ps.PinnedNetwork.from_graph(G, pinned=list(range(n)), c=c, tau_r=tau, tau_p=tau)
    mus = 2 * np.cos(2 * np.pi * np.arange(n) / n)
    expected = 0
    for mu in mus:
        z = _lambert_roots(-(mu - c), tau, shift=2.0, branches=range(-3000, 3001))
        assert z.real[[0, -1]].max() < alpha  # the enumeration reaches past the line
        expected += int(np.count_nonzero(z.real > alpha))
    assert expected > 500
    assert ps.count_roots_right_of(net, alpha) == expected


# ---------------------------------------------------------------------------- exact zero roots
def test_zero_root_when_c_is_zero():
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(6), pinned=[0], c=0.0, tau_r=0.3, tau_p=0.5)
    assert CharacteristicMatrix.from_network(net).zero_root_multiplicity() == 1
    assert ps.count_roots_right_of(net, 0.0) == 0  # consensus with delay: the rest is stable
    assert ps.is_stable(net) is False


def test_zero_root_when_H_fails_and_unstable_roots_beside_it():
    # 0 -> 1 <- 2, 1 -> 3, only 0 pinned: {2} is an unpinned source, so lam = 0 is a root; the
    # network is triangular, det = (lam + 2 e^{-lam}) (lam + 2 - ...) lam (lam + 1), and
    # lam + 2 e^{-lam} (c tau_p = 2 > pi / 2) has exactly two roots right of the axis, W_0(-2)
    # and its conjugate
    G = nx.DiGraph([(0, 1), (2, 1), (1, 3)])
    net = ps.PinnedNetwork.from_graph(G, pinned=[0], c=2.0, tau_r=0.3, tau_p=1.0)
    assert not net.satisfies_H()
    assert CharacteristicMatrix.from_network(net).zero_root_multiplicity() == 1
    w = _lambert_roots(2.0, 1.0)
    assert int(np.count_nonzero(w.real > 0)) == 2
    assert ps.count_roots_right_of(net, 0.0) == 2
    assert ps.is_stable(net) is False


# ---------------------------------------------------------------------------- budgets, progress, threads
def test_budget_error_names_the_limit_and_what_was_done():
    # a directed ring (no modal normaliser: the count right of -0.5 walks the contour at some
    # 10^5 samples; the undirected ring's modal normaliser holds its 6219 roots in 29)
    n, tau = 10, 10.0
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(n, create_using=nx.DiGraph), pinned=[0], c=1,
                                      tau_r=tau, tau_p=tau)
    with pytest.raises(ps.BudgetExceeded) as info:
        ps.count_roots_right_of(net, -0.5, max_evaluations=2000)
    exc = info.value
    assert exc.parameter == "max_evaluations" and exc.limit == 2000 and exc.evaluations > 2000
    assert "counting the roots right of Re = -0.5" in str(exc)
    assert isinstance(exc, ps.PinsymError)
    with pytest.raises(ps.BudgetExceeded, match="max_seconds"):
        ps.rightmost_roots(net, 4, verify=True, max_seconds=1e-9)


def test_progress_is_off_by_default_and_on_when_asked(capsys):
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(8), pinned=[0], c=1, tau_r=0.5, tau_p=1.0)
    ps.dominant_root(net)
    assert capsys.readouterr().err == ""
    ps.spectrum.cache_clear()  # (a repeated call returns the kept result, with no work to show)
    ps.dominant_root(net, progress=True)
    assert "dominant_root" in capsys.readouterr().err


def test_thread_limit_inside_calls_and_restored_after(monkeypatch):
    threadpoolctl = pytest.importorskip("threadpoolctl")

    def blas_threads():
        info = [i for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]
        return [i["num_threads"] for i in info]

    before = blas_threads()
    monkeypatch.delenv("PINSYM_BLAS_THREADS", raising=False)
    with _run.engine_call("test", n=100):
        inside = blas_threads()
        with _run.engine_call("nested", n=100):  # a nested call keeps the outer limit
            assert blas_threads() == inside
    assert all(t == 1 for t in inside)
    assert blas_threads() == before
    with _run.engine_call("test", n=5000):  # large networks keep the caller's threads
        assert blas_threads() == before
    monkeypatch.setenv("PINSYM_BLAS_THREADS", "default")
    with _run.engine_call("test", n=100):
        assert blas_threads() == before
    monkeypatch.setenv("PINSYM_BLAS_THREADS", "many")
    with pytest.raises(ps.PinsymError, match="PINSYM_BLAS_THREADS"):
        with _run.engine_call("test", n=100):
            pass
    assert os.environ["PINSYM_BLAS_THREADS"] == "many"


def test_roots_say_whether_they_are_certified():
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(8), pinned=[0], c=1, tau_r=0.5, tau_p=1.0)
    default = ps.rightmost_roots(net, 4)
    assert default[0].certified and not default[-1].certified  # verify=None: the dominant root
    assert all(r.certified for r in ps.rightmost_roots(net, 4, verify=True))
    # verify=False computes no certificate; a result certified by an earlier call on the same
    # network is kept and says so
    assert all(r.certified for r in ps.rightmost_roots(net, 4, verify=False))
    ps.spectrum.cache_clear()
    assert not any(r.certified for r in ps.rightmost_roots(net, 4, verify=False))
    assert complex(default[0]) == default[0].value
    # the delay-free spectrum is complete: every eigenvalue is certified
    assert all(r.certified for r in ps.rightmost_roots(net.replace(tau_r=0.0, tau_p=0.0), 3))


# ---------------------------------------------------------------------------- multiplicity
def test_star_with_pinned_leaves_has_a_root_of_multiplicity_n_minus_2():
    # 60 leaves pinned, tau = (0.2, 1): the modes that vanish on the hub and sum to zero on the
    # leaves satisfy lam + 1 + e^{-lam} = 0 (59 independent ones), lam = -1 + W_k(-e); the
    # dominant root is W_0's, with multiplicity 59.  Relative 1e-12.  (This case took minutes:
    # each Arnoldi run saw only 5 of the 59 copies and the certificate retried.)
    net = ps.PinnedNetwork.from_graph(nx.star_graph(60), pinned=list(range(1, 61)), c=1.0, tau_r=0.2, tau_p=1.0)
    r = ps.dominant_root(net, max_seconds=120)
    ref = -1 + complex(lambertw(-np.e, 0))
    assert abs(r.value - ref) < 1e-12 * abs(ref)
    assert r.multiplicity == 59 and r.certified


def test_complete_graph_multiplicity_against_the_closed_form():
    # K_20 with nodes 0, 1 pinned: the 17 modes that vanish on {0, 1} and sum to zero elsewhere
    # have A v = -v, so lam + 19 + e^{-lam tau_r} = 0: lam = -19 + W_0(-tau_r e^{19 tau_r}) / tau_r,
    # multiplicity 17; certified with the 19 roots right of it.  Relative 1e-12.
    net = ps.PinnedNetwork.from_graph(nx.complete_graph(20), pinned=[0, 1], c=1.0, tau_r=0.05, tau_p=0.2)
    roots = ps.rightmost_roots(net, 20, verify=True, max_seconds=120)
    ref = -19 + complex(lambertw(-0.05 * np.exp(0.95), 0)) / 0.05
    hit = [r for r in roots if abs(r.value - ref) < 1e-12 * abs(ref)]
    assert len(hit) == 1 and hit[0].multiplicity == 17 and hit[0].certified
    assert sum(r.multiplicity for r in roots) == 30
    assert ps.count_roots_right_of(net, ref.real - 0.1) == 30


def test_delay_margin_honours_a_time_budget():
    # a margin at a long delay (the karate club with tau_p* ~ 32) took minutes: a budget stops it
    # with a named error; the same call without one is tested in test_margins
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(12), pinned=[0], c=1.0, tau_r=0.1)
    with pytest.raises(ps.BudgetExceeded, match="delay_margin: max_seconds"):
        ps.delay_margin(net, max_seconds=1e-9)
    with pytest.raises(ps.ParameterError, match="max_evaluations"):
        ps.delay_margin(net, method="sweep", max_evaluations=3)  # a march option, named


def test_default_certificate_says_so_when_it_would_take_too_long(monkeypatch):
    # verify=None walks no contour predicted (from its first grid) to take more than
    # CERTIFY_MAX_SECONDS: dominant_root warns and returns the root uncertified, is_stable raises;
    # verify=True certifies whatever it costs.  A limit of 1e-9 s makes every contour too long.
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(30), pinned=[0, 15], c=1, tau_r=0.3, tau_p=1.0)
    ref = ps.dominant_root(net, verify=True)
    assert ref.certified
    ps.spectrum.cache_clear()
    monkeypatch.setattr(ps.spectrum, "CERTIFY_MAX_SECONDS", 1e-9)
    with pytest.warns(ps.CertificateWarning, match="would take (about|at least)"):
        r = ps.dominant_root(net)
    assert not r.certified and abs(r.value - ref.value) <= 1e-12 * abs(ref.value)
    with pytest.raises(ps.CertificateTooCostly, match="verify=True certifies") as info:
        ps.is_stable(net)
    assert info.value.diagnostics["predicted_seconds"] > 1e-9
    # the refusal carries what the search saw (the dominant root, uncertified)
    assert "not certified" in str(info.value) and "verify=False" in str(info.value)
    assert abs(info.value.diagnostics["dominant_root_uncertified"] - ref.value) <= 1e-12 * abs(ref.value)
    assert ps.is_stable(net, verify=True) is True
    assert ps.dominant_root(net, verify=True).certified


def test_dense_fill_is_factorised_as_dense_with_the_same_roots():
    # a random graph of mean degree 12 fills its sparse LU (> SPARSE_MAX_FILL of n^2): the kit
    # stores Delta dense; a ring or a grid keeps SuperLU.  The roots from both storages agree
    # (1e-12 relative: two factorisations of the same matrices, each polished by Newton).
    from pinsym._delta import SPARSE_MAX_FILL, CharacteristicMatrix

    G = nx.gnp_random_graph(120, 12 / 119, seed=5)
    net = ps.PinnedNetwork.from_graph(G, pinned=list(range(0, 120, 4)), c=1.0, tau_r=0.2, tau_p=0.5)
    auto = CharacteristicMatrix.from_network(net)
    forced = CharacteristicMatrix(net.degrees, net.A, net.pinned_mask, net.c, net.tau_r, net.tau_p, sparse=True)
    assert not auto.sparse and forced.sparse and forced._fill() > SPARSE_MAX_FILL
    ring = ps.PinnedNetwork.from_graph(nx.cycle_graph(120), pinned=[0, 60], c=1.0, tau_r=0.2, tau_p=0.5)
    assert CharacteristicMatrix.from_network(ring).sparse
    a = ps.rightmost_roots(auto, 4, verify=True)
    b = ps.rightmost_roots(forced, 4, verify=True)
    assert [r.multiplicity for r in a] == [r.multiplicity for r in b]
    for x, y in zip(a, b):
        assert abs(x.value - y.value) <= 1e-12 * max(1.0, abs(y.value))


@pytest.mark.parametrize("tau", [1e3, 1e4])
def test_long_pinning_delay_count_matches_the_asymptotic_density(tau):
    # one pinned node, tau_r = 0: det Delta = det(lam + L) (1 + c e^{-lam tau} g(lam)) with
    # g = [(lam + L)^{-1}]_00.  For large tau the roots near the axis solve e^{-lam tau} = -1/(c g):
    # Re lam = ln|c g(j omega)| / tau, spaced 2 pi / tau in omega, so the number right of the axis
    # is tau / (2 pi) * |{omega : |c g(j omega)| > 1}| + O(1) (the band's ends).  The measure is
    # computed here from the resolvent on a fine grid, independently of the engine.
    from scipy.optimize import brentq

    L = nx.laplacian_matrix(nx.cycle_graph(6)).toarray().astype(float)
    e0 = np.eye(6)[:, 0]

    def excess(x):  # |c g(j omega)| - 1, c = 1
        return abs(np.linalg.solve(1j * x * np.eye(6) + L, e0)[0]) - 1.0

    # the band's ends, bracketed on a grid of omega > 0 (|g| < 1 beyond omega = 5; g(0) = inf)
    # and refined to 1e-13: the measure is then exact far below one root spacing 2 pi / tau
    w = np.linspace(1e-9, 5.0, 2001)
    f = np.array([excess(x) for x in w])
    ends = [brentq(excess, w[i], w[i + 1], xtol=1e-13) for i in np.flatnonzero(np.sign(f[:-1]) != np.sign(f[1:]))]
    edges = np.concatenate([[0.0], ends])  # f > 0 from omega = 0 on
    measure = 2.0 * sum(b - a for a, b in zip(edges[::2], edges[1::2]))  # both signs of omega
    if len(edges) % 2:
        raise AssertionError(f"the band does not close before omega = 5: {edges}")
    predicted = measure * tau / (2 * np.pi)
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(6), pinned=[0], c=1.0, tau_p=tau)
    count = ps.count_roots_right_of(net, 0.0)
    assert abs(count - predicted) <= 2, (count, predicted)  # O(1): a root or so at each end of the band
