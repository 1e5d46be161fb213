"""Tests of pinsym.refine: the python-flint refinement, its enclosure, and the mpmath fallback.

References (never computed by pinsym): the Lambert W closed forms of the one-node equation and
of a fully pinned ring with equal delays (mpmath.lambertw at 80 digits, so that their own
error, about 1e-80, is negligible next to every tolerance below), the double-precision root
of the search, and the mpmath loop as a second implementation.

Tolerances: ``refine(dps=q)`` promises ``|z - lam| <= 10^-q max(1, |lam|)`` (docstring of
:func:`pinsym.refine`); the closed-form checks use exactly that bound.
"""

import mpmath as mp
import networkx as nx
import numpy as np
import pytest

import pinsym as ps
from pinsym._delta import CharacteristicMatrix
from pinsym.spectrum import highprec
from pinsym.spectrum.highprec import _digits, _refine_ball

REF_DPS = 80


def one_node():
    # y' = -c y(t - tau): lam + c e^{-lam tau} = 0, roots W_k(-c tau) / tau
    return ps.PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=1.0)


def lambert_root(k):
    with mp.workdps(REF_DPS):
        return mp.lambertw(-1, k)


def ring_root(n, j, c, tau, k):
    """A root of the fully pinned ring: lam + 2 - (mu_j - c) e^{-lam tau} = 0, mu_j = 2 cos(2 pi j / n)."""
    with mp.workdps(REF_DPS):
        mu = 2 * mp.cos(2 * mp.pi * j / n)
        return -2 + mp.lambertw((mu - c) * tau * mp.exp(2 * tau), k) / tau


def within(z, ref, dps):
    with mp.workdps(REF_DPS):
        return abs(z - ref) <= mp.mpf(10) ** (-dps) * max(1, abs(ref))


def directed_six():
    G = nx.DiGraph()
    rng = np.random.default_rng(3)
    for u in range(6):
        for v in range(6):
            if u != v and rng.random() < 0.4:
                G.add_edge(u, v, weight=float(rng.uniform(0.5, 2.0)))
    return ps.PinnedNetwork.from_graph(G, pinned=[0, 3], c=1.5, tau_r=0.4, tau_p=0.9)


# ------------------------------------------------------------------------------- closed forms
@pytest.mark.parametrize("k", [0, -1, 1, 2])
def test_one_node_lambert_branches(k):
    net = one_node()
    ref = lambert_root(k)
    # a start 1e-6 off (relative): the refinement must still land on this branch
    start = complex(ref) * (1 + 1e-6)
    z = ps.refine(net, start, dps=60)
    assert within(z, ref, 60)
    # the enclosure is certified (a simple root) and contains the closed form
    zb, r = _refine_ball(CharacteristicMatrix.from_network(net), start, 60, 50)
    assert r is not None and _digits(zb, r) >= 60
    with mp.workdps(REF_DPS):
        assert abs(zb - ref) <= r


def test_ring_closed_form():
    n, c, tau = 8, 1.0, 0.5
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(n), pinned=range(n), c=c, tau_r=tau, tau_p=tau)
    prob = CharacteristicMatrix.from_network(net)
    for j in [0, 1, 2, 4]:
        for k in [0, -1, 1]:
            ref = ring_root(n, j, c, tau, k)
            z = ps.refine(net, complex(ref), dps=40)
            assert within(z, ref, 40), (j, k)
            zb, r = _refine_ball(prob, complex(ref), 40, 50)
            if j in (0, n // 2):
                # mu = +-2 are simple eigenvalues of the ring: a simple root, certified, containing ref
                assert r is not None and _digits(zb, r) >= 40, (j, k)
                with mp.workdps(REF_DPS):
                    assert abs(zb - ref) <= r
            else:
                # mu_j = mu_{n-j}: a double root, where the test (which proves simplicity) must fail
                assert r is None, (j, k)


# ------------------------------------------------------------------------------- second method
def test_flint_and_mpmath_agree(monkeypatch):
    net = directed_six()
    dps = 30
    for root in ps.rightmost_roots(net, 4):
        z = ps.refine(net, root, dps=dps)
        monkeypatch.setattr(highprec, "_FLINT", None)
        zm = ps.refine(net, root, dps=dps)
        monkeypatch.undo()
        # each promises 10^-dps max(1, |lam|); 10^{-dps+2} leaves room for the mpmath loop,
        # whose step criterion is not a proof
        with mp.workdps(dps + 20):
            assert abs(z - zm) <= mp.mpf(10) ** (-dps + 2) * max(1, abs(zm))


def test_rayleigh_fallback_closed_form(monkeypatch):
    # the dense Rayleigh-functional Newton (run when the mixed-precision steps stagnate), forced
    # by failing the first call of the mixed-precision steps; the settling steps after it run
    chord = highprec._chord

    def failing(ex, lam, v, zh, R, dps, maxit):
        if maxit > 5:
            return lam, v, False, 0
        return chord(ex, lam, v, zh, R, dps, maxit)

    monkeypatch.setattr(highprec, "_chord", failing)
    net = directed_six()
    prob = CharacteristicMatrix.from_network(net)
    root = ps.rightmost_roots(net, 2)[-1]
    z, r = _refine_ball(prob, root.value, 40, 50)
    monkeypatch.undo()
    z2, r2 = _refine_ball(prob, root.value, 40, 50)
    assert r is not None and r2 is not None
    # both certified: two discs about the same simple root overlap
    with mp.workdps(60):
        assert abs(z - z2) <= r + r2


def test_mpmath_fallback_closed_form(monkeypatch):
    monkeypatch.setattr(highprec, "_FLINT", None)
    ref = lambert_root(-1)
    z = ps.refine(one_node(), complex(ref), dps=40)
    assert within(z, ref, 38)     # the fallback's step criterion: 10^-38 leaves two digits' room


def test_sparse_network_300():
    n = 300
    G = nx.random_regular_graph(3, n, seed=5)
    net = ps.PinnedNetwork.from_graph(G, pinned=ps.pin_random(n, 0.3, seed=1), c=2.0, tau_r=0.5, tau_p=1.0,
                                      sparse=True)
    prob = CharacteristicMatrix.from_network(net)
    assert prob.sparse and net.is_sparse
    r = ps.dominant_root(net, verify=False)
    dps = 40
    z, rad = _refine_ball(prob, r.value, dps, 50)
    assert rad is not None and _digits(z, rad) >= dps
    # the double root is correct to about 1e-15 relative (backward error ~1e-16, modest
    # condition): 1e-13 leaves a margin of 100
    assert abs(complex(z) - r.value) <= 1e-13 * max(1, abs(r.value))
    z20 = ps.refine(net, r, dps=dps + 20)
    with mp.workdps(dps + 30):
        assert abs(z20 - z) <= mp.mpf(10) ** (-dps) * max(1, abs(z20))
        assert abs(z20 - z) <= rad + mp.mpf(10) ** (-dps - 20) * max(1, abs(z20))


# ------------------------------------------------------------------------------- bad input
def test_bad_dps_and_root():
    net = one_node()
    with pytest.raises(ps.ParameterError, match="dps"):
        ps.refine(net, -0.3 + 1.3j, dps=2)
    with pytest.raises(ps.ParameterError, match="root"):
        ps.refine(net, "abc")
    with pytest.raises(ps.ParameterError, match="root"):
        ps.refine(net, complex("nan"))
    with pytest.raises(ps.ConvergenceError):
        ps.refine(net, -0.3 + 1.3j, maxit=0)


def test_digits():
    assert _digits(mp.mpc(250), mp.mpf("2.4e-38")) == 40
    assert _digits(mp.mpc(0.1), mp.mpf("3e-31")) == 30
    assert _digits(mp.mpc(1), None) is None


def test_public_enclosure_contains_the_closed_form():
    # refine(..., enclosure=True) returns the proved radius; W_0(-1) at 60 digits is inside it
    net = ps.PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=1.0)
    with mp.workdps(60):
        z, r = ps.refine(net, ps.dominant_root(net), dps=30, enclosure=True)
        assert r is not None and r <= mp.mpf(10) ** -30
        assert abs(z - mp.lambertw(-1)) <= r
