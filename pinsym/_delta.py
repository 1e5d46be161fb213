"""The characteristic-matrix kit: ``Delta(lam)``, its derivatives, factorisation, null vectors
and backward error, in one place for every engine, margin, chart and criterion.

The characteristic matrix of eq. (pintransdelayM) of the paper is

    Delta(lam) = lam I + K - A exp(-lam tau_r) + c D exp(-lam tau_p),

eq. (chpintransdelay), with ``K = diag(k)`` the in-degrees, ``A`` the (weighted) adjacency
matrix and ``D = diag(d)`` the pinned nodes.  :class:`CharacteristicMatrix` holds these arrays
once, in the storage best for factorising ``Delta`` (scipy.sparse CSC with a fixed pattern
when ``A`` is sparse enough, dense otherwise), and is built from a
:class:`~pinsym.model.PinnedNetwork` or from raw arrays (e.g. the reduced system
``lam I + K_2 - A_22 e^{-lam tau_r}`` of Proposition 5).

==========================================  ====================================================
:meth:`CharacteristicMatrix.from_network`   the kit of a network
:meth:`CharacteristicMatrix.from_arrays`    the kit of raw ``(k, A, d, c, tau_r, tau_p)``
:meth:`~CharacteristicMatrix.with_delays`   the same arrays at other delays (no copying)
:meth:`~CharacteristicMatrix.matrix`        ``Delta(lam)``
:meth:`~CharacteristicMatrix.d_lam`         ``Delta'(lam) x`` (or ``Delta'(lam)^H x``)
:meth:`~CharacteristicMatrix.d_delay`       ``(d Delta / d tau) x`` for ``tau_r`` or ``tau_p``
:meth:`~CharacteristicMatrix.factor`        LU of ``Delta(lam)`` (:class:`LU`)
:meth:`~CharacteristicMatrix.null_spaces`   right and left null bases at a root
:meth:`~CharacteristicMatrix.null_vectors`  one right and one left null vector
:meth:`~CharacteristicMatrix.backward_error` the normwise backward error of ``(lam, v)``
:meth:`~CharacteristicMatrix.bound`         Gershgorin radius of the roots right of ``alpha``
:meth:`~CharacteristicMatrix.box`           the numerical-range box of those roots
:class:`LU`                                 one LU wrapper (dense or sparse): solves, ``det``
==========================================  ====================================================

Examples
--------
>>> import numpy as np
>>> from pinsym.model import PinnedNetwork
>>> net = PinnedNetwork(np.array([[1., -1.], [-1., 1.]]), pinned=[0], c=2.0)
>>> kit = CharacteristicMatrix.from_network(net)
>>> kit.matrix(0.0).real.tolist()
[[3.0, -1.0], [-1.0, 1.0]]
>>> lam = complex(-2 + np.sqrt(2))              # a root: eig(-(L + cD))
>>> v, w = kit.null_vectors(lam)
>>> kit.backward_error(lam, v) < 1e-15
True
"""

from __future__ import annotations

import copy

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import _run
from .errors import ConvergenceError

__all__ = ["CharacteristicMatrix", "LU", "Iterative", "SPARSE_MIN_N", "SPARSE_MAX_DENSITY", "ITERATIVE_MIN_N",
           "ITERATIVE_MIN_DEGREE"]

#: dense networks at least this large and at most this dense are factorised as sparse
SPARSE_MIN_N = 40
SPARSE_MAX_DENSITY = 0.1

#: a sparse network of at most SPARSE_FILL_MAX_N nodes whose LU factors fill more than this
#: fraction of ``n^2`` (random graphs of mean degree 10 or more: 0.30-0.72) is factorised as
#: dense instead: SuperLU on such a fill is slower than LAPACK on the full matrix (E-R, mean
#: degree 10, n = 200: 3.8 ms against 1.4 ms; mean degree 30, n = 500: 46 ms against 14 ms),
#: while sparse graphs of mean degree 3.4 (fill 0.04-0.08) or grids (0.05) keep SuperLU
#: (n = 960: 10 ms against 127 ms).  The fill is that of one factorisation at a fixed point.
SPARSE_MAX_FILL = 0.25
SPARSE_FILL_MAX_N = 3000

_EPS = np.finfo(float).eps
_TINY = np.finfo(float).tiny


def _times(A, z):
    """``A @ z`` for a real ``A`` (dense or sparse) and a real or complex ``z``; a dense ``A`` is
    not converted to complex (numpy would copy it on every product)."""
    z = np.asarray(z)
    if sp.issparse(A) or not np.iscomplexobj(z):
        return A @ z
    zc = np.ascontiguousarray(z)
    flat = zc.reshape(zc.shape[0], -1)
    return (A @ flat.view(float).reshape(flat.shape[0], -1)).view(complex).reshape(zc.shape)


#: the blocked ``sytrf``'s workspace per (size, type), from LAPACK's query
_SYTRF_LWORK = {}
_ZSYTRF = []


def _zsytrf_nogil():
    """``f(M, lwork) -> (ipiv, info)``: LAPACK's ``zsytrf`` (lower) on the Fortran-ordered complex
    ``M`` in place, called through ``ctypes`` from the function pointer that
    :mod:`scipy.linalg.cython_lapack` exports, so that it runs without the GIL (scipy's f2py
    wrapper of ``sytrf`` keeps it, unlike ``getrf``'s: two contour samples in threads then
    factorised one after the other, 46 ms a factorisation at n = 1000 against 30 ms so);
    ``None`` where that pointer is not available."""
    if not _ZSYTRF:
        f = None
        try:
            import ctypes

            from scipy.linalg import cython_lapack

            cap = cython_lapack.__pyx_capi__["zsytrf"]
            api = ctypes.pythonapi
            api.PyCapsule_GetName.restype = ctypes.c_char_p
            api.PyCapsule_GetName.argtypes = [ctypes.py_object]
            api.PyCapsule_GetPointer.restype = ctypes.c_void_p
            api.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
            name = api.PyCapsule_GetName(cap)
            # void zsytrf(char *uplo, int *n, z *a, int *lda, int *ipiv, z *work, int *lwork, int *info)
            if name is not None and name.startswith(b"void (char *, int *,") and ctypes.sizeof(ctypes.c_int) == 4:
                P = ctypes.POINTER(ctypes.c_int)
                c_fn = ctypes.CFUNCTYPE(None, ctypes.c_char_p, P, ctypes.c_void_p, P, ctypes.c_void_p,
                                        ctypes.c_void_p, P, P)(api.PyCapsule_GetPointer(cap, name))

                def call(M, lwork):
                    n = M.shape[0]
                    ipiv = np.zeros(n, dtype=np.intc)
                    work = np.empty(lwork, dtype=np.complex128)
                    nn, lda, lw, info = (ctypes.c_int(n), ctypes.c_int(max(M.strides[1] // 16, 1)),
                                         ctypes.c_int(lwork), ctypes.c_int(0))
                    c_fn(b"L", ctypes.byref(nn), M.ctypes.data, ctypes.byref(lda), ipiv.ctypes.data,
                         work.ctypes.data, ctypes.byref(lw), ctypes.byref(info))
                    return ipiv, info.value

                f = call
        except Exception:  # (no cython_lapack capsule: scipy's wrapper, with the GIL)
            f = None
        _ZSYTRF.append(f)
    return _ZSYTRF[0]


class LU:
    """LU factorisation of one ``Delta(lam)``, dense (LAPACK) or sparse (SuperLU).

    The sparse factorisation uses the symmetric minimum-degree ordering of ``A + A^T`` (the
    pattern of ``A + I`` is that of a graph) with diagonal pivots preferred, as ``Delta`` is
    diagonally dominant away from its roots.  ``singular`` is True when a pivot is exactly
    zero (``Delta`` exactly singular: ``lam`` is a root); the solves then return NaN.
    ``count``: whether the factorisation counts against the engine call's budget;
    ``overwrite``: a dense ``M`` may be overwritten by its factors (a matrix built for it);
    ``symmetric``: a dense ``M`` is complex symmetric (``M^T = M``: ``Delta`` of an undirected
    network), factorised as ``P L D L^T P^T`` by LAPACK's ``sytrf`` (Bunch-Kaufman pivoting,
    ``D`` with 1 x 1 and 2 x 2 blocks, ``det M = det D``): half the flops of ``getrf``, 43 ms
    against 76 ms at n = 1000 on one thread (with the blocked code's workspace: at ``sytrf``'s
    default of ``n`` it is unblocked and slower than ``getrf``).
    """

    def __init__(self, M, count=True, overwrite=False, symmetric=False):
        if count:
            _run.tick()  # one evaluation of the engine call's budget
        self.sparse = sp.issparse(M)
        self.symmetric = bool(symmetric) and not self.sparse
        if self.symmetric:
            self._sytrf(M, overwrite)
            return
        if self.sparse:
            try:
                self._f = spla.splu(sp.csc_matrix(M), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1,
                                    options={"SymmetricMode": True})
                self.singular = False
            except RuntimeError:  # exactly singular
                self._f = None
                self.singular = True
            return
        # LAPACK's getrf itself, not lu_factor: an exactly singular Delta is reported by
        # `singular`, with no LinAlgWarning to silence (warnings.catch_warnings is not thread-safe:
        # with contour samples and ensembles in threads it let the warning through, and could
        # leave the caller's warning filters changed)
        getrf, = sla.get_lapack_funcs(("getrf",), (M,))
        self._lu, self._piv, info = getrf(M, overwrite_a=overwrite)
        if info < 0:
            raise ValueError(f"LU: illegal value in argument {-info} of getrf")
        self._udiag = np.diagonal(self._lu)
        self.singular = not np.all(self._udiag != 0)

    def _sytrf(self, M, overwrite):
        """The symmetric factorisation ``P L D L^T P^T`` (lower storage) and the determinants of
        the blocks of ``D``."""
        M = np.asarray(M)
        sytrf, = sla.get_lapack_funcs(("sytrf",), (M,))
        n = M.shape[0]
        lwork = _SYTRF_LWORK.get((n, M.dtype.char))
        if lwork is None:
            query, = sla.get_lapack_funcs(("sytrf_lwork",), (M,))
            lwork = max(int(np.real(query(n, lower=1)[0])), 64 * n, 1)
            _SYTRF_LWORK[(n, M.dtype.char)] = lwork
        nogil = _zsytrf_nogil() if M.dtype == np.complex128 and n > 0 else None
        if nogil is not None:
            if not (overwrite and M.flags.f_contiguous and M.flags.writeable):
                M = np.array(M, order="F", dtype=np.complex128)
            self._lu, self._piv, info = M, *nogil(M, lwork)
        else:
            self._lu, self._piv, info = sytrf(M, lower=1, lwork=lwork, overwrite_a=overwrite)
        if info < 0:
            raise ValueError(f"LU: illegal value in argument {-info} of sytrf")
        d = np.diagonal(self._lu).copy()
        starts = np.flatnonzero(self._piv < 0)[::2]  # 2 x 2 blocks: IPIV(j) = IPIV(j + 1) < 0, in order
        one = np.ones(n, dtype=bool)
        one[starts] = one[starts + 1] = False
        off = self._lu[starts + 1, starts]
        self._blocks = np.concatenate([d[one], d[starts] * d[starts + 1] - off * off])
        self.singular = not np.all(self._blocks != 0)

    def solve(self, b):
        """``Delta(lam)^{-1} b`` (``b`` a vector or a block of columns)."""
        if self.sparse:
            if self._f is None:
                return np.full(np.shape(b), np.nan, dtype=complex)
            return self._f.solve(np.asarray(b, dtype=complex))
        if self.symmetric:
            return self._sytrs(b)
        return sla.lu_solve((self._lu, self._piv), b, check_finite=False)

    def _sytrs(self, b):
        b = np.asarray(b)
        if self.singular:
            return np.full(b.shape, np.nan, dtype=complex)
        sytrs, = sla.get_lapack_funcs(("sytrs",), (self._lu,))
        x, info = sytrs(self._lu, self._piv, np.asarray(b, dtype=self._lu.dtype).reshape(b.shape[0], -1), lower=1)
        if info < 0:
            raise ValueError(f"LU: illegal value in argument {-info} of sytrs")
        return x.reshape(b.shape)

    def solve_H(self, b):
        """``Delta(lam)^{-H} b``."""
        if self.sparse:
            if self._f is None:
                return np.full(np.shape(b), np.nan, dtype=complex)
            return self._f.solve(np.asarray(b, dtype=complex), trans="H")
        if self.symmetric:  # M^H = conj(M) for M^T = M
            return np.conj(self._sytrs(np.conj(b)))
        return sla.lu_solve((self._lu, self._piv), b, trans=2, check_finite=False)

    def phase_logabs(self, cache=None):
        """``arg det`` (mod 2 pi) and ``log |det|``; ``cache`` (a dict) keeps permutation parities."""
        if self.symmetric:  # det P L D L^T P^T = det D
            with np.errstate(divide="ignore"):
                return np.angle(self._blocks).sum(), np.log(np.abs(self._blocks)).sum()
        if self.sparse:
            if self._f is None:
                return 0.0, -np.inf
            u = self._f.U.diagonal()
            par = _perm_parity(self._f.perm_r, cache) + _perm_parity(self._f.perm_c, cache)
            return np.angle(u).sum() + np.pi * par, np.log(np.abs(u)).sum()
        swaps = np.count_nonzero(self._piv != np.arange(self._piv.size))
        return (np.angle(self._udiag).sum() + np.pi * swaps, np.log(np.abs(self._udiag)).sum())


#: sparse networks of at least this many nodes solve ``Delta(sigma) x = b`` in the search's
#: shift-invert and polish by a preconditioned Krylov method (:class:`Iterative`) instead of a
#: sparse LU: the LU of a random graph fills like a dense block (E-R, mean degree 3.4, 30 %
#: pinned: n = 10^4 1.2 s and 334 n entries, n = 3 10^4 41 s and 993 n; n = 10^5 unfinished
#: after 10 min), while Jacobi-preconditioned CG reaches 1e-12 in 62-67 steps (9 ms at 10^4, 30 ms at
#: 3 10^4).  The argument-principle count still needs determinants, i.e. LUs.
ITERATIVE_MIN_N = 15000
#: ... and so do sparse networks of more than SPARSE_FILL_MAX_N nodes with at least this many
#: links per node (nonzeros of A per row): their LU fills like a dense block already (E-R of
#: mean degree 10 at n <= 3000: 0.30-0.72 of n^2; at n = 5000 0.26), and SuperLU on it is
#: slower than the whole Krylov search: E-R, 30 % pinned, n = 5000, the search's dominant root
#: with mean degree 10 in 7.5 s against 21.6 s by LU (the same root to 1e-16), with mean
#: degree 30 in 24.7 s against no answer in 10 min.  Mean degree 3.4 (fill 0.03-0.08) and
#: grids keep the LU and their counts.
ITERATIVE_MIN_DEGREE = 8.0


class Iterative:
    """Krylov solves with one ``Delta(lam)`` (sparse), with :class:`LU`'s ``solve`` / ``solve_H``
    and no determinant.

    Jacobi-preconditioned conjugate gradients when ``Delta`` is real, symmetric and strictly
    diagonally dominant with a positive diagonal (hence positive definite: ``sigma > 0`` real
    on an undirected network, the search's first shift); conjugate-orthogonal CG (van der
    Vorst & Melissen, IEEE Trans. Magn. 26 (1990) 706-708) when it is complex symmetric
    (an undirected network at a complex point); BiCGSTAB (van der Vorst, SIAM J. Sci. Stat.
    Comput. 13 (1992) 631-644) otherwise, and as the fallback of the other two.  Each column
    is iterated to a relative residual ``rtol``; a column that does not get there in
    ``maxiter`` steps raises :class:`~pinsym.errors.ConvergenceError`.  (Written here rather than
    taken from scipy.sparse.linalg: blocks of right-hand sides at once, convergence judged on
    the true residual, and no dependence on the ``tol``/``rtol`` keyword that changed across
    the scipy versions this package allows.)
    """

    sparse = True
    singular = False

    def __init__(self, M, rtol=1e-12, maxiter=5000, count=True):
        if count:
            _run.tick()
        self.M = sp.csr_matrix(M)
        self.MH = self.M.conj().T.tocsr()
        self.rtol, self.maxiter = float(rtol), int(maxiter)
        diag = self.M.diagonal()
        if np.any(diag == 0):
            diag = np.where(diag == 0, 1.0, diag)
        self._dinv = 1.0 / diag
        real = not np.any(self.M.data.imag) if np.iscomplexobj(self.M.data) else True
        self.symmetric = (abs(self.M - self.M.T) > 0).nnz == 0
        off = np.asarray(abs(self.M).sum(axis=1)).ravel() - np.abs(self.M.diagonal())
        self.spd = bool(real and self.symmetric and np.all(diag.real > off))

    def loose(self, rtol):
        """The same solves to the relative residual ``rtol`` (a shallow copy): for iterations
        that correct a residual, such as residual inverse iteration, whose convergence does not
        need exact solves."""
        out = copy.copy(self)
        out.rtol = float(rtol)
        return out

    def solve(self, b):
        """``Delta^{-1} b`` (``b`` a vector or a block of columns)."""
        return self._solve(self.M, self._dinv, b)

    def solve_H(self, b):
        """``Delta^{-H} b``."""
        return self._solve(self.MH, np.conj(self._dinv), b)

    def phase_logabs(self, cache=None):
        raise NotImplementedError("Iterative: no determinant (the count needs an LU)")

    def _solve(self, M, dinv, b):
        b = np.asarray(b, dtype=complex)
        B = b.reshape(b.shape[0], -1)
        if self.spd:
            X, ok = _pcg(M, dinv, B, self.rtol, self.maxiter, conjugate=True)
        elif self.symmetric:
            X, ok = _pcg(M, dinv, B, self.rtol, self.maxiter, conjugate=False)
        else:
            X, ok = np.zeros_like(B), np.zeros(B.shape[1], dtype=bool)
        if not ok.all():
            bad = np.flatnonzero(~ok)
            Y, ok2 = _bicgstab(M, dinv, B[:, bad], self.rtol, self.maxiter)
            X[:, bad] = Y
            if not ok2.all():
                raise ConvergenceError(
                    f"Iterative: the Krylov solve with Delta did not reach a relative residual of "
                    f"{self.rtol:g} in {self.maxiter} steps (n = {M.shape[0]})",
                    {"rtol": self.rtol, "maxiter": self.maxiter})
        return X.reshape(b.shape)


def _pcg(M, dinv, B, rtol, maxiter, conjugate):
    """Jacobi-preconditioned CG (``conjugate``: Hermitian inner products) or COCG (bilinear
    ones, for complex symmetric ``M``) on the columns of ``B`` at once; ``(X, converged)``."""
    dot = (lambda u, v: np.einsum("ij,ij->j", u.conj(), v)) if conjugate else \
        (lambda u, v: np.einsum("ij,ij->j", u, v))
    X = np.zeros_like(B)
    R = B.copy()
    nb = np.linalg.norm(B, axis=0)
    target = rtol * np.where(nb > 0, nb, 1.0)
    Z = dinv[:, None] * R
    P = Z.copy()
    rz = dot(R, Z)
    done = np.linalg.norm(R, axis=0) <= target
    for _ in range(maxiter):
        if done.all():
            break
        Q = M @ P
        pq = dot(P, Q)
        with np.errstate(divide="ignore", invalid="ignore"):
            a = np.where(done | (pq == 0), 0.0, rz / pq)
        X += a * P
        R -= a * Q
        done = done | (np.linalg.norm(R, axis=0) <= target)
        Z = dinv[:, None] * R
        rz_new = dot(R, Z)
        with np.errstate(divide="ignore", invalid="ignore"):
            beta = np.where(done | (rz == 0), 0.0, rz_new / rz)
        if np.any((rz_new == 0) & ~done):
            break  # breakdown
        P = Z + beta * P
        rz = rz_new
    ok = np.linalg.norm(B - M @ X, axis=0) <= 10 * target  # the true residual, not the recursion's
    return X, ok


def _bicgstab(M, dinv, B, rtol, maxiter):
    """Jacobi-preconditioned BiCGSTAB on the columns of ``B`` at once; ``(X, converged)``."""
    def dot(u, v):
        return np.einsum("ij,ij->j", u.conj(), v)
    X = np.zeros_like(B)
    R = B.copy()
    R0 = R.copy()
    nb = np.linalg.norm(B, axis=0)
    target = rtol * np.where(nb > 0, nb, 1.0)
    rho = alpha = omega = np.ones(B.shape[1], dtype=complex)
    V = np.zeros_like(B)
    P = np.zeros_like(B)
    done = np.linalg.norm(R, axis=0) <= target
    with np.errstate(divide="ignore", invalid="ignore"):
        for _ in range(maxiter):
            if done.all():
                break
            rho_new = dot(R0, R)
            beta = np.where(done, 0.0, (rho_new / rho) * (alpha / omega))
            P = R + beta * (P - omega * V)
            Ph = dinv[:, None] * P
            V = M @ Ph
            alpha = np.where(done, 0.0, rho_new / dot(R0, V))
            S = R - alpha * V
            X += alpha * Ph
            sdone = np.linalg.norm(S, axis=0) <= target
            Sh = dinv[:, None] * S
            T = M @ Sh
            tt = dot(T, T)
            omega = np.where(done | sdone | (tt == 0), 0.0, dot(T, S) / tt)
            X += omega * Sh
            R = S - omega * T
            rho = rho_new
            done = done | sdone | (np.linalg.norm(R, axis=0) <= target)
            if not np.all(np.isfinite(X)):
                break
            omega = np.where(omega == 0, 1.0, omega)
    ok = np.isfinite(X).all(axis=0) & (np.linalg.norm(B - M @ X, axis=0) <= 10 * target)
    return X, ok


class CharacteristicMatrix:
    """``Delta(lam) = lam I + diag(k) - A e^{-lam tau_r} + c diag(d) e^{-lam tau_p}``.

    Build it with :meth:`from_network` or :meth:`from_arrays`.

    Attributes
    ----------
    n : int
    k, d : ndarray
        Diagonal of ``K`` (in-degrees) and of ``D`` (1 on pinned nodes), floats.
    c, tau_r, tau_p : float
    A : ndarray or scipy.sparse.csr_matrix
    Aop : ndarray or scipy.sparse.csr_matrix
        ``A`` for products: a CSR copy where ``A`` is stored dense (its LU fills) but at most
        ``SPARSE_MAX_DENSITY`` of it is nonzero, else ``A`` itself.
    sparse : bool
        Whether ``Delta`` is stored and factorised as sparse.
    hermitian : bool
        Whether ``A`` is symmetric.
    rho : float
        Bound of the numerical radius of ``A`` (so of ``|w^H A w|`` for unit ``w``): the
        Collatz-Wielandt bound ``max_i (H x)_i / x_i >= rho(H)`` of ``H = (|A| + |A|^T) / 2``
        at a power iterate ``x > 0`` (:func:`_radius_bound`), at most ``||A||_inf`` if ``A`` is
        symmetric, else ``(||A||_1 + ||A||_inf) / 2``.
    dominance : float or None
        ``s >= 0`` with ``K + s I +- A`` diagonally dominant (``L_ii + s >= sum_j |A_ij|``: 0 up to
        rounding for a Laplacian), so that ``|w^H A w| <= w^H K w + s``; None if no such ``s`` is
        within rounding of 0.
    normA : float
        ``||A||_inf``.
    """

    def __init__(self, k, A, d, c, tau_r, tau_p, *, sparse=None):
        self.k = np.asarray(k, dtype=float).ravel()
        self.n = self.k.size
        self.d = np.asarray(d, dtype=float).ravel()
        self.c, self.tau_r, self.tau_p = float(c), float(tau_r), float(tau_p)
        nnz = A.nnz if sp.issparse(A) else np.count_nonzero(A)
        auto = sparse is None
        if auto:
            sparse = sp.issparse(A) or (self.n >= SPARSE_MIN_N and nnz <= SPARSE_MAX_DENSITY * self.n ** 2)
        self.sparse = bool(sparse)
        if self.sparse:
            self._sparse_layout(A)
            if auto and self.n <= SPARSE_FILL_MAX_N and self._fill() > SPARSE_MAX_FILL:
                self.sparse = False
                A = self.A
        if not self.sparse:
            # Fortran order: Delta(lam) built from it is too, and LAPACK factorises it in place
            self.A = np.asfortranarray(A.toarray() if sp.issparse(A) else A, dtype=float)
            self._AH = self.A.T
        # A for products (A z, A^T z): a sparse copy of a dense-stored A that is sparse (an E-R
        # network of 1000 nodes, mean degree 30, has its LU dense, but 3 % of A is nonzero: the
        # search's 7400 products of A with a state took 1.4 s dense, 0.2 s so)
        if not self.sparse and self.n >= SPARSE_MIN_N and nnz <= SPARSE_MAX_DENSITY * self.n ** 2:
            self.Aop = sp.csr_matrix(self.A)
            self._AHop = self.Aop.T.tocsr()
        else:
            self.Aop, self._AHop = self.A, self._AH
        absA = abs(self.A)
        n1 = float(absA.sum(axis=0).max()) if self.n else 0.0
        rows = np.asarray(absA.sum(axis=1)).ravel()
        self._abs_rows = rows
        self.normA = float(rows.max()) if self.n else 0.0
        if sp.issparse(self.A):
            self.hermitian = (abs(self.A - self.A.T) > 0).nnz == 0
        else:
            self.hermitian = bool(np.array_equal(self.A, self.A.T))
        # |w^H A w| <= numerical radius <= rho((|A| + |A|^T) / 2), bounded from above by Collatz-Wielandt
        self.rho = _radius_bound(absA, self.normA if self.hermitian else 0.5 * (n1 + self.normA))
        # K +- A diagonally dominant up to ``dominance`` (a Laplacian: 0): |w^H A w| <= w^H K w + dominance
        slack = float(np.max(rows - self.k, initial=0.0))
        self.dominance = slack + 1e-9 * self.normA if slack <= 1e-9 * max(self.normA, 1e-300) else None
        self.parity_cache = {}

    def _fill(self):
        """``nnz(L + U) / n^2`` of the sparse LU of ``Delta`` at the fixed point
        ``lam = (1 + i) scale`` (away from the roots)."""
        if self.n < SPARSE_MIN_N:
            return 0.0
        lam = complex(1.0, 1.0) * (1.0 + float(self.k.max()) + self.c)
        F = LU(self.matrix(lam), count=False)
        if F.singular:
            return 0.0
        return (F._f.L.nnz + F._f.U.nnz) / float(self.n) ** 2

    @classmethod
    def from_network(cls, net):
        """The kit of a :class:`~pinsym.model.PinnedNetwork`."""
        return cls(net.degrees, net.A, net.pinned_mask, net.c, net.tau_r, net.tau_p)

    @classmethod
    def from_arrays(cls, k, A, d=None, c=0.0, tau_r=0.0, tau_p=0.0):
        """The kit of raw arrays: ``k`` the diagonal of ``K``, ``A`` dense or sparse, ``d`` the
        diagonal of ``D`` (default: no pinned node)."""
        k = np.asarray(k, dtype=float).ravel()
        d = np.zeros(k.size) if d is None else d
        return cls(k, A, d, c, tau_r, tau_p)

    def fingerprint(self, delays=True):
        """A digest of ``k``, ``A``, ``d``, ``c``, ``tau_r`` and ``tau_p``: equal for equal networks
        (the key of the results kept between calls, :mod:`pinsym.spectrum.memo`).  The arrays
        are hashed on every call (an in-place change of the network gives a new key).
        ``delays=False``: of the delay-free network only (``k``, ``A``, ``d``, ``c``), the key of
        what does not depend on the delays (the modal normaliser's eigenvectors)."""
        import hashlib

        h = hashlib.blake2b(digest_size=20)
        taus = [self.tau_r, self.tau_p] if delays else [np.nan, np.nan]
        h.update(np.array([self.n, self.c] + taus, dtype=float).tobytes())
        h.update(np.ascontiguousarray(self.k).tobytes())
        h.update(np.ascontiguousarray(self.d).tobytes())
        A = self.A
        if sp.issparse(A):
            A = sp.csr_matrix(A)
            A.sort_indices()
            for part in (A.indptr, A.indices, A.data):
                h.update(np.ascontiguousarray(part).tobytes())
        else:
            h.update(b"dense")
            h.update(np.ascontiguousarray(A).tobytes())
        return h.digest()

    def delay_free(self):
        """Whether ``Delta`` has no delay term: both delays zero, or the delayed terms absent
        (``A = 0`` for ``tau_r``; ``c = 0`` or no pinned node for ``tau_p``).  Then its roots are
        the ``n`` eigenvalues of ``-(K - A + cD)`` (a block of a directed network without a
        pinned node, with ``tau_r = 0``)."""
        no_r = self.tau_r == 0.0 or (self.A.nnz == 0 if sp.issparse(self.A) else not np.any(self.A))
        no_p = self.tau_p == 0.0 or self.c == 0.0 or not np.any(self.d)
        return bool(no_r and no_p)

    def with_delays(self, tau_r=None, tau_p=None):
        """The same arrays at other delays (a shallow copy: nothing is recomputed)."""
        out = copy.copy(self)
        if tau_r is not None:
            out.tau_r = float(tau_r)
        if tau_p is not None:
            out.tau_p = float(tau_p)
        return out

    def with_delay(self, parameter, tau):
        """:meth:`with_delays` for one delay by name (``"tau_r"`` or ``"tau_p"``)."""
        return self.with_delays(**{parameter: tau})

    # ---------------------------------------------------------------------- Delta and derivatives
    def exps(self, lam):
        """``(e^{-lam tau_r}, e^{-lam tau_p})``."""
        return np.exp(-lam * self.tau_r), np.exp(-lam * self.tau_p)

    def matrix(self, lam, er=None, ep=None):
        """``Delta(lam)`` (CSC if sparse); ``er``, ``ep`` override the two exponentials."""
        e_r, e_p = self.exps(lam)
        er = e_r if er is None else er
        ep = e_p if ep is None else ep
        diag = lam + self.k + self.c * self.d * ep
        if self.sparse:
            data = (-er) * self._Adata
            data[self._diagpos] += diag[self._dpos_order]  # (a self-loop A_ii: -e_r A_ii there)
            M = self._template.copy()
            M.data = data
            return M
        M = self.A * complex(-er)  # one complex array in one pass
        M[np.diag_indices(self.n)] += diag
        return M

    def d_lam(self, lam, z, adjoint=False):
        """``Delta'(lam) z`` (``Delta'(lam)^H z`` if ``adjoint``); ``z`` a vector or an ``(n, m)`` block.

        ``Delta'(lam) = I + tau_r e^{-lam tau_r} A - c tau_p e^{-lam tau_p} D``.
        """
        er, ep = self.exps(lam)
        diag = 1.0 - self.c * self.tau_p * self.d * ep
        if adjoint:
            diag, er = np.conj(diag), np.conj(er)
        Az = _times(self._AHop if adjoint else self.Aop, z)
        return (self.tau_r * er) * Az + (diag if np.ndim(z) == 1 else diag[:, None]) * z

    def d_delay(self, lam, parameter, z):
        """``(d Delta / d p) z`` for ``parameter`` ``"tau_p"`` (``-c lam e^{-lam tau_p} D z``),
        ``"tau_r"`` (``lam e^{-lam tau_r} A z``) or ``"c"`` (``e^{-lam tau_p} D z``)."""
        er, ep = self.exps(lam)
        if parameter == "c":
            return ep * (self.d * z if np.ndim(z) == 1 else self.d[:, None] * z)
        if parameter == "tau_p":
            dz = self.d * z if np.ndim(z) == 1 else self.d[:, None] * z
            return -self.c * lam * ep * dz
        return lam * er * _times(self.Aop, z)

    def delta0(self, lam, beta):
        """The decoupled nodes ``lam + L_ii + beta + c d_i e^{-lam tau_p}`` (a vector)."""
        return lam + self.k + beta + self.c * self.d * np.exp(-lam * self.tau_p)

    def A_dense(self):
        """``A`` as a dense array."""
        return self.A.toarray() if sp.issparse(self.A) else self.A

    # ---------------------------------------------------------------------- factorisation, vectors
    def factor(self, lam, er=None, ep=None):
        """:class:`LU` of ``Delta(lam)`` (the symmetric factorisation where ``A`` is symmetric)."""
        return LU(self.matrix(lam, er, ep), overwrite=True, symmetric=self.hermitian and not self.sparse)

    @property
    def iterative(self):
        """Whether the search solves with ``Delta`` by :class:`Iterative` (sparse, at least
        :data:`ITERATIVE_MIN_N` nodes, or more than :data:`SPARSE_FILL_MAX_N` with at least
        :data:`ITERATIVE_MIN_DEGREE` links per node)."""
        if not self.sparse:
            return False
        return self.n >= ITERATIVE_MIN_N or (self.n > SPARSE_FILL_MAX_N and self.degree >= ITERATIVE_MIN_DEGREE)

    @property
    def degree(self):
        """Mean number of links per node (nonzeros of ``A`` per row)."""
        A = self.A
        return (A.nnz if sp.issparse(A) else np.count_nonzero(A)) / max(self.n, 1)

    def solver(self, lam, er=None, ep=None):
        """What solves with ``Delta(lam)`` away from a root (the search's shifts): :meth:`factor`,
        or :class:`Iterative` for a large sparse network (:attr:`iterative`)."""
        if self.iterative:
            return Iterative(self.matrix(lam, er, ep))
        return self.factor(lam, er, ep)

    def null_spaces(self, lam, m=1, iters=2):
        """Right and left null bases ``V``, ``W`` (``n x m``, orthonormal columns) of ``Delta(lam)``
        at a root of multiplicity ``m``, by block inverse iteration from a point a rounding-level
        distance off the root (``Delta(lam)`` itself may be exactly singular); ``None`` if the
        iteration breaks down."""
        scale = self.scale()
        mu = lam + 1e-9 * scale * (1 + 0.5j) * max(1.0, abs(lam) / scale)
        F = self.factor(mu)
        if F.singular:
            return None
        rng = np.random.default_rng(4321)
        V = rng.standard_normal((self.n, m)) + 0j
        W = V.copy()
        for _ in range(iters):
            with np.errstate(over="ignore", invalid="ignore"):
                V, W = F.solve(V), F.solve_H(W)
            if not (np.all(np.isfinite(V)) and np.all(np.isfinite(W))):
                return None
            V, W = np.linalg.qr(V)[0], np.linalg.qr(W)[0]
        return V, W

    def null_vectors(self, lam, iters=3, refine=0):
        """Unit right and left null vectors ``(v, w)`` of ``Delta(lam)`` near a simple root
        (:meth:`null_spaces` with ``m = 1``); the exact null vectors of a dense copy if that
        breaks down.

        :meth:`null_spaces` iterates at a point ``1e-9`` (relative) off ``lam``, so the vectors
        are accurate to about ``1e-9``; ``refine`` more steps of inverse iteration at ``lam``
        itself bring them to rounding level (unless ``Delta(lam)`` is exactly singular: then
        ``lam`` is a root and they are kept)."""
        bases = self.null_spaces(lam, 1, iters)
        if bases is None:
            M = self.matrix(lam)
            Md = M.toarray() if sp.issparse(M) else M
            U, _, Vh = np.linalg.svd(Md)
            return Vh[-1].conj().astype(complex), U[:, -1].astype(complex)
        v, w = bases[0][:, 0], bases[1][:, 0]
        F = self.factor(lam) if refine else None
        for _ in range(refine if F is not None and not F.singular else 0):
            with np.errstate(over="ignore", invalid="ignore"):
                x, y = F.solve(v), F.solve_H(w)
            if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
                break
            v, w = x / np.linalg.norm(x), y / np.linalg.norm(y)
        return v, w

    def backward_error(self, lam, v):
        """Normwise backward error of the approximate eigenpair ``(lam, v)``,

            ||Delta(lam) v||_inf / ((|lam| + ||K||_inf + |e^{-lam tau_r}| ||A||_inf
                                     + c |e^{-lam tau_p}| ||D||_inf) ||v||_inf)

        (Tisseur, Linear Algebra Appl. 309 (2000) 339-361, with infinity norms): the smallest
        relative perturbation of the coefficient matrices that makes ``(lam, v)`` exact, up to a
        factor ``n``.  Of order machine epsilon at a converged root.
        """
        er, ep = self.exps(lam)
        dmax = float(self.d.max()) if self.n else 0.0
        scale = abs(lam) + float(self.k.max()) + abs(er) * self.normA + self.c * abs(ep) * dmax
        r = np.abs(self.matrix(lam) @ v).max() / max(np.abs(v).max(), _TINY)
        return float(r / max(scale, _TINY))

    def root_error(self, lam, v, w):
        """First-order forward-error estimate of a computed simple root ``lam`` with right and
        left null vectors ``v``, ``w``: ``kappa * eta * s``, the backward error ``eta``
        (:meth:`backward_error`, at least machine epsilon) times the coefficient size
        ``s = |lam| + ||K|| + |e^{-lam tau_r}| ||A|| + c |e^{-lam tau_p}|`` times the condition
        number ``kappa = ||v|| ||w|| / |w^H Delta'(lam) v|`` (Tisseur 2000).  Infinite at a
        multiple root that is not semisimple (``w^H Delta' v = 0``)."""
        er, ep = self.exps(lam)
        dmax = float(self.d.max()) if self.n else 0.0
        s = abs(lam) + float(self.k.max()) + abs(er) * self.normA + self.c * abs(ep) * dmax
        den = abs(np.vdot(w, self.d_lam(lam, v)))
        if not den > 0:
            return np.inf
        kappa = np.linalg.norm(v) * np.linalg.norm(w) / den
        return float(kappa * max(self.backward_error(lam, v), _EPS) * s)

    # ---------------------------------------------------------------------- a-priori root region
    @property
    def tau_max(self):
        """The larger delay."""
        return max(self.tau_r, self.tau_p)

    def strong_components(self):
        """``(count, labels)`` of the strongly connected components of the graph of ``A`` (link
        ``j -> i`` where ``A_ij != 0``, self-loops ignored); kept on the kit (the pattern of
        ``A`` does not change with the delays)."""
        if getattr(self, "_scc", None) is None:
            from scipy.sparse.csgraph import connected_components

            S = sp.coo_matrix(self.A)
            off = (S.row != S.col) & (S.data != 0)
            G = sp.csr_matrix((np.ones(int(off.sum())), (S.col[off], S.row[off])), shape=(self.n, self.n))
            self._scc = connected_components(G, directed=True, connection="strong")
        return self._scc

    def zero_root_multiplicity(self):
        """How many times ``lam = 0`` is a root, for every delay: ``Delta(0) = L + cD`` does not
        depend on the delays and is singular exactly when ``c = 0`` or a source strongly connected
        component (one that receives no link from outside) has no pinned node, hypothesis (H).

        For a Laplacian (``k`` the row sums of a nonnegative ``A``) this is read off the graph:
        the number of source components (``c = 0``) or of unpinned ones.  Each contributes one
        null vector; the root is semisimple when ``W^H Delta'(0) V`` is nonsingular, which is
        checked (``ConvergenceError`` otherwise).  For other arrays (a reduced system) it is 0
        unless ``Delta(0)`` is exactly singular, then 1.
        """
        if getattr(self, "_zero_mult", None) is not None:
            return self._zero_mult
        A = self.A
        rows = np.asarray(A.sum(axis=1)).ravel()
        nonnegative = bool((A.data >= 0).all()) if sp.issparse(A) else bool(np.all(A >= 0))
        laplacian = nonnegative and \
            np.allclose(rows, self.k, rtol=1e-12, atol=1e-12 * max(1.0, float(np.max(np.abs(self.k), initial=0))))
        if not laplacian:
            self._zero_mult = int(LU(self.matrix(0.0)).singular) if self.n <= 5000 else 0
            return self._zero_mult
        S = sp.coo_matrix(A)
        off = (S.row != S.col) & (S.data != 0)
        ncomp, labels = self.strong_components()
        incoming = np.zeros(ncomp, dtype=bool)
        src, dst = S.col[off], S.row[off]
        cross = labels[src] != labels[dst]
        incoming[labels[dst[cross]]] = True
        pinned = np.zeros(ncomp, dtype=bool)
        if self.c > 0:
            pinned[labels[self.d > 0]] = True
        m = int(np.count_nonzero(~incoming & ~pinned))
        if m:
            bases = self.null_spaces(0.0, m)
            if bases is not None:
                V, W = bases
                S0 = W.conj().T @ self.d_lam(0.0, V)
                sv = np.linalg.svd(S0, compute_uv=False)
                if sv[-1] <= 1e-8 * max(1.0, sv[0]):
                    raise ConvergenceError("the zero root is defective (W^H Delta'(0) V is singular): "
                                           "its algebraic multiplicity is not known", {"geometric": m})
        self._zero_mult = m
        return m

    def scale(self):
        """``1 + max L_ii + c``: the natural size of the roots, for relative tolerances."""
        return 1.0 + float(self.k.max()) + self.c

    def bound(self, alpha):
        """Gershgorin radius: every root with ``Re lam >= alpha`` has
        ``|lam| <= max_i (|L_ii| + sum_j |A_ij| e^{-alpha tau_r} + c d_i e^{-alpha tau_p})``
        (``L_ii (1 + e^{-alpha tau_r}) + ...`` for a Laplacian)."""
        with np.errstate(over="ignore"):
            pin = np.zeros(self.n)
            on = self.d > 0
            if self.c > 0:
                pin[on] = self.c * self.d[on] * np.exp(-alpha * self.tau_p)
            return float(np.max(np.abs(self.k) + self._abs_rows * np.exp(-alpha * self.tau_r) + pin, initial=0.0))

    def box(self, alpha):
        """``(X, Y)``: every root with ``Re lam >= alpha`` has ``Re lam <= X`` and ``|Im lam| <= Y``.

        A root ``lam = x + i y`` with unit null vector ``w`` satisfies
        ``lam = -kappa - c delta e^{-lam tau_p} + a e^{-lam tau_r}`` with ``kappa = w^H K w`` in
        ``[min L_ii, max L_ii]``, ``delta = w^H D w`` in ``[0, 1]`` and ``a = w^H A w`` in the numerical
        range of ``A`` (real for a symmetric ``A``), ``|a| <=`` :attr:`rho`.  Taking imaginary parts,
        ``|y| <= g(|y|) = c e^{-alpha tau_p} min(1, |y| tau_p) + rho e^{-alpha tau_r} s(|y|)``, with
        ``s = min(1, |y| tau_r)`` if ``A`` is symmetric and 1 otherwise; ``g`` is nondecreasing, so
        the iterates ``Y <- g(Y)`` from ``Y = g(inf)`` stay upper bounds.  Real parts give
        ``x <= -kappa + |a| e^{-alpha tau_r} + c e^{-alpha tau_p} max_{|y| <= Y} max(0, -cos(y tau_p))``,
        maximised over ``kappa`` with ``|a| <= min(rho, kappa + s)`` where ``K +- A`` is diagonally
        dominant up to ``s`` (:attr:`dominance`; a Laplacian: ``K +- A`` positive semidefinite), else
        ``|a| <= rho`` (an E-R network of 1000 nodes and mean degree 10, ``alpha = -0.3``: ``X =``
        1.9 against 25.6 from ``-min L_ii + ||A||_inf e^{-alpha tau_r}``).  Both are capped by the
        Gershgorin radius :meth:`bound`.
        """
        R = self.bound(alpha)
        pinned = self.c > 0 and bool(np.any(self.d))
        with np.errstate(over="ignore"):
            cp = self.c * np.exp(-alpha * self.tau_p) if pinned else 0.0
            ar = self.rho * np.exp(-alpha * self.tau_r)
        if not (np.isfinite(cp) and np.isfinite(ar)):
            return R, R

        def g(y):
            return cp * min(1.0, y * self.tau_p) + ar * (min(1.0, y * self.tau_r) if self.hermitian else 1.0)

        Y = cp + ar
        for _ in range(200):
            Yn = g(Y)
            if Yn >= Y * (1 - 1e-12):
                break
            Y = Yn
        Y = min(Y, R)
        phase_p = Y * self.tau_p
        worst = 0.0 if phase_p <= np.pi / 2 else (-np.cos(phase_p) if phase_p < np.pi else 1.0)
        er = np.exp(-alpha * self.tau_r)
        kmin, kmax = float(self.k.min()), float(self.k.max())
        if self.dominance is None:
            real = -kmin + ar
        else:  # -kappa + min(rho, kappa + s) e^{-alpha tau_r}: piecewise linear, kinked at rho - s
            s = self.dominance
            real = max(-kap + min(self.rho, kap + s) * er
                       for kap in (kmin, kmax, min(max(self.rho - s, kmin), kmax)))
        X = min(R, real + cp * worst)
        return float(X), float(Y)

    # ---------------------------------------------------------------------- internals
    def _sparse_layout(self, A):
        """CSC template of ``Delta`` on the pattern of ``A + I``, so that :meth:`matrix` only
        writes the values."""
        n = self.n
        self.A = sp.csr_matrix(A, dtype=float)
        P = (sp.csc_matrix(self.A) + sp.identity(n, format="csc")).tocsc()
        P.sort_indices()
        rows = P.indices
        cols = np.repeat(np.arange(n), np.diff(P.indptr))
        self._diagpos = np.flatnonzero(rows == cols)
        self._Adata = np.asarray(sp.csc_matrix(self.A)[rows, cols]).ravel().astype(complex)
        self._dpos_order = cols[self._diagpos]
        self._template = sp.csc_matrix((np.zeros(P.nnz, complex), P.indices, P.indptr), shape=(n, n))
        self._AH = self.A.T.tocsr()


def _radius_bound(absA, cap, iterations=100, rtol=1e-3):
    """An upper bound of the numerical radius of ``A`` from ``|A|`` (dense or sparse): the
    Collatz-Wielandt bound ``rho(H) <= max_i (H x)_i / x_i`` (any ``x > 0``; ``H = (|A| + |A|^T)
    / 2`` nonnegative, and ``|w^H A w| <= |w|^T H |w| <= rho(H)``), at the iterates ``x`` of the
    shifted power method ``x <- H x + s x`` (``s`` half the running lower bound ``min_i (H x)_i
    / x_i``: a bipartite graph's ``-rho`` converges away too), until the upper and lower bounds
    agree to ``rtol``; the least upper bound seen, with a margin for rounding, and at most
    ``cap`` (a norm bound).  An E-R network of 1000 nodes and mean degree 10: 11.9 against
    ``||A||_inf = 25``."""
    n = absA.shape[0]
    if n == 0 or cap == 0:
        return float(cap)
    H = 0.5 * (absA + absA.T)
    x = np.ones(n)
    best = float(cap)
    shift = 0.5 * float(np.asarray(H.sum()).ravel()[0]) / n
    for _ in range(iterations):
        y = np.asarray(H @ x).ravel()
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            ratio = y / x
        if not np.all(np.isfinite(ratio)):
            break
        hi, lo = float(ratio.max()), float(ratio.min())
        best = min(best, hi * (1.0 + 1e-10))  # (the sums' rounding, relative, is far below that)
        if hi - lo <= rtol * hi:
            break
        shift = max(shift, 0.5 * lo)
        x = y + shift * x
        x /= x.max()
        if not np.all(x > 0):
            break
    return best


def _perm_parity(p, cache=None):
    """Parity of a permutation, ``(n - #cycles) mod 2``; cycles found by pointer doubling."""
    p = np.asarray(p, dtype=np.intp)
    if cache is not None:
        key = p.tobytes()
        par = cache.get(key)
        if par is None:
            if len(cache) > 64:
                cache.clear()
            par = cache[key] = _perm_parity(p)
        return par
    n = p.size
    low = np.arange(n)
    q = p.copy()
    for _ in range(max(1, int(np.ceil(np.log2(max(n, 2)))))):
        low = np.minimum(low, low[q])
        q = q[q]
    cycles = np.count_nonzero(low == np.arange(n))
    return (n - cycles) % 2
