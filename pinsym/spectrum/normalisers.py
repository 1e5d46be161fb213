"""Normalisers of the generic certificate: functions with known zeros that ``det Delta`` is divided by.

Private module of :mod:`pinsym.spectrum`.  The argument principle counts the zeros of
``f = det Delta / N`` inside the contour and adds the known zeros of ``N``; a good ``N`` cancels
most of the phase of ``det Delta``, so that ``f`` varies slowly and the contour needs few
samples.  Each normaliser's ``at(lam, F)`` gives its phase at a contour point and its
logarithmic derivative ``N^{-1} N'`` as an operator on blocks of columns (the step control's
probes and power steps); ``batch(z, probes)`` the same at many points for the stacked samples.

================================  =================================================================
:class:`_DiagonalNormaliser`      ``prod_i (lam + L_ii + beta + c d_i e^{-lam tau_p})``: the
                                  decoupled nodes, zeros by Lambert W; any size
:class:`_DelayFreeNormaliser`     ``det(lam I + L + c D + beta I)``: the network without delays,
                                  zeros from one dense eigenvalue problem
:class:`_ModalNormaliser`         ``prod_k n_k(lam)`` times a second-order factor ``e^{g}``: the
                                  delay-free network's eigenmodes with the delays put back to first
                                  order (symmetric networks up to :data:`EIGH_MAX_N` nodes, the
                                  default there); zeros counted per mode by a Lipschitz walk
:func:`_normaliser_zeros`         the zeros of the diagonal normaliser right of a line
:func:`_choose_beta`              a shift that keeps a normaliser's zeros off the counting line
================================  =================================================================
"""

from __future__ import annotations

import threading

import numpy as np
import scipy.sparse as sp

from .._delta import LU, _times
from ..errors import ConvergenceError
from .lambert import _scalar_zeros
from .winding import _inside, _wrap

__all__ = ["_DiagonalNormaliser", "_DelayFreeNormaliser", "_ModalNormaliser", "_normaliser_zeros", "_choose_beta", "EIGH_MAX_N"]

#: symmetric networks of at most this many nodes evaluate the delay-free normaliser from one
#: eigendecomposition ``L + cD = Q Lambda Q^T`` (``O(n^2)`` per point, no factorisation: an
#: E-R network of 960 nodes, mean degree 3.4, counts in half the time of a sparse LU of ``N``
#: per point); larger ones factorise ``N`` per point (``eigh`` is ``O(n^3)`` time and ``O(n^2)``
#: memory once)
EIGH_MAX_N = 2000

#: the modal normaliser's second-order factor (:meth:`_ModalNormaliser._second_order`) couples
#: the modes whose zeros lie at least this times ``1 + max L_ii + c`` from the contour
SECOND_ORDER_DISTANCE = 0.05
SECOND_ORDER = True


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

    def at(self, lam, F):
        """``(phase, op, dlog)`` at ``lam``: ``op(Z) = N^{-1} N' Z`` for any block ``Z``."""
        p = self.prob
        d0 = p.delta0(lam, self.beta)
        ratio = (1.0 - p.c * p.tau_p * p.d * np.exp(-lam * p.tau_p)) / d0
        return np.angle(d0).sum(), lambda Z: ratio[:, None] * Z, 0.0

    def batch(self, z, probes):
        """:meth:`at` at the points ``z`` at once: phases ``(B,)``, probes ``(B, n, p)``."""
        p = self.prob
        z = np.asarray(z, dtype=complex)[:, None]
        ep = np.exp(-z * p.tau_p)
        d0 = z + p.k + self.beta + p.c * p.d * ep
        ratio = (1.0 - p.c * p.tau_p * p.d * ep) / d0
        return np.angle(d0).sum(axis=1), ratio[:, :, None] * probes[None, :, :], 0.0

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
        self._qp_kept = None
        self._M = L + self.beta * np.eye(prob.n)
        if prob.sparse:
            self._M = sp.csc_matrix(self._M)

    def at(self, lam, F):
        """``(phase, op, dlog)`` at ``lam``: ``op(Z) = N^{-1} N' Z`` for any block ``Z``."""
        if self._Q is not None:
            d = lam + self.beta + self._ev
            if np.any(d == 0):
                raise ConvergenceError("count_roots_right_of: the delay-free normaliser is singular on the "
                                       "contour", {"lam": lam})
            return np.angle(d).sum(), lambda Z: _times(self._Q, _qt(self, Z) / d[:, None]), 0.0
        M = self._M + lam * (sp.identity(self.prob.n, format="csc") if sp.issparse(self._M) else np.eye(self.prob.n))
        G = LU(M)
        if G.singular:
            raise ConvergenceError("count_roots_right_of: the delay-free normaliser is singular on the contour",
                                   {"lam": lam})
        return G.phase_logabs()[0], G.solve, 0.0

    def batch(self, z, probes):
        """:meth:`at` at the points ``z`` at once: phases ``(B,)``, probes ``(B, n, p)``."""
        z = np.asarray(z, dtype=complex)
        if self._Q is not None:
            d = z[:, None] + self.beta + self._ev[None, :]
            if np.any(d == 0):
                raise ConvergenceError("count_roots_right_of: the delay-free normaliser is singular on the "
                                       "contour", {"lam": complex(z[np.flatnonzero(np.any(d == 0, axis=1))[0]])})
            qp = _qt(self, probes, keep=True)
            return np.angle(d).sum(axis=1), self._Q @ (qp[None, :, :] / d[:, :, None]), 0.0
        M = np.asarray(self._M.toarray() if sp.issparse(self._M) else self._M, dtype=complex)
        Ms = M[None, :, :] + z[:, None, None] * np.eye(self.prob.n)[None, :, :]
        sign, logabs = np.linalg.slogdet(Ms)
        if np.any(~np.isfinite(logabs)):
            raise ConvergenceError("count_roots_right_of: the delay-free normaliser is singular on the contour",
                                   {"lam": complex(z[np.flatnonzero(~np.isfinite(logabs))[0]])})
        return np.angle(sign), np.linalg.solve(Ms, np.broadcast_to(probes, (z.size,) + probes.shape)), 0.0

    def speed(self, lam, hmin):
        """No extra phase speed: the normaliser's zeros are in the probes' ``N^{-1} N'``."""
        return 0.0

    def speed_many(self, z, hmin):
        """:meth:`speed` at the points ``z`` at once."""
        return np.zeros(len(z))


def _qt(norm, Z, keep=False):
    """``Q^T Z`` of a normaliser with modes ``Q``; with ``keep``, computed once for the sampler's
    fixed probe block (kept as one ``(block, product)`` pair: contour samples run in threads)."""
    kept = norm._qp_kept
    if kept is not None and kept[0] is Z:
        return kept[1]
    val = _times(norm._Q.T, Z)  # (not Q^T @ Z: numpy would copy Q to complex on every product)
    if keep:
        norm._qp_kept = (Z, val)
    return val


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


class _ModalNormaliser:
    """``prod_k n_k(lam)``, ``n_k = lam + beta_k + kappa_k - a_k e^{-lam tau_r} + p_k e^{-lam tau_p}``:
    each eigenmode of the delay-free network with the delays put back to first order.

    ``L + c D = Q Theta Q^T`` (symmetric networks; one dense eigendecomposition) and
    ``kappa_k = q_k^T K q_k``, ``a_k = q_k^T A q_k``, ``p_k = q_k^T (c D) q_k`` (so
    ``kappa_k - a_k + p_k = theta_k``): ``n_k(lam) = q_k^T Delta(lam) q_k``, the diagonal of
    ``Delta`` in the basis of the delay-free modes.  The normaliser is
    ``det Q diag(n_k) Q^T = prod_k n_k``.  Where the delay-free normaliser's zeros ``-theta_k``
    miss the roots of ``Delta`` by the delays' shift (an E-R network of 960 nodes, tau = (0.2,
    0.5): the phase of ``det Delta / N`` moved at up to 260 rad per unit along the counting line),
    these follow them (4 rad per unit), and the contour needs far fewer samples.

    Each ``n_k`` is a scalar quasi-polynomial whose zeros in the box are counted by its own
    argument principle (:func:`_modal_zero_counts`), with steps that a Lipschitz bound of
    ``n_k`` on the box proves safe.

    Parameters
    ----------
    prob : CharacteristicMatrix
        A network with a symmetric ``L + c D`` (:meth:`applies`).
    box : tuple
        ``(alpha, X, Y)``, the counting box.
    """

    name = "modal"

    @staticmethod
    def applies(prob):
        """Whether the network has a symmetric ``A`` and at most :data:`EIGH_MAX_N` nodes, and a delay."""
        return bool(prob.hermitian) and prob.n <= EIGH_MAX_N and (prob.tau_r > 0 or prob.tau_p > 0)

    def __init__(self, prob, box):
        alpha, Xb, Yb = box
        Q, self.a, self.kappa, self.p = _modes(prob)
        self._Q = Q
        self.prob = prob
        scale = prob.scale()
        self.beta = np.zeros(prob.n)
        hmin = 1e-10 * scale
        counts, stuck, floor = _modal_zero_counts(self.kappa + self.beta, self.a, self.p, prob.tau_r, prob.tau_p,
                                                  box, hmin)
        for shift in np.array([0.031, 0.067, 0.13, 0.21]) * scale:
            if not stuck.any():
                break
            self.beta[stuck] = shift
            c2, s2, f2 = _modal_zero_counts(self.kappa[stuck] + shift, self.a[stuck], self.p[stuck],
                                            prob.tau_r, prob.tau_p, box, hmin)
            counts[stuck] = c2
            floor[stuck] = f2
            idx = np.flatnonzero(stuck)
            stuck = np.zeros(prob.n, dtype=bool)
            stuck[idx[s2]] = True
        if stuck.any():
            raise ConvergenceError("count_roots_right_of: a zero of the modal normaliser lies on the contour",
                                   {"alpha": alpha})
        self.zero_count = int(counts.sum())
        self._b = self.kappa + self.beta
        self._qp_kept = None
        self._second_order(Q, floor, SECOND_ORDER_DISTANCE * scale)
        self._box = box
        self._nu_k = np.zeros(0, dtype=int)  # the factors' zeros divided out (:meth:`pair`)
        self._nu = np.zeros(0, dtype=complex)

    def pair(self, roots, mult):
        """Divide out of ``N`` the zeros of its factors that lie next to the known roots ``roots``
        (``Im >= 0``, multiplicities ``mult``), which the count divides out of ``det Delta``.

        A known root ``r`` at distance ``d`` from the contour usually has a factor ``n_k`` with a
        zero ``nu`` much closer to it than ``d`` (the mode that carries it).  ``f = det Delta /
        (N prod (lam - r_j))`` then has the pole ``nu`` next to the contour, which the step
        control must respect (``N^{-1} N'`` holds ``1 / (lam - nu)``): on an E-R network of 1000
        nodes and mean degree 10, the dominant root 0.2 right of the counting line and its
        mode's zero kept the steps near 0.03 along the line.  With ``n_k / (lam - nu)`` in place
        of ``n_k`` that pole is gone and the phase of ``f`` is the same function up to the
        factor ``(lam - nu)``, whose zero inside the box is taken off :attr:`zero_count`.

        The zeros are located by Newton's method on ``n_k`` from ``r``, for the modes whose
        Newton step from ``r`` is under a quarter of ``d``, and kept if Newton converged within
        half of ``d`` of ``r`` (so on the same side of the contour as ``r`` and at least ``d / 2``
        from it), at most ``m`` per root of multiplicity ``m``.  Where ``nu`` is no exact zero
        (rounding), ``n_k / (lam - nu)`` has a zero and a pole within rounding of each other,
        together of winding 0 on the contour: the count is exact either way."""
        alpha, Xb, Yb = self._box
        scale = self.prob.scale()
        found_k, found_nu = [], []
        for r, m in zip(roots, mult):
            r = complex(r)
            d = min(abs(r.real - alpha), abs(r.real - Xb), abs(Yb - abs(r.imag)))
            if not (d > 1e-6 * scale):
                continue
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # (roots far left)
                nk, dk = self._values(r)
                step = np.abs(nk / dk)
            cand = np.flatnonzero(step < 0.25 * d)
            if not cand.size:
                continue
            nu = np.full(cand.size, r)
            ok = np.zeros(cand.size, dtype=bool)
            for _ in range(40):
                with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                    f, df = self._values(nu, cand)
                    dnu = np.where(ok, 0.0, f / df)
                nu = nu - dnu
                ok |= np.abs(dnu) <= 1e-14 * max(1.0, abs(r))
                if ok.all():
                    break
            keep = np.flatnonzero(ok & np.isfinite(nu) & (np.abs(nu - r) < 0.5 * d))
            keep = keep[np.argsort(np.abs(nu[keep] - r))[:int(m)]]
            found_k.extend(cand[keep])
            found_nu.extend(nu[keep])
        ks, nus = [], []
        for k, nu in zip(found_k, found_nu):
            if any(k == k2 and abs(nu - nu2) <= 1e-9 * max(1.0, abs(nu)) for k2, nu2 in zip(ks, nus)):
                continue  # the same zero, reached from two known roots
            if abs(nu.imag) <= 1e-12 * max(1.0, abs(nu)):
                ks.append(int(k))
                nus.append(complex(nu.real, 0.0))
            else:  # the factor's coefficients are real: its conjugate zero too
                ks.extend([int(k), int(k)])
                nus.extend([complex(nu.real, abs(nu.imag)), complex(nu.real, -abs(nu.imag))])
        if ks:
            self._nu_k = np.array(ks, dtype=int)
            self._nu = np.array(nus, dtype=complex)
            self.zero_count -= _inside(self._nu, self._box)
        return len(ks)

    def _paired(self, z):
        """At the points ``z`` (a number, or any shape with the modes last): the phase of the
        divided-out zeros, ``arg prod (z - nu)``, and each factor's share ``sum_{nu of n_k}
        1 / (z - nu)`` and ``sum 1 / (z - nu)^2`` of the first two logarithmic derivatives."""
        z = np.asarray(z, dtype=complex)
        base = z[..., :1] if z.ndim else z.reshape(1)
        shape = base.shape[:-1] + (self.prob.n,)
        share, share2 = np.zeros(shape, dtype=complex), np.zeros(shape, dtype=complex)
        if not self._nu.size:
            return np.zeros(base.shape[:-1]), share, share2
        diff = base - self._nu
        inv = 1.0 / diff
        np.add.at(np.moveaxis(share, -1, 0), self._nu_k, np.moveaxis(inv, -1, 0))
        np.add.at(np.moveaxis(share2, -1, 0), self._nu_k, np.moveaxis(inv * inv, -1, 0))
        return np.angle(diff).sum(axis=-1), share, share2

    def _second_order(self, Q, floor, far):
        """The second-order factor ``e^{g}``, ``g = -tr((N_F^{-1} O_F)^2) / 2``, over the modes ``F``
        whose zeros lie at least ``far`` from the contour (``O`` the off-diagonal part of
        ``Q^T Delta Q``).

        ``Q^T Delta(lam) Q = diag(n_k) + x(lam) Ahat + y(lam) Phat`` off the diagonal, with
        ``x = 1 - e^{-lam tau_r}``, ``y = e^{-lam tau_p} - 1``, ``Ahat = Q^T A Q`` and ``Phat =
        Q^T c D Q`` (their diagonals zeroed), so ``log det Delta = sum_k log n_k - tr((N^{-1}
        O)^2) / 2 + ...``.  ``g`` is a single-valued function, analytic on the contour (its poles
        are zeros of ``n_k``, ``k`` in ``F``, away from it), so ``e^{g}`` has winding number
        ``(2 pi i)^{-1} \\oint g' = 0``: dividing by it leaves the count unchanged, and takes the
        mode coupling's share of the phase off ``det Delta / prod n_k`` (on an E-R network of 500
        nodes and mean degree 10 the phase speed left along the counting line fell from about 5
        to 0.3)."""
        F = np.flatnonzero(floor >= far)
        self._F = F
        if F.size < 2 or not SECOND_ORDER:
            self._S = None
            return
        prob = self.prob
        QF = Q[:, F]
        Ah = QF.T @ _times(prob.Aop, QF)
        Ph = QF.T @ ((prob.c * prob.d)[:, None] * QF)
        np.fill_diagonal(Ah, 0.0)
        np.fill_diagonal(Ph, 0.0)
        # (|F|, 3|F|): one product per point, in single precision (e^g need only be some analytic
        # function near the second order: its rounding is a fixed function that the walk samples)
        self._S = np.hstack([Ah * Ah, Ah * Ph, Ph * Ph]).astype(np.float32)

    def _g(self, z, nk, dk):
        """``(g, g')`` at the points ``z`` (``nk``, ``dk``: ``n_k`` and ``n_k'`` there, modes last)."""
        if self._S is None:
            return 0.0, 0.0
        p = self.prob
        F = self._F
        w = 1.0 / nk[..., F]
        wd = -dk[..., F] * w * w
        m = F.size
        wf = np.stack([w.real, w.imag]).astype(np.float32)
        Sw = (wf @ self._S).astype(float)  # S_i symmetric
        Sw = (Sw[0] + 1j * Sw[1]).reshape(w.shape[:-1] + (3, m))
        q = np.einsum("...j,...kj->...k", w, Sw)
        dq = 2.0 * np.einsum("...j,...kj->...k", wd, Sw)
        zz = np.asarray(z)
        er, ep = np.exp(-zz * p.tau_r), np.exp(-zz * p.tau_p)
        x, dx = 1.0 - er, p.tau_r * er
        y, dy = ep - 1.0, -p.tau_p * ep
        qa, qb, qc = q[..., 0], q[..., 1], q[..., 2]
        da, db, dc = dq[..., 0], dq[..., 1], dq[..., 2]
        c2 = x * x * qa + 2 * x * y * qb + y * y * qc
        dc2 = (2 * x * dx * qa + x * x * da + 2 * (dx * y + x * dy) * qb + 2 * x * y * db
               + 2 * y * dy * qc + y * y * dc)
        return -0.5 * c2, -0.5 * dc2

    def _values(self, lam, modes=slice(None)):
        """``(n_k, n_k')`` at ``lam`` (broadcast against the ``modes`` last)."""
        p = self.prob
        b, a, pk = self._b[modes], self.a[modes], self.p[modes]
        er, ep = np.exp(-lam * p.tau_r), np.exp(-lam * p.tau_p)
        nk = lam + b - a * er + pk * ep
        dk = 1.0 + p.tau_r * a * er - p.tau_p * pk * ep
        return nk, dk

    def at(self, lam, F):
        """``(phase, op, dlog)`` at ``lam``: ``op(Z) = N^{-1} N' Z`` for any block ``Z``."""
        nk, dk = self._values(lam)
        if np.any(nk == 0) or np.any(self._nu == lam):
            raise ConvergenceError("count_roots_right_of: the modal normaliser is singular on the contour",
                                   {"lam": lam})
        g, dg = self._g(lam, nk, dk)
        pph, share, _ = self._paired(lam)
        ratio = (dk / nk - share)[:, None]
        return (np.angle(nk).sum() - float(pph) + np.imag(g),
                lambda Z: _times(self._Q, _qt(self, Z) * ratio), dg)

    def batch(self, z, probes):
        """:meth:`at` at the points ``z`` at once: phases ``(B,)``, probes ``(B, n, p)``."""
        z = np.asarray(z, dtype=complex)[:, None]
        nk, dk = self._values(z)
        if np.any(nk == 0) or np.any(z == self._nu[None, :]):
            raise ConvergenceError("count_roots_right_of: the modal normaliser is singular on the contour", {})
        qp = _qt(self, probes, keep=True)
        g, dg = self._g(z[:, 0], nk, dk)
        pph, share, _ = self._paired(z)
        return (np.angle(nk).sum(axis=1) - pph + np.imag(g),
                self._Q @ (qp[None, :, :] * (dk / nk - share)[:, :, None]), dg)

    def _guard(self, z):
        """``max_k (|n_k'/n_k| + |n_k''/n_k|^(1/2))`` at the points ``z`` (any shape, last axis the modes)."""
        p = self.prob
        nk, dk = self._values(z)
        d2 = -p.tau_r ** 2 * self.a * np.exp(-z * p.tau_r) + p.tau_p ** 2 * self.p * np.exp(-z * p.tau_p)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            l1, l2 = dk / nk, d2 / nk
            if self._nu.size:  # of n_k / prod (z - nu): log' less the shares, log'' plus the squares
                _, share, share2 = self._paired(z)
                l2 = l2 - l1 * l1 + share2
                l1 = l1 - share
                l2 = l2 + l1 * l1
            g = np.abs(l1) + np.sqrt(np.abs(l2))
        return np.max(np.where(np.isfinite(g), g, np.inf), axis=-1)

    def speed(self, lam, hmin):
        """A step guard at ``lam``: ``max_k (|n_k'/n_k| + |n_k''/n_k|^(1/2))``, about one over the
        distance from ``lam`` to the nearest zero of ``N`` (the second term where two zeros of one
        factor cancel in ``n_k'/n_k``).

        The normaliser's zeros follow the roots of ``Delta`` closely, so a zero of ``N`` and a root
        on either side of the contour nearly cancel in ``Delta^{-1} Delta' - N^{-1} N'``, which
        then no longer sees them (a triangle with delays near 9 lost 2 of its 155 roots so): the
        steps must also stay short next to the zeros of ``N``."""
        return float(self._guard(complex(lam)))

    def speed_many(self, z, hmin):
        """:meth:`speed` at the points ``z`` at once."""
        return self._guard(np.asarray(z, dtype=complex)[:, None])


#: the eigendecompositions of ``L + c D`` kept for the modal normaliser, newest last (they do
#: not depend on the delays: a delay margin or a sweep counts the same network at many delays)
_MODES = {}
#: how many :data:`_MODES` keeps (at most ``EIGH_MAX_N^2`` doubles, 32 MB, each)
MODES_KEPT = 2
_MODES_LOCK = threading.Lock()


def _modes(prob):
    """``(Q, a, kappa, p)`` of :class:`_ModalNormaliser`: the eigenvectors ``Q`` of ``L + c D``
    and ``a_k = q_k^T A q_k``, ``kappa_k = q_k^T K q_k``, ``p_k = q_k^T c D q_k``; kept per
    delay-free network (:meth:`~pinsym._delta.CharacteristicMatrix.fingerprint` without the
    delays), the last :data:`MODES_KEPT` of them."""
    key = prob.fingerprint(delays=False)
    with _MODES_LOCK:
        hit = _MODES.pop(key, None)
    if hit is None:
        L = np.diag(prob.k + prob.c * prob.d) - prob.A_dense()
        _, Q = np.linalg.eigh(L)
        AQ = _times(prob.Aop, Q)
        a = np.einsum("ik,ik->k", Q, AQ)
        kappa = (prob.k[:, None] * Q * Q).sum(axis=0)
        p = ((prob.c * prob.d)[:, None] * Q * Q).sum(axis=0)
        for arr in (Q, a, kappa, p):
            arr.setflags(write=False)
        hit = (Q, a, kappa, p)
    with _MODES_LOCK:  # (threads of an ensemble build normalisers at once)
        _MODES[key] = hit
        while len(_MODES) > MODES_KEPT:
            _MODES.pop(next(iter(_MODES)))
    return hit


def _modal_zero_counts(b, a, p, tau_r, tau_p, box, hmin, grid=16):
    """Zeros of each ``n_k(lam) = lam + b_k - a_k e^{-lam tau_r} + p_k e^{-lam tau_p}`` inside the box
    ``(alpha, X, Y)`` (real coefficients: the upper half of the boundary is walked, and doubled).

    On a segment of length ``h`` with an end ``z0`` where ``M_k h < 0.9 |n_k(z0)|``, ``M_k = 1 +
    tau_r |a_k| e^{-alpha tau_r} + tau_p |p_k| e^{-alpha tau_p}`` bounding ``|n_k'|`` on the box,
    ``n_k`` stays in the disc of radius ``0.9 |n_k(z0)|`` about ``n_k(z0)``: no zero on the segment,
    and a phase change under ``asin 0.9 < pi/2`` from either end, which the wrapped difference of
    the end phases gives.  Other segments are halved.  Returns ``(counts, stuck, floor)``: the
    counts; the modes with a segment still unsafe at length ``hmin`` (a zero on the contour); and
    for each mode a lower bound of the distance from the contour to its zeros inside the box
    (``M_k`` holds there only; for the zeros outside, an estimate)."""
    alpha, Xb, Yb = box
    nm = b.size
    M = 1.0 + tau_r * np.abs(a) * np.exp(-alpha * tau_r) + tau_p * np.abs(p) * np.exp(-alpha * tau_p)
    corners = [complex(Xb, 0.0), complex(Xb, Yb), complex(alpha, Yb), complex(alpha, 0.0)]
    pts = np.concatenate([np.linspace(corners[i], corners[i + 1], grid + 1)[:-1] for i in range(3)] + [[corners[3]]])

    def f(m, z):
        return z + b[m] - a[m] * np.exp(-z * tau_r) + p[m] * np.exp(-z * tau_p)

    m = np.repeat(np.arange(nm), pts.size - 1)
    z0 = np.tile(pts[:-1], nm)
    z1 = np.tile(pts[1:], nm)
    f0, f1 = f(m, z0), f(m, z1)
    total = np.zeros(nm)
    floor = np.full(nm, np.inf)
    stuck = np.zeros(nm, dtype=bool)
    while m.size:
        h = np.abs(z1 - z0)
        big = np.maximum(np.abs(f0), np.abs(f1))
        safe = M[m] * h < 0.9 * big
        if np.any(safe):
            np.add.at(total, m[safe], _wrap(np.angle(f1[safe]) - np.angle(f0[safe])))
            np.minimum.at(floor, m[safe], (big[safe] - M[m[safe]] * h[safe]) / M[m[safe]])
        bad = ~safe
        tiny = bad & (h <= hmin)
        if np.any(tiny):
            stuck[m[tiny]] = True
            bad &= ~tiny
        m, z0, z1, f0, f1 = m[bad], z0[bad], z1[bad], f0[bad], f1[bad]
        if not m.size:
            break
        zm = 0.5 * (z0 + z1)
        fm = f(m, zm)
        m = np.concatenate([m, m])
        z0, z1 = np.concatenate([z0, zm]), np.concatenate([zm, z1])
        f0, f1 = np.concatenate([f0, fm]), np.concatenate([fm, f1])
    w = total / np.pi
    counts = np.rint(w).astype(int)
    off = ~stuck & (np.abs(w - counts) > 0.05)
    if np.any(off):
        raise ConvergenceError("count_roots_right_of: non-integer winding of a modal normaliser factor",
                               {"winding": float(w[off][0])})
    counts[stuck] = 0
    floor[stuck] = 0.0
    return counts, stuck, floor

