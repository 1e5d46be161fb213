"""The low-rank certificate: ``det Delta`` by the matrix determinant lemma, ``m x m`` samples.

Private module of :mod:`pinsym.spectrum`.  For a symmetric ``A`` with ``tau_r = 0`` or equal
degrees, ``Delta(lam) = U diag(b_i(lam)) U^T + c e^{-lam tau_p} E E^T`` with ``E`` the ``m``
pinned columns, so that ``det Delta = prod_i b_i * det(I_m + c e^{-lam tau_p} F^T diag(1/b) F)``;
the zeros of the ``b_i`` are known in closed form and the contour samples are ``m x m``
determinants evaluated in vectorised batches.

===============================  ==================================================================
:class:`_LowRank`                the factorisation of one network, and ``g`` and ``G^{-1} G'`` at
                                 a batch of points
:func:`_count_lowrank`           the argument-principle count with it (a :class:`Count`)
:func:`_eigh_cached`             ``eigh`` of a symmetric matrix, remembered for the last few
:func:`_merge_close`             distinct values of a real array up to a tolerance, with counts
:func:`_cluster_points`          complex points merged within a tolerance, with counts
===============================  ==================================================================
"""

from __future__ import annotations

import numpy as np

from .. import _run
from ..errors import ConvergenceError
from .lambert import _scalar_zeros_many
from .results import Count, Root
from .winding import _inside, _winding

__all__ = ["_LowRank", "_count_lowrank", "_eigh_cached", "_merge_close", "_cluster_points"]

#: the low-rank certificate is used up to this many pinned nodes (its samples cost O(n m^2))
_LOWRANK_MAX_M = 64
_LOWRANK_MAX_N = 2000


class _LowRank:
    """``Delta(lam) = U diag(b_i(lam)) U^T + c e^{-lam tau_p} E E^T`` for a symmetric ``A`` when
    ``tau_r = 0`` (``b_i = lam + theta_i``, ``theta_i`` the eigenvalues of ``L``) or all ``L_ii``
    are equal to ``k`` (``b_i = lam + k - a_i e^{-lam tau_r}``, ``a_i`` those of ``A``); ``E`` has
    the ``m`` columns ``e_j`` of the pinned nodes.  Then

        det Delta(lam) = prod_i b_i(lam) * det(I_m + c e^{-lam tau_p} F^T diag(1/b(lam)) F),

    ``F = U^T E``, by the matrix determinant lemma.  The zeros of each ``b_i`` are known in closed
    form (Lambert W), so the argument principle needs only the phase of the ``m x m``
    determinant ``g``, whose logarithmic derivative ``tr(G^{-1} G')`` is computed exactly; the
    samples are evaluated in vectorised batches.

    Parameters
    ----------
    prob : CharacteristicMatrix
        A network for which :meth:`applies` holds.
    """

    def __init__(self, prob):
        self.prob = prob
        A = prob.A_dense()
        self.kind = "laplacian" if prob.tau_r == 0.0 else "adjacency"
        self.kk = float(prob.k[0])
        M = np.diag(prob.k) - A if self.kind == "laplacian" else A
        self.ev, U = _eigh_cached(M)
        self.F = U[np.flatnonzero(prob.d), :].T.copy()  # n x m
        self.m = self.F.shape[1]
        self.Ft, self.Fc = self.F.T.astype(complex), self.F.astype(complex)
        # rows F_i (x) F_i, so that F^T diag(x) F = (x @ P).reshape(m, m); only while small
        self.P = (np.einsum("ia,ib->iab", self.F, self.F).reshape(prob.n, -1).astype(complex)
                  if prob.n * self.m ** 2 <= 4_000_000 else None)

    @staticmethod
    def applies(prob):
        """Whether the factorisation exists and is affordable for ``prob``."""
        m = int(np.count_nonzero(prob.d)) if prob.c > 0 else 0
        # the b_i carry e^{L_ii tau_r}: beyond exp's range (L_ii tau_r > 700: strong links and a long
        # transmission delay) the factorisation loses the roots next to the axis (a ring of weight
        # 100 with tau_r = 5 counted 0 roots where there are 10), so the generic count is used
        return (prob.hermitian and prob.n <= _LOWRANK_MAX_N and m <= _LOWRANK_MAX_M
                and (prob.tau_r == 0.0 or (np.all(prob.k == prob.k[0])
                                           and float(prob.k[0]) * prob.tau_r <= 700.0)))

    def b_zeros(self, box, margin=0.0):
        """Distinct zeros of ``prod_i b_i`` (eigenvalues equal to rounding merged) with
        ``Re > alpha - margin`` and ``|Im| < Y + margin``, and their multiplicities."""
        alpha, Xb, Yb = box
        vals, mult = _merge_close(self.ev, 1e-13 * max(1.0, float(np.max(np.abs(self.ev)))))
        if self.kind == "laplacian":
            z, mu = (-vals).astype(complex), mult
        else:
            z, idx = _scalar_zeros_many(self.kk, -vals, self.prob.tau_r, alpha - margin, Yb + margin)
            mu = mult[idx]
        sel = (z.real > alpha - margin) & (np.abs(z.imag) < Yb + margin)
        return z[sel], mu[sel]

    def b(self, lam):
        """``b_i(lam)`` and ``b_i'(lam)`` for a vector of points: ``(M, n)`` arrays."""
        lam = np.asarray(lam, dtype=complex)[:, None]
        if self.kind == "laplacian":
            b = lam + self.ev[None, :]
            return b, np.ones_like(b)
        e = np.exp(-lam * self.prob.tau_r)
        return lam + self.kk - self.ev[None, :] * e, 1.0 + self.prob.tau_r * self.ev[None, :] * e

    def g(self, lam):
        """``arg g`` (mod 2 pi) and ``Y = G^{-1} G'`` (``(M, m, m)``, ``g'/g = tr Y``) at a
        vector of points."""
        p = self.prob
        lam = np.asarray(lam, dtype=complex)
        b, db = self.b(lam)
        hit = np.any(b == 0, axis=1)
        if np.any(hit):  # exactly at a zero of a b_i (not a root of det Delta): step off it
            lam = np.where(hit, lam + 1e-12 * p.scale() * (1 + 1j), lam)
            b, db = self.b(lam)
        ib = 1.0 / b
        if self.m == 0:
            return np.zeros(lam.size), np.zeros((lam.size, 0, 0), complex)
        coef = np.concatenate([ib, -db * ib * ib])  # (2M, n): 1/b and (1/b)'
        if self.P is not None:  # S = sum_i F_i F_i^T / b_i as one product with the outer products
            SS = (coef @ self.P).reshape(-1, self.m, self.m)
        else:
            SS = (coef[:, None, :] * self.Ft[None, :, :]) @ self.Fc  # (2M, m, n) @ (n, m)
        S, dS = SS[: lam.size], SS[lam.size:]
        e = (p.c * np.exp(-lam * p.tau_p))[:, None, None]
        G = np.eye(self.m)[None, :, :] + e * S
        dG = e * (dS - p.tau_p * S)
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            sign, _ = np.linalg.slogdet(G)
            Y = np.linalg.solve(G, dG)
        ok = (sign != 0) & np.all(np.isfinite(Y), axis=(1, 2))
        return np.angle(sign), np.where(ok[:, None, None], Y, np.inf)


def _count_lowrank(lr, box, max_points, known=(), max_seconds=None):
    """Argument-principle count with the low-rank factorisation ``lr`` (:class:`_LowRank`).

    ``det Delta = prod_i b_i * g``: the zeros of the ``b_i`` inside the box are counted in
    closed form, and the winding of ``g`` (``m x m`` determinants, vectorised batches) is added.
    The zeros (known roots) and poles (zeros of the ``b_i``) of ``g`` next to the contour are
    divided out, ``g_d = g / prod_j (lam - z_j)^{t_j}``, the order ``t_j`` read off the residue
    ``R_j`` of ``Y = G^{-1} G'`` (``t_j = tr R_j`` rounded, ``R_j`` measured at ``z_j + eps``;
    a point that is neither zero nor pole of ``g`` gives ``t_j = 0`` and is dropped).  Exact
    bookkeeping: the count adds the ``t_j`` inside the contour.  Step control: ``|tr Y_d|``
    (the phase speed) plus the guard ``||Y_d||_F`` against zeros that are not known,
    ``Y_d = Y - sum_j R_j / (lam - z_j)``.

    Returns
    -------
    Count
    """
    alpha, Xb, Yb = box
    half = (Xb - alpha) + 2 * Yb
    hmax, hmin = half / 12.0, 1e-9 * lr.prob.scale()
    bz, bmult = lr.b_zeros(box, 0.1 * half)
    zeros_b = _inside(bz, box, bmult)
    if lr.m == 0:
        return Count(zeros_b, 0, "low-rank", zeros_b, 0, 0)
    zj, R, t = _singular_points(lr, box, bz, known)
    inside_t = _inside(zj, box, t)
    evaluate = _sampler(lr, zj, R, t, hmax, hmin)
    # samples cost O(n m^2) here, not a factorisation: allow more of them
    w, npts = _winding(evaluate, box, hmax, hmin, 20 * max_points, max_seconds=max_seconds)
    count = zeros_b + inside_t + w
    if count < 0:
        raise ConvergenceError("count_roots_right_of: negative count", {"alpha": alpha, "count": count})
    return Count(count, npts, "low-rank", zeros_b, inside_t, w)


def _singular_points(lr, box, bz, known):
    """The zeros and poles ``z_j`` of ``g`` next to the contour, their residues ``R_j`` of
    ``G^{-1} G'`` and orders ``t_j`` (see :func:`_count_lowrank`); both members of a pair."""
    alpha, Xb, Yb = box
    scale = lr.prob.scale()
    half = (Xb - alpha) + 2 * Yb
    margin = 0.1 * half
    # singular points of g next to the contour: the known roots, and the b-zeros right of the
    # leftmost known root (a pole whose neighbouring roots are not known partly cancels them in
    # Y, and removing it alone would undo that) or within 1e-3 of the box size of the contour
    kn, floor = [], np.inf
    for r in known:
        lam, m = (r.value, r.multiplicity) if isinstance(r, Root) else (complex(r), 1)
        if lam.imag >= 0 and lam.real > alpha - margin and lam.imag < Yb + margin and lam.real < Xb + margin:
            kn.append(lam)
            floor = min(floor, lam.real)
    bz = bz[(bz.imag >= 0) & (bz.real < Xb + margin)]
    dist = np.minimum.reduce([np.abs(bz.real - alpha), np.abs(bz.real - Xb), np.abs(bz.imag - Yb)])
    # b-zeros first: a known root that is also one (a mode vanishing on the pinned nodes) is
    # represented by the b-zero, so that inside/outside is decided on the same number
    cand = list(bz[(bz.real >= floor - 1e-9 * scale) | (dist <= 1e-3 * half)]) + kn
    zj, _ = _cluster_points(np.array(cand, dtype=complex), 1e-8 * scale)
    R, t = np.zeros((0, lr.m, lr.m), complex), np.zeros(0)
    if zj.size:
        eps = 1e-7 * scale * np.exp(0.25j * np.pi)
        R = eps * lr.g(zj + eps)[1]
        tj = np.trace(R, axis1=1, axis2=2)
        t = np.round(tj.real)
        keep = np.isfinite(tj) & (t != 0) & (np.abs(tj - t) < 0.1)
        zj, R, t = zj[keep], R[keep], t[keep]
        cz = zj.imag != 0
        zj, R, t = (np.concatenate([zj, zj[cz].conj()]), np.concatenate([R, R[cz].conj()]),
                    np.concatenate([t, t[cz]]))
    return zj, R, t


def _sampler(lr, zj, R, t, hmax, hmin):
    """``evaluate(z)`` for :func:`_winding`: the phase of ``g_d`` and a safe step at a batch of
    points, in chunks of bounded memory."""
    scale = lr.prob.scale()
    chunk = max(1, int(4e6 // (max(lr.m, 1) * lr.prob.n)))  # bounded memory per batch

    def evaluate(z):
        if z.size > chunk:
            parts = [evaluate(z[i:i + chunk]) for i in range(0, z.size, chunk)]
            return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])
        _run.tick(z.size)  # m x m determinants: one evaluation each
        if zj.size:  # a sample on a divided-out point: g_d is smooth there, sample next to it
            close = np.min(np.abs(z[:, None] - zj[None, :]), axis=1) <= 1e-10 * scale
            z = np.where(close, z + 1e-9j * scale, z)
        ang, Y = lr.g(z)
        if zj.size:
            d = z[:, None] - zj[None, :]
            Y = Y - np.tensordot(1.0 / d, R, axes=(1, 0))
            ang = ang - np.sum(t[None, :] * np.angle(d), axis=1)
        with np.errstate(over="ignore", invalid="ignore"):
            speed = np.abs(np.trace(Y, axis1=1, axis2=2)) + np.sqrt(np.sum(np.abs(Y) ** 2, axis=(1, 2)))
        speed = np.where(np.isfinite(speed), speed, np.inf)
        with np.errstate(divide="ignore"):
            h = np.where(speed > 0, (np.pi / 6) / speed, hmax)
        return ang, np.clip(h, hmin, hmax)

    return evaluate


_EIGH_CACHE = {}


def _eigh_cached(M):
    """``numpy.linalg.eigh`` of a symmetric matrix, remembered for the last few matrices: the
    decomposition depends on the graph alone, so sweeps over ``c``, ``tau_r`` and ``tau_p`` (and
    repeated calls) reuse it.  Keyed by the bytes of the matrix, so equal matrices hit."""
    M = np.ascontiguousarray(M, dtype=float)
    key = (M.shape, hash(M.tobytes()))
    hit = _EIGH_CACHE.get(key)
    if hit is not None and np.array_equal(hit[0], M):
        return hit[1], hit[2]
    ev, U = np.linalg.eigh(M)
    ev.setflags(write=False)
    U.setflags(write=False)
    if len(_EIGH_CACHE) >= 4:
        _EIGH_CACHE.pop(next(iter(_EIGH_CACHE)))
    _EIGH_CACHE[key] = (M, ev, U)
    return ev, U


def _merge_close(x, tol):
    """Sorted distinct values of the real array ``x`` up to ``tol``, with their counts."""
    x = np.sort(np.asarray(x, dtype=float))
    if not x.size:
        return x, np.zeros(0, dtype=int)
    starts = np.concatenate([[0], np.flatnonzero(np.diff(x) > tol) + 1])
    counts = np.diff(np.concatenate([starts, [x.size]]))
    return x[starts], counts


def _cluster_points(z, tol):
    """Merge complex points closer than ``tol``: representatives and counts."""
    reps, counts = [], []
    for v in z:
        for i, r in enumerate(reps):
            if abs(v - r) <= tol:
                counts[i] += 1
                break
        else:
            reps.append(v)
            counts.append(1)
    return np.array(reps, dtype=complex), np.array(counts, dtype=int)
