"""Helpers shared by the criteria: dense Laplacian and adjacency, the left Perron vector."""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from ..errors import AssumptionError


def dense_L(net):
    """``L`` as a dense float array."""
    L = net.L
    return np.asarray(L.toarray() if net.is_sparse else L, dtype=float)


def dense_A(net):
    """``A`` as a dense float array."""
    A = net.A
    return np.asarray(A.toarray() if net.is_sparse else A, dtype=float)


def left_perron(L):
    """Left null vector ``psi`` of ``L`` with ``sum(psi) = 1`` (zero a simple eigenvalue)."""
    N = sla.null_space(L.T, rcond=1e-10)
    if N.shape[1] != 1:
        raise AssumptionError(f"zero must be a simple eigenvalue of L; its left null space has "
                              f"dimension {N.shape[1]}")
    psi = N[:, 0]
    return psi / psi.sum()
