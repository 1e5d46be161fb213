"""Results kept between calls on the same network (pinsym.spectrum.memo).

The kept results must be the ones a fresh call gives, must be found again only for an equal
network, and must spare the work they claim to spare: a call answered from a kept result
costs no evaluation, which ``max_evaluations=1`` checks (one factorisation would exceed it)."""

import networkx as nx
import numpy as np
import pytest
from scipy.special import lambertw

import pinsym as ps
from pinsym._delta import CharacteristicMatrix
from pinsym.spectrum import memo


def _ring():
    return ps.PinnedNetwork.from_graph(nx.cycle_graph(12), pinned=[0, 6], c=1.0, tau_r=0.3, tau_p=1.0)


def test_is_stable_after_dominant_root_reads_the_certified_region():
    net = _ring()
    r = ps.dominant_root(net)
    assert r.certified and r.value.real < 0
    assert ps.is_stable(net, max_evaluations=1) is True  # no contour walked
    # the region also answers counts right of any line at or right of its own
    for alpha in (0.0, r.value.real + 1e-3, 2.0):
        assert ps.count_roots_right_of(net, alpha, max_evaluations=1) == 0
    # and agrees with fresh counts (a contour each)
    ps.spectrum.cache_clear()
    assert ps.is_stable(net) is True
    alpha = r.value.real - 0.01
    fresh = ps.count_roots_right_of(net, alpha)
    assert fresh == r.multiplicity * (2 if r.value.imag else 1)


def test_is_stable_after_an_uncertified_dominant_root_reuses_its_search(monkeypatch):
    # dominant_root without certificate (verify=False) kept its search; is_stable's count at 0
    # deflates those roots instead of searching again (n = 2000, mean degree 10: 31 s of 39)
    from pinsym.spectrum import search

    net = _ring()
    r = ps.dominant_root(net, verify=False)
    assert not r.certified

    def no_search(*args, **kwargs):
        raise AssertionError("a second search")

    monkeypatch.setattr(search._Search, "rightmost", no_search)
    assert ps.is_stable(net) is True           # the certified count at 0 decides
    assert ps.is_stable(net, verify=False) is True  # kept (the count is in the memo now)
    ps.spectrum.cache_clear()
    monkeypatch.undo()
    assert ps.is_stable(net) is True


def test_a_changed_network_is_computed_again():
    # one pinned node: roots W_k(-c tau)/tau; changing c in place changes the fingerprint
    A = np.zeros((1, 1))
    kit = CharacteristicMatrix.from_arrays([0.0], A, [1.0], c=1.0, tau_p=1.0)
    key = kit.fingerprint()
    r1 = ps.dominant_root(kit)
    assert abs(r1.value - complex(lambertw(-1.0))) < 1e-13
    kit.c = 0.2
    assert kit.fingerprint() != key
    r2 = ps.dominant_root(kit)
    assert abs(r2.value - complex(lambertw(-0.2))) < 1e-13
    # equal networks built apart share the kept result
    other = CharacteristicMatrix.from_arrays([0.0], A.copy(), [1.0], c=0.2, tau_p=1.0)
    assert other.fingerprint() == kit.fingerprint()
    assert ps.dominant_root(other, max_evaluations=1).value == r2.value


def test_the_memo_holds_only_the_last_networks():
    nets = [ps.PinnedNetwork([[0.0]], pinned=[0], c=0.1 * (i + 1), tau_p=1.0) for i in range(memo.MEMO_SIZE + 1)]
    for net in nets:
        ps.dominant_root(net)
    assert len(memo._ENTRIES) == memo.MEMO_SIZE
    with pytest.raises(ps.BudgetExceeded):  # the first one was forgotten: computed again
        ps.dominant_root(nets[0], max_evaluations=1)
    ps.dominant_root(nets[-1], max_evaluations=1)  # the last one is kept


def test_a_root_on_the_line_is_not_read_off_a_region():
    e = memo._Entry()
    e.add_region(-1.0, [ps.Root(-0.5 + 0j, 0.0, 2, 0, "newton")])
    assert e.count_right_of(-0.75, 1.0) == 2
    assert e.count_right_of(-0.5, 1.0) is None  # within rounding of the root: count properly
    assert e.count_right_of(-1.5, 1.0) is None  # left of the region
