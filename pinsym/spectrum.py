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
   in an a-priori box ``[alpha, X] x [-Y, Y]`` (from the numerical range of the
   characteristic equation, capped by Gershgorin's
   ``|lam| <= max_i (L_ii (1 + e^{-alpha tau_r}) + c d_i e^{-alpha tau_p})``); the count
   must equal the number of roots found there, so no root to the right of the reported
   ones can have been missed.  The phase of ``det Delta`` is normalised so that it varies
   slowly: for a symmetric ``A`` with ``tau_r = 0`` or equal degrees, by the matrix
   determinant lemma (``det Delta = prod_i b_i(lam) det(I_m + ...)``, an ``m x m``
   determinant for ``m`` pinned nodes, with the zeros of the ``b_i`` in closed form);
   otherwise by the same network without delays, or by the decoupled nodes (Lambert W).
   Roots already found are divided out exactly.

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

from . import _validate as _v
from ._collocation import Collocation
from ._delta import LU, CharacteristicMatrix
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
    "UNCERTIFIED_EXTRA_DISCS",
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
    lam = _v.complex_number("lam", lam)
    return _Problem(net).matrix(lam)


def root_bound(net, alpha=0.0):
    """A-priori bound ``R``: every root with ``Re lam >= alpha`` has ``|lam| <= R``.

    From Gershgorin's theorem applied to ``Sigma(lam) = -K + A e^{-lam tau_r} - c D e^{-lam tau_p}``,
    of which every root is an eigenvalue:
    ``R = max_i (L_ii (1 + e^{-alpha tau_r}) + c d_i e^{-alpha tau_p})``.
    """
    alpha = _v.real("alpha", alpha)
    return _Problem(net).bound(alpha)


#: without the certificate (``verify=False``), networks of fewer than 3000 nodes get up to this
#: many more Arnoldi discs over the root box (see ``benchmarks/bench_coverage.py``)
UNCERTIFIED_EXTRA_DISCS = 4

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
    k = _v.integer("k", k, minimum=1)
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

    The argument principle on a box ``[alpha, X] x [-Y, Y]`` that contains every root with
    ``Re lam >= alpha`` (a numerical-range bound, inside the Gershgorin radius of
    :func:`root_bound`), applied to ``det Delta`` divided by a normaliser with known zeros so
    that the phase to track varies slowly: the low-rank factor ``prod_i b_i`` when ``A`` is
    symmetric and ``tau_r = 0`` or all degrees are equal (then each sample is an ``m x m``
    determinant, ``m`` = number of pinned nodes <= 64), else the network without delays
    (``n <= VERIFY_MAX_N``) or the decoupled nodes ``lam + L_ii + c d_i e^{-lam tau_p}``
    (Lambert W zeros).  The phase is sampled adaptively: steps below ``(pi/6)`` over an
    estimate of the phase speed, and phase increments below ``pi/4``.

    Raises
    ------
    ConvergenceError
        If a root lies on (or within rounding of) the line ``Re lam = alpha``.
    """
    alpha = _v.real("alpha", alpha)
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

    dps = _v.dps(dps, minimum=5)
    lam0 = root.value if isinstance(root, Root) else _v.complex_number("root", root)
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
        v0 = prob.null_vectors(lam0)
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
class _Problem(CharacteristicMatrix):
    """The kit of one network (:class:`pinsym._delta.CharacteristicMatrix`), with the
    certificate's low-rank factorisation built on first use."""

    def __init__(self, net):
        kit = net if isinstance(net, CharacteristicMatrix) else CharacteristicMatrix.from_network(net)
        self.__dict__.update(kit.__dict__)
        self._lowrank = None

    def lowrank(self):
        if self._lowrank is None:
            self._lowrank = _LowRank(self)
        return self._lowrank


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
    return complex(lam), prob.backward_error(lam, v), it, converged, v


# ------------------------------------------------------------------------------ counting
def _scalar_zeros(kk, c, tp, alpha_low, im_max=np.inf):
    """Zeros of ``lam + kk + c e^{-lam tp}`` with ``Re lam > alpha_low`` and ``|Im lam| <= im_max``
    (Lambert W branches; see :func:`_scalar_zeros_many`)."""
    return _scalar_zeros_many(kk, [c], tp, alpha_low, im_max)[0]


def _scalar_zeros_many(kk, cs, tp, alpha_low, im_max):
    """Zeros of ``lam + kk + c e^{-lam tp}`` with ``Re lam > alpha_low`` and ``|Im lam| <= im_max``
    for many ``c`` at once: the zeros and, for each, the index of its ``c``.

    ``lam = -kk + W_j(-c tp e^{kk tp}) / tp`` over the Lambert W branches ``j``, vectorised over
    ``c``; branch ``j`` has ``|Im W_j| >= (2|j| - 2) pi``, which ends the enumeration.  Without a
    delay (or a negligible one) there is one zero near ``-(kk + c)``; the others have real
    parts of order ``log(c tp) / tp``."""
    from scipy.special import lambertw

    cs = np.asarray(cs, dtype=float)
    idx = np.arange(cs.size)
    flat = (cs == 0.0) | (tp * (abs(kk) + np.abs(cs)) <= 1e-12)
    zs, ids = [(-(kk + cs[flat])).astype(complex)], [idx[flat]]
    keep = zs[0].real > alpha_low
    zs[0], ids[0] = zs[0][keep], ids[0][keep]
    arg = -cs[~flat] * tp * np.exp(kk * tp)
    live = idx[~flat]
    j = 0
    while live.size:
        a = arg[np.searchsorted(idx[~flat], live)]
        for b in ([0] if j == 0 else [j, -j]):
            z = -kk + lambertw(a, b) / tp
            ok = (z.real > alpha_low) & (np.abs(z.imag) <= im_max)
            zs.append(z[ok])
            ids.append(live[ok])
        j += 1
        if j >= 2:
            # |W_j| >= (2|j| - 2) pi: Re W_j <= log|arg| - log((2j - 2) pi), |Im W_j| >= (2j - 2) pi
            done = ((-kk + (np.log(np.abs(a)) - np.log((2 * j - 2) * np.pi)) / tp < alpha_low)
                    | ((2 * j - 2) * np.pi / tp > im_max))
            live = live[~done]
    return np.concatenate(zs), np.concatenate(ids)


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


def _inside(z, box, weights=None):
    """How many of the points ``z`` lie inside the box ``(alpha, X, Y)`` (each counted with its
    weight, if given)."""
    alpha, Xb, Yb = box
    z = np.asarray(z, dtype=complex)
    ins = (z.real > alpha) & (z.real < Xb) & (np.abs(z.imag) < Yb)
    return int(np.count_nonzero(ins)) if weights is None else int(np.sum(np.asarray(weights)[ins]))


class CertificateTooCostly(ConvergenceError):
    """The argument-principle certificate would need more contour samples than allowed."""


class CertificateWarning(UserWarning):
    """Roots returned without the argument-principle certificate (see the message)."""


class _DiagonalNormaliser:
    """``prod_i delta_i(lam)``, ``delta_i = lam + L_ii + beta + c d_i e^{-lam tau_p}``: the decoupled
    nodes, zeros known through the Lambert W function.  Works at any size."""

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

    def __init__(self, prob, box):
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
        self.beta, _ = _choose_beta(lambda beta: -ev - beta, box, scale)
        self.zero_count = _inside(-ev - self.beta, box)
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
        G = LU(M)
        if G.singular:
            raise ConvergenceError("count_roots_right_of: the delay-free normaliser is singular on the contour",
                                   {"lam": lam})
        return G.phase_logabs()[0], G.solve(probes)

    def speed(self, lam, hmin):
        return 0.0


class _Deflation:
    """Known roots divided out of ``det Delta``: ``f = det Delta / (N prod_j (lam - r_j)^{m_j})``.

    Dividing by the known factors is exact bookkeeping (the count adds the ``m_j`` of the
    ``r_j`` inside the contour), so it is valid whatever the ``r_j`` are.  It pays because
    the known roots are the ones next to the contour: with them divided out the phase of
    ``f`` varies slowly there.  For the step control the principal parts
    ``V_j S_j^{-1} W_j^H Delta'(r_j) / (lam - r_j)`` (``S_j = W_j^H Delta'(r_j) V_j``; the
    residue of ``Delta^{-1} Delta'`` at a semisimple root) are subtracted from
    ``Delta^{-1} Delta'``, so that a probe sees only the roots that are not known.  A root
    whose null bases do not give a well-conditioned ``S_j`` (a Jordan chain) keeps its pole
    in the step control, which is then merely cautious near it."""

    def __init__(self, prob, known, box):
        alpha, Xb, Yb = box
        pts, mult = [], []
        for r in known:
            lam, m = (r.value, r.multiplicity) if isinstance(r, Root) else (complex(r), 1)
            if lam.imag < 0:
                continue  # its conjugate partner is in the list (or is added below)
            pts.append(lam)
            mult.append(m)
        self.r = np.array(pts, dtype=complex)
        self.m = np.array(mult, dtype=float)
        self.inside = 0
        V_all, U_all, rr = [], [], []
        for lam, m in zip(pts, mult):
            self.inside += int(m) * _inside([lam, lam.conjugate()] if lam.imag else [lam], box)
            # the step control needs the principal part only near the contour
            near = (lam.real > alpha - 0.5 * (Xb - alpha) - 0.1 * Yb and abs(lam.imag) < 1.5 * Yb)
            if not near:
                continue
            bases = prob.null_spaces(lam, int(m))
            if bases is None:
                continue
            V, W = bases
            dV = prob.d_lam(lam, V)
            S = W.conj().T @ dV
            if not np.all(np.isfinite(S)):
                continue
            smin = np.linalg.svd(S, compute_uv=False)[-1]
            if smin <= 1e-6 * np.linalg.norm(dV):
                continue  # W^H Delta' V (nearly) singular: a Jordan chain, no simple pole to remove
            U = np.linalg.solve(S, prob.d_lam(lam, W, adjoint=True).conj().T)  # S^{-1} W^H Delta'(lam)
            for VV, UU, rt in ([(V, U, lam)] if lam.imag == 0 else [(V, U, lam), (V.conj(), U.conj(), lam.conjugate())]):
                V_all.append(VV)
                U_all.append(UU)
                rr.append(np.full(VV.shape[1], rt))
        if V_all:
            self.V = np.hstack(V_all)
            self.U = np.vstack(U_all)
            self.rp = np.concatenate(rr)
        else:
            self.V = None
        # both members of each pair, for the phase
        conj = self.r.imag != 0
        self.r_all = np.concatenate([self.r, self.r[conj].conj()])
        self.m_all = np.concatenate([self.m, self.m[conj]])

    def phase(self, lam):
        if not self.r_all.size:
            return 0.0
        return float(np.sum(self.m_all * np.angle(lam - self.r_all)))

    def principal(self, lam, probes):
        if self.V is None:
            return 0.0
        return self.V @ ((self.U @ probes) / (lam - self.rp)[:, None])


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
        m = int(np.count_nonzero(prob.d)) if prob.c > 0 else 0
        return (prob.hermitian and prob.n <= _LOWRANK_MAX_N and m <= _LOWRANK_MAX_M
                and (prob.tau_r == 0.0 or np.all(prob.k == prob.k[0])))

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


def _count_lowrank(prob, box, max_points, known=()):
    """Argument-principle count with the low-rank factorisation (:class:`_LowRank`).

    ``det Delta = prod_i b_i * g``: the zeros of the ``b_i`` inside the box are counted in
    closed form, and the winding of ``g`` (``m x m`` determinants, vectorised batches) is added.
    The zeros (known roots) and poles (zeros of the ``b_i``) of ``g`` next to the contour are
    divided out, ``g_d = g / prod_j (lam - z_j)^{t_j}``, the order ``t_j`` read off the residue
    ``R_j`` of ``Y = G^{-1} G'`` (``t_j = tr R_j`` rounded, ``R_j`` measured at ``z_j + eps``;
    a point that is neither zero nor pole of ``g`` gives ``t_j = 0`` and is dropped).  Exact
    bookkeeping: the count adds the ``t_j`` inside the contour.  Step control: ``|tr Y_d|``
    (the phase speed) plus the guard ``||Y_d||_F`` against zeros that are not known,
    ``Y_d = Y - sum_j R_j / (lam - z_j)``.
    """
    alpha, Xb, Yb = box
    lr = prob.lowrank()
    scale = prob.scale()
    half = (Xb - alpha) + 2 * Yb
    hmax, hmin = half / 12.0, 1e-9 * scale
    margin = 0.1 * half
    bz, bmult = lr.b_zeros(box, margin)
    zeros_b = _inside(bz, box, bmult)
    if lr.m == 0:
        return zeros_b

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
    inside_t = _inside(zj, box, t)

    chunk = max(1, int(4e6 // (max(lr.m, 1) * prob.n)))  # bounded memory per batch

    def evaluate(z):
        if z.size > chunk:
            parts = [evaluate(z[i:i + chunk]) for i in range(0, z.size, chunk)]
            return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])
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

    # samples cost O(n m^2) here, not a factorisation: allow more of them
    w, npts = _winding(evaluate, box, hmax, hmin, 20 * max_points)
    count = zeros_b + inside_t + w
    if count < 0:
        raise ConvergenceError("count_roots_right_of: negative count", {"alpha": alpha, "count": count})
    _count.last_points = npts
    return count


def _count(prob, alpha, *, known=(), max_points=50000, normaliser="auto"):
    """Argument-principle count of roots with ``Re lam > alpha`` (see count_roots_right_of).

    The contour is the boundary of the box ``[alpha, X] x [-Y, Y]`` of :meth:`_Problem.box`
    (only its upper half is walked: the phase is conjugate-symmetric).  ``known`` are roots
    already found (:class:`Root` or complex), divided out of the determinant
    (:class:`_Deflation`).  ``normaliser`` is ``"diagonal"``, ``"delay-free"`` or ``"auto"``
    (delay-free up to VERIFY_MAX_N nodes).
    """
    X, Y = prob.box(alpha)
    if alpha >= X:
        return 0
    scale = prob.scale()
    Xb = X + 1e-3 * (X - alpha) + 1e-9 * scale
    Yb = max(Y * (1 + 1e-3) + 1e-9 * scale, 0.1 * (Xb - alpha))  # a flat box would graze real roots
    half = (Xb - alpha) + 2 * Yb  # length of the walked path
    hmax = half / 24.0
    hmin = 1e-9 * scale
    box = (alpha, Xb, Yb)
    if normaliser == "auto" and _LowRank.applies(prob):
        normaliser = "low-rank"
    if normaliser == "low-rank":
        return _count_lowrank(prob, box, max_points, known)
    if normaliser == "auto":
        normaliser = "delay-free" if prob.n <= VERIFY_MAX_N else "diagonal"
    norm = (_DelayFreeNormaliser(prob, box) if normaliser == "delay-free"
            else _DiagonalNormaliser(prob, box, hmax))
    defl = _Deflation(prob, known, box)

    # Step control.  f = det Delta / (N prod (lam - r_j)) has f'/f = tr Y with
    # Y = Delta^{-1} Delta' - N^{-1} N' - sum_j P_j / (lam - r_j), and its phase moves along the
    # contour at |Im tr Y|.  Hutchinson estimates of |tr Y| and ||Y||_F from four Rademacher
    # probes (E z^H Y z = tr Y, E ||Y z||^2 = ||Y||_F^2); their sum bounds the phase speed both
    # when an unknown root is near (||Y||_F ~ 1/distance) and when many far ones add up
    # (|tr Y|).  The step is kept below (pi/6) / speed, and a phase increment above pi/4
    # between two samples is subdivided.
    rng = np.random.default_rng(99)
    probes = rng.choice([-1.0, 1.0], size=(prob.n, 4)).astype(complex)

    def phase(lam):
        """Phase of f at lam (mod 2 pi) and a safe step from lam."""
        F = prob.factor(lam)
        if F.singular:
            raise ConvergenceError(
                f"count_roots_right_of: a characteristic root lies on the contour at lam = {lam:.6g} "
                f"(alpha = {alpha!r}); choose another alpha", {"alpha": alpha, "lam": lam})
        ph, _ = F.phase_logabs(prob.parity_cache)
        nph, nprobe = norm(lam, probes, F)
        with np.errstate(over="ignore", invalid="ignore"):  # huge near a root: a tiny step
            Ym = F.solve(prob.d_lam(lam, probes)) - nprobe - defl.principal(lam, probes)
            fro = np.sqrt(np.mean(np.sum(np.abs(Ym) ** 2, axis=0)))
            tr = abs(np.mean(np.sum(probes.conj() * Ym, axis=0)))
        speed = fro + tr if np.isfinite(fro) else np.inf
        speed += norm.speed(lam, hmin)
        h = (np.pi / 6) / speed if speed > 0 else hmax
        return ph - nph - defl.phase(complex(lam)), float(np.clip(h, hmin, hmax))

    def evaluate(z):
        out = [phase(lam) for lam in z]
        return np.array([o[0] for o in out]), np.array([o[1] for o in out])

    w, npts = _winding(evaluate, box, hmax, hmin, max_points, batch=False)
    count = norm.zero_count + defl.inside + w
    if count < 0:
        raise ConvergenceError("count_roots_right_of: negative count", {"alpha": alpha, "count": count})
    _count.last_points = npts
    return count


def _winding(evaluate, box, hmax, hmin, max_points, batch=True):
    """Winding number of a conjugate-symmetric function around the box ``(alpha, X, Y)``.

    ``evaluate(z)`` returns, for an array of points, the phase (mod 2 pi) and a safe step.
    The upper half of the boundary, ``X -> X + iY -> alpha + iY -> alpha``, is sampled on a
    uniform grid of steps <= ``hmax``, then refined until on every interval the step is
    within reach from either end (the smaller end step, at most tripled) and the phase moves
    by less than pi/4: with ``batch``, in rounds that evaluate all their new points in one
    call (cheap vectorised samples); otherwise one point at a time, each placed with the
    latest step information (samples that cost a factorisation each).  The
    uniform grid also gives the a-priori cost: far to the left of the roots the box grows like
    ``e^{-alpha tau}`` and the phase winds with every unit of height, so a certificate can be
    out of reach; :class:`CertificateTooCostly` says so at once.  Returns
    ``(winding, samples)``."""
    alpha, Xb, Yb = box
    corners = [complex(Xb, 0.0), complex(Xb, Yb), complex(alpha, Yb), complex(alpha, 0.0)]
    edges, estimate, npts = [], 0.0, 0
    for a, b in zip(corners[:-1], corners[1:]):
        length = abs(b - a)
        u = (b - a) / length
        ts = np.linspace(0.0, length, max(2, int(np.ceil(length / hmax))) + 1)
        ph, hs = evaluate(a + ts * u)
        npts += ts.size
        # (the larger end step of each interval: a singular point next to one grid point costs
        # only O(log) refinements, a phase that winds all along the edge costs length / step)
        estimate += float(np.sum(np.diff(ts) / np.maximum(hs[:-1], hs[1:])))
        edges.append([a, u, length, ts, ph, hs])
    if estimate > max_points:
        raise CertificateTooCostly(
            f"count_roots_right_of: the contour for alpha = {alpha:.6g} would need about {estimate:.3g} "
            f"samples (box [{alpha:.3g}, {Xb:.3g}] x [-{Yb:.3g}, {Yb:.3g}]); more than max_points = {max_points}",
            {"alpha": alpha, "estimate": estimate, "X": Xb, "Y": Yb})
    total = 0.0
    for a, u, length, ts, ph, hs in edges:
        while True:
            dt = np.diff(ts)
            dphi = _wrap(np.diff(ph))
            # a step is safe from either end, but not where the safe step changes by more than
            # a factor 3 across it (the phase speed varies on a shorter scale than the step)
            reach = np.minimum(np.maximum(hs[:-1], hs[1:]), 3.0 * np.minimum(hs[:-1], hs[1:]))
            far = dt > reach + 1e-12 * length
            bad = far | (np.abs(dphi) > np.pi / 4)
            if not bad.any():
                total += float(dphi.sum())
                break
            stuck = bad & (dt <= hmin)
            if np.any(stuck):
                i = int(np.flatnonzero(stuck)[0])
                raise ConvergenceError(
                    f"count_roots_right_of: a characteristic root lies on or within rounding of the "
                    f"contour near lam = {a + ts[i] * u:.6g} (alpha = {alpha!r}); choose another alpha",
                    {"alpha": alpha})
            new = []
            for i in np.flatnonzero(bad)[: None if batch else 1]:
                if far[i] and batch:  # in equal parts of at most the reach
                    parts = int(min(np.ceil(dt[i] / reach[i]), 64))
                    new.append(ts[i] + dt[i] * np.arange(1, parts) / parts)
                elif far[i]:  # one step in from the end with the smaller step, which is then re-measured
                    part = dt[i] / np.ceil(dt[i] / reach[i])
                    new.append([ts[i] + part if hs[i] <= hs[i + 1] else ts[i + 1] - part])
                else:  # the phase moved too much: bisect
                    new.append([ts[i] + 0.5 * dt[i]])
            new = np.concatenate(new)
            npts += new.size
            if npts > max_points:
                raise ConvergenceError("count_roots_right_of: the contour needs too many points",
                                       {"alpha": alpha, "points": npts})
            nph, nhs = evaluate(a + new * u)
            order = np.argsort(np.concatenate([ts, new]), kind="stable")
            ts = np.concatenate([ts, new])[order]
            ph = np.concatenate([ph, nph])[order]
            hs = np.concatenate([hs, nhs])[order]
    winding = total / np.pi  # conjugate symmetry: full contour = 2 x upper half
    w = int(round(winding))
    if abs(winding - w) > 0.05:
        raise ConvergenceError(f"count_roots_right_of: non-integer winding {winding:.4f}",
                               {"alpha": alpha, "winding": winding})
    return w, npts


def _wrap(x):
    return (x + np.pi) % (2 * np.pi) - np.pi


# ------------------------------------------------------------------------------ search
class _Search:
    """Collocation + Arnoldi exploration, polish and certification for one network."""

    N0 = 8
    NMAX = 256

    def __init__(self, prob):
        self.prob = prob
        self.scale = prob.scale()
        # the generic certificate divides the polished roots out of the count (fewer samples),
        # so it wants the roots next to the counting line polished; the low-rank one does not
        self.polish_below = not _LowRank.applies(prob)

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
        kk = min(max(2 * k + 6, 8), 60)  # estimates of the next roots also speed up the certificate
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
        if not verify and coll.N and p.n < _RII_MIN_N:
            # without the certificate, cover the root box right of the k-th root with up to four
            # more Arnoldi discs: insurance, not a guarantee (on 150 random networks the search
            # alone missed the dominant root 15 times, with the discs 3 times).  Not for large
            # networks, where the discs are tiny and each costs seconds.
            extra = self._uncovered(out, max_extra=UNCERTIFIED_EXTRA_DISCS)
            if extra:
                roots, _ = self._explore(coll, k, kk, extra_shifts=extra)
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

    def _uncovered(self, out, max_extra):
        """Shifts for up to ``max_extra`` more Arnoldi discs over the root box right of the last
        root in ``out``.  A disc of radius r around sigma holds every collocation eigenvalue
        there; the candidates are the points of a grid of spacing 1.5 r over the box (r of the
        first disc, which a new one is assumed to match), and the uncovered one nearest the first
        shift is taken first, so that the searched region grows outward from where the rightmost
        roots usually are."""
        discs = list(getattr(self, "_discs", []))
        if not discs or not np.isfinite(discs[0][1]) or discs[0][1] <= 0:
            return []
        alpha = min(r.value.real for r in out)
        X, Y = self.prob.box(alpha)
        if not (np.isfinite(X) and np.isfinite(Y)) or X <= alpha:
            return []
        s0, r0 = discs[0]
        step = 1.5 * r0
        nx_, ny_ = (min(int(np.ceil((X - alpha) / step)) + 1, 40), min(int(np.ceil(Y / step)) + 1, 40))
        grid = (np.linspace(alpha, X, nx_)[:, None] + 1j * np.linspace(0.0, Y, ny_)[None, :]).ravel()
        shifts = []
        for _ in range(max_extra):
            gap = np.min([np.abs(grid - c) - r for c, r in discs], axis=0)
            open_ = np.flatnonzero(gap > 0)
            if not open_.size:
                break
            i = open_[np.argmin(np.abs(grid[open_] - s0))]
            shifts.append(complex(grid[i]))
            discs.append((grid[i], r0))
        return shifts

    def _arnoldi(self, coll, sigma, nev):
        key = (coll.N, complex(sigma), nev)  # the collocation matrix depends on N alone
        runs = self.__dict__.setdefault("_runs", {})
        if key not in runs:
            runs[key] = self._arnoldi_run(coll, sigma, nev) + (self._shift_factor,)
        lam, V, radius, self._shift_factor = runs[key]
        return lam, V, radius

    def _arnoldi_run(self, coll, sigma, nev):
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
        ncv = min(size, max(2 * nev + 1, 20))
        rng = np.random.default_rng(2024)
        v0 = rng.standard_normal(size) + 0j
        try:
            # tol bounds |d nu| / |nu|, i.e. |d lam| <= tol |lam - sigma|: far below what the
            # polish and the 1e-6 convergence test need
            nu, V = spla.eigs(op, k=nev, which="LM", ncv=ncv, v0=v0, tol=1e-10, maxiter=2000)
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
        self._discs, factors = [], []
        for run, s in enumerate(shifts):
            lam, V, radius = self._arnoldi(coll, s, nev)
            self._discs.append((complex(s), radius))
            factors.append(self._shift_factor)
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
        self._estimates = []
        for g in groups:
            if kth_real is not None and len(reals_below) >= 2 and self.polish_below:
                break
            est = g["est"]
            with np.errstate(over="ignore"):
                gersh = p.bound(est.real)
            if not abs(est) <= 1.5 * gersh + self.scale:
                continue  # outside every Gershgorin region: a spurious collocation eigenvalue
            if (kth_real is not None and not self.polish_below
                    and est.real < kth_real - 1e-5 * self.scale * max(1.0, abs(est) / self.scale)):
                # left of the k-th root: its estimate is enough to place the counting line
                # (and, for the low-rank certificate, to divide it out of the count)
                reals_below.append(est.real)
                e = complex(est.real, 0.0) if abs(est.imag) <= 1e-6 * max(self.scale, abs(est)) else est
                self._estimates.append(Root(e, np.nan, max(g["runs"].values()), 0, "collocation"))
                continue
            if p.n >= _RII_MIN_N:  # with the factorisation of the shift whose disc found it
                lam, res, its, conv, v = _polish_rii(p, g["est"], g["v"], factors[min(g["runs"])])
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
        self._below = reals_below
        return roots, est_ok

    def _certify(self, out, roots, k):
        """Check with the argument principle that ``out`` are the rightmost roots."""
        for attempt in range(6):
            alpha = _gap_alpha(out, roots, self.scale, self._below)
            expected = sum(r.multiplicity for r in roots if r.value.real > alpha)
            counted = _count(self.prob, alpha, known=roots + self._estimates)
            if counted == expected:
                return [r for r in out]
            # missed roots: explore more shifts up the imaginary axis and more eigenvalues
            coll = self._last_coll
            R = self.prob.box(alpha)[1]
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


def _gap_alpha(out, roots, scale, below=()):
    """A vertical line just left of the returned roots, in the middle of the gap to the next root
    (from ``roots`` and the real parts ``below`` of estimates of the next ones)."""
    last = min(r.value.real for r in out)
    below = sorted({r.value.real for r in roots if r.value.real < last - 1e-9 * scale}
                   | {float(b) for b in below if b < last - 1e-9 * scale}, reverse=True)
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
