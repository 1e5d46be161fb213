"""d lam / d p of a simple root (pinsym.root_sensitivity), against closed forms and against
finite differences of the engine's roots at nearby parameters."""

import networkx as nx
import numpy as np
import pytest

import pinsym as ps
from pinsym.errors import AssumptionError, ParameterError


def test_one_node_closed_forms():
    # lam + k + c e^{-lam tau} = 0:  d lam/dc = -e / (1 - c tau e),  d lam/dtau = c lam e / (1 - c tau e)
    for k, c, tau in [(0.0, 1.0, 1.0), (2.0, 3.0, 0.4), (1.0, 0.2, 5.0)]:
        L = np.array([[k, -k], [-k, k]]) if k else np.zeros((1, 1))
        net = ps.PinnedNetwork(L, pinned=[0] if not k else [0, 1], c=c, tau_p=tau)
        r = ps.dominant_root(net)
        lam = r.value
        e = np.exp(-lam * tau)
        if k:  # two equal pinned nodes: the symmetric mode lam + c e^{-lam tau} = 0 (k cancels),
            # the antisymmetric lam + 2k + c e^{-lam tau} = 0; the dominant is the symmetric one
            assert abs(lam + c * e) <= 1e-12 * max(1.0, abs(lam))
        den = 1.0 - c * tau * e
        assert abs(ps.root_sensitivity(net, r, "c") - (-e / den)) <= 1e-12 * max(1.0, abs(e / den))
        assert abs(ps.root_sensitivity(net, r, "tau_p") - c * lam * e / den) <= 1e-12 * max(1.0, abs(lam))


@pytest.mark.parametrize("wrt", ["c", "tau_r", "tau_p"])
def test_against_finite_differences_of_the_engine(wrt):
    # a ring of 8 with two pinned nodes and both delays; central differences of the certified
    # dominant root with h = 1e-6 relative: truncation ~ h^2 |lam'''|, rounding ~ 1e-16 |lam| / h,
    # both below 1e-8 relative, so 1e-7 is a safe tolerance
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(8), pinned=[0, 3], c=1.2, tau_r=0.3, tau_p=0.5)
    r = ps.dominant_root(net)
    s = ps.root_sensitivity(net, r, wrt)
    p = getattr(net, wrt)
    h = 1e-6 * p
    up = ps.dominant_root(net.replace(**{wrt: p + h})).value
    down = ps.dominant_root(net.replace(**{wrt: p - h})).value
    fd = (up - down) / (2 * h)
    assert abs(fd - s) <= 1e-7 * max(1.0, abs(s)), (wrt, s, fd)


def test_a_crossing_direction_is_the_sign_of_the_real_part():
    # at the delay margin the crossing root j omega moves right as tau_p grows: Re dlam/dtau_p > 0,
    # equal to the margin's own crossing speed
    net = ps.PinnedNetwork.from_graph(nx.path_graph(5), pinned=[0], c=2.0, tau_p=0.0)
    m = ps.delay_margin(net)
    at = net.replace(tau_p=m.value)
    s = ps.root_sensitivity(at, complex(0.0, m.omega), "tau_p")
    assert s.real > 0 and abs(s.real - m.speed) <= 1e-8 * abs(m.speed)


def test_bad_input_is_named():
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(6), pinned=[0], c=1.0, tau_p=0.2)
    with pytest.raises(ParameterError, match="wrt: expected one of"):
        ps.root_sensitivity(net, ps.dominant_root(net), "L")
    with pytest.raises(ParameterError, match="is not a characteristic root of this network"):
        ps.root_sensitivity(net, 0.3 + 0.1j, "c")
    star = ps.PinnedNetwork.from_graph(nx.star_graph(5), pinned=[1, 2, 3, 4, 5], c=1.0, tau_r=0.2, tau_p=1.0)
    r = ps.dominant_root(star)  # the leaves' root, 4 times
    assert r.multiplicity == 4
    with pytest.raises(AssumptionError, match="needs a simple root"):
        ps.root_sensitivity(star, r, "c")
    with pytest.raises(AssumptionError, match="two independent null vectors"):
        ps.root_sensitivity(star, r.value, "c")  # (a bare complex: found by the null space)
