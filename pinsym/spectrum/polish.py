"""The polish: local refinement of a root estimate on the exact ``Delta``.

Private module of :mod:`pinsym.spectrum`.  The search (:mod:`~pinsym.spectrum.search`) hands
each collocation estimate to :func:`_polish` (a factorisation per step) or, for large
networks, to :func:`_polish_rii` (the factorisation of the Arnoldi shift reused); both return a
:class:`Polished` record.  :func:`_refine_mp` is the multiprecision refinement behind
:func:`pinsym.spectrum.refine`: python-flint (:mod:`~pinsym.spectrum.highprec`) when it is
importable, else the mpmath loop :func:`_refine_mpmath`.

===============================  ==================================================================
:class:`Polished`                a polished root: value, residual, iterations, converged, vector
:func:`_polish`                  two-sided Rayleigh-functional Newton in double precision
:func:`_polish_rii`              residual inverse iteration with one fixed factorisation
:func:`_refine_mp`               the refinement: python-flint if importable, else the mpmath loop
:func:`_refine_mpmath`           two-sided Rayleigh-functional Newton in mpmath
===============================  ==================================================================

Examples
--------
>>> import numpy as np
>>> from pinsym._delta import CharacteristicMatrix
>>> from pinsym.model import PinnedNetwork
>>> prob = CharacteristicMatrix.from_network(PinnedNetwork([[1., -1.], [-1., 1.]], pinned=[0], c=1.0))
>>> p = _polish(prob, -0.4 + 0.01j)                # the root -(3 - sqrt 5) / 2 of det(lam I + L + D)
>>> p.converged, bool(abs(p.value - (np.sqrt(5) - 3) / 2) < 1e-15)
(True, True)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import ConvergenceError

__all__ = ["Polished", "_polish", "_polish_rii", "_refine_mp", "_refine_mpmath", "_RII_MIN_N"]

_EPS = np.finfo(float).eps

#: from this size on, roots are polished by residual inverse iteration with the one
#: factorisation of the Arnoldi shift instead of a new factorisation per Newton step
_RII_MIN_N = 3000


@dataclass(frozen=True)
class Polished:
    """The result of a polish.

    Attributes
    ----------
    value : complex
        The root (the start value if the iteration broke down).
    residual : float
        Backward error of ``(value, vector)`` (:meth:`~pinsym._delta.CharacteristicMatrix.backward_error`).
    iterations : int
    converged : bool
    vector : ndarray
        The last right null-vector iterate.
    error : float
        Forward-error estimate (:meth:`~pinsym._delta.CharacteristicMatrix.root_error`): the
        distance below which two polished values may be one root; ``inf`` for a Jordan chain.
    left : ndarray or None
        The last left null-vector iterate (``None`` where the iteration broke down).
    """

    value: complex
    residual: float
    iterations: int
    converged: bool
    vector: np.ndarray
    error: float = np.inf
    left: np.ndarray | None = None


def _polish(prob, lam, v=None, w=None, maxit=40):
    """Two-sided Rayleigh-functional Newton (nonlinear inverse iteration) from ``lam`` with right
    and left start vectors ``v`` and ``w`` (default: a seeded random ``v``, ``w = conj(v)``).

    Each step solves ``x = Delta(lam)^{-1} Delta'(lam) v`` and the adjoint for ``w``, and takes the
    Newton step of the Rayleigh functional ``w^H Delta(lam) v = 0``; converged when the step is
    at the rounding level, or stagnates there, or ``Delta(lam)`` is singular.  Returns a
    :class:`Polished` record."""
    with np.errstate(over="ignore", invalid="ignore"):
        out = _polish_steps(prob, lam, v, w, maxit)
    if not np.isfinite(out.value):
        return Polished(complex(lam), np.inf, out.iterations, False, out.vector)
    return out


def _polish_steps(prob, lam, v, w, maxit):
    """The iteration of :func:`_polish`."""
    n = prob.n
    if v is None:
        rng = np.random.default_rng(7)
        v = rng.standard_normal(n) + 0j
    v = np.asarray(v, dtype=complex)
    v = v / np.linalg.norm(v)
    w = v.conj() if w is None else np.asarray(w, dtype=complex) / np.linalg.norm(w)
    scale = prob.scale()
    converged = False
    prev = np.inf
    it = 0
    for it in range(1, maxit + 1):
        F = prob.factor(lam)
        x = F.solve(prob.d_lam(lam, v))
        y = F.solve_H(prob.d_lam(lam, w, adjoint=True))
        if F.singular or not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))) \
                or np.linalg.norm(x) == 0 or np.linalg.norm(y) == 0:
            converged = True  # Delta(lam) singular to working precision: lam is a root
            break
        v, w = x / np.linalg.norm(x), y / np.linalg.norm(y)
        M = prob.matrix(lam)
        num = np.vdot(w, M @ v)
        den = np.vdot(w, prob.d_lam(lam, v))
        if den == 0:
            break
        step = num / den
        if not np.isfinite(step):
            break
        lam = lam - step
        floor = 8 * _EPS * max(abs(lam), 1e-2 * scale)
        if abs(step) <= floor:
            converged = True
            break
        if it > 2 and abs(step) >= 0.5 * prev and abs(step) <= 1e4 * floor:
            converged = True  # the steps stagnate at the rounding level
            break
        prev = abs(step)
    return _polished(prob, lam, v, w, it, converged)


def _polished(prob, lam, v, w, it, converged):
    """The :class:`Polished` record of ``(lam, v, w)``."""
    lam = complex(lam)
    with np.errstate(over="ignore", invalid="ignore"):
        err = prob.root_error(lam, v, w) if np.isfinite(lam) else np.inf
    return Polished(lam, prob.backward_error(lam, v), it, converged, v, err, w)


#: Relative residual of the Krylov solves in residual inverse iteration (a large network's
#: polish): each step corrects the residual ``Delta(mu) v``, so an error of the solve of
#: ``rtol`` relative to that correction slows the linear convergence by about ``rtol``, and the
#: root is judged on its exact backward error.  A delay margin's tracking at 10^4 nodes
#: (Krylov path): the same iterations (26, 56, 18, 13, 8, 4) and crossing to the last digit
#: with 1e-12, 1e-8, 1e-6 and 1e-4, in 8.5 s, 5.9 s, 5.0 s and 3.3 s.  If the iteration does
#: not converge so, it goes on with the exact solves.
RII_SOLVE_RTOL = 1e-4


def _polish_rii(prob, lam, v, F, maxit=60, w=None):
    """:func:`_rii` with loose Krylov solves (:data:`RII_SOLVE_RTOL`) when ``F`` is iterative,
    continued with ``F``'s own when that does not converge."""
    G = F.loose(RII_SOLVE_RTOL) if hasattr(F, "loose") else F
    p = _rii(prob, lam, v, G, maxit, w)
    if p.converged or G is F or not (np.isfinite(p.value) and np.all(np.isfinite(p.vector))):
        return p
    return _rii(prob, p.value, p.vector, F, maxit, p.left)


def _rii(prob, lam, v, F, maxit=60, w=None):
    """Residual inverse iteration (Neumaier, SIAM J. Numer. Anal. 22 (1985) 914-923).

    ``F`` factorises a fixed matrix near ``Delta(lam)`` (the shift's); ``w`` starts the left
    vector (default ``conj(v)``, exact for a symmetric ``Delta``).  Each step solves the
    scalar two-sided Rayleigh equation ``w^H Delta(mu) v = 0`` by Newton and corrects
    ``v <- v - F^{-1} Delta(mu) v`` (and ``w`` likewise with ``F^{-H}``).  Linear
    convergence, at a rate proportional to the distance of the shift to the root.
    Returns a :class:`Polished` record like :func:`_polish`."""
    v = np.asarray(v, dtype=complex)
    v = v / np.linalg.norm(v)
    w = v.conj() if w is None else np.asarray(w, dtype=complex) / np.linalg.norm(w)
    scale = prob.scale()
    converged = False
    it = 0
    for it in range(1, maxit + 1):
        mu = lam
        for _ in range(4):  # scalar Newton on w^H Delta(mu) v = 0
            g = np.vdot(w, prob.matrix(mu) @ v)
            dg = np.vdot(w, prob.d_lam(mu, v))
            if dg == 0 or not np.isfinite(g / dg):
                break
            step = g / dg
            mu = mu - step
            if abs(step) <= 8 * _EPS * max(abs(mu), 1e-2 * scale):
                break
        moved = abs(mu - lam)
        lam = complex(mu)
        M = prob.matrix(lam)
        r = M @ v
        rl = M.conj().T @ w
        v = v - F.solve(r)
        w = w - F.solve_H(rl)
        nv, nw = np.linalg.norm(v), np.linalg.norm(w)
        if not (np.isfinite(nv) and np.isfinite(nw)) or nv == 0 or nw == 0:
            break
        v, w = v / nv, w / nw
        if prob.backward_error(lam, v) <= 4 * _EPS and moved <= 8 * _EPS * max(abs(lam), 1e-2 * scale):
            converged = True
            break
        if it > 3 and moved <= 64 * _EPS * max(abs(lam), 1e-2 * scale) and prob.backward_error(lam, v) <= 1e-13:
            converged = True  # rounding floor
            break
    return _polished(prob, lam, v, w, it, converged)


def _refine_mp(prob, lam0, dps, maxit, enclosure=False):
    """Refine the root near ``lam0`` to ``dps`` digits; returns an ``mpmath.mpc`` (with
    ``enclosure``, the pair ``(value, radius)``, the radius ``None`` when not certified).

    With python-flint importable (``highprec._FLINT`` not ``None``): the mixed-precision
    Newton of :func:`~pinsym.spectrum.highprec._refine_ball`, whose value is certified by a
    Krawczyk test, or when that fails, checked by a refinement at ``dps + 20`` digits.
    Otherwise :func:`_refine_mpmath`.  Raises ``ConvergenceError`` when Newton does not
    converge in ``maxit`` steps."""
    from . import highprec

    if highprec._FLINT is not None:
        out = highprec._refine_ball(prob, lam0, dps, maxit)
        return out if enclosure else out[0]
    z = _refine_mpmath(prob, lam0, dps, maxit)
    return (z, None) if enclosure else z


def _refine_mpmath(prob, lam0, dps, maxit):
    """Two-sided Rayleigh-functional Newton on ``Delta`` in ``dps + 10`` digits (mpmath) from
    ``lam0``, to a step below ``10^{-dps-3} max(1, |lam|)``; the entries of ``L`` are taken as the
    exact binary numbers they are.  Returns an ``mpmath.mpc``; raises ``ConvergenceError``
    after ``maxit`` steps.  ``O(n^3)`` mpmath operations per step: the fallback of
    :func:`_refine_mp` without python-flint."""
    import mpmath as mp

    n = prob.n
    with mp.workdps(int(dps) + 10):
        k = [mp.mpf(float(v)) for v in prob.k]
        d = [mp.mpf(float(v)) for v in prob.d]
        c, tr, tp = mp.mpf(prob.c), mp.mpf(prob.tau_r), mp.mpf(prob.tau_p)
        Acoo = sp.coo_matrix(prob.A)
        Aent = [(int(i), int(j), mp.mpf(float(v))) for i, j, v in zip(Acoo.row, Acoo.col, Acoo.data)]
        lam = mp.mpc(lam0)
        # start vectors from a double-precision null vector
        v0 = prob.null_vectors(lam0)
        v = mp.matrix([mp.mpc(x) for x in v0[0]])
        w = mp.matrix([mp.mpc(x) for x in v0[1]])
        tol = mp.mpf(10) ** (-int(dps) - 3) * max(1, abs(lam))
        step = mp.mpc(mp.nan)        # no step taken yet (maxit = 0, or W^H Delta' V = 0 at once)
        for it in range(maxit):
            er, ep = mp.exp(-lam * tr), mp.exp(-lam * tp)
            M = mp.matrix(n, n)
            dM = mp.matrix(n, n)
            for i in range(n):
                M[i, i] = lam + k[i] + c * d[i] * ep
                dM[i, i] = 1 - c * tp * d[i] * ep
            for i, j, a in Aent:
                M[i, j] = -a * er
                dM[i, j] = tr * a * er
            try:
                x = mp.lu_solve(M, dM * v)
                y = mp.lu_solve(M.transpose_conj(), dM.transpose_conj() * w)
            except ZeroDivisionError:
                return +lam  # Delta(lam) exactly singular: lam is a root
            v = x / mp.norm(x)
            w = y / mp.norm(y)
            num = (w.transpose_conj() * M * v)[0]
            den = (w.transpose_conj() * dM * v)[0]
            if den == 0:
                break
            step = num / den
            lam -= step
            if abs(step) <= tol:
                return +lam
        raise ConvergenceError(f"refine: Newton did not reach {dps} digits in {maxit} iterations",
                               {"last_step": complex(step), "lam": complex(lam)})
