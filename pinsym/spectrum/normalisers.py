"""Normalisers of the generic certificate: functions with known zeros that ``det Delta`` is divided by.

Private module of :mod:`pinsym.spectrum`.  The argument principle counts the zeros of
``f = det Delta / N`` inside the contour and adds the known zeros of ``N``; a good ``N`` cancels
most of the phase of ``det Delta``, so that ``f`` varies slowly and the contour needs few
samples.  Each normaliser is called at a contour point with the Rademacher probes of the step
control and returns its phase and its logarithmic derivative applied to the probes.

================================  =================================================================
:class:`_DiagonalNormaliser`      ``prod_i (lam + L_ii + beta + c d_i e^{-lam tau_p})``: the
                                  decoupled nodes, zeros by Lambert W; any size
:class:`_DelayFreeNormaliser`     ``det(lam I + L + c D + beta I)``: the network without delays,
                                  zeros from one dense eigenvalue problem
:func:`_normaliser_zeros`         the zeros of the diagonal normaliser right of a line
:func:`_choose_beta`              a shift that keeps a normaliser's zeros off the counting line
================================  =================================================================
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .._delta import LU, _times
from ..errors import ConvergenceError
from .lambert import _scalar_zeros
from .winding import _inside

__all__ = ["_DiagonalNormaliser", "_DelayFreeNormaliser", "_normaliser_zeros", "_choose_beta", "EIGH_MAX_N"]

#: symmetric networks of at most this many nodes evaluate the delay-free normaliser from one
#: eigendecomposition ``L + cD = Q Lambda Q^T`` (``O(n^2)`` per point, no factorisation: an
#: E-R network of 960 nodes, mean degree 3.4, counts in half the time of a sparse LU of ``N``
#: per point); larger ones factorise ``N`` per point (``eigh`` is ``O(n^3)`` time and ``O(n^2)``
#: memory once)
EIGH_MAX_N = 2000


class _DiagonalNormaliser:
    """``prod_i delta_i(lam)``, ``delta_i = lam + L_ii + beta + c d_i e^{-lam tau_p}``: the decoupled
    nodes, zeros known through the Lambert W function.  Works at any size.

    Parameters
    ----------
    prob : CharacteristicMatrix
    box : tuple
        ``(alpha, X, Y)``, the counting box.
    hmax : float
        The largest contour step (zeros this close to the box are enumerated too).
    """

    name = "diagonal"

    def __init__(self, prob, box, hmax):
        alpha, Xb, Yb = box
        self.beta, zs = _choose_beta(
            lambda beta: _normaliser_zeros(prob, alpha - min(2 * hmax, 0.5 * prob.scale()), beta, Yb + 2 * hmax),
            box, prob.scale())
        self.zero_count = _inside(zs, box)
        self.zeros, self.mult = (np.unique(zs, return_counts=True) if zs.size else (zs, np.zeros(0)))
        self.prob = prob

    def __call__(self, lam, probes, F):
        """Phase of the normaliser, and its logarithmic derivative applied to ``probes``."""
        p = self.prob
        d0 = p.delta0(lam, self.beta)
        ratio = (1.0 - p.c * p.tau_p * p.d * np.exp(-lam * p.tau_p)) / d0
        return np.angle(d0).sum(), ratio[:, None] * probes

    def batch(self, z, probes):
        """:meth:`__call__` at the points ``z`` at once: phases ``(B,)``, probes ``(B, n, p)``."""
        p = self.prob
        z = np.asarray(z, dtype=complex)[:, None]
        ep = np.exp(-z * p.tau_p)
        d0 = z + p.k + self.beta + p.c * p.d * ep
        ratio = (1.0 - p.c * p.tau_p * p.d * ep) / d0
        return np.angle(d0).sum(axis=1), ratio[:, :, None] * probes[None, :, :]

    def speed_many(self, z, hmin):
        """:meth:`speed` at the points ``z`` at once."""
        return np.array([self.speed(lam, hmin) for lam in z]) if self.zeros.size else np.zeros(len(z))

    def speed(self, lam, hmin):
        """The phase speed of the normaliser's own zeros at ``lam`` (for the step control)."""
        if not self.zeros.size:
            return 0.0
        return float(np.sum(self.mult / np.maximum(np.abs(self.zeros - lam), hmin))
                     + np.sum(self.mult / np.maximum(np.abs(self.zeros.conj() - lam), hmin)))


class _DelayFreeNormaliser:
    """``det(lam I + L + c D + beta I)``: the same network without delays, whose zeros are the
    eigenvalues of ``-(L + c D) - beta`` (a dense eigenvalue problem, done once).  For
    moderate delays it cancels the bulk of the roots near the real axis, so the phase of
    ``det Delta / det N`` varies slowly and the contour needs few points.

    Parameters
    ----------
    prob : CharacteristicMatrix
    box : tuple
        ``(alpha, X, Y)``, the counting box.
    """

    name = "delay-free"

    def __init__(self, prob, box):
        scale = prob.scale()
        L = np.diag(prob.k) - prob.A_dense() + np.diag(prob.c * prob.d)
        sym = np.array_equal(L, L.T)
        if sym and (not prob.sparse or prob.n <= EIGH_MAX_N):  # N = Q (lam + beta + Lambda) Q^T: O(n^2) per point
            ev, self._Q = np.linalg.eigh(L)
            ev = ev.astype(complex)
        elif sym:  # sparse storage: factorise N per point (cheap), eigenvalues only for the count
            ev, self._Q = np.linalg.eigvalsh(L).astype(complex), None
        else:
            ev, self._Q = np.linalg.eigvals(L).astype(complex), None
        self.beta, _ = _choose_beta(lambda beta: -ev - beta, box, scale)
        self.zero_count = _inside(-ev - self.beta, box)
        self.prob = prob
        self._ev = ev
        self._qp_for = self._qp_val = None
        self._M = L + self.beta * np.eye(prob.n)
        if prob.sparse:
            self._M = sp.csc_matrix(self._M)

    def __call__(self, lam, probes, F):
        """Phase of the normaliser, and its logarithmic derivative applied to ``probes``."""
        if self._Q is not None:
            d = lam + self.beta + self._ev
            if np.any(d == 0):
                raise ConvergenceError("count_roots_right_of: the delay-free normaliser is singular on the "
                                       "contour", {"lam": lam})
            return np.angle(d).sum(), _times(self._Q, self._qp(probes) / d[:, None])
        M = self._M + lam * (sp.identity(self.prob.n, format="csc") if sp.issparse(self._M) else np.eye(self.prob.n))
        G = LU(M)
        if G.singular:
            raise ConvergenceError("count_roots_right_of: the delay-free normaliser is singular on the contour",
                                   {"lam": lam})
        return G.phase_logabs()[0], G.solve(probes)

    def _qp(self, probes):
        """``Q^T probes``, computed once for the sampler's fixed probe block."""
        if self._qp_for is not probes:
            self._qp_for, self._qp_val = probes, self._Q.T @ probes
        return self._qp_val

    def batch(self, z, probes):
        """:meth:`__call__` at the points ``z`` at once: phases ``(B,)``, probes ``(B, n, p)``."""
        z = np.asarray(z, dtype=complex)
        if self._Q is not None:
            d = z[:, None] + self.beta + self._ev[None, :]
            if np.any(d == 0):
                raise ConvergenceError("count_roots_right_of: the delay-free normaliser is singular on the "
                                       "contour", {"lam": complex(z[np.flatnonzero(np.any(d == 0, axis=1))[0]])})
            qp = self._qp(probes)
            return np.angle(d).sum(axis=1), self._Q @ (qp[None, :, :] / d[:, :, None])
        M = np.asarray(self._M.toarray() if sp.issparse(self._M) else self._M, dtype=complex)
        Ms = M[None, :, :] + z[:, None, None] * np.eye(self.prob.n)[None, :, :]
        sign, logabs = np.linalg.slogdet(Ms)
        if np.any(~np.isfinite(logabs)):
            raise ConvergenceError("count_roots_right_of: the delay-free normaliser is singular on the contour",
                                   {"lam": complex(z[np.flatnonzero(~np.isfinite(logabs))[0]])})
        return np.angle(sign), np.linalg.solve(Ms, np.broadcast_to(probes, (z.size,) + probes.shape))

    def speed(self, lam, hmin):
        """No extra phase speed: the normaliser's zeros are in the probes' ``N^{-1} N'``."""
        return 0.0

    def speed_many(self, z, hmin):
        """:meth:`speed` at the points ``z`` at once."""
        return np.zeros(len(z))


def _normaliser_zeros(prob, alpha_low, beta, im_max=np.inf):
    """Zeros (repeated by multiplicity) of ``prod_i delta_i`` with ``Re > alpha_low`` and
    ``|Im| <= im_max``."""
    c = prob.c
    pinned = prob.d == 1.0 if c > 0 else np.zeros(prob.n, dtype=bool)
    zs = []
    ks, mult = np.unique(prob.k[pinned], return_counts=True)
    for kk, m in zip(ks, mult):
        zs.extend(np.repeat(_scalar_zeros(kk + beta, c, prob.tau_p, alpha_low, im_max), m))
    unp = -(prob.k[~pinned] + beta)
    zs.extend(unp[unp > alpha_low].astype(complex))
    return np.array(zs, dtype=complex)


def _choose_beta(zeros, box, scale):
    """A shift ``beta`` of a normaliser that keeps its zeros ``zeros(beta)`` off the line
    ``Re lam = alpha`` (at least 2 % of ``scale`` away, or as far as the candidates allow), and
    those zeros."""
    alpha, _, Yb = box
    best = None
    for beta in np.array([0.0, 0.031, 0.067, 0.13, 0.21, 0.34, 0.55]) * scale:
        z = zeros(beta)
        near = z[np.abs(z.imag) <= Yb]
        dist = np.min(np.abs(near.real - alpha)) if near.size else np.inf
        if best is None or dist > best[0]:
            best = (dist, beta, z)
        if dist >= 0.02 * scale:
            break
    return best[1], best[2]
