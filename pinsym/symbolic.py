"""SymPy derivations of the equations of Lu & Atay [1]_, and their cached mpmath lambdas.

Every function here *derives* an equation of the paper from the one it is obtained from
(the model, a lemma, a substitution, an expansion) and returns SymPy expressions in the
module-level symbols below; ``tests/test_symbolic.py`` compares each with the formula as
the paper prints it.  Equation labels are those of the paper's LaTeX source.

Symbols
-------
``lam`` (lambda, complex), ``omega`` (real frequency), ``z`` (= omega**2 > 0), ``t`` (time),
``c`` (pinning strength > 0), ``l`` (in-degree >= 0), ``tau``, ``tau_r``, ``tau_p`` (delays
>= 0), ``s`` (Lambert variable of eq. eqnx22), ``w`` (a value of the Lambert W function),
``eps`` (= 1/c), ``mu`` (= lam/c, or a root of the reduced system), ``nu`` (first-order
large-c root), ``tau_pc`` (= tau_p c), ``k`` (Lambert branch, integer).

The lambdified functions (``modules="mpmath"``) are built once per name by
:func:`lambdified` (an :func:`functools.lru_cache`) and evaluated at a chosen precision by
:func:`evaluate`.

Examples
--------
>>> import mpmath as mp
>>> from pinsym import symbolic as sy
>>> sy.gershgorin_F()
c**2 + 2*c*l*cos(omega*tau) - 2*c*omega*sin(omega*tau) + omega**2
>>> with mp.workdps(30):
...     print(mp.nstr(sy.evaluate("F", 1, 2, 0.5, 0.1, dps=30), 20))
6.5906746639687388998

References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from __future__ import annotations

import functools

import mpmath as mp
import sympy as sp

from .errors import ParameterError

__all__ = [
    # symbols
    "lam", "omega", "z", "t", "c", "l", "tau", "tau_r", "tau_p", "s", "w", "eps", "mu", "nu",
    "tau_pc", "k",
    # the model and its characteristic equation
    "example_network", "characteristic_matrix", "characteristic_equation",
    # Proposition 1
    "gershgorin_F", "gershgorin_first_zero", "gershgorin_tangency",
    # single pinned node
    "determinant_lemma", "single_pin_factorization", "resolvent_cramer",
    "modal_weights_exact", "modal_sum", "ab_functions", "chsing_real_imag", "tt_relations",
    "secular_equation", "secular_polynomial", "secular_partial_fractions",
    "lambert_substitution", "lambert_root",
    # small and large c
    "SMALL_C_FORMS", "small_c_coefficients", "small_c_implicit",
    "large_c_rescaled", "large_c_reduced", "large_c_limit_determinant",
    "scalar_delay_crossing",
    # lambdify
    "EXPRESSIONS", "lambdified", "evaluate",
]

lam = sp.Symbol("lambda")
omega = sp.Symbol("omega", real=True)
z = sp.Symbol("z", positive=True)
t = sp.Symbol("t", real=True)
c = sp.Symbol("c", positive=True)
l = sp.Symbol("l", nonnegative=True)
tau = sp.Symbol("tau", nonnegative=True)
tau_r = sp.Symbol("tau_r", nonnegative=True)
tau_p = sp.Symbol("tau_p", nonnegative=True)
s = sp.Symbol("s")
w = sp.Symbol("w")
eps = sp.Symbol("epsilon", positive=True)
mu = sp.Symbol("mu")
nu = sp.Symbol("nu")
tau_pc = sp.Symbol("tau_pc", nonnegative=True)
k = sp.Symbol("k", integer=True)

#: Scalar symbols of the general second-order formula: ``psi^T D phi``, ``psi^T A phi`` and
#: ``psi^T X L^# Y phi`` for ``X, Y`` in ``{A, D}`` (``L^#`` the group inverse of ``L``).
SMALL_C_FORMS = sp.symbols("pDp pAp pAsA pAsD pDsA pDsD", real=True)


EXPRESSIONS = {
    "F": lambda: _F_derivs()["F"],
    "dF_domega": lambda: _F_derivs()["dF_domega"],
    "dF_dtau": lambda: _F_derivs()["dF_dtau"],
    "d2F_domega2": lambda: _F_derivs()["d2F_domega2"],
    "d2F_domega_dtau": lambda: _F_derivs()["d2F_domega_dtau"],
    "gershgorin_first_zero": lambda: _expr_first_zero(),
    "lambert_root": lambda: _expr_lambert(),
    "scalar_delay_root": lambda: _expr_scalar(),
}
"""Name -> zero-argument callable returning ``(expression, argument symbols)`` to lambdify."""


def example_network(n=3, pinned=None):
    """A generic symbolic ``n``-node network: weights ``a_ij > 0`` and pin indicators ``d_i``.

    Parameters
    ----------
    n : int
        Number of nodes.
    pinned : iterable of int, optional
        Pinned nodes (then ``D`` is a 0/1 matrix); default: symbolic indicators ``d_i``.

    Returns
    -------
    dict
        ``L, K, A, D`` (SymPy matrices) with ``L = K - A``, ``K = diag(L_ii)``.

    Examples
    --------
    >>> net = example_network(2)
    >>> net["L"]
    Matrix([
    [ a_0_1, -a_0_1],
    [-a_1_0,  a_1_0]])
    """
    A = sp.zeros(n, n)
    for i in range(n):
        for j in range(n):
            if i != j:
                A[i, j] = sp.Symbol(f"a_{i}_{j}", positive=True)
    K = sp.diag(*[sum(A.row(i)) for i in range(n)])
    if pinned is None:
        D = sp.diag(*sp.symbols(f"d0:{n}", nonnegative=True))
    else:
        pins = set(pinned)
        D = sp.diag(*[1 if i in pins else 0 for i in range(n)])
    return {"L": K - A, "K": K, "A": A, "D": D}


def characteristic_matrix(K, A, D):
    """Characteristic matrix of eq. (pintransdelayM), derived by the exponential ansatz.

    Substitutes ``y(t) = exp(lam t) xi`` into ``y' = -K y + A y(t - tau_r) - c D y(t - tau_p)``,
    divides by ``exp(lam t)`` and reads off the matrix acting on ``xi``.

    Parameters
    ----------
    K, A, D : SymPy matrices (n, n)

    Returns
    -------
    sympy.Matrix
        ``Delta(lam)``, whose determinant is the left side of eq. (chpintransdelay).

    Examples
    --------
    >>> characteristic_matrix(sp.Matrix([[1]]), sp.Matrix([[0]]), sp.Matrix([[1]]))
    Matrix([[c*exp(-lambda*tau_p) + lambda + 1]])
    """
    K, A, D = (sp.Matrix(M) for M in (K, A, D))
    n = K.shape[0]
    xi = sp.Matrix(sp.symbols(f"xi0:{n}"))

    def y(time):
        return sp.exp(lam * time) * xi

    residual = sp.diff(y(t), t) - (-K * y(t) + A * y(t - tau_r) - c * D * y(t - tau_p))
    residual = (residual * sp.exp(-lam * t)).applyfunc(lambda e: sp.powsimp(sp.expand(e)))
    return residual.jacobian(xi).applyfunc(sp.expand)


def characteristic_equation(K, A, D):
    """``chi(lam) = det Delta(lam)`` of eq. (chpintransdelay), expanded.

    Examples
    --------
    >>> net = example_network(2, pinned=[0])
    >>> chi = characteristic_equation(net["K"], net["A"], net["D"])
    >>> sp.expand(chi.subs({lam: 0, c: 0}))
    0
    """
    return sp.expand(characteristic_matrix(K, A, D).det(method="berkowitz"))


def gershgorin_F():
    """``F(omega, c, l, tau)`` of eq. (F), from the disc condition (disc0) at ``lam = j omega``.

    For a pinned node of in-degree ``l``, (disc0) at ``lam = j omega`` reads
    ``|j omega + l + c exp(-j omega tau)| <= l``; ``F`` is ``|...|**2 - l**2``.

    Examples
    --------
    >>> gershgorin_F().subs(tau, 0)
    c**2 + 2*c*l + omega**2
    """
    centre = sp.I * omega + l + c * sp.exp(-sp.I * omega * tau)
    re, im = sp.expand(centre, complex=True).as_real_imag()
    return sp.expand(sp.trigsimp(sp.expand(re**2 + im**2 - l**2)))


def gershgorin_first_zero():
    """Smallest ``tau > 0`` with ``F(omega, c, l, tau) = 0`` at fixed ``omega > 0``.

    Writing ``l cos(omega tau) - omega sin(omega tau) = R cos(omega tau + phi)`` with
    ``R = sqrt(l**2 + omega**2)``, ``phi = atan2(omega, l)``, eq. (F) is
    ``c**2 + omega**2 + 2 c R cos(omega tau + phi)``; it first vanishes at
    ``omega tau + phi = acos(-(c**2 + omega**2) / (2 c R))``, which exists iff
    ``(omega**2 - c**2)**2 <= 4 c**2 l**2`` (the *band*).  ``H(c, l)`` is the minimum of this
    function over the band.

    Examples
    --------
    >>> gershgorin_first_zero().subs({l: 0, c: 1, omega: 1})     # H(c, 0) = pi/(2c)
    pi/2
    """
    R = sp.sqrt(l**2 + omega**2)
    return (sp.acos(-(c**2 + omega**2) / (2 * c * R)) - sp.atan2(omega, l)) / omega


def gershgorin_tangency():
    """The tangency system ``(F, dF/domega)`` whose root ``(omega, tau)`` gives ``H(c, l)``.

    Examples
    --------
    >>> Fe, Fw = gershgorin_tangency()
    >>> sp.simplify(Fw - sp.diff(gershgorin_F(), omega))
    0
    """
    F = gershgorin_F()
    return F, sp.expand(sp.diff(F, omega))


def determinant_lemma(n=3):
    """Both sides of Lemma (lem0), ``det(I + u v^T)`` and ``1 + v^T u``, for generic ``u, v``.

    Examples
    --------
    >>> lhs, rhs = determinant_lemma(3)
    >>> sp.expand(lhs - rhs)
    0
    """
    u = sp.Matrix(sp.symbols(f"u0:{n}"))
    v = sp.Matrix(sp.symbols(f"v0:{n}"))
    return sp.expand((sp.eye(n) + u * v.T).det()), 1 + (v.T * u)[0, 0]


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


@functools.lru_cache(maxsize=None)
def lambdified(name):
    """The mpmath function of ``EXPRESSIONS[name]`` (built once, cached).

    Examples
    --------
    >>> lambdified("F") is lambdified("F")
    True
    """
    if name not in EXPRESSIONS:
        raise ParameterError(f"name: unknown expression {name!r}; known: {sorted(EXPRESSIONS)}")
    expr, args = EXPRESSIONS[name]()
    return sp.lambdify(args, expr, modules="mpmath")


def evaluate(name, *args, dps=None):
    """Evaluate the lambdified ``EXPRESSIONS[name]`` at ``args`` with ``dps`` decimal digits.

    Parameters
    ----------
    name : str
    *args : numbers
        In the order of the expression's argument symbols (see ``EXPRESSIONS``).
    dps : int, optional
        Working precision (default: the current ``mp.dps``).

    Examples
    --------
    >>> with mp.workdps(25):
    ...     print(evaluate("scalar_delay_root", 1, 0, dps=25))   # W_0(-1)
    (-0.3181315052047641353126542 + 1.337235701430689408901162j)
    """
    f = lambdified(name)
    if dps is None:
        dps = mp.mp.dps
    if not isinstance(dps, int) or dps < 1:
        raise ParameterError(f"dps: expected a positive integer, got {dps!r}")
    with mp.workdps(dps):
        conv = [mp.mpmathify(a) for a in args]
        return f(*conv)


# ---------------------------------------------------------------------------- private helpers
def _mode_symbols(n, zero_mode=False):
    th = list(sp.symbols(f"theta0:{n}", nonnegative=True))
    if zero_mode:
        th[0] = sp.Integer(0)
    return th, list(sp.symbols(f"w0:{n}", real=True))


def _large_c_scaled_limit(K, A, D):
    n = K.shape[0]
    M = large_c_rescaled(K, A, D).subs({mu: eps * nu, tau_p: eps * tau_pc})
    M = M.applyfunc(sp.powsimp)
    for i in range(n):
        if D[i, i] == 0:
            M[i, :] = M[i, :] / eps
    return M.applyfunc(lambda e: sp.simplify(e).subs(eps, 0))


def _F_derivs():
    F = gershgorin_F()
    return {
        "F": (F, (omega, c, l, tau)),
        "dF_domega": (sp.diff(F, omega), (omega, c, l, tau)),
        "dF_dtau": (sp.diff(F, tau), (omega, c, l, tau)),
        "d2F_domega2": (sp.diff(F, omega, 2), (omega, c, l, tau)),
        "d2F_domega_dtau": (sp.diff(F, omega, tau), (omega, c, l, tau)),
    }


def _expr_first_zero():
    return gershgorin_first_zero(), (omega, c, l)


def _expr_lambert():
    return lambert_root(), (mu, tau, l, k)


def _expr_scalar():
    # root of mu + exp(-mu tau) = 0: lambert_root with l = 0 and mu -> -1
    return lambert_root().subs({l: 0, mu: -1}), (tau, k)
