"""Chebyshev collocation of the infinitesimal generator, and its shift-invert operator.

Private module of :mod:`pinsym.spectrum` (the search, :mod:`~pinsym.spectrum.search`, explores
it with shift-invert Arnoldi).  The delay equation
``y' = -K y + A y(t - tau_r) - c D y(t - tau_p)`` has, on the state space
``C([-tau, 0], R^n)`` with ``tau = max(tau_r, tau_p)``, the infinitesimal generator
``(A phi)(theta) = phi'(theta)`` with the domain condition
``phi'(0) = -K phi(0) + A phi(-tau_r) - c D phi(-tau_p)``.  Its eigenvalues are the
characteristic roots.  Collocating at the ``N + 1`` Chebyshev points
``theta_j = tau (x_j - 1) / 2``, ``x_j = cos(j pi / N)`` (Breda, Maset & Vermiglio,
SIAM J. Sci. Comput. 27 (2005) 482-495) gives a matrix of order ``n (N + 1)`` whose
rightmost eigenvalues converge spectrally to the rightmost roots.

The derivative block is ``Dtheta (x) I_n`` with a scalar ``N x N`` core, so the
shift-invert operator ``(A_N - sigma I)^{-1}`` costs one factorisation of the
``n x n`` matrix ``S(sigma) = sigma I + K - e_r(sigma) A + c e_p(sigma) D`` per shift,
where ``e_k(sigma)`` is the collocation approximation of ``exp(-sigma tau_k)``, plus
``O(n N)`` work per application.  This is what makes large sparse networks feasible.

===============================  ==================================================================
:class:`Collocation`             the collocated generator of one network with ``N`` intervals
:meth:`Collocation.dense_matrix` its full matrix of order ``n (N + 1)``
:meth:`Collocation.shift_invert` ``(A_N - sigma I)^{-1}`` as a function, and ``S(sigma)``'s LU
:func:`cheb`                     Chebyshev points and differentiation matrix
:func:`lagrange_row`             the Lagrange basis on Chebyshev points at one point
===============================  ==================================================================

Examples
--------
Without delays the collocation is the matrix ``-(L + c D)`` itself (``N = 0``):

>>> import numpy as np
>>> from pinsym._delta import CharacteristicMatrix
>>> kit = CharacteristicMatrix.from_arrays([1.0, 1.0], np.array([[0., 1.], [1., 0.]]), d=[1.0, 0.0], c=1.0)
>>> Collocation(kit, 8).dense_matrix().tolist()
[[-2.0, 1.0], [1.0, -1.0]]
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from .. import _run
from .._delta import _times

__all__ = ["Collocation", "cheb", "lagrange_row"]


def cheb(N):
    """Chebyshev points ``x_j = cos(j pi / N)`` and the differentiation matrix (Trefethen, *Spectral Methods in MATLAB*)."""
    if N == 0:
        return np.zeros((1, 1)), np.ones(1)
    j = np.arange(N + 1)
    x = np.cos(np.pi * j / N)
    cw = np.ones(N + 1)
    cw[0] = cw[-1] = 2.0
    cw *= (-1.0) ** j
    X = x[:, None] - x[None, :]
    Dm = np.outer(cw, 1.0 / cw) / (X + np.eye(N + 1))
    Dm -= np.diag(Dm.sum(axis=1))
    return Dm, x


def lagrange_row(x, xstar):
    """Values at ``xstar`` of the Lagrange basis on Chebyshev points ``x`` (barycentric formula)."""
    N = x.size - 1
    w = (-1.0) ** np.arange(N + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    diff = xstar - x
    hit = np.flatnonzero(np.abs(diff) < 1e-15)
    if hit.size:
        row = np.zeros(N + 1)
        row[hit[0]] = 1.0
        return row
    t = w / diff
    return t / t.sum()


class Collocation:
    """The collocated generator of a network with ``N`` intervals.

    Parameters
    ----------
    prob : CharacteristicMatrix
        The network's kit (:class:`pinsym._delta.CharacteristicMatrix`).
    N : int
        Number of collocation intervals (0 without delays).
    """

    #: a delay with ``tau * scale`` below this is treated as zero by the *search* (the
    #: rightmost roots move by O(tau * scale) relative, and the other roots have real parts
    #: of order log(tau * scale) / tau); the polish always uses the true delays.
    NEGLIGIBLE = 1e-10

    def __init__(self, prob, N):
        self.prob = prob
        scale = prob.scale()
        self.tau_r = prob.tau_r if prob.tau_r * scale > self.NEGLIGIBLE else 0.0
        self.tau_p = prob.tau_p if prob.tau_p * scale > self.NEGLIGIBLE else 0.0
        self.tau = max(self.tau_r, self.tau_p)
        if self.tau == 0.0:
            N = 0
        self.N = N
        Dx, x = cheb(N)
        self.x = x
        self.Dt = (2.0 / self.tau) * Dx if N else Dx
        # interpolation rows at -tau_r and -tau_p (only for positive delays)
        self.ell = {}
        for name, t in (("r", self.tau_r), ("p", self.tau_p)):
            if t > 0.0:
                self.ell[name] = lagrange_row(x, 1.0 - 2.0 * t / self.tau)

    @property
    def size(self):
        return self.prob.n * (self.N + 1)

    # ---------------------------------------------------------------- dense matrix
    def dense_matrix(self):
        """The full collocation matrix of order ``n (N + 1)`` (small problems and tests only)."""
        p, n, N = self.prob, self.prob.n, self.N
        A = p.A_dense()
        negcD = np.diag(-p.c * p.d)
        K = np.diag(p.k)
        M = np.zeros(((N + 1) * n, (N + 1) * n))
        blk0 = -K.copy()
        if self.tau_r == 0.0:
            blk0 += A
        if self.tau_p == 0.0:
            blk0 += negcD
        for j in range(N + 1):
            B = blk0.copy() if j == 0 else np.zeros((n, n))
            if "r" in self.ell:
                B += self.ell["r"][j] * A
            if "p" in self.ell:
                B += self.ell["p"][j] * negcD
            M[:n, j * n:(j + 1) * n] = B
        if N:
            M[n:, :] = np.kron(self.Dt[1:, :], np.eye(n))
        return M

    # ---------------------------------------------------------------- shift-invert
    def shift_invert(self, sigma):
        """Return ``(apply, S_factor)``: ``apply(w) = (A_N - sigma I)^{-1} w``."""
        p, n, N = self.prob, self.prob.n, self.N
        sigma = complex(sigma)
        e = {"r": 1.0, "p": 1.0}
        h = {}
        if N:
            core = self.Dt[1:, 1:] - sigma * np.eye(N)
            lu = sla.lu_factor(core, check_finite=False)
            Md0 = sla.lu_solve(lu, self.Dt[1:, 0].astype(complex), check_finite=False)
            for name, row in self.ell.items():
                e[name] = row[0] - row[1:] @ Md0
                # h = row[1:] @ M  ->  M^T h = row[1:]
                h[name] = sla.lu_solve(lu, row[1:].astype(complex), trans=1, check_finite=False)
            # the N x N core is small: apply its inverse (one matrix product per application
            # instead of a LAPACK call on N x n)
            core_inv = sla.lu_solve(lu, np.eye(N, dtype=complex), check_finite=False)
        else:
            lu = Md0 = core_inv = None
        S = p.solver(sigma, er=e["r"], ep=e["p"])
        cd = p.c * p.d
        A = p.A

        def apply(w):
            _run.tick(0)  # the time budget is checked at each Arnoldi step
            w = np.asarray(w, dtype=complex).ravel()
            rhs = w[:n].copy()
            if N:
                W = w[n:].reshape(N, n)
                if "r" in h:
                    rhs -= _times(A, h["r"] @ W)  # (a dense real A is not copied to complex)
                if "p" in h:
                    rhs += cd * (h["p"] @ W)
            u0 = -S.solve(rhs)
            if not N:
                return u0
            out = np.empty(n * (N + 1), dtype=complex)
            out[:n] = u0
            out[n:] = (core_inv @ W - Md0[:, None] * u0[None, :]).ravel()
            return out

        return apply, S
