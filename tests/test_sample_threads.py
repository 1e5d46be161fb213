"""Contour samples evaluated two at a time in threads (pinsym.spectrum.certificate).

The unsafe intervals of the contour walk are refined independently of one another, so taking
one new point in each of two intervals per round (evaluated concurrently) must give exactly
the samples, the phases and the count of the one-at-a-time walk; the budget of the engine call
must still be charged from the worker threads."""

import networkx as nx
import pytest

import pinsym as ps
from pinsym import _run
from pinsym.spectrum import certificate as C


def _net():
    # unequal degrees and tau_r > 0: not the low-rank certificate, the sampler of Delta
    G, _ = ps.connected_gnp(150, 0.06, seed=2)
    return ps.PinnedNetwork.from_graph(G, pinned=list(range(0, 150, 4)), c=1.0, tau_r=0.2, tau_p=0.5)


def test_two_lanes_give_the_same_samples_and_count(monkeypatch):
    kit = ps.spectrum._kit(_net())
    assert not kit.sparse and kit.n > C.BATCH_MAX_N  # the one-point-at-a-time sampler
    r = ps.dominant_root(kit, verify=True)
    alpha = r.value.real - 0.05
    monkeypatch.setattr(C, "SAMPLE_THREADS_MIN_N", 10 ** 9)
    monkeypatch.setattr(C, "SYMMETRIC_SAMPLE_THREADS_MIN_N", 10 ** 9)
    assert C._sample_lanes(kit) == 1
    one = C.Certificate(kit).count(alpha)
    monkeypatch.setattr(C, "SAMPLE_THREADS_MIN_N", 100)
    monkeypatch.setattr(C, "SYMMETRIC_SAMPLE_THREADS_MIN_N", 100)
    assert C._sample_lanes(kit) == 2
    two = C.Certificate(kit).count(alpha)
    assert one.normaliser == two.normaliser == "modal"  # the sampler of Delta, not the low-rank count
    assert (two.count, two.points, two.winding) == (one.count, one.points, one.winding)
    assert one.count >= 1  # the dominant root (and its conjugate, if complex) is inside


def test_the_budget_is_charged_from_the_sample_threads(monkeypatch):
    kit = ps.spectrum._kit(_net())
    monkeypatch.setattr(C, "SAMPLE_THREADS_MIN_N", 100)
    monkeypatch.setattr(C, "SYMMETRIC_SAMPLE_THREADS_MIN_N", 100)
    with pytest.raises(ps.BudgetExceeded):
        with _run.engine_call("count_roots_right_of", kit.n, max_evaluations=20):
            C.Certificate(kit).count(-0.5)


def test_singular_factorisations_in_threads_leave_the_warning_filters_alone():
    # the dense LU reports an exactly singular Delta by `singular`; it once silenced scipy's
    # LinAlgWarning with warnings.catch_warnings, which is not thread-safe: with samples (or an
    # ensemble's tasks) in two threads the warning got through, and the filters could be left
    # changed for the caller
    import warnings
    from concurrent.futures import ThreadPoolExecutor

    import numpy as np

    from pinsym._delta import LU

    M = np.zeros((60, 60), dtype=complex)
    M[np.arange(59), np.arange(59)] = 1.0        # rank 59: the last pivot is exactly zero
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        before = list(warnings.filters)
        with ThreadPoolExecutor(2) as pool:
            out = list(pool.map(lambda _: LU(M.copy(), count=False).singular, range(400)))
        assert all(out)
        assert warnings.filters == before
    F = LU(np.eye(3, dtype=complex) * 2, count=False)
    assert not F.singular and np.allclose(F.solve(np.ones(3)), 0.5)
