"""Pinning a single node (Section IV): the determinant lemma, the modal expansion (chsing), (AB),
(TT), the secular equation (eqnx2)/(eqnx3) and the Lambert-W form (eqnx22)."""

from __future__ import annotations

import sympy as sp

from .symbols import (c, k, l, lam, mu, omega, s, tau, tau_p, w,
                      z)

__all__ = ['single_pin_factorization', 'resolvent_cramer', 'modal_weights_exact', 'modal_sum', 'ab_functions', 'chsing_real_imag', 'tt_relations', 'secular_equation', 'secular_polynomial', 'secular_partial_fractions', 'lambert_substitution', 'lambert_root']


def single_pin_factorization(n=3, q=0):
    """Both sides of eq. (eqnxx1) for a generic ``n x n`` matrix ``M`` (standing for
    ``lam I + K - A exp(-lam tau_r)``) and the pinned node ``q``.

    The right side is *derived*: ``det(M + c E u u^T) = det(M) det(I + (c E u)(M^{-T} u)^T)``
    and Lemma (lem0) with ``u -> c E u_q``, ``v -> M^{-T} u_q``, where ``E = exp(-lam tau_p)``.

    Returns
    -------
    lhs, rhs, M : SymPy expressions and the generic matrix

    Examples
    --------
    >>> lhs, rhs, M = single_pin_factorization(2)
    >>> sp.simplify(lhs - rhs)
    0
    """
    M = sp.Matrix(n, n, sp.symbols(f"m0:{n * n}"))
    E = sp.exp(-lam * tau_p)
    uq = sp.zeros(n, 1)
    uq[q] = 1
    lhs = (M + c * E * uq * uq.T).det()
    uvec, vvec = c * E * uq, M.inv().T * uq
    rhs = M.det() * (1 + (vvec.T * uvec)[0, 0])  # Lemma (lem0): det(I + u v^T) = 1 + v^T u
    return lhs, rhs, M


def resolvent_cramer(L, q):
    """``u_q^T (lam I + L)^{-1} u_q`` as ``det(lam I + L_[q]) / det(lam I + L)`` (Cramer's rule).

    ``L_[q]`` is ``L`` with row and column ``q`` deleted (the grounded Laplacian).  Its
    eigenvalues ``eta_j`` are the zeros and the ``theta_i`` the poles of (eqnx1)'s resolvent,
    so eq. (eqnx2) is ``c**2 prod_j (z + eta_j**2) = prod_i (z + theta_i**2)`` for real spectra.

    Examples
    --------
    >>> resolvent_cramer(sp.Matrix([[1, -1], [-1, 1]]), 0)
    (lambda + 1)/(lambda*(lambda + 2))
    """
    L = sp.Matrix(L)
    n = L.shape[0]
    keep = [i for i in range(n) if i != q]
    num = (lam * sp.eye(n - 1) + L.extract(keep, keep)).det() if keep else sp.Integer(1)
    return sp.factor(sp.cancel(num / (lam * sp.eye(n) + L).det()))


def modal_weights_exact(L, q):
    """Exact modal weights of (chsing): residues of ``u_q^T (lam I + L)^{-1} u_q`` at ``-theta_i``.

    For a diagonalisable ``L = V diag(theta) V^{-1}`` the residue at ``lam = -theta`` is
    ``sum_{i: theta_i = theta} V[q, i] (V^{-1})[i, q]``: the product of the ``q``-th components
    of the right and left eigenvectors of ``theta`` (normalised ``psi_i^T phi_i = 1``).  This
    is what (eqnx11) needs; the paper's wording ("``zeta`` is the ``q``th left eigenvector,
    ``xi`` the ``q``th right eigenvector") does not give it.

    Parameters
    ----------
    L : SymPy matrix with rational entries
    q : int

    Returns
    -------
    dict
        ``{theta: weight}`` over the distinct eigenvalues (weights sum to 1).

    Examples
    --------
    >>> P3 = sp.Matrix([[1, -1, 0], [-1, 2, -1], [0, -1, 1]])
    >>> modal_weights_exact(P3, 0)
    {0: 1/3, 1: 1/2, 3: 1/6}
    >>> modal_weights_exact(P3, 1)
    {0: 1/3, 3: 2/3}
    """
    f = resolvent_cramer(L, q)
    out = {}
    for theta in sorted(sp.Matrix(L).eigenvals(), key=lambda e: sp.re(e)):
        res = sp.simplify(sp.residue(f, lam, -theta))
        if res != 0:
            out[theta] = res
    return out


def modal_sum(n=3, zero_mode=False):
    """Left side of eq. (chsing), ``1 + c sum_i w_i exp(-lam tau_p) / (lam + theta_i)``.

    ``w_i`` stands for the weight ``xi_i zeta_i``.  Returns ``(expr, thetas, weights)``.

    Examples
    --------
    >>> modal_sum(1)[0]
    c*w0*exp(-lambda*tau_p)/(lambda + theta0) + 1
    """
    th, wt = _mode_symbols(n, zero_mode)
    return 1 + c * sum(wi * sp.exp(-lam * tau_p) / (lam + ti) for wi, ti in zip(wt, th)), th, wt


def ab_functions(n=3, zero_mode=False):
    """``a(omega), b(omega)`` of eq. (AB): ``c sum w_i / (j omega + theta_i) = a - j b``.

    Derived as ``a = Re``, ``b = -Im`` of the modal sum's rational part at ``lam = j omega``;
    with this sign (chsing) splits exactly as printed (see :func:`chsing_real_imag`).

    Returns
    -------
    a, b, thetas, weights

    Examples
    --------
    >>> a, b, th, wt = ab_functions(1)
    >>> a, b
    (c*theta0*w0/(omega**2 + theta0**2), c*omega*w0/(omega**2 + theta0**2))
    """
    th, wt = _mode_symbols(n, zero_mode)
    a = b = sp.Integer(0)
    for wi, ti in zip(wt, th):
        re, im = (c * wi / (sp.I * omega + ti)).as_real_imag()
        a += sp.simplify(re)
        b += sp.simplify(-im)
    return a, b, th, wt


def chsing_real_imag(n=3):
    """Real and imaginary parts of eq. (chsing) at ``lam = j omega`` (``tau_p`` real).

    Returns ``(re, im, thetas, weights)``.  ``re = 1 + a cos - b sin`` and
    ``im = -(b cos + a sin)``: the paper's second equation is ``-im = 0``.
    """
    expr, th, wt = modal_sum(n)
    expr = sp.expand(expr.subs(lam, sp.I * omega), complex=True)
    re, im = expr.as_real_imag()
    return sp.simplify(re), sp.simplify(im), th, wt


def tt_relations():
    """Solve the real/imaginary system of (chsing) for ``cos, sin`` of ``omega tau_p``.

    Returns
    -------
    dict
        ``cos``/``sin``: the general solution ``-a/(a^2+b^2)``, ``b/(a^2+b^2)`` in the
        plain symbols ``a, b``; ``modulus``: ``a^2 + b^2`` forced by ``cos^2 + sin^2 = 1``
        (it must equal 1: eq. eqnx2); ``cos_TT``/``sin_TT``: eq. (TT) after substituting it.

    Examples
    --------
    >>> r = tt_relations()
    >>> r["cos_TT"], r["sin_TT"], r["modulus"]
    (-a, b, a**2 + b**2)
    """
    a, b, C, S = sp.symbols("a b C S", real=True)
    sol = sp.solve([1 + a * C - b * S, b * C + a * S], [C, S], dict=True)[0]
    cos_, sin_ = sp.factor(sol[C]), sp.factor(sol[S])
    # cos^2 + sin^2 = 1/(a^2 + b^2) must equal 1
    modulus = sp.factor(1 / sp.simplify(cos_**2 + sin_**2))
    on_circle = {b**2: 1 - a**2}
    return {"cos": cos_, "sin": sin_, "modulus": modulus,
            "cos_TT": sp.simplify(cos_.subs(on_circle)), "sin_TT": sp.simplify(sin_.subs(on_circle))}


def secular_equation(n=3, zero_mode=False):
    """``a(sqrt z)**2 + b(sqrt z)**2`` of eq. (eqnx2) as a function of ``z = omega**2``.

    (eqnx3) is ``secular_equation / c**2 = 1 / c**2``.  Returns ``(g, thetas, weights)``.
    """
    a, b, th, wt = ab_functions(n, zero_mode)
    g = (a**2 + b**2).subs(omega, sp.sqrt(z))
    return sp.simplify(g), th, wt


def secular_polynomial(n=3, zero_mode=False):
    """Eq. (eqnx2) with the denominators cleared: ``prod_i (z + theta_i**2) (a^2 + b^2 - 1)``.

    It is the polynomial ``c**2 |P(j omega)|**2 - prod_i (z + theta_i**2)`` of degree ``n`` in
    ``z`` (not ``2n``: one factor of each squared denominator cancels), with
    ``P(x) = sum_i w_i prod_{k != i} (x + theta_k)``.

    Returns
    -------
    sympy.Poly in ``z``, thetas, weights

    Examples
    --------
    >>> p, th, wt = secular_polynomial(2)
    >>> p.degree()
    2
    """
    g, th, wt = secular_equation(n, zero_mode)
    Q = sp.Mul(*[(z + ti**2) for ti in th])
    return sp.Poly(sp.expand(sp.cancel(Q * (g - 1))), z), th, wt


def secular_partial_fractions(n=3):
    """Partial fractions of ``a^2 + b^2`` in ``z`` when ``theta_0 = 0`` (the Laplacian's zero mode).

    ``a^2 + b^2 = c**2 [w_0**2 / z + sum_{k>=1} gamma_k / (z + theta_k**2)]`` with
    ``gamma_k = 2 theta_k w_k S(theta_k)`` and ``S(x) = sum_l w_l / (x + theta_l)``.  All poles
    lie at ``z <= 0``; if every ``gamma_k >= 0`` (e.g. all weights ``>= 0``, as for undirected
    graphs) the left side is strictly decreasing on ``z > 0`` and (eqnx2) has exactly one
    positive root.  Returns ``(expr, gammas, thetas, weights)``.
    """
    th, wt = _mode_symbols(n, zero_mode=True)

    def S(x):
        return sum(wl / (x + tl) for wl, tl in zip(wt, th))

    gam = [2 * th[j] * wt[j] * S(th[j]) for j in range(1, n)]
    expr = c**2 * (wt[0]**2 / z + sum(g / (z + th[j]**2) for j, g in zip(range(1, n), gam)))
    return expr, gam, th, wt


def lambert_substitution():
    """One term of (chsing1) and of (eqnx22), with ``lam = w/tau_p - l`` and ``s = w exp(w)``.

    ``s = tau_p (lam + l) exp(tau_p (lam + l))`` means ``w = tau_p (lam + l)`` is a value
    ``W_k(s)`` of the Lambert function.  Returns ``(term_chsing1, term_eqnx22, theta, weight)``
    with both terms written in ``w``; they are equal (see the tests).
    """
    th, wt = sp.Symbol("theta", nonnegative=True), sp.Symbol("w_k", real=True)
    E = sp.exp(-lam * tau_p)
    term1 = c * wt * E / ((lam + l) + (th - l) * E)
    term1 = term1.subs(lam, w / tau_p - l)
    term22 = c * wt / (sp.exp(-l * tau_p) * s / tau_p + (th - l))
    term22 = term22.subs(s, w * sp.exp(w))
    return term1, term22, th, wt


def lambert_root():
    """``lam = W_k(mu tau exp(l tau)) / tau - l``: root of ``lam + l - mu exp(-lam tau) = 0``.

    Examples
    --------
    >>> r = lambert_root()
    >>> r
    -l + LambertW(mu*tau*exp(l*tau), k)/tau
    """
    return sp.LambertW(mu * tau * sp.exp(l * tau), k) / tau - l


def _mode_symbols(n, zero_mode=False):
    th = list(sp.symbols(f"theta0:{n}", nonnegative=True))
    if zero_mode:
        th[0] = sp.Integer(0)
    return th, list(sp.symbols(f"w0:{n}", real=True))
