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
