"""The delay margin without certificate: ``delay_margin(..., verify=False)`` (the march of
``pinsym._march._Track``, the default above ``VERIFY_MAX_N`` nodes) and the root tracking of
``pinsym._crossing.track``.

References are independent of the tracking: closed forms (the single node, ``pi / (4)``; the
all-pinned torus, the ``theta = 0`` mode's ``pi / (2 c)``; the decoupled ring in ``tau_r``), the
certified march (root counts on both sides of a Newton crossing on ``(omega, tau)``) and the
frequency sweep (Brent on the crossing condition, then root counts)."""

import math

import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp

import pinsym as ps
import pinsym._delta as _delta
import pinsym.spectrum.search as _search
from pinsym import PinnedNetwork
from pinsym._crossing import kit_of, track
from pinsym.criteria import tau_p_star
from pinsym.errors import ParameterError
from pinsym.margins import delay_margin
from pinsym.spectrum import cache_clear

from .oracles import single_node
from .test_margins import CROSS_CHECKS, all_pinned_mode_margin


def _er_net(n=150, seed=3, c=2.0, tau_r=0.1):
    g = nx.gnp_random_graph(n, 3.4 / n, seed=seed)
    g = nx.convert_node_labels_to_integers(g.subgraph(max(nx.connected_components(g), key=len)))
    rng = np.random.default_rng(seed)
    pins = sorted(rng.choice(g.number_of_nodes(), int(0.3 * g.number_of_nodes()), replace=False).tolist())
    return PinnedNetwork(sp.csr_matrix(nx.laplacian_matrix(g).astype(float)), pinned=pins, c=c,
                         tau_r=tau_r, tau_p=0.1)


def test_track_single_node_to_pi_over_4():
    # y' = -2 y(t - tau): the principal root W_0(-2 tau) / tau is unstable at tau = 1.2 and
    # crosses at tau = pi / 4 with omega = 2 (c tau = pi / 2).  Newton on Re lam(tau) = 0
    # ends at a relative step of 4 eps: 1e-14 leaves room for the last polish.
    c, tau = 2.0, 1.2
    lam = single_node(c, tau, branches=(0,))[0]
    assert lam.real > 0
    x = track(kit_of(PinnedNetwork([[0.0]], pinned=[0], c=c)), "tau_p", lam, tau)
    assert abs(x.tau - math.pi / 4) <= 1e-14 and abs(x.omega - 2.0) <= 1e-14
    # d lam / d tau at the crossing: -lam^2 / (1 + tau lam) (implicit differentiation of
    # lam + c e^{-lam tau} = 0), real part at lam = 2j, tau = pi / 4
    lam0 = 2j
    assert abs(x.speed - (-lam0 ** 2 / (1 + math.pi / 4 * lam0)).real) <= 1e-12


@pytest.mark.parametrize("krylov", [False, True])
def test_uncertified_margin_matches_the_certified_march(monkeypatch, krylov):
    # The certified march (root counts, Newton on (omega, tau) with LU solves at the root)
    # and the tracking march (the search's dominant roots, residual inverse iteration from a
    # shift 1e-3 of the scale off the root) share only the search; both end at a relative
    # step of a few eps in tau, so 1e-12 relative fails on any other crossing.  With
    # ``krylov`` the tracking polishes with Krylov solves, the path of networks above
    # ITERATIVE_MIN_N nodes.
    net = _er_net()
    ref = delay_margin(net, verify=True)
    assert ref.certified and ref.method == "march+newton"
    if krylov:
        monkeypatch.setattr(_delta, "ITERATIVE_MIN_N", 50)
        monkeypatch.setattr(_search, "_RII_MIN_N", 50)
    calls = []
    real_init = _delta.Iterative.__init__

    def spy(self, *a, **kw):
        calls.append(1)
        real_init(self, *a, **kw)

    monkeypatch.setattr(_delta.Iterative, "__init__", spy)
    cache_clear()
    got = delay_margin(net, verify=False)
    cache_clear()
    assert bool(calls) == krylov
    assert got.certified is False and got.method == "march+track" and got.status == "crossing"
    assert abs(got.value - ref.value) <= 1e-12 * ref.value
    assert abs(got.omega - ref.omega) <= 1e-12 * ref.omega
    assert abs(got.speed - ref.speed) <= 1e-8 * abs(ref.speed)    # the same root, other vectors
    assert got.bracket[0] < got.value < got.bracket[1]
    assert got.residual <= 1e-13
    # the march starts at Proposition 1's tau_p* (stable below it by the theorem), so it
    # searches at fewer delays than the certified march counts at
    assert tau_p_star(net) < got.value
    assert got.evaluations < ref.evaluations


@pytest.mark.parametrize("name", [k for k in CROSS_CHECKS if k != "star4"])
def test_uncertified_margin_matches_the_sweep(name):
    # The frequency sweep (Brent on the crossing condition, root counts) against the tracking
    # march on test_margins' cross-check networks (the star's margin is 12.5 / 4: its
    # root counts take long; the others cover directed, tau_r and several pins); 1e-9 as
    # there, and the closed forms to 1e-11.
    make, parameter, closed = CROSS_CHECKS[name]
    net = make()
    sweep = delay_margin(net, parameter, method="sweep")
    got = delay_margin(net, parameter, verify=False)
    assert got.method == "march+track" and not got.certified and got.is_crossing
    np.testing.assert_allclose(got.value, sweep.value, rtol=1e-9)
    np.testing.assert_allclose(got.omega, sweep.omega, rtol=1e-9)
    if closed is not None:
        np.testing.assert_allclose(got.value, closed, rtol=1e-11)


def test_all_pinned_torus_margin_is_pi_over_2c(monkeypatch):
    # 40 x 40 periodic grid, every node pinned, tau_r = 0: each Laplacian mode theta gives
    # lam + theta + c e^{-lam tau_p} = 0, whose first crossing acos(-theta / c) / sqrt(c^2 -
    # theta^2) grows with theta; the margin is the theta = 0 mode's, pi / (2 c), omega = c.
    # The next modes (theta = 2 - 2 cos(2 pi / 40), fourfold) cross 2.5e-3 later (relative)
    # and their roots lie 2.5e-2 from the first one: the tracked root must be the first one,
    # to 1e-12.  As on a network above VERIFY_MAX_N and ITERATIVE_MIN_N nodes (the 128 x 128
    # torus, 16 384 nodes, takes minutes): the default is the march without certificate, and
    # the search and the tracking solve by Krylov iterations.
    m, c = 40, 10.0
    monkeypatch.setattr(ps.spectrum, "VERIFY_MAX_N", 1000)
    monkeypatch.setattr(_delta, "ITERATIVE_MIN_N", 1000)
    g = nx.convert_node_labels_to_integers(nx.grid_2d_graph(m, m, periodic=True), ordering="sorted")
    net = PinnedNetwork(nx.laplacian_matrix(g).astype(float), pinned=list(range(m * m)), c=c,
                        tau_r=0.0, tau_p=0.1)
    cache_clear()
    got = delay_margin(net)
    cache_clear()
    second = all_pinned_mode_margin(2 - 2 * math.cos(2 * math.pi / m), c)[0]
    assert math.pi / (2 * c) < got.bracket[1] < second
    assert got.certified is False and got.method == "march+track"
    assert abs(got.value - math.pi / (2 * c)) <= 1e-12 * got.value
    assert abs(got.omega - c) <= 1e-12 * c


def test_uncertified_statuses():
    # tau_p = 0: stable for every tau_r (Proposition 1's proof); a single node with
    # c tau_p = 2 > pi / 2 is unstable at tau_r = 0 already
    net = PinnedNetwork.from_graph(nx.path_graph(3), pinned=[0], c=1.0)
    m = delay_margin(net, "tau_r", verify=False, upper=50.0)
    assert (m.value, m.status, m.bracket, m.certified) == (math.inf, "stable_up_to_upper",
                                                           (50.0, math.inf), False)
    m = delay_margin(PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=2.0), "tau_r", verify=False)
    assert (m.value, m.status, m.method, m.certified) == (0.0, "unstable_at_zero", "engine", False)


def test_verify_is_checked():
    net = PinnedNetwork([[0.0]], pinned=[0], c=2.0)
    with pytest.raises(ParameterError, match="verify"):
        delay_margin(net, verify="no")
    with pytest.raises(ParameterError, match="verify.*march"):
        delay_margin(net, method="sweep", verify=False)
    assert delay_margin(net).certified and delay_margin(net, method="sweep", verify=None).certified


def test_window_of_instability_between_two_steps():
    # A tree-like 11-node graph from bench_coverage.py's draws, node 0 pinned: unstable for
    # tau_p in (0.88616, ~1.3), stable again until 3.40014 (root counts at 0.8861 / 0.8862:
    # 0 / 2, at 1.5 and 2.5: 0).  The certified march, sampling 0.25 / R 2^k, stepped over the
    # window (3.40014) until it followed a complex dominant root at a stable step to its
    # crossing (_March.predicted); the tracking march's first probe above tau_p* = 0.4618
    # finds a complex dominant root and tracks it to the window's edge.  The frequency sweep,
    # which cannot step over a window, is the reference (1e-9 as in test_margins).
    edges = [(0, 2), (0, 4), (1, 4), (1, 9), (2, 3), (3, 5), (3, 8), (4, 6), (5, 9), (5, 10), (7, 10)]
    g = nx.Graph(edges)
    net = PinnedNetwork(nx.laplacian_matrix(g, nodelist=range(11)).astype(float).toarray(), pinned=[0],
                        c=2.55350455672024, tau_r=0.9383412868646139)
    sweep = delay_margin(net, method="sweep")
    got = delay_margin(net, verify=False)
    assert abs(sweep.value - 0.88616) < 1e-5
    np.testing.assert_allclose(got.value, sweep.value, rtol=1e-9)
    np.testing.assert_allclose(got.omega, sweep.omega, rtol=1e-9)
    assert ps.count_roots_right_of(net.replace(tau_p=1.5), 0.0) == 0      # the window closes
    march = delay_margin(net, verify=True)
    assert march.certified
    np.testing.assert_allclose(march.value, sweep.value, rtol=1e-9)


@pytest.mark.parametrize("rii", [False, True])
def test_rightmost_from_another_root_finds_the_dominant_one(monkeypatch, rii):
    # rightmost_from (the rightward check from a known root, no disc) handed the fourth root
    # of an unstable E-R network must return its dominant root, a complex pair right of it;
    # reference: the certified dominant root (argument-principle count), 1e-10 of the scale
    # (both are polished to rounding; the polish from the Ritz vector is another iteration).
    # With ``rii`` the polish is residual inverse iteration, the path of large networks.
    from pinsym.spectrum.search import rightmost_from

    net = _er_net().replace(tau_p=1.4)
    ref = ps.dominant_root(net, verify=True)
    assert ref.certified and ref.value.real > 0 and ref.value.imag > 0
    fourth = ps.rightmost_roots(net, 4, verify=False)[3].value
    assert fourth.real < ref.value.real - 1e-3
    if rii:
        monkeypatch.setattr(_search, "_RII_MIN_N", 50)
    kit = kit_of(net)
    got = rightmost_from(kit, complex(fourth.real, abs(fourth.imag)))
    assert abs(got - ref.value) <= 1e-10 * kit.scale()


def test_margin_below_the_crossing_from_the_crossing_root(monkeypatch):
    # Just below the crossing the march decides stability from the crossing root (its
    # vectors, the rightward check) without a search: on the E-R network it is the only
    # stability decision of the margin that is not a search, and the margin is the certified
    # march's (1e-12, as in test_uncertified_margin_matches_the_certified_march).
    import pinsym._march as _march

    net = _er_net()
    ref = delay_margin(net, verify=True)
    lean, searches = [], []
    real_rightmost, real_dominant = _march._Track.rightmost, _march.dominant_root

    def spy_rightmost(self, tau, *a):
        out = real_rightmost(self, tau, *a)
        lean.append((tau, out))
        return out

    def spy_dominant(n, **kw):
        searches.append(n.tau_p)
        return real_dominant(n, **kw)

    monkeypatch.setattr(_march._Track, "rightmost", spy_rightmost)
    monkeypatch.setattr(_march, "dominant_root", spy_dominant)
    cache_clear()
    got = delay_margin(net, verify=False)
    cache_clear()
    assert abs(got.value - ref.value) <= 1e-12 * ref.value
    assert len(lean) == 1 and lean[0][0] == got.bracket[0] and lean[0][1].real < 0
    assert abs(lean[0][1].imag - got.omega) <= 1e-4 * got.omega
    assert got.bracket[0] not in searches


def test_a_root_unstable_below_the_crossing_is_tracked_in_turn():
    # y' = -2 y(t - tau): branch k of W_k(-2 tau) / tau crosses at tau_k = (pi / 2 + 2 pi k) / 2.
    # Handed the crossing of branch 1 (5 pi / 4), the march finds the principal branch
    # unstable just below it (by the rightward check from the crossing root), tracks that one
    # and returns pi / 4: 1e-14 as in test_track_single_node_to_pi_over_4.
    import pinsym._march as _march
    from pinsym._crossing import VERIFY_DELTA, zero_delay_bound

    c = 2.0
    net = PinnedNetwork([[0.0]], pinned=[0], c=c)
    kit = kit_of(net)
    lam1 = single_node(c, 4.0, branches=(1,))[0]
    assert lam1.real > 0
    x = track(kit, "tau_p", lam1, 4.0)
    assert abs(x.tau - 5 * math.pi / 4) <= 1e-13
    m = _march._Track(net, kit, "tau_p", zero_delay_bound(kit, "tau_p"), 100.0, VERIFY_DELTA, 80)
    got = m.accept(x, 0.5)
    assert abs(got.value - math.pi / 4) <= 1e-14 and abs(got.omega - c) <= 1e-14
    assert got.certified is False


def test_track_halves_a_step_after_which_the_root_does_not_polish(monkeypatch):
    # A polish that stalls after a step (as in a crowd of roots far past the crossing: 10^5
    # nodes, tau_p 1.244 -> 0.799) sends the tracking back to half the step; the crossing is
    # the same (the single node's pi / 4, 1e-14).  The stall is injected at the first step.
    import pinsym._crossing as _crossing

    c = 2.0
    kit = kit_of(PinnedNetwork([[0.0]], pinned=[0], c=c))
    lam = single_node(c, 1.2, branches=(0,))[0]
    real = _crossing.track_polish
    seen = []

    def stall_once(k, lam_, v, w, shift):
        p = real(k, lam_, v, w, shift)
        seen.append(k.tau_p)
        if len(seen) == 2:
            from dataclasses import replace
            return replace(p, converged=False)
        return p

    monkeypatch.setattr(_crossing, "track_polish", stall_once)
    x = track(kit, "tau_p", lam, 1.2, v=np.ones(1, dtype=complex))   # (a vector: the polish loop)
    assert abs(x.tau - math.pi / 4) <= 1e-14
    # the step after the stall goes half as far from the last polished delay
    assert abs(seen[2] - 0.5 * (seen[0] + seen[1])) <= 1e-15 * seen[0]
