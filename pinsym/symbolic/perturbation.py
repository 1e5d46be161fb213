"""Small and large pinning strengths (Section V): the perturbation coefficients of (lambda11) and the
second order, the rescaled equation (large_tau_ch) and the reduced system (large_c_equ)."""

from __future__ import annotations

import sympy as sp

from ..errors import ParameterError
from .model import characteristic_matrix
from .symbols import (SMALL_C_FORMS, c, eps, lam, mu, nu, tau, tau_p, tau_pc, tau_r)

__all__ = ['small_c_coefficients', 'small_c_implicit', 'large_c_rescaled', 'large_c_reduced', 'large_c_limit_determinant', 'scalar_delay_crossing']


def small_c_coefficients(L=None, D=None):
    """``lambda_1^1`` and ``lambda_1^2`` of ``lambda_1(c) = lambda_1^1 c + lambda_1^2 c^2 + O(c^3)``.

    Derived by the perturbation expansion of ``Delta(lam, c) phi(c) = 0`` around
    ``(lam, c) = (0, 0)``, with ``phi = 1``, ``psi^T L = 0``, ``psi^T phi = 1``, and the
    Taylor coefficients ``T_lam = I + tau_r A``, ``T_c = D``, ``T_lamlam = -tau_r**2 A``,
    ``T_lamc = -tau_p D``, ``T_cc = 0`` of ``Delta``.  Order ``c`` gives ``L phi^1 = -M1 phi``
    with ``M1 = lambda_1^1 T_lam + D``; solvability (``psi^T M1 phi = 0``) is (lambda11) and
    ``phi^1 = -L^# M1 phi``.  Order ``c**2``, multiplied by ``psi^T``, gives::

        lambda_1^1 = - psi^T D phi / (1 + tau_r psi^T A phi)                       (lambda11)
        lambda_1^2 = [psi^T B L^# B phi + lambda_1^1**2 tau_r**2 psi^T A phi / 2
                      + lambda_1^1 tau_p psi^T D phi] / (1 + tau_r psi^T A phi),
        B = lambda_1^1 tau_r A + D   (the part of M1 not killed by L^#).

    ``L^#`` is the group inverse ``(L + phi psi^T)^{-1} - phi psi^T``.  Any solution of
    ``L x = -M1 phi`` may replace ``L^# (-M1 phi)``: it changes by a multiple of ``phi`` and
    ``psi^T M1 phi = 0``, so the Moore-Penrose pseudo-inverse gives the same ``lambda_1^2``.

    Parameters
    ----------
    L, D : SymPy matrices, optional
        A concrete Laplacian (zero a simple eigenvalue) and 0/1 pin matrix.  Without them the
        general formula is returned in the scalar symbols :data:`SMALL_C_FORMS`
        (``pDp, pAp, pAsA, pAsD, pDsA, pDsD``, with ``pXsY = psi^T X L^# Y phi``).

    Returns
    -------
    lam1, lam2 : SymPy expressions in ``tau_r, tau_p`` (and the forms, in the general case)

    Examples
    --------
    >>> l1, l2 = small_c_coefficients(sp.Matrix([[0]]), sp.Matrix([[1]]))   # y' = -c y(t - tau_p)
    >>> l1, l2
    (-1, -tau_p)
    """
    pDp, pAp, pAsA, pAsD, pDsA, pDsD = SMALL_C_FORMS
    den = 1 + tau_r * pAp
    lam1 = -pDp / den
    # psi^T B L^# B phi with B = lam1 tau_r A + D, expanded bilinearly
    quad = lam1**2 * tau_r**2 * pAsA + lam1 * tau_r * (pAsD + pDsA) + pDsD
    lam2 = (quad + lam1**2 * tau_r**2 * pAp / 2 + lam1 * tau_p * pDp) / den
    if L is None:
        return lam1, lam2
    L, D = sp.Matrix(L), sp.Matrix(D)
    n = L.shape[0]
    A = sp.diag(*[L[i, i] for i in range(n)]) - L
    phi = sp.ones(n, 1)
    ns = L.T.nullspace()
    if len(ns) != 1:
        raise ParameterError(f"L: zero must be a simple eigenvalue, got nullity {len(ns)}")
    psi = ns[0] / sum(ns[0])
    Ls = (L + phi * psi.T).inv() - phi * psi.T

    def form(*Ms):
        M = sp.eye(n)
        for X in Ms:
            M = M * X
        return sp.simplify((psi.T * M * phi)[0, 0])

    vals = dict(zip(SMALL_C_FORMS, [form(D), form(A), form(A, Ls, A), form(A, Ls, D),
                                    form(D, Ls, A), form(D, Ls, D)]))
    return sp.simplify(lam1.subs(vals)), sp.simplify(lam2.subs(vals))


def small_c_implicit(L, D):
    """``lambda_1^1, lambda_1^2`` by implicit differentiation of ``det Delta(lam, c) = 0`` at (0, 0).

    With ``f(lam, c) = det Delta``: ``lam' = -f_c / f_lam``,
    ``lam'' = -(f_cc + 2 f_lamc lam' + f_lamlam lam'**2) / f_lam``; returns ``(lam', lam''/2)``.
    An independent check of :func:`small_c_coefficients`.

    Examples
    --------
    >>> small_c_implicit(sp.Matrix([[0]]), sp.Matrix([[1]]))
    (-1, -tau_p)
    """
    L, D = sp.Matrix(L), sp.Matrix(D)
    n = L.shape[0]
    K = sp.diag(*[L[i, i] for i in range(n)])
    f = (lam * sp.eye(n) + K - (K - L) * sp.exp(-lam * tau_r) + c * D * sp.exp(-lam * tau_p)).det()
    at0 = {lam: 0, c: 0}
    d = {key: sp.diff(f, *key).subs(at0) for key in [(lam,), (c,), (c, c), (lam, c), (lam, lam)]}
    l1 = sp.simplify(-d[(c,)] / d[(lam,)])
    l2 = sp.simplify(-(d[(c, c)] + 2 * d[(lam, c)] * l1 + d[(lam, lam)] * l1**2) / d[(lam,)] / 2)
    return l1, l2


def large_c_rescaled(K, A, D):
    """Eq. (chpintransdelay) with ``lam = mu / eps``, ``c = 1/eps``, divided by ``c``: (large_tau_ch).

    Returns the rescaled matrix ``eps Delta(mu/eps)|_{c = 1/eps}``.
    """
    Delta = characteristic_matrix(K, A, D)
    return Delta.subs({c: 1 / eps}).subs(lam, mu / eps).applyfunc(lambda e: sp.expand(eps * e))


def large_c_reduced(K, A, pinned):
    """The reduced characteristic matrix of (large_c_equ): ``nu I + K2 - A22 exp(-nu tau_r)``.

    Derived from (large_tau_ch) with ``mu = eps nu``, ``tau_p = eps tau_pc``: the rows of the
    unpinned nodes are ``O(eps)``; dividing them by ``eps`` and letting ``eps -> 0`` leaves a
    block-triangular matrix whose unpinned diagonal block is returned (the pinned block tends
    to ``I``).  ``K2, A22`` are ``K, A`` restricted to the unpinned nodes.
    """
    K, A = sp.Matrix(K), sp.Matrix(A)
    n = K.shape[0]
    pins = set(pinned)
    D = sp.diag(*[1 if i in pins else 0 for i in range(n)])
    M = _large_c_scaled_limit(K, A, D)
    free = [i for i in range(n) if i not in pins]
    return M.extract(free, free)


def large_c_limit_determinant(K, A, pinned):
    """``lim_{eps->0} det(large_tau_ch) / eps**(n-m)`` at ``mu = eps nu``, ``tau_p = eps tau_pc``.

    Equals ``det(nu I + K2 - A22 exp(-nu tau_r))``: the first-order roots ``nu = mu_i^1`` of
    (large_order_1x) are the characteristic roots of (large_c_equ).
    """
    K, A = sp.Matrix(K), sp.Matrix(A)
    pins = set(pinned)
    D = sp.diag(*[1 if i in pins else 0 for i in range(K.shape[0])])
    return sp.expand(_large_c_scaled_limit(K, A, D).det())


def scalar_delay_crossing():
    """Imaginary-axis crossing of ``mu + exp(-mu tau) = 0`` (pinned block at ``eps = 0``).

    With ``mu = j omega``: ``cos(omega tau) = 0`` and ``omega = sin(omega tau)``, so the first
    crossing is ``omega = 1`` at ``tau = pi/2``: all roots have ``Re mu < 0`` iff
    ``tau < pi/2`` (the condition ``tau_p c < pi/2``).

    Returns
    -------
    dict with ``re``, ``im`` (the two real equations), ``omega`` and ``tau``.

    Examples
    --------
    >>> r = scalar_delay_crossing()
    >>> r["omega"], r["tau"]
    (1, pi/2)
    """
    wp = sp.Symbol("omega", positive=True)
    re, im = sp.expand(sp.I * wp + sp.exp(-sp.I * wp * tau), complex=True).as_real_imag()
    # re = cos(omega tau) = 0 -> omega tau = pi/2 (first positive solution); then im gives omega
    theta = sp.pi / 2
    om = sp.solve(sp.Eq(im.subs(wp * tau, theta).subs(tau, theta / wp), 0), wp)
    om = [r for r in om if r.is_positive][0]
    return {"re": re, "im": im, "omega": om, "tau": theta / om}


def _large_c_scaled_limit(K, A, D):
    n = K.shape[0]
    M = large_c_rescaled(K, A, D).subs({mu: eps * nu, tau_p: eps * tau_pc})
    M = M.applyfunc(sp.powsimp)
    for i in range(n):
        if D[i, i] == 0:
            M[i, :] = M[i, :] / eps
    return M.applyfunc(lambda e: sp.simplify(e).subs(eps, 0))
