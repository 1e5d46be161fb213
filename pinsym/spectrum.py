"""Exact rightmost characteristic roots of the delayed pinned network.

The characteristic matrix of eq. (pintransdelayM) is

    Delta(lam) = lam I + K - A exp(-lam tau_r) + c D exp(-lam tau_p),

eq. (chpintransdelay) of the paper.  The roots of ``det Delta`` are found in three
steps that check one another:

1. **Global location.**  Chebyshev collocation of the infinitesimal generator
   (:mod:`pinsym._collocation`), explored by shift-invert Arnoldi: every shift
   ``sigma`` returns *all* collocation eigenvalues in a disc around it, and the
   discs are placed until they cover the region where the wanted roots can lie.
2. **Polish.**  Each candidate is refined by two-sided Rayleigh-functional Newton
   (nonlinear inverse iteration) on the exact ``Delta`` to full double precision.
   The number ``N`` of collocation intervals is doubled until the polished roots
   agree with their collocation estimates (the convergence test).
3. **Certificate.**  The argument principle counts the roots with ``Re lam > alpha``
   in the a-priori box ``|lam| <= max_i (L_ii (1 + e^{-alpha tau_r}) + c d_i e^{-alpha tau_p})``
   (Gershgorin); the count must equal the number of roots found there, so no root
   to the right of the reported ones can have been missed.

Examples
--------
One pinned node alone is ``y' = -c y(t - tau)``, whose roots are ``W_k(-c tau)/tau``:

>>> import numpy as np
>>> from scipy.special import lambertw
>>> from pinsym.model import PinnedNetwork
>>> from pinsym.spectrum import dominant_root
>>> net = PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=1.0)
>>> r = dominant_root(net)
>>> bool(abs(r.value - lambertw(-1.0, 0)) < 1e-13)
True
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ._collocation import Collocation
from .errors import ConvergenceError, ParameterError

__all__ = [
    "Root",
    "characteristic_matrix",
    "rightmost_roots",
    "dominant_root",
    "count_roots_right_of",
    "is_stable",
    "refine",
    "root_bound",
    "VERIFY_MAX_N",
    "CertificateWarning",
    "CertificateTooCostly",
]

_EPS = np.finfo(float).eps


@dataclass(frozen=True)
class Root:
    """A characteristic root.

    Attributes
    ----------
    value : complex
        The root ``lam``.
    residual : float
        Normwise backward error ``||Delta(lam) v|| / ((|lam| + ||K|| + |e^{-lam tau_r}| ||A||
        + c |e^{-lam tau_p}|) ||v||)`` with ``v`` the computed null vector (infinity norms);
        of order machine epsilon when converged.
    multiplicity : int
        Algebraic multiplicity (how many collocation eigenvalues converge to it;
        the total is confirmed by the argument-principle count).
    iterations : int
        Newton iterations used by the polish.
    method : str
        How it was obtained, e.g. ``"collocation+newton"`` or ``"eig"``.
    """

    value: complex
    residual: float
    multiplicity: int = 1
    iterations: int = 0
    method: str = "collocation+newton"

    @property
    def real(self):
        return self.value.real

    @property
    def imag(self):
        return self.value.imag


# =============================================================================== public API
def characteristic_matrix(net, lam):
    """``Delta(lam) = lam I + K - A e^{-lam tau_r} + c D e^{-lam tau_p}``, eq. (chpintransdelay).

    Returns a dense complex ``(n, n)`` array, or a scipy.sparse CSC matrix when ``net.L``
    is sparse.

    >>> import numpy as np
    >>> from pinsym.model import PinnedNetwork
    >>> net = PinnedNetwork(np.array([[1., -1.], [-1., 1.]]), pinned=[0], c=2.0, tau_r=0.0, tau_p=0.0)
    >>> characteristic_matrix(net, 0.0).real.tolist()
    [[3.0, -1.0], [-1.0, 1.0]]
    """
    lam = _as_complex("lam", lam)
    return _Problem(net).matrix(lam)


def root_bound(net, alpha=0.0):
    """A-priori bound ``R``: every root with ``Re lam >= alpha`` has ``|lam| <= R``.

    From Gershgorin's theorem applied to ``Sigma(lam) = -K + A e^{-lam tau_r} - c D e^{-lam tau_p}``,
    of which every root is an eigenvalue:
    ``R = max_i (L_ii (1 + e^{-alpha tau_r}) + c d_i e^{-alpha tau_p})``.
    """
    alpha = _as_real("alpha", alpha)
    return _Problem(net).bound(alpha)


#: ``verify=None`` certifies networks of at most this many nodes: the certificate samples
#: the contour at O(n) points (the phase of ``det Delta`` moves with every nearby root), each
#: a factorisation, so it costs O(n) times the search above a few thousand nodes.
VERIFY_MAX_N = 2000


def rightmost_roots(net, k=6, *, verify=None):
    """The ``k`` rightmost characteristic roots, certified.

    Parameters
    ----------
    net : PinnedNetwork
    k : int
        Number of distinct roots wanted (a conjugate pair counts two; if the ``k``-th
        root has a conjugate partner, the partner is returned too).
    verify : bool or None
        Certify with the argument principle that no root to the right of the last
        one returned was missed.  ``None`` (default) certifies when
        ``net.n <= VERIFY_MAX_N`` and the contour is affordable (otherwise it warns
        with :class:`CertificateWarning`); ``True`` certifies or raises; without a
        certificate the result rests on the collocation search (shift-invert Arnoldi
        discs around the shifts) alone, which can miss roots far up the imaginary axis.

    Returns
    -------
    list of Root
        Sorted by decreasing real part; of a conjugate pair, ``Im > 0`` first.

    Raises
    ------
    ConvergenceError
        If the search cannot reconcile the roots found with the root count.
    """
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ParameterError(f"k: expected an integer >= 1, got {k!r}")
    mode = ("auto" if net.n <= VERIFY_MAX_N else False) if verify is None else ("strict" if verify else False)
    return _Search(_Problem(net)).rightmost(int(k), verify=mode)


def dominant_root(net, *, verify=None):
    """The rightmost characteristic root (of a conjugate pair, the member with ``Im >= 0``).

    With ``verify=True`` the argument principle certifies that no root lies to its
    right; ``None`` (default) does so for ``net.n <= VERIFY_MAX_N`` (see
    :func:`rightmost_roots`).

    >>> import numpy as np
    >>> from pinsym.model import PinnedNetwork
    >>> L = np.array([[1., -1.], [-1., 1.]])
    >>> r = dominant_root(PinnedNetwork(L, pinned=[0], c=1.0))   # no delay: eig(-(L + cD))
    >>> round(r.value.real, 12), r.multiplicity
    (-0.381966011250, 1)
    """
    roots = rightmost_roots(net, 1, verify=verify)
    return max(roots[:2], key=lambda r: (round(r.value.real, 12), r.value.imag))


def count_roots_right_of(net, alpha=0.0):
    """Number of characteristic roots with ``Re lam > alpha``, with multiplicity.

    The argument principle on the box ``[alpha, R] x [-R, R]`` with ``R`` from
    :func:`root_bound`, applied to ``det Delta(lam) / prod_i delta_i(lam)`` where
    ``delta_i(lam) = lam + L_ii + c d_i e^{-lam tau_p}`` are the decoupled nodes (their
    zeros are known in closed form through the Lambert W function), so the phase to
    track varies slowly.  The phase is sampled adaptively (steps of less than pi/4).

    Raises
    ------
    ConvergenceError
        If a root lies on (or within rounding of) the line ``Re lam = alpha``.
    """
    alpha = _as_real("alpha", alpha)
    return _count(_Problem(net), alpha)


def is_stable(net):
    """Whether every characteristic root has ``Re lam < 0``.

    Certified by the argument principle for ``net.n <= VERIFY_MAX_N`` (pass
    ``verify=True`` to :func:`dominant_root` to certify larger networks).  A root on the
    imaginary axis (to within ``1e-12`` relative) counts as not stable.
    """
    r = dominant_root(net)
    return bool(r.value.real < -1e-12 * max(1.0, abs(r.value)))


def refine(net, root, dps=50, *, maxit=50):
    """Refine a root to ``dps`` significant digits with mpmath.

    Two-sided Rayleigh-functional Newton on ``Delta`` in ``dps + 10`` digits of working
    precision; the entries of ``L`` are taken as the exact binary numbers they are.
    Cost is ``O(n^3)`` multiprecision operations per step: meant for checking, for
    networks of up to a few hundred nodes.

    Parameters
    ----------
    net : PinnedNetwork
    root : Root or complex
        Starting value, e.g. from :func:`dominant_root`.
    dps : int
        Decimal digits wanted.

    Returns
    -------
    mpmath.mpc

    >>> import mpmath as mp
    >>> from pinsym.model import PinnedNetwork
    >>> net = PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=1.0)
    >>> with mp.workdps(40):
    ...     z = refine(net, dominant_root(net), dps=40)
    ...     abs(z - mp.lambertw(-1)) < mp.mpf(10) ** -38
    True
    """
    import mpmath as mp

    if isinstance(dps, bool) or not isinstance(dps, (int, np.integer)) or dps < 5:
        raise ParameterError(f"dps: expected an integer >= 5, got {dps!r}")
    lam0 = root.value if isinstance(root, Root) else _as_complex("root", root)
    prob = _Problem(net)
    n = prob.n
    with mp.workdps(int(dps) + 10):
        k = [mp.mpf(float(v)) for v in prob.k]
        d = [mp.mpf(float(v)) for v in prob.d]
        c, tr, tp = mp.mpf(prob.c), mp.mpf(prob.tau_r), mp.mpf(prob.tau_p)
        Acoo = sp.coo_matrix(prob.A)
        Aent = [(int(i), int(j), mp.mpf(float(v))) for i, j, v in zip(Acoo.row, Acoo.col, Acoo.data)]
        lam = mp.mpc(lam0)
        # start vectors from a double-precision null vector
        v0 = _null_vectors(prob, lam0)
        v = mp.matrix([mp.mpc(x) for x in v0[0]])
        w = mp.matrix([mp.mpc(x) for x in v0[1]])
        tol = mp.mpf(10) ** (-int(dps) - 3) * max(1, abs(lam))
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


# =============================================================================== internals
def _as_real(name, x):
    if isinstance(x, (bool, np.bool_)):
        raise ParameterError(f"{name}: expected a real number, got {x!r}")
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: expected a real number, got {x!r}") from None
    if not np.isfinite(v):
        raise ParameterError(f"{name}: expected a finite real number, got {x!r}")
    return v


def _as_complex(name, x):
    if isinstance(x, (bool, np.bool_)):
        raise ParameterError(f"{name}: expected a complex number, got {x!r}")
    try:
        v = complex(x)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: expected a complex number, got {x!r}") from None
    if not np.isfinite(v.real) or not np.isfinite(v.imag):
        raise ParameterError(f"{name}: expected a finite complex number, got {x!r}")
    return v


class _DenseLU:
    def __init__(self, M):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.lu, self.piv = sla.lu_factor(M, check_finite=False)
        self.udiag = np.diagonal(self.lu)
        self.singular = not np.all(self.udiag != 0)

    def solve(self, b):
        return sla.lu_solve((self.lu, self.piv), b, check_finite=False)

    def solve_H(self, b):
        return sla.lu_solve((self.lu, self.piv), b, trans=2, check_finite=False)

    def phase_logabs(self):
        """``arg det`` (mod 2 pi) and ``log |det|``."""
        swaps = np.count_nonzero(self.piv != np.arange(self.piv.size))
        return (np.angle(self.udiag).sum() + np.pi * swaps, np.log(np.abs(self.udiag)).sum())


class _SparseLU:
    def __init__(self, M):
        try:
            # a symmetric fill-reducing ordering (the pattern of A + I is that of a graph)
            # with diagonal pivots preferred: Delta is diagonally dominant off its roots
            self.f = spla.splu(M, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1,
                               options={"SymmetricMode": True})
            self.singular = False
        except RuntimeError:  # exactly singular
            self.f = None
            self.singular = True

    def solve(self, b):
        if self.f is None:
            return np.full(np.shape(b), np.nan, dtype=complex)
        return self.f.solve(np.asarray(b, dtype=complex))

    def solve_H(self, b):
        if self.f is None:
            return np.full(np.shape(b), np.nan, dtype=complex)
        return self.f.solve(np.asarray(b, dtype=complex), trans="H")

    def phase_logabs(self):
        if self.f is None:
            return 0.0, -np.inf
        u = self.f.U.diagonal()
        par = _perm_parity(self.f.perm_r) + _perm_parity(self.f.perm_c)
        return np.angle(u).sum() + np.pi * par, np.log(np.abs(u)).sum()


def _perm_parity(p):
    """Parity of a permutation, ``(n - #cycles) mod 2``; cycles found by pointer doubling."""
    p = np.asarray(p, dtype=np.intp)
    n = p.size
    low = np.arange(n)
    q = p.copy()
    for _ in range(max(1, int(np.ceil(np.log2(max(n, 2)))))):
        low = np.minimum(low, low[q])
        q = q[q]
    cycles = np.count_nonzero(low == np.arange(n))
    return (n - cycles) % 2


#: dense networks at least this large and at most this dense are factorised as sparse
_SPARSE_MIN_N = 40
_SPARSE_MAX_DENSITY = 0.1


class _Problem:
    """Arrays of one network, in the storage best for factorising ``Delta``."""

    def __init__(self, net):
        self.net = net
        self.n = net.n
        self.k = np.asarray(net.degrees, dtype=float)
        self.d = np.asarray(net.pinned_mask, dtype=float)
        self.c, self.tau_r, self.tau_p = net.c, net.tau_r, net.tau_p
        A = net.A
        nnz = A.nnz if sp.issparse(A) else np.count_nonzero(A)
        self.sparse = sp.issparse(A) or (self.n >= _SPARSE_MIN_N and nnz <= _SPARSE_MAX_DENSITY * self.n ** 2)
        if self.sparse:
            self.A = sp.csr_matrix(A)
            P = (sp.csc_matrix(A) + sp.identity(self.n, format="csc")).tocsc()
            P.sort_indices()
            self._pat = P
            rows = P.indices
            cols = np.repeat(np.arange(self.n), np.diff(P.indptr))
            self._diagpos = np.flatnonzero(rows == cols)
            Adata = np.asarray(sp.csc_matrix(A)[rows, cols]).ravel()
            self._Adata = Adata.astype(complex)
            self._dpos_order = cols[self._diagpos]
            self._template = sp.csc_matrix((np.zeros(P.nnz, complex), P.indices, P.indptr), shape=(self.n, self.n))
            self._AH = self.A.T.tocsr()
        else:
            self.A = np.asarray(A, dtype=float)

    def A_dense(self):
        return self.A.toarray() if sp.issparse(self.A) else self.A

    def bound(self, alpha):
        return float(np.max(self.k * (1.0 + np.exp(-alpha * self.tau_r)) + self.c * self.d * np.exp(-alpha * self.tau_p)))

    def _exps(self, lam):
        return np.exp(-lam * self.tau_r), np.exp(-lam * self.tau_p)

    def matrix(self, lam, er=None, ep=None):
        e_r, e_p = self._exps(lam)
        er = e_r if er is None else er
        ep = e_p if ep is None else ep
        diag = lam + self.k + self.c * self.d * ep
        if self.sparse:
            data = (-er) * self._Adata
            data[self._diagpos] = diag[self._dpos_order]
            M = self._template.copy()
            M.data = data
            return M
        M = (-er) * self.A.astype(complex)
        M[np.diag_indices(self.n)] = diag
        return M

    def dmv(self, lam, z):
        """``Delta'(lam) @ z`` (``z`` a vector or an ``(n, m)`` block)."""
        er, ep = self._exps(lam)
        diag = 1.0 - self.c * self.tau_p * self.d * ep
        return (self.tau_r * er) * (self.A @ z) + (diag if z.ndim == 1 else diag[:, None]) * z

    def dmv_H(self, lam, z):
        """``Delta'(lam)^H @ z``."""
        er, ep = self._exps(lam)
        AH = self._AH if self.sparse else self.A.T
        return np.conj(self.tau_r * er) * (AH @ z) + np.conj(1.0 - self.c * self.tau_p * self.d * ep) * z

    def factor(self, lam, er=None, ep=None):
        M = self.matrix(lam, er, ep)
        return _SparseLU(M) if self.sparse else _DenseLU(M)

    def backward_error(self, lam, v):
        """Normwise backward error ``||Delta(lam) v|| / ((|lam| + ||K|| + |e_r| ||A|| + c |e_p|) ||v||)``
        (Tisseur, Linear Algebra Appl. 309 (2000)), with infinity norms ``||K|| = ||A|| = max L_ii``."""
        er, ep = self._exps(lam)
        kmax = float(self.k.max())
        scale = abs(lam) + kmax + abs(er) * kmax + self.c * abs(ep) * float(self.d.max())
        r = np.linalg.norm(self.matrix(lam) @ v) / max(np.linalg.norm(v), np.finfo(float).tiny)
        return float(r / max(scale, np.finfo(float).tiny))

    def scale(self):
        return 1.0 + float(self.k.max()) + self.c

    def delta0(self, lam, beta):
        """Decoupled-node normaliser ``lam + L_ii + beta + c d_i e^{-lam tau_p}``."""
        return lam + self.k + beta + self.c * self.d * np.exp(-lam * self.tau_p)


def _null_vectors(prob, lam, iters=3):
    """Approximate right and left null vectors of ``Delta(lam)`` by inverse iteration."""
    F = prob.factor(lam)
    rng = np.random.default_rng(12345)
    v = rng.standard_normal(prob.n) + 0j
    w = v.copy()
    for _ in range(iters):
        x, y = F.solve(v), F.solve_H(w)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            break
        v, w = x / np.linalg.norm(x), y / np.linalg.norm(y)
    return v, w


def _polish(prob, lam, v=None, w=None, maxit=40):
    """Two-sided Rayleigh-functional Newton.  Returns ``(lam, residual, iterations, converged, v)``."""
    with np.errstate(over="ignore", invalid="ignore"):
        out = _polish_steps(prob, lam, v, w, maxit)
    if not np.isfinite(out[0]):
        return complex(lam), np.inf, out[2], False, out[4]
    return out


def _polish_steps(prob, lam, v, w, maxit):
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
        x = F.solve(prob.dmv(lam, v))
        y = F.solve_H(prob.dmv_H(lam, w))
        if F.singular or not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))) \
                or np.linalg.norm(x) == 0 or np.linalg.norm(y) == 0:
            converged = True  # Delta(lam) singular to working precision: lam is a root
            break
        v, w = x / np.linalg.norm(x), y / np.linalg.norm(y)
        M = prob.matrix(lam)
        num = np.vdot(w, M @ v)
        den = np.vdot(w, prob.dmv(lam, v))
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
    return complex(lam), prob.backward_error(lam, v), it, converged, v


#: from this size on, roots are polished by residual inverse iteration with the one
#: factorisation of the Arnoldi shift instead of a new factorisation per Newton step
_RII_MIN_N = 3000


def _polish_rii(prob, lam, v, F, maxit=60):
    """Residual inverse iteration (Neumaier, SIAM J. Numer. Anal. 22 (1985) 914-923).

    ``F`` factorises a fixed matrix near ``Delta(lam)`` (the shift's); each step solves the
    scalar two-sided Rayleigh equation ``w^H Delta(mu) v = 0`` by Newton and corrects
    ``v <- v - F^{-1} Delta(mu) v`` (and ``w`` likewise with ``F^{-H}``).  Linear
    convergence, at a rate proportional to the distance of the shift to the root.
    Returns ``(lam, residual, iterations, converged, v)`` like :func:`_polish`."""
    v = np.asarray(v, dtype=complex)
    v = v / np.linalg.norm(v)
    w = v.conj()
    scale = prob.scale()
    converged = False
    it = 0
    for it in range(1, maxit + 1):
        mu = lam
        for _ in range(4):  # scalar Newton on w^H Delta(mu) v = 0
            g = np.vdot(w, prob.matrix(mu) @ v)
            dg = np.vdot(w, prob.dmv(mu, v))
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
    return complex(lam), prob.backward_error(lam, v), it, converged, v


# ------------------------------------------------------------------------------ counting
def _scalar_zeros(kk, c, tp, alpha_low, im_max=np.inf):
    """Zeros of ``lam + kk + c e^{-lam tp}`` with ``Re lam > alpha_low`` and ``|Im lam| <= im_max``
    (Lambert W branches; branch ``j`` has ``|Im W_j| >= (2|j| - 2) pi``)."""
    if c == 0.0 or tp * (abs(kk) + c) <= 1e-12:
        # no delay, or a negligible one: one zero near -(kk + c), the others at Re ~ log(c tp) / tp
        z = -(kk + c)
        return np.array([z + 0j]) if z > alpha_low else np.zeros(0, complex)
    from scipy.special import lambertw

    arg = -c * tp * np.exp(kk * tp)
    out = []
    j = 0
    while True:
        for b in ([0] if j == 0 else [j, -j]):
            z = -kk + complex(lambertw(arg, b)) / tp
            if z.real > alpha_low:
                out.append(z)
        j += 1
        # |W_j| >= (2|j| - 2) pi for |j| >= 2, hence Re W_j <= log|arg| - log((2|j| - 2) pi)
        if j >= 2 and -kk + (np.log(abs(arg)) - np.log((2 * j - 2) * np.pi)) / tp < alpha_low:
            break
        if j >= 2 and (2 * j - 2) * np.pi / tp > im_max:
            break
    out = [z for z in out if abs(z.imag) <= im_max]
    return np.array(out, dtype=complex)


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


class CertificateTooCostly(ConvergenceError):
    """The argument-principle certificate would need more contour samples than allowed."""


class CertificateWarning(UserWarning):
    """Roots returned without the argument-principle certificate (see the message)."""


class _DiagonalNormaliser:
    """``prod_i delta_i(lam)``, ``delta_i = lam + L_ii + beta + c d_i e^{-lam tau_p}``: the decoupled
    nodes, zeros known through the Lambert W function.  Works at any size."""

    def __init__(self, prob, alpha, hmax, Rb):
        scale = prob.scale()
        best = None
        for beta in np.array([0.0, 0.031, 0.067, 0.13, 0.21, 0.34, 0.55]) * scale:
            zs = _normaliser_zeros(prob, alpha - min(2 * hmax, 0.5 * scale), beta, Rb + 2 * hmax)
            near = zs[np.abs(zs.imag) <= Rb]
            dist = np.min(np.abs(near.real - alpha)) if near.size else np.inf
            if best is None or dist > best[0]:
                best = (dist, beta, zs)
            if dist >= 0.02 * scale:
                break
        _, self.beta, zs = best
        self.zero_count = int(np.count_nonzero(zs.real > alpha))
        zs = zs[np.abs(zs.imag) <= Rb + 2 * hmax]
        self.zeros, self.mult = (np.unique(zs, return_counts=True) if zs.size else (zs, np.zeros(0)))
        self.prob = prob

    def __call__(self, lam, probes, F):
        """Phase of the normaliser, and its logarithmic derivative applied to ``probes``."""
        p = self.prob
        d0 = p.delta0(lam, self.beta)
        ratio = (1.0 - p.c * p.tau_p * p.d * np.exp(-lam * p.tau_p)) / d0
        return np.angle(d0).sum(), ratio[:, None] * probes

    def speed(self, lam, hmin):
        if not self.zeros.size:
            return 0.0
        return float(np.sum(self.mult / np.maximum(np.abs(self.zeros - lam), hmin))
                     + np.sum(self.mult / np.maximum(np.abs(self.zeros.conj() - lam), hmin)))


class _DelayFreeNormaliser:
    """``det(lam I + L + c D + beta I)``: the same network without delays, whose zeros are the
    eigenvalues of ``-(L + c D) - beta`` (a dense eigenvalue problem, done once).  For
    moderate delays it cancels the bulk of the roots near the real axis, so the phase of
    ``det Delta / det N`` varies slowly and the contour needs few points."""

    def __init__(self, prob, alpha, Rb):
        scale = prob.scale()
        L = np.diag(prob.k) - prob.A_dense() + np.diag(prob.c * prob.d)
        sym = np.array_equal(L, L.T)
        if sym and (not prob.sparse or prob.n <= 500):  # N = Q (lam + beta + Lambda) Q^T: O(n), O(n^2) per point
            ev, self._Q = np.linalg.eigh(L)
            ev = ev.astype(complex)
        elif sym:  # sparse storage: factorise N per point (cheap), eigenvalues only for the count
            ev, self._Q = np.linalg.eigvalsh(L).astype(complex), None
        else:
            ev, self._Q = np.linalg.eigvals(L).astype(complex), None
        best = None
        for beta in np.array([0.0, 0.031, 0.067, 0.13, 0.21, 0.34, 0.55]) * scale:
            z = -ev - beta
            near = z[np.abs(z.imag) <= Rb]
            dist = np.min(np.abs(near.real - alpha)) if near.size else np.inf
            if best is None or dist > best[0]:
                best = (dist, beta)
            if dist >= 0.02 * scale:
                break
        self.beta = best[1]
        self.zero_count = int(np.count_nonzero((-ev - self.beta).real > alpha))
        self.prob = prob
        self._ev = ev
        self._M = L + self.beta * np.eye(prob.n)
        if prob.sparse:
            self._M = sp.csc_matrix(self._M)

    def __call__(self, lam, probes, F):
        if self._Q is not None:
            d = lam + self.beta + self._ev
            if np.any(d == 0):
                raise ConvergenceError("count_roots_right_of: the delay-free normaliser is singular on the "
                                       "contour", {"lam": lam})
            return np.angle(d).sum(), self._Q @ ((self._Q.T @ probes) / d[:, None])
        M = self._M + lam * (sp.identity(self.prob.n, format="csc") if sp.issparse(self._M) else np.eye(self.prob.n))
        G = _SparseLU(sp.csc_matrix(M)) if sp.issparse(M) else _DenseLU(M)
        if G.singular:
            raise ConvergenceError("count_roots_right_of: the delay-free normaliser is singular on the contour",
                                   {"lam": lam})
        return G.phase_logabs()[0], G.solve(probes)

    def speed(self, lam, hmin):
        return 0.0


def _count(prob, alpha, *, known=(), max_points=50000, normaliser="auto"):
    """Argument-principle count of roots with ``Re lam > alpha`` (see count_roots_right_of).

    ``known`` are points (e.g. roots already found) near which the contour is sampled
    finely, at steps below half the distance to them.  ``normaliser`` is ``"diagonal"``,
    ``"delay-free"`` or ``"auto"`` (delay-free up to VERIFY_MAX_N nodes).
    """
    R = prob.bound(alpha)
    if alpha >= R:
        return 0
    scale = prob.scale()
    Rb = R * (1 + 1e-3) + 1e-9 * scale
    hmax = Rb / 12.0
    hmin = 1e-9 * scale
    if normaliser == "auto":
        normaliser = "delay-free" if prob.n <= VERIFY_MAX_N else "diagonal"
    norm = (_DelayFreeNormaliser(prob, alpha, Rb) if normaliser == "delay-free"
            else _DiagonalNormaliser(prob, alpha, hmax, Rb))
    zcount = norm.zero_count

    # Step control.  f = det Delta / N has f'/f = tr Y, Y = Delta^{-1} Delta' - N^{-1} N', and its
    # phase moves along the contour at |Im tr Y|.  Hutchinson estimates of |tr Y| and ||Y||_F
    # from four Rademacher probes (E z^H Y z = tr Y, E ||Y z||^2 = ||Y||_F^2); their sum bounds
    # the phase speed both when a few roots are near (||Y||_F ~ 1/distance) and when many far
    # ones add up (|tr Y|).  The step is kept below (pi/6) / speed, and a phase increment above
    # pi/4 between two samples is bisected.
    rng = np.random.default_rng(99)
    probes = rng.choice([-1.0, 1.0], size=(prob.n, 4)).astype(complex)
    extra = np.asarray(known, dtype=complex).ravel()
    extra = np.concatenate([extra, extra.conj()])

    def phase(lam):
        """Phase of f at lam (mod 2 pi) and a safe step from lam."""
        F = prob.factor(lam)
        if F.singular:
            raise ConvergenceError(
                f"count_roots_right_of: a characteristic root lies on the contour at lam = {lam:.6g} "
                f"(alpha = {alpha!r}); choose another alpha", {"alpha": alpha, "lam": lam})
        ph, _ = F.phase_logabs()
        nph, nprobe = norm(lam, probes, F)
        with np.errstate(over="ignore", invalid="ignore"):  # huge near a root: a tiny step
            Y = F.solve(prob.dmv(lam, probes)) - nprobe
            fro = np.sqrt(np.mean(np.sum(np.abs(Y) ** 2, axis=0)))
            tr = abs(np.mean(np.sum(probes.conj() * Y, axis=0)))
        speed = fro + tr if np.isfinite(fro) else np.inf
        speed += norm.speed(lam, hmin)
        if extra.size:
            speed = max(speed, float(np.max(1.0 / np.maximum(np.abs(extra - lam), hmin))))
        h = (np.pi / 6) / speed if speed > 0 else hmax
        return ph - nph, float(np.clip(h, hmin, hmax))

    corners = [complex(Rb, 0.0), complex(Rb, Rb), complex(alpha, Rb), complex(alpha, 0.0)]
    # a-priori cost: the number of samples the step rule will need, from 12 probes per edge
    # (far to the left of the roots the box grows like e^{-alpha tau} and the phase winds
    # with every unit of height, so a certificate can be out of reach; say so at once)
    estimate = 0.0
    for a, b in zip(corners[:-1], corners[1:]):
        hs = [phase(a + t * (b - a))[1] for t in (np.arange(12) + 0.5) / 12]
        estimate += abs(b - a) * float(np.mean(1.0 / np.asarray(hs)))
    if estimate > max_points:
        raise CertificateTooCostly(
            f"count_roots_right_of: the contour for alpha = {alpha:.6g} would need about {estimate:.3g} "
            f"samples (box half-width {Rb:.3g}); more than max_points = {max_points}",
            {"alpha": alpha, "estimate": estimate, "R": Rb})
    total, npts = 0.0, 0
    for a, b in zip(corners[:-1], corners[1:]):
        length = abs(b - a)
        u = (b - a) / length
        ts, vals = [0.0], [phase(a)]
        while ts[-1] < length:
            ts.append(min(length, ts[-1] + vals[-1][1]))
            vals.append(phase(a + ts[-1] * u))
            if len(ts) > max_points:
                raise ConvergenceError("count_roots_right_of: the contour needs too many points",
                                       {"alpha": alpha, "points": len(ts)})
        vals = [v[0] for v in vals]
        npts += len(ts)
        i = 0
        while i < len(ts) - 1:
            dphi = _wrap(vals[i + 1] - vals[i])
            if abs(dphi) > np.pi / 4:
                if ts[i + 1] - ts[i] <= hmin:
                    raise ConvergenceError(
                        f"count_roots_right_of: a characteristic root lies on or within rounding of the "
                        f"contour near lam = {a + ts[i] * u:.6g} (alpha = {alpha!r}); choose another alpha",
                        {"alpha": alpha})
                tm = 0.5 * (ts[i] + ts[i + 1])
                ts.insert(i + 1, tm)
                vals.insert(i + 1, phase(a + tm * u)[0])
                npts += 1
                if npts > max_points:
                    raise ConvergenceError("count_roots_right_of: the contour needs too many points",
                                           {"alpha": alpha, "points": npts})
                continue
            total += dphi
            i += 1
    winding = total / np.pi  # conjugate symmetry: full contour = 2 x upper half
    w = int(round(winding))
    if abs(winding - w) > 0.05:
        raise ConvergenceError(f"count_roots_right_of: non-integer winding {winding:.4f}",
                               {"alpha": alpha, "winding": winding})
    count = zcount + w
    if count < 0:
        raise ConvergenceError("count_roots_right_of: negative count", {"alpha": alpha, "count": count})
    _count.last_points = npts
    return count


def _wrap(x):
    return (x + np.pi) % (2 * np.pi) - np.pi


# ------------------------------------------------------------------------------ search
class _Search:
    """Collocation + Arnoldi exploration, polish and certification for one network."""

    N0 = 16
    NMAX = 256

    def __init__(self, prob):
        self.prob = prob
        self.scale = prob.scale()

    # -- eigenvalue case: no delays
    def _no_delay_roots(self):
        p = self.prob
        if p.n <= 2000:
            M = -(np.diag(p.k) - p.A_dense() + np.diag(p.c * p.d))
            ev = np.linalg.eigvals(M)
            return _cluster_eig(ev, self.scale)
        return None

    def rightmost(self, k, verify=True):
        p = self.prob
        if p.tau_r == 0.0 and p.tau_p == 0.0:
            roots = self._no_delay_roots()
            if roots is not None:
                return _take(roots, k)
        N = self.N0 if p.n < _RII_MIN_N else 8
        kk = min(max(2 * k + 6, 12), 60) if p.n < _RII_MIN_N else min(max(2 * k + 4, 6), 60)
        while True:
            coll = Collocation(p, N)
            found = self._explore(coll, k, kk)
            if found is not None:
                roots, est_ok = found
                if est_ok or N >= self.NMAX or coll.N == 0:
                    break
            N *= 2
            if N > self.NMAX:
                raise ConvergenceError("rightmost_roots: collocation did not converge",
                                       {"N": N // 2})
        out = _take(roots, k)
        if verify:
            try:
                out = self._certify(out, roots, k)
            except CertificateTooCostly as exc:
                if verify == "strict":
                    raise
                warnings.warn(f"rightmost_roots: returned without certificate: {exc}", CertificateWarning,
                              stacklevel=3)
        return out

    def _arnoldi(self, coll, sigma, nev):
        apply, S = coll.shift_invert(sigma)
        self._shift_factor = S
        size = coll.size
        if size <= max(3 * nev, 200):
            # small: dense eigen-decomposition of the collocation matrix
            M = coll.dense_matrix()
            ev, V = np.linalg.eig(M)
            return ev, V[: self.prob.n, :], np.inf
        nev = min(nev, size - 2)
        op = spla.LinearOperator((size, size), matvec=apply, dtype=complex)
        ncv = min(size, max(2 * nev + 1, 40 if self.prob.n < _RII_MIN_N else 20))
        rng = np.random.default_rng(2024)
        v0 = rng.standard_normal(size) + 0j
        try:
            nu, V = spla.eigs(op, k=nev, which="LM", ncv=ncv, v0=v0, tol=1e-12, maxiter=2000)
        except spla.ArpackNoConvergence as exc:
            nu, V = exc.eigenvalues, exc.eigenvectors
            if nu.size == 0:
                raise ConvergenceError("Arnoldi did not converge", {"sigma": sigma}) from None
        lam = sigma + 1.0 / nu
        radius = float(np.max(np.abs(lam - sigma))) if nev < size - 2 else np.inf
        return lam, V[: self.prob.n, :], radius

    def _explore(self, coll, k, nev, extra_shifts=()):
        """Arnoldi runs at the shifts, clustering of the collocation eigenvalues, and the
        polish of the rightmost clusters (``k`` roots and two more distinct real parts)."""
        p = self.prob
        shifts = [1e-3 * self.scale, *extra_shifts]
        cand = []  # (lam_col, v, run)
        for run, s in enumerate(shifts):
            lam, V, _ = self._arnoldi(coll, s, nev)
            for j in range(lam.size):
                if np.isfinite(lam[j]) and lam[j].imag >= -1e-9 * self.scale:
                    cand.append((complex(lam[j]), V[:, j], run))
        cand.sort(key=lambda t: -t[0].real)
        groups = []
        tol = 1e-6 * self.scale
        for lam0, v0, run in cand:
            for g in groups:
                if abs(g["est"] - lam0) <= tol * max(1.0, abs(lam0) / self.scale):
                    g["runs"][run] = g["runs"].get(run, 0) + 1
                    break
            else:
                groups.append({"est": lam0, "v": v0, "runs": {run: 1}})
        polished = []
        nroots, reals_below = 0, []
        kth_real = None
        for g in groups:
            if kth_real is not None and len(reals_below) >= 2:
                break
            est = g["est"]
            with np.errstate(over="ignore"):
                gersh = p.bound(est.real)
            if not abs(est) <= 1.5 * gersh + self.scale:
                continue  # outside every Gershgorin region: a spurious collocation eigenvalue
            if p.n >= _RII_MIN_N and getattr(self, "_shift_factor", None) is not None:
                lam, res, its, conv, v = _polish_rii(p, g["est"], g["v"], self._shift_factor)
            else:
                lam, res, its, conv, v = _polish(p, g["est"], g["v"])
            if not conv or abs(lam - g["est"]) > 1e-3 * self.scale * max(1.0, abs(lam) / self.scale):
                continue  # no convergence, or Newton strayed to another root than the estimate's
            polished.append((lam, res, its, dict(g["runs"]), g["est"]))
            if kth_real is None:
                nroots += 1 if abs(lam.imag) <= 1e-12 * max(1.0, abs(lam)) else 2
                if nroots >= k:
                    kth_real = lam.real
            elif lam.real < kth_real - 1e-9 * self.scale:
                reals_below.append(lam.real)
        roots = _cluster(polished, self.scale)
        # convergence test: polished roots agree with their collocation estimates
        est_ok = bool(roots) and all(
            abs(lam - est) <= 1e-6 * self.scale * max(1.0, abs(lam) / self.scale)
            for lam, _r, _i, _m, est in polished[: max(k, 1)])
        self._last_coll = coll
        self._nev = nev
        return roots, est_ok

    def _certify(self, out, roots, k):
        """Check with the argument principle that ``out`` are the rightmost roots."""
        for attempt in range(6):
            alpha = _gap_alpha(out, roots, self.scale)
            expected = sum(r.multiplicity for r in roots if r.value.real > alpha)
            counted = _count(self.prob, alpha, known=[r.value for r in roots])
            if counted == expected:
                return [r for r in out]
            # missed roots: explore more shifts up the imaginary axis and more eigenvalues
            coll = self._last_coll
            R = self.prob.bound(alpha)
            ms = 4 * (attempt + 1)
            shifts = [complex(max(alpha, 0.0) + 1e-3 * self.scale, R * (j + 1) / ms) for j in range(ms)]
            nev = min(self._nev * 2, 200)
            roots, _ = self._explore(coll, k, nev, extra_shifts=shifts)
            if counted > expected and attempt >= 2:
                coll = Collocation(self.prob, min(coll.N * 2, self.NMAX))
                roots, _ = self._explore(coll, k, nev, extra_shifts=shifts)
            out = _take(roots, k)
        raise ConvergenceError(
            f"rightmost_roots: {counted} roots counted right of Re = {alpha:.6g}, {expected} found",
            {"alpha": alpha, "counted": counted, "found": expected})


def _gap_alpha(out, roots, scale):
    """A vertical line just left of the returned roots, in the middle of the gap to the next root."""
    last = min(r.value.real for r in out)
    below = sorted({r.value.real for r in roots if r.value.real < last - 1e-9 * scale}, reverse=True)
    gap = (last - below[0]) if below else 0.2 * scale
    return last - min(0.5 * gap, 0.1 * scale)


def _cluster(polished, scale):
    """Merge polished roots ``(lam, residual, iterations, runs, estimate)``.

    ``runs`` maps each Arnoldi run to the number of collocation eigenvalues of the group
    it found.  Groups that polish to one root add their counts run by run, and the
    multiplicity is the largest count of one run (a run finds every copy within its
    radius; different runs see the same eigenvalues again)."""
    tol = 1e-7 * scale
    groups = []
    for lam, res, its, runs, _est in sorted(polished, key=lambda t: (-t[0].real, -t[0].imag)):
        for g in groups:
            if abs(g["lam"] - lam) <= tol * max(1.0, abs(lam) / scale):
                for r, m in runs.items():
                    g["runs"][r] = g["runs"].get(r, 0) + m
                if res < g["res"]:
                    g["lam"], g["res"], g["its"] = lam, res, its
                break
        else:
            groups.append({"lam": lam, "res": res, "its": its, "runs": dict(runs)})
    roots = []
    for g in groups:
        lam, m = g["lam"], max(g["runs"].values())
        if abs(lam.imag) <= 1e-12 * max(1.0, abs(lam)):
            roots.append(Root(complex(lam.real, 0.0), g["res"], m, g["its"]))
        else:
            lam = complex(lam.real, abs(lam.imag))
            roots.append(Root(lam, g["res"], m, g["its"]))
            roots.append(Root(lam.conjugate(), g["res"], m, g["its"]))
    roots.sort(key=lambda r: (-round(r.value.real, 12), -r.value.imag))
    return roots


def _cluster_eig(ev, scale):
    ev = np.sort_complex(ev)
    tol = 1e-7 * scale
    roots, used = [], np.zeros(ev.size, dtype=bool)
    for i in range(ev.size):
        if used[i]:
            continue
        same = np.flatnonzero(~used & (np.abs(ev - ev[i]) <= tol))
        used[same] = True
        lam = complex(ev[same].mean())
        if abs(lam.imag) <= 1e-12 * max(1.0, abs(lam)):
            lam = complex(lam.real, 0.0)
        roots.append(Root(lam, 0.0, int(same.size), 0, "eig"))
    roots.sort(key=lambda r: (-round(r.value.real, 12), -r.value.imag))
    return roots


def _take(roots, k):
    out = list(roots[:k])
    if out and len(roots) > k and out[-1].value.imag > 0 and abs(roots[k].value - out[-1].value.conjugate()) < 1e-9 * (1 + abs(out[-1].value)):
        out.append(roots[k])
    return out
