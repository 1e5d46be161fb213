"""High-precision refinement of a characteristic root with python-flint, and its enclosure.

Private module of :mod:`pinsym.spectrum`: :func:`~pinsym.spectrum.polish._refine_mp` (the loop
behind :func:`pinsym.spectrum.refine`) calls :func:`_refine_ball` when python-flint is
importable (``_FLINT`` is the module, or ``None``; setting it to ``None`` selects the mpmath
loop).

Method
------
A root ``lam`` with right null vector ``v`` is a zero of the bordered system

    F(v, lam) = [Delta(lam) v ; z^H v - 1],   J(v, lam) = [[Delta(lam), Delta'(lam) v], [z^H, 0]],

with ``z`` the unit double-precision null vector at the start; ``J`` is the Jacobian, and it is
nonsingular at ``(v, lam)`` exactly when ``lam`` is an algebraically simple root (geometric
multiplicity one and ``w^H Delta'(lam) v != 0``).

*Newton steps in mixed precision.*  ``F`` is evaluated in ball arithmetic at ``dps + 10``
digits (``O(n)`` ball operations and one product ``A v`` with ``A`` an acb_mat holding the
nonzeros); the correction is
``R F`` with ``R`` the double-precision inverse of ``J`` at the start (simplified Newton: each
step gains about ``16 - log10 cond(J)`` digits, so a few steps reach ``dps + 10`` digits, at
``O(n^2)`` double-precision work each plus the one ``O(n^3)`` inversion).  The start is the
double-precision polish (:func:`~pinsym.spectrum.polish._polish`) of the given root.  If these
steps stagnate (an ill-conditioned or multiple root, or a start too far off) the two-sided
Rayleigh-functional Newton of the mpmath loop is run instead, with python-flint's approximate
(midpoint) dense solves at ``dps + 10`` digits (``O(n^3)`` multiprecision per step).

*The enclosure (Krawczyk test).*  Let ``X`` be the polydisc of radius ``rho`` about the computed
``(v~, lam~)`` (every entry of ``v`` and ``lam`` within ``rho``).  In ball arithmetic at the
working precision the residual ``F(v~, lam~)`` and an entrywise enclosure ``S`` of every slope
and Jacobian ``[[Delta(lam), Delta'(lam) v], [z^H, 0]]`` over ``lam`` in the disc and ``v`` in
``X`` are computed (exactly as balls; an integral mean of ``Delta'`` lies in the convex ball
enclosure of ``Delta'`` over the disc).  Then, with floating-point error bounds for the products
with the double matrix ``R`` (``|fl(x^T y) - x^T y| <= 2 gamma_{m+3} |x|^T |y|`` for complex
inner products of length ``m`` in any summation order, ``gamma_m = m u / (1 - m u)``, ``u =
2^-53``, plus margins for ``abs`` and row sums and an absolute term for underflow), upper bounds

    beta >= max_{S} ||I - R S||_inf,      a >= ||R F(v~, lam~)||_inf

are formed.  If ``beta < 1`` and ``r = 1.001 a / (1 - beta) <= rho``, then on the polydisc
``X_r`` of radius ``r`` the map ``h(x) = x - R F(x) = x~ - R F(x~) + (I - R S)(x - x~)`` (``S``
the slope from ``x~`` to ``x``) satisfies ``||h(x) - x~||_inf <= a + beta r < r``: ``h`` maps
``X_r`` into itself (a fixed point exists, by Brouwer) and is a contraction there (the slope
between any two points of ``X_r`` is also enclosed by ``S``), and ``R`` is nonsingular
(``||I - R S|| < 1``).  So ``F`` has exactly one zero ``(v*, lam*)`` in ``X_r``, and
``J(v*, lam*)``, a member of the enclosure, is nonsingular (the Krawczyk test: R. Krawczyk,
Computing 4 (1969) 187-201; R. E. Moore, SIAM J. Numer. Anal. 14 (1977) 611-615).  Proved:
*there is an algebraically simple characteristic root ``lam*`` with ``|lam* - lam~| <= r``*.
``rho = 2^e <= 10^-dps max(1, |lam~|)``, so a certificate always means ``dps`` correct
significant digits (in the sense ``|error| <= 10^-dps max(1, |lam|)``); the radius returned is
``r`` itself, usually near ``10^{-dps-10}``.  The rigour rests on IEEE double arithmetic with
rounding to nearest in numpy/BLAS/scipy products (no Strassen-type products) and on Arb's
ball arithmetic; the entries of ``k``, ``A``, ``d``, ``c`` and the delays are the exact binary
numbers they are.  At a multiple root ``J`` is singular and the test fails, as it must (see
:func:`_refine_ball` for what is then returned).

Cost: one dense ``(n + 1) x (n + 1)`` double inverse (``O(n^3)``, ``16 (n + 1)^2`` bytes) and
one product of it with the sparse slope matrix (``O(n nnz(A))``); the multiprecision work is
``O(n^2)`` per step (the product ``A v`` with an acb_mat).  About a second at n = 1000.

=============================  ===================================================================
:func:`_refine_ball`           the refined root and a certified radius (or ``None``)
:func:`_digits`                the number of significant digits a radius guarantees
=============================  ===================================================================

Examples
--------
>>> import mpmath as mp
>>> from pinsym._delta import CharacteristicMatrix
>>> from pinsym.model import PinnedNetwork
>>> prob = CharacteristicMatrix.from_network(PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=1.0))
>>> z, r = _refine_ball(prob, -0.318 + 1.337j, dps=30, maxit=50)   # lam = W_0(-1)
>>> with mp.workdps(40):
...     bool(abs(z - mp.lambertw(-1)) <= r), _digits(z, r) >= 30
(True, True)
"""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import scipy.sparse as sp

from ..errors import ConvergenceError

try:  # pragma: no cover - the import either works or does not
    import flint as _flint_module
except ImportError:  # pragma: no cover
    _flint_module = None

__all__ = ["_FLINT", "_digits", "_refine_ball"]

#: the python-flint module, or ``None`` (then :func:`~pinsym.spectrum.polish._refine_mp` runs
#: its mpmath loop); tests set it to ``None`` to exercise that loop
_FLINT = _flint_module

_U = 2.0 ** -53
#: an absolute term covering underflow in every double-precision sum below
_TINYSUM = 1e-300
#: extra digits of working precision, as in the mpmath loop
_EXTRA = 10
#: a sparse slope matrix is multiplied as sparse below this density
_SPARSE_DENSITY = 0.2


def _gamma(m):
    """``gamma_m = m u / (1 - m u)``."""
    return m * _U / (1.0 - m * _U)


def _up(x):
    """A float upper bound of the exact nonnegative arb ``x`` (``float`` rounds within an ulp)."""
    f = float(x)
    return f * (1.0 + 2.0 ** -50) + 4.0 * 2.0 ** -1074 if math.isfinite(f) else math.inf


def _pow2(e):
    """``2^e`` as an exact arb."""
    return _FLINT.arb((1, int(e)))


def _acb(z):
    """A double (or Python complex) as an exact acb."""
    z = complex(z)
    return _FLINT.acb(z.real, z.imag)


def _to_mpc(z):
    """The midpoint of an acb as an exact mpmath.mpc."""
    return mp.mpc(_mpf_of(z.real), _mpf_of(z.imag))


def _arb_of(x):
    """An mpmath.mpf as an exact arb (``mpf.man_exp`` drops the sign: read ``_mpf_``)."""
    sign, man, exp, _ = mp.mpf(x)._mpf_
    if not man:
        if exp:
            raise ValueError(f"not a finite number: {x}")
        return _FLINT.arb(0)
    return _FLINT.arb((-int(man) if sign else int(man), int(exp)))


def _mpf_of(x):
    """The midpoint of an arb as an exact mpmath.mpf (whatever the mpmath precision)."""
    man, exp = x.mid().man_exp()
    man, exp = int(man), int(exp)
    with mp.workprec(max(53, man.bit_length() + 1)):
        return mp.mpf((man, exp))


def _from_mpc(z):
    """An mpmath.mpc as an exact acb."""
    z = mp.mpc(z)
    return _FLINT.acb(_arb_of(z.real), _arb_of(z.imag))


def _tol(value, dps):
    """``10^-dps max(1, |value|)`` as an arb ball (compare with ``<=``: certain comparisons)."""
    return _FLINT.arb(10) ** (-int(dps)) * max(_FLINT.arb(1), abs(_from_mpc(value)))


def _log2_abs(x):
    """``log2 |x|`` of a float, ``-inf`` for 0."""
    return math.log2(x) if x > 0 else -math.inf


def _to_double(vals, scaled=False):
    """Doubles ``m`` and rigorous radii ``r`` with ``|vals[i] 2^-e - m[i]| <= r[i]``.

    ``e = 0`` unless ``scaled``: then ``e`` makes the largest entry of order one (so that
    residuals below the double range survive).  Returns ``(m, r, e)``."""
    e = 0
    if scaled:
        top = -math.inf
        for x in vals:
            ub = x.abs_upper()
            if not ub.is_zero():
                man, ex = ub.man_exp()
                top = max(top, int(man).bit_length() + int(ex))
        e = 0 if top == -math.inf else int(top)
    s = _pow2(-e)
    m = np.empty(len(vals), dtype=complex)
    r = np.empty(len(vals))
    for i, x in enumerate(vals):
        y = x * s if e else x
        m[i] = complex(y.mid())
        r[i] = _up((y - _acb(m[i])).abs_upper())
    return m, r, e


class _Exact:
    """The kit's arrays as exact flint numbers, and ``Delta``, ``Delta'`` applied in ball
    arithmetic at the current precision.  As in the kit's ``matrix``, ``Delta`` does not use
    the diagonal of ``A`` (a network has none)."""

    def __init__(self, prob):
        fl = _FLINT
        self.n = n = prob.n
        A = sp.coo_matrix(sp.csr_matrix(prob.A, dtype=float))
        A.sum_duplicates()
        keep = (A.row != A.col) & (A.data != 0)
        self.rows, self.cols, self.vals = A.row[keep], A.col[keep], A.data[keep].astype(float)
        self.A = fl.acb_mat(n, n)
        for i, j, a in zip(self.rows.tolist(), self.cols.tolist(), self.vals.tolist()):
            self.A[i, j] = a
        self.kf = np.asarray(prob.k, dtype=float)
        self.df = np.asarray(prob.d, dtype=float)
        self.k = [fl.arb(float(x)) for x in self.kf]
        self.d = [fl.arb(float(x)) for x in self.df]
        self.c, self.tr, self.tp = fl.arb(prob.c), fl.arb(prob.tau_r), fl.arb(prob.tau_p)

    def col(self, v):
        return _FLINT.acb_mat(self.n, 1, list(v))

    def exps(self, lam):
        return (-lam * self.tr).exp(), (-lam * self.tp).exp()

    def parts(self, lam, v):
        """``(diag, er, ep, A v)``: the diagonal of ``Delta(lam)``, the two exponentials, ``A v``."""
        er, ep = self.exps(lam)
        cep = self.c * ep
        diag = [lam + self.k[i] + cep * self.d[i] for i in range(self.n)]
        return diag, er, ep, (self.A * self.col(v)).entries()

    def residual(self, lam, v, zh):
        """``F(v, lam) = [Delta(lam) v ; z^H v - 1]`` (``zh`` the row ``z^H`` as an acb_mat)."""
        diag, er, _, Av = self.parts(lam, v)
        top = [diag[i] * v[i] - er * Av[i] for i in range(self.n)]
        return top + [(zh * self.col(v)).entries()[0] - 1]

    def d_lam(self, v, er, ep, Av):
        """``Delta'(lam) v = v + tau_r e^{-lam tau_r} A v - c tau_p e^{-lam tau_p} D v``."""
        a, b = self.tr * er, self.c * self.tp * ep
        return [v[i] + a * Av[i] - b * self.d[i] * v[i] for i in range(self.n)]

    def matrices(self, lam):
        """``Delta(lam)`` and ``Delta'(lam)`` as dense acb_mat (for the Rayleigh fallback)."""
        fl = _FLINT
        n = self.n
        er, ep = self.exps(lam)
        M, dM = fl.acb_mat(n, n), fl.acb_mat(n, n)
        for i in range(n):
            M[i, i] = lam + self.k[i] + self.c * self.d[i] * ep
            dM[i, i] = 1 - self.c * self.tp * self.d[i] * ep
        mer, ter = -er, self.tr * er
        for i, j, a in zip(self.rows.tolist(), self.cols.tolist(), self.vals.tolist()):
            M[i, j] = mer * a
            dM[i, j] = ter * a
        return M, dM


# ---------------------------------------------------------------------------- double precision
def _jacobian(prob, lam, v, z):
    """``J(v, lam)`` in double precision, dense, ``(n + 1) x (n + 1)``."""
    n = prob.n
    M = prob.matrix(lam)
    J = np.zeros((n + 1, n + 1), dtype=complex)
    J[:n, :n] = M.toarray() if sp.issparse(M) else M
    J[:n, n] = prob.d_lam(lam, v)
    J[n, :n] = z.conj()
    return J


def _inverse(J):
    """The double-precision inverse of ``J``, or ``None`` if it is singular or not finite."""
    with np.errstate(all="ignore"):
        try:
            R = np.linalg.inv(J)
        except np.linalg.LinAlgError:
            return None
    return R if np.all(np.isfinite(R)) else None


# ---------------------------------------------------------------------------- Newton steps
def _chord(ex, lam, v, zh, R, dps, maxit):
    """Simplified Newton ``x <- x - R F(x)`` on the bordered system, ``F`` in ball arithmetic.

    Stops when the step in ``lam`` is below ``10^{-dps-3} max(1, |lam|)`` and the step in ``v``
    below ``10^{-dps-3}``; gives up when a step does not at least halve the previous one (after
    the first two) or after ``maxit`` steps.  Returns ``(lam, v, converged, steps)``."""
    n = ex.n
    ltol = -(dps + 3) * math.log2(10)
    prev = math.inf
    for it in range(1, maxit + 1):
        F = ex.residual(lam, v, zh)
        Fd, _, e = _to_double(F, scaled=True)
        with np.errstate(all="ignore"):
            dx = R @ Fd
        if not np.all(np.isfinite(dx)):
            return lam, v, False, it
        s = _pow2(e)
        v = [(v[i] - _acb(dx[i]) * s).mid() for i in range(n)]
        lam = (lam - _acb(dx[n]) * s).mid()
        lmag = max(0.0, math.log2(max(abs(complex(lam)), 1e-300)))
        sl = _log2_abs(abs(dx[n])) + e
        sv = _log2_abs(float(np.abs(dx[:n]).max(initial=0.0))) + e
        if sl <= ltol + lmag and sv <= ltol:
            return lam, v, True, it
        step = max(sl - lmag, sv)
        if step > prev + 1 or (it > 2 and step > prev - 1):
            return lam, v, False, it
        prev = step
    return lam, v, False, maxit


def _norm2(x):
    return sum((abs(t) ** 2 for t in x), _FLINT.arb(0)).sqrt()


def _rayleigh(ex, lam, v, w, dps, maxit):
    """The two-sided Rayleigh-functional Newton of the mpmath loop with python-flint's approximate
    dense solves (``O(n^3)`` multiprecision per step).  Returns ``(lam, v, converged, step)``."""
    fl = _FLINT
    tol = fl.arb(10) ** (-int(dps) - 3) * max(1.0, abs(complex(lam)))
    step = fl.acb(fl.arb.nan())
    vm, wm = ex.col(v), ex.col(w)
    for _ in range(maxit):
        M, dM = ex.matrices(lam)
        try:
            x = M.solve(dM * vm, algorithm="approx")
            y = M.conjugate().transpose().solve(dM.conjugate().transpose() * wm, algorithm="approx")
        except (ZeroDivisionError, ValueError):
            return lam, vm.entries(), True, step  # Delta(lam) singular at the working precision
        nx, ny = _norm2(x.entries()), _norm2(y.entries())
        if not (nx.is_finite() and ny.is_finite()) or nx.is_zero() or ny.is_zero():
            return lam, vm.entries(), True, step
        vm = fl.acb_mat(ex.n, 1, [t / nx for t in x.entries()])
        wm = fl.acb_mat(ex.n, 1, [t / ny for t in y.entries()])
        wh = wm.conjugate().transpose()
        num, den = (wh * (M * vm)).entries()[0], (wh * (dM * vm)).entries()[0]
        if den == 0 or not den.is_finite():
            break
        step = (num / den).mid()
        lam = (lam - step).mid()
        if abs(step).mid() <= tol:
            return lam, [t.mid() for t in vm.entries()], True, step
    return lam, [t.mid() for t in vm.entries()], False, step


# ---------------------------------------------------------------------------- the enclosure
def _slope_doubles(ex, lam, v, z, rho):
    """``(S_d, S_r)``: a double matrix and entrywise radii with ``|S - S_d| <= S_r`` for every
    ``S = [[Delta(l), Delta'(l) u], [z^H, 0]]``, ``|l - lam| <= rho``, ``|u_j - v_j| <= rho``
    (and every slope between two such points).  Sparse (CSR) when ``A`` is sparse enough."""
    fl = _FLINT
    n = ex.n
    box = fl.acb(fl.arb(0, rho), fl.arb(0, rho))
    L = lam + box
    V = [t + box for t in v]
    diag, er, ep, AV = ex.parts(L, V)
    col = ex.d_lam(V, er, ep, AV)
    dd, dr, _ = _to_double(diag)
    cd, cr, _ = _to_double(col)
    (erd,), (err,), _ = _to_double([er])
    # off-diagonal -a e^{-lam tau_r}: |fl(a e_d) - a e_d| <= u |a e_d| <= 1.01 u |fl(a e_d)|
    od = -ex.vals * erd
    orr = np.abs(ex.vals) * err + 1.01 * _U * np.abs(od)
    rows = np.concatenate([ex.rows, np.arange(n), np.arange(n), np.full(n, n)])
    cols = np.concatenate([ex.cols, np.arange(n), np.full(n, n), np.arange(n)])
    dat = np.concatenate([od, dd, cd, z.conj()])
    rad = np.concatenate([orr, dr, cr, np.zeros(n)])
    m = n + 1
    if rows.size <= _SPARSE_DENSITY * m * m:
        return (sp.csr_matrix((dat, (rows, cols)), shape=(m, m)),
                sp.csr_matrix((rad, (rows, cols)), shape=(m, m)))
    Sd, Sr = np.zeros((m, m), dtype=complex), np.zeros((m, m))
    Sd[rows, cols] = dat          # the positions are distinct
    Sr[rows, cols] = rad
    return Sd, Sr


def _certify(ex, lam, v, z, zh, R, rho):
    """The Krawczyk test of the module docstring on the polydisc of radius ``rho`` (an exact
    arb) about ``(v, lam)``; returns the certified radius ``r`` (an exact arb upper bound) or
    ``None``."""
    fl = _FLINT
    m = ex.n + 1
    g = 2.0 * _gamma(m + 3)                 # complex inner products of length <= m
    infl = 1.0 + 16.0 * (m + 32) * _U      # abs (1 ulp), row sums and formation of the bounds
    Sd, Sr = _slope_doubles(ex, lam, v, z, rho)
    absR = np.abs(R)
    with np.errstate(all="ignore"):
        if sp.issparse(Sd):
            P = np.asarray(Sd.T @ R.T).T          # R S_d: sums of <= m products
            rowM = np.asarray((g * abs(Sd) + Sr).sum(axis=1)).ravel()
        else:
            P = R @ Sd
            rowM = (g * np.abs(Sd) + Sr).sum(axis=1)
        C = -P
        C[np.diag_indices(m)] += 1.0
        # |I - R S| <= (1 + 4u)|C_d| + g |R||S_d| + |R| S_r, and (|R| M) 1 = |R| (M 1)
        beta = float(((1 + 4 * _U) * np.abs(C).sum(axis=1) + absR @ rowM).max()) * infl + _TINYSUM
        F = ex.residual(lam, v, zh)
        Fd, Fr, e = _to_double(F, scaled=True)
        y = R @ Fd
        a = float(((1 + 2 * _U) * np.abs(y) + absR @ (g * np.abs(Fd) + Fr)).max()) * infl + _TINYSUM
    if not (math.isfinite(beta) and math.isfinite(a)) or beta >= 1.0:
        return None
    # r = 1.001 a 2^e / (1 - beta): then a 2^e + beta r < r; rounded up
    r = (fl.arb(a) * _pow2(e) * fl.arb(1.001) / (1 - fl.arb(beta))).abs_upper()
    return r if r <= rho else None


# ---------------------------------------------------------------------------- driver
def _refine_once(prob, lam0, dps, maxit):
    """One refinement at ``dps + 10`` digits: ``(mpc, radius or None)``; raises
    ``ConvergenceError`` when neither iteration reaches ``dps`` digits."""
    from .polish import _polish

    fl = _FLINT
    n = prob.n
    bits = mp.libmp.dps_to_prec(int(dps) + _EXTRA)
    v0, w0 = prob.null_vectors(lam0, refine=1)
    p = _polish(prob, lam0, v0, w0, maxit=max(int(maxit), 1)) if maxit > 0 else None
    if p is not None and p.converged:
        lam_d = p.value
        v0, w0 = prob.null_vectors(lam_d, refine=1)
    else:
        lam_d = complex(lam0)
    z = v0 / np.linalg.norm(v0)
    with fl.ctx.workprec(bits), mp.workprec(bits):
        ex = _Exact(prob)
        zh = fl.acb_mat(1, n, [_acb(t) for t in z.conj()])
        lam = _acb(lam_d)
        v = [_acb(t) for t in z]
        R = _inverse(_jacobian(prob, lam_d, z, z))
        ok = False
        if R is not None:
            lam, v, ok, _ = _chord(ex, lam, v, zh, R, dps, maxit)
        if not ok:
            lam, v, ok, step = _rayleigh(ex, _acb(lam_d), [_acb(t) for t in v0], [_acb(t) for t in w0],
                                         dps, maxit)
            if not ok:
                raise ConvergenceError(f"refine: Newton did not reach {dps} digits in {maxit} iterations",
                                       {"last_step": complex(step.mid()), "lam": complex(lam)})
            # border with the converged vector, then settle the bordered residual
            vd = np.array([complex(t) for t in v])
            z = vd / np.linalg.norm(vd)
            zh = fl.acb_mat(1, n, [_acb(t) for t in z.conj()])
            s = (zh * ex.col(v)).entries()[0]
            v = [(t / s).mid() for t in v]
            R = _inverse(_jacobian(prob, complex(lam), z, z))
            if R is not None:
                lam, v, _, _ = _chord(ex, lam, v, zh, R, dps, 5)
        value = _to_mpc(lam)
        lam = _from_mpc(value)                 # the certificate is about the returned value itself
        radius = None
        if R is not None:
            target = _tol(value, dps)
            k = math.floor(float(mp.log(mp.mpf(10) ** (-int(dps)) * max(1, abs(value)), 2)))
            while not _pow2(k) <= target:
                k -= 1
            r = _certify(ex, lam, v, z, zh, R, _pow2(k))
            if r is not None:
                radius = _mpf_of(r)
    return value, radius


def _refine_ball(prob, lam0, dps, maxit):
    """Refine a root of ``Delta`` to ``dps`` digits with python-flint; with a certified radius.

    Parameters
    ----------
    prob : pinsym._delta.CharacteristicMatrix
    lam0 : complex
        The start.
    dps : int
        Decimal digits wanted; the working precision is ``dps + 10`` digits.
    maxit : int
        Newton steps allowed (in each of the iterations of the module docstring).

    Returns
    -------
    value : mpmath.mpc
        The refined root (of ``dps + 10`` digits' precision).
    radius : mpmath.mpf or None
        If not ``None``: proved, there is an algebraically simple characteristic root within
        ``radius`` of ``value``, and ``radius <= 10^-dps max(1, |value|)`` (the Krawczyk test of
        the module docstring).  When the test fails at ``dps`` (a multiple or ill-conditioned
        root, or residuals too large for the precision), the refinement is repeated at
        ``dps + 20``: if that one is certified with radius ``r2`` and
        ``|value - value2| + r2 <= 10^-dps max(1, |value|)``, ``radius`` is that sum (still a
        proof); otherwise ``radius`` is ``None`` and only the convergence criterion holds: the
        last Newton step was below ``10^{-dps-3} max(1, |value|)`` and the ``dps + 20``
        refinement agrees to ``10^-dps max(1, |value|)``.

    Raises
    ------
    ConvergenceError
        If Newton does not converge in ``maxit`` steps, or the ``dps + 20`` refinement does not
        agree.
    """
    value, radius = _refine_once(prob, lam0, dps, maxit)
    if radius is not None:
        return value, radius
    value2, radius2 = _refine_once(prob, lam0, int(dps) + 20, maxit)
    fl = _FLINT
    with fl.ctx.workprec(mp.libmp.dps_to_prec(int(dps) + 40)), mp.workdps(int(dps) + 40):
        tol = _tol(value, dps)
        diff = (_from_mpc(value) - _from_mpc(value2)).abs_upper()
        if radius2 is not None:
            bound = (diff + _arb_of(radius2)).abs_upper()
            if bound <= tol:
                return value, _mpf_of(bound)
        if diff <= tol:
            return value, None
    raise ConvergenceError(f"refine: the refinements at {dps} and {int(dps) + 20} digits disagree",
                           {"lam": complex(value), "lam_more_digits": complex(value2)})


def _digits(value, radius):
    """Significant digits a radius guarantees: the largest ``q`` with
    ``radius <= 10^-q max(1, |value|)`` (``None`` for no radius).

    >>> import mpmath as mp
    >>> _digits(mp.mpc(3), mp.mpf("2e-41")), _digits(mp.mpc(0.5), None)
    (41, None)
    """
    if radius is None:
        return None
    if radius == 0:
        return math.inf
    with mp.workdps(30):
        return int(mp.floor(mp.log10(max(1, abs(mp.mpc(value))) / mp.mpf(radius))))
