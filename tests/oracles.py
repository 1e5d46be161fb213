"""Closed-form characteristic roots used as independent references (DESIGN.md, 'Exact oracles').

Every function returns roots computed from the Lambert W function or a plain
eigenvalue problem, never from pinsym.spectrum.
"""

import numpy as np
from scipy.special import lambertw


def _sorted(z):
    z = np.asarray(z, dtype=complex).ravel()
    return z[np.lexsort((-z.imag, -np.round(z.real, 10)))]


def single_node(c, tau, branches=range(-6, 7)):
    """``y' = -c y(t - tau)``: ``lam = W_k(-c tau) / tau``."""
    return _sorted([lambertw(-c * tau, k) / tau for k in branches])


def all_pinned_no_transmission(L, c, tau_p, branches=range(-6, 7)):
    """All nodes pinned, ``tau_r = 0``, symmetric ``L``: ``lam = -theta + W_k(-c tau_p e^{theta tau_p}) / tau_p``."""
    theta = np.linalg.eigvalsh(L)
    return _sorted([-t + lambertw(-c * tau_p * np.exp(t * tau_p), k) / tau_p for t in theta for k in branches])


def regular_equal_delays(A, l, pinned_mask, c, tau, branches=range(-6, 7)):
    """``L_ii = l`` and ``tau_r = tau_p = tau``: ``lam = W_k(mu tau e^{l tau}) / tau - l``, mu in eig(A - cD)."""
    mu = np.linalg.eigvals(np.asarray(A, dtype=float) - c * np.diag(pinned_mask))
    return _sorted([lambertw(m * tau * np.exp(l * tau), k) / tau - l for m in mu for k in branches])


def no_delay(L, pinned_mask, c):
    """``tau_r = tau_p = 0``: eigenvalues of ``-(L + cD)``."""
    return _sorted(np.linalg.eigvals(-(np.asarray(L, dtype=float) + c * np.diag(pinned_mask))))


def lipschitz_count(f, M, box, hmin=1e-12):
    """Zeros of an entire function ``f`` (vectorised, real on the real axis) in the box
    ``[alpha, X] x [-Y, Y]``, by the argument principle on its boundary, walked in steps that
    ``M`` (a bound of ``|f'|`` on the box) proves safe: on a segment of length ``h`` with
    ``M h < 0.9 max(|f(z0)|, |f(z1)|)`` the values stay in a disc about one end that excludes 0,
    so the phase changes by less than ``pi/2`` and the wrapped difference of the end phases is
    the change.  Only the upper half is walked (``f`` real on the real axis: the lower half is its
    mirror), so the count is twice its winding.  Raises ``ValueError`` where a segment stays
    unsafe at length ``hmin`` (a zero on the boundary)."""
    alpha, X, Y = box
    corners = [complex(X, 0.0), complex(X, Y), complex(alpha, Y), complex(alpha, 0.0)]
    z0 = np.concatenate([np.linspace(corners[i], corners[i + 1], 65)[:-1] for i in range(3)])
    z1 = np.concatenate([z0[1:], [corners[3]]])
    f0, f1 = f(z0), f(z1)
    total = 0.0
    while z0.size:
        h = np.abs(z1 - z0)
        safe = M * h < 0.9 * np.maximum(np.abs(f0), np.abs(f1))
        d = np.angle(f1[safe]) - np.angle(f0[safe])
        total += float(np.sum((d + np.pi) % (2 * np.pi) - np.pi))
        bad = ~safe
        if np.any(bad & (h <= hmin)):
            raise ValueError("lipschitz_count: a zero lies on the boundary")
        z0, z1, f0, f1 = z0[bad], z1[bad], f0[bad], f1[bad]
        zm = 0.5 * (z0 + z1)
        fm = f(zm)
        z0, z1 = np.concatenate([z0, zm]), np.concatenate([zm, z1])
        f0, f1 = np.concatenate([f0, fm]), np.concatenate([fm, f1])
    w = total / np.pi
    assert abs(w - round(w)) < 1e-6, w
    return int(round(w))


def torus_all_pinned(m, c, tau, branches=(0,)):
    """The ``m x m`` periodic grid (every ``L_ii = 4``), every node pinned, ``tau_r = tau_p = tau``:
    ``lam = W_k(mu tau e^{4 tau}) / tau - 4`` over the adjacency eigenvalues
    ``mu + c = 2 cos(2 pi i / m) + 2 cos(2 pi j / m)``, known in closed form (no eigensolver), so
    it serves at sizes where a dense one would not.  The principal branch holds the rightmost
    root of each mode (Shinozaki & Mori, Automatica 42 (2006) 1791-1799)."""
    t = 2.0 * np.cos(2.0 * np.pi * np.arange(m) / m)
    mu = (t[:, None] + t[None, :]).ravel() - c
    return _sorted([lambertw(mu * tau * np.exp(4.0 * tau), k) / tau - 4.0 for k in branches])
