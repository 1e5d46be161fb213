"""Tests of pinsym.symbolic: each derivation against the formula as the paper prints it.

The "printed" expressions below are typed from paper/local-pinning-delays.tex (equation
labels in the comments); the derived ones come from pinsym.symbolic.  Symbolic equalities
are exact (``sp.simplify(derived - printed) == 0``); numeric spot checks use ``evalf`` at
50 digits and a tolerance stated with its reason.
"""

import mpmath as mp
import pytest
import sympy as sp

from pinsym import symbolic as sy
from pinsym.errors import ParameterError
from pinsym.symbolic import c, k, l, lam, mu, nu, omega, tau, tau_p, tau_pc, tau_r, w, z

SPOT_TOL = 1e-40   # 50-digit evalf of two algebraically equal expressions: only rounding remains


def _spot(expr_a, expr_b, subs):
    va = sp.N(expr_a.subs(subs), 50)
    vb = sp.N(expr_b.subs(subs), 50)
    assert abs(complex(va - vb)) <= SPOT_TOL * max(1.0, abs(complex(vb)))


# ---------------------------------------------------------------------------- (chpintransdelay)
def test_characteristic_matrix_from_ansatz_matches_printed():
    net = sy.example_network(3)
    K, A, D = net["K"], net["A"], net["D"]
    derived = sy.characteristic_matrix(K, A, D)
    # (chpintransdelay): lam I + K - A exp(-lam tau_r) + c D exp(-lam tau_p)
    printed = lam * sp.eye(3) + K - A * sp.exp(-lam * tau_r) + c * D * sp.exp(-lam * tau_p)
    assert sp.simplify(derived - printed) == sp.zeros(3, 3)
    chi = sy.characteristic_equation(K, A, D)
    assert sp.simplify(chi - sp.expand(printed.det())) == 0
    others = sorted(chi.free_symbols - {lam}, key=str)
    subs = {sym: sp.Rational(i % 7 + 2, 5) for i, sym in enumerate(others)}   # deterministic
    subs[lam] = sp.Rational(1, 3) + sp.I / 5
    _spot(chi, printed.det(), subs)


def test_characteristic_equation_vanishes_at_zero_without_pinning():
    # c = 0: Delta(0) = L is singular (zero Laplacian eigenvalue)
    net = sy.example_network(3, pinned=[0])
    chi = sy.characteristic_equation(net["K"], net["A"], net["D"])
    assert sp.simplify(chi.subs({lam: 0, c: 0})) == 0
    assert sp.simplify(chi.subs(lam, 0) - (net["L"] + c * net["D"]).det()) == 0


# ---------------------------------------------------------------------------- Prop. 1, eq. (F)
def test_F_from_disc_condition_matches_printed():
    # (F): c^2 + omega^2 + 2 c [l cos(omega tau) - omega sin(omega tau)]
    printed = c**2 + omega**2 + 2 * c * (l * sp.cos(omega * tau) - omega * sp.sin(omega * tau))
    derived = sy.gershgorin_F()
    assert sp.simplify(derived - printed) == 0
    _spot(derived, printed, {omega: sp.Rational(7, 5), c: 2, l: 3, tau: sp.Rational(1, 3)})


def test_first_zero_is_a_zero_of_F_and_the_l0_limit():
    F, t1 = sy.gershgorin_F(), sy.gershgorin_first_zero()
    for cv, lv, wv in [(1, 2, sp.Rational(3, 2)), (2, sp.Rational(1, 2), 2), (3, 1, sp.Rational(5, 2))]:
        tv = t1.subs({c: cv, l: lv, omega: wv})
        val = sp.N(F.subs({c: cv, l: lv, omega: wv, tau: tv}), 50)
        assert abs(val) < SPOT_TOL
        assert sp.N(tv, 30) > 0
    # l = 0, omega = c: tau = pi / (2 c)
    assert sp.simplify(t1.subs({l: 0, omega: c}) - sp.pi / (2 * c)) == 0


def test_tangency_system_is_F_and_its_omega_derivative():
    F, Fw = sy.gershgorin_tangency()
    assert sp.simplify(F - sy.gershgorin_F()) == 0
    assert sp.simplify(Fw - sp.diff(sy.gershgorin_F(), omega)) == 0


# ---------------------------------------------------------------------------- (lem0), (eqnxx1)
def test_matrix_determinant_lemma():
    lhs, rhs = sy.determinant_lemma(3)
    assert sp.simplify(lhs - rhs) == 0


def test_single_pin_factorization_matches_printed():
    lhs, rhs, M = sy.single_pin_factorization(3, q=1)
    u = sp.Matrix([0, 1, 0])
    # (eqnxx1): det(M) (1 + c u_q^T M^{-1} u_q exp(-lam tau_p))
    printed = M.det() * (1 + c * (u.T * M.inv() * u)[0, 0] * sp.exp(-lam * tau_p))
    assert sp.simplify(lhs - printed) == 0
    assert sp.simplify(rhs - printed) == 0
    subs = {sym: sp.Rational(i % 5 + 1, i % 3 + 2) for i, sym in enumerate(M)}
    subs.update({c: 2, lam: sp.Rational(1, 2), tau_p: sp.Rational(1, 3)})
    _spot(lhs, printed, subs)


def test_resolvent_by_cramer_and_exact_modal_weights():
    P3 = sp.Matrix([[1, -1, 0], [-1, 2, -1], [0, -1, 1]])
    for q in range(3):
        u = sp.zeros(3, 1)
        u[q] = 1
        direct = (u.T * (lam * sp.eye(3) + P3).inv() * u)[0, 0]
        assert sp.simplify(sy.resolvent_cramer(P3, q) - direct) == 0
        wts = sy.modal_weights_exact(P3, q)
        assert sum(wts.values()) == 1
        # (chsing) with the residue weights is (eqnx1)
        assert sp.simplify(sum(wv / (lam + th) for th, wv in wts.items()) - direct) == 0
    # weights depend on q; the printed reading (zeta = Perron vector, xi = 1) gives 1/3 each
    assert sy.modal_weights_exact(P3, 0) == {0: sp.Rational(1, 3), 1: sp.Rational(1, 2), 3: sp.Rational(1, 6)}
    assert sy.modal_weights_exact(P3, 1) == {0: sp.Rational(1, 3), 3: sp.Rational(2, 3)}


# ---------------------------------------------------------------------------- (AB), (TT), (eqnx3)
def _printed_ab(th, wt):
    # (AB): a = c sum xi zeta theta / (omega^2 + theta^2), b = c sum xi zeta omega / (omega^2 + theta^2)
    a = c * sum(wi * ti / (omega**2 + ti**2) for wi, ti in zip(wt, th))
    b = c * sum(wi * omega / (omega**2 + ti**2) for wi, ti in zip(wt, th))
    return a, b


def test_ab_match_printed_and_split_chsing_as_printed():
    a, b, th, wt = sy.ab_functions(3)
    pa, pb = _printed_ab(th, wt)
    assert sp.simplify(a - pa) == 0
    assert sp.simplify(b - pb) == 0
    re, im, th2, wt2 = sy.chsing_real_imag(3)
    pa, pb = _printed_ab(th2, wt2)
    C, S = sp.cos(omega * tau_p), sp.sin(omega * tau_p)
    # printed system: 1 + a cos - b sin = 0,  b cos + a sin = 0 (the imaginary part is minus it)
    assert sp.simplify(re - (1 + pa * C - pb * S)) == 0
    assert sp.simplify(im + (pb * C + pa * S)) == 0


def test_tt_relations():
    r = sy.tt_relations()
    a, b = sp.symbols("a b", real=True)
    assert sp.simplify(r["cos"] - (-a / (a**2 + b**2))) == 0     # printed "Rearranging gives"
    assert sp.simplify(r["sin"] - (b / (a**2 + b**2))) == 0
    assert sp.simplify(r["modulus"] - (a**2 + b**2)) == 0        # must be 1: (eqnx2)
    assert (r["cos_TT"], r["sin_TT"]) == (-a, b)                  # (TT)


def _printed_eqnx3_lhs(th, wt):
    n = len(th)
    diag = sum((wt[i]) ** 2 / (z + th[i] ** 2) for i in range(n))
    cross = 2 * sum(wt[i] * wt[j] * (th[i] * th[j] + z) / ((z + th[i] ** 2) * (z + th[j] ** 2))
                    for i in range(n) for j in range(i))
    return diag + cross      # = 1 / c^2 in (eqnx3)


def test_secular_equation_matches_printed_eqnx3():
    g, th, wt = sy.secular_equation(3)
    assert sp.simplify(g / c**2 - _printed_eqnx3_lhs(th, wt)) == 0
    subs = {th[0]: 0, th[1]: sp.Rational(3, 2), th[2]: 4, wt[0]: sp.Rational(1, 3),
            wt[1]: sp.Rational(1, 2), wt[2]: sp.Rational(1, 6), c: 2, z: sp.Rational(5, 3)}
    _spot(g / c**2, _printed_eqnx3_lhs(th, wt), subs)


def test_secular_polynomial_has_degree_n_and_the_modulus_form():
    p, th, wt = sy.secular_polynomial(3)
    assert p.degree() == 3
    x = sp.Symbol("x")
    P = sum(wt[i] * sp.Mul(*[(x + th[m]) for m in range(3) if m != i]) for i in range(3))
    Pj = sp.expand(P.subs(x, sp.I * omega))
    modulus = sp.expand(Pj * sp.conjugate(Pj)).subs(omega, sp.sqrt(z))
    form = c**2 * modulus - sp.Mul(*[(z + ti**2) for ti in th])
    assert sp.simplify(p.as_expr() - form) == 0
    # the positive roots of the polynomial solve (eqnx3)
    subs = {th[0]: 0, th[1]: 1, th[2]: 3, wt[0]: sp.Rational(1, 3), wt[1]: sp.Rational(1, 2),
            wt[2]: sp.Rational(1, 6), c: 2}
    roots = [r for r in sp.Poly(p.as_expr().subs(subs), z).nroots(n=40) if r.is_real and r > 0]
    assert len(roots) == 1
    lhs = _printed_eqnx3_lhs(th, wt).subs(subs).subs(z, roots[0])
    assert abs(sp.N(lhs - sp.Rational(1, 4), 40)) < 1e-30   # nroots at 40 digits


def test_secular_partial_fractions():
    expr, gam, th, wt = sy.secular_partial_fractions(3)
    g, th2, wt2 = sy.secular_equation(3, zero_mode=True)
    assert sp.simplify(expr - g) == 0
    # the residues add up to (sum w)^2: a^2 + b^2 ~ c^2 (sum w)^2 / z as z -> oo
    assert sp.simplify(wt[0]**2 + sum(gam) - sum(wt) ** 2) == 0


# ---------------------------------------------------------------------------- (chsing1) -> (eqnx22)
def test_lambert_substitution_turns_chsing1_into_eqnx22():
    t1, t22, th, wk = sy.lambert_substitution()
    assert sp.simplify(t1 - t22) == 0
    _spot(t1, t22, {w: sp.Rational(1, 3) + sp.I / 2, c: 2, l: 3, tau_p: sp.Rational(1, 4),
                    th: sp.Rational(5, 2), wk: sp.Rational(1, 5)})


def test_lambert_root_solves_the_scalar_equation():
    r = sy.lambert_root()
    for kv in (-2, -1, 0, 1, 2):
        vals = {mu: sp.Rational(-3, 2), tau: sp.Rational(1, 2), l: 2, k: kv}
        lv = sp.N(r.subs(vals), 50)
        res = sp.N(lv + 2 - vals[mu] * sp.exp(-lv * vals[tau]), 50)
        assert abs(complex(res)) < SPOT_TOL


# ---------------------------------------------------------------------------- (lambda11), (approxc)
SMALL_C_CASES = [
    (sp.Matrix([[1, -1], [-1, 1]]), sp.diag(1, 0)),                          # 2-node path
    (sp.Matrix([[1, -1, 0], [-1, 2, -1], [0, -1, 1]]), sp.diag(0, 1, 0)),    # 3-node path, middle
    (sp.Matrix([[1, 0, -1], [-2, 2, 0], [0, -1, 1]]), sp.diag(1, 0, 0)),     # weighted directed cycle
    (sp.Matrix([[2, -1, -1], [-1, 1, 0], [-1, 0, 1]]), sp.diag(0, 1, 1)),    # star, two pins
]


@pytest.mark.parametrize("L, D", SMALL_C_CASES)
def test_small_c_coefficients_against_implicit_differentiation(L, D):
    l1, l2 = sy.small_c_coefficients(L, D)
    i1, i2 = sy.small_c_implicit(L, D)
    assert sp.simplify(l1 - i1) == 0
    assert sp.simplify(l2 - i2) == 0
    # printed (lambda11) with psi^T A phi, and (approxc) with psi^T K phi
    n = L.shape[0]
    K = sp.diag(*[L[i, i] for i in range(n)])
    A = K - L
    psi = L.T.nullspace()[0]
    psi = psi / sum(psi)
    phi = sp.ones(n, 1)
    lambda11 = -(psi.T * D * phi)[0, 0] / (1 + tau_r * (psi.T * A * phi)[0, 0])
    approxc = -(psi.T * D * phi)[0, 0] / (1 + tau_r * (psi.T * K * phi)[0, 0])
    assert sp.simplify(i1 - lambda11) == 0
    assert sp.simplify(i1 - approxc) == 0


def test_small_c_general_first_order_formula():
    l1, l2 = sy.small_c_coefficients()
    pDp, pAp = sy.SMALL_C_FORMS[:2]
    assert sp.simplify(l1 - (-pDp / (1 + tau_r * pAp))) == 0
    # tau_r = 0: lambda_1^2 = psi^T D L^# D phi - tau_p (psi^T D phi)^2
    assert sp.simplify(l2.subs(tau_r, 0) - (sy.SMALL_C_FORMS[5] - tau_p * pDp**2)) == 0


# ---------------------------------------------------------------------------- large c
def test_large_c_rescaling_matches_printed():
    net = sy.example_network(3, pinned=[0])
    K, A, D = net["K"], net["A"], net["D"]
    eps = sy.eps
    derived = sy.large_c_rescaled(K, A, D)
    # (large_tau_ch): mu I + eps K - eps A exp(-mu tau_r / eps) + D exp(-mu tau_p / eps)
    printed = mu * sp.eye(3) + eps * K - eps * A * sp.exp(-mu * tau_r / eps) + D * sp.exp(-mu * tau_p / eps)
    assert sp.simplify(derived - printed) == sp.zeros(3, 3)


def test_large_c_reduced_system_matches_printed():
    net = sy.example_network(3, pinned=[0])
    K, A = net["K"], net["A"]
    red = sy.large_c_reduced(K, A, [0])
    K2, A22 = K.extract([1, 2], [1, 2]), A.extract([1, 2], [1, 2])
    # (large_c_equ): y' = -K2 y + A22 y(t - tau_r) -> nu I + K2 - A22 exp(-nu tau_r)
    printed = nu * sp.eye(2) + K2 - A22 * sp.exp(-nu * tau_r)
    assert sp.simplify(red - printed) == sp.zeros(2, 2)
    lim = sy.large_c_limit_determinant(K, A, [0])
    assert sp.simplify(lim - printed.det()) == 0
    assert tau_pc not in lim.free_symbols   # the pinning delay drops out at first order


def test_scalar_delay_crossing_gives_pi_over_two():
    r = sy.scalar_delay_crossing()
    assert r["omega"] == 1 and r["tau"] == sp.pi / 2
    root = sp.I + sp.exp(-sp.I * sp.pi / 2)       # mu = j at tau = pi/2
    assert sp.simplify(root) == 0
    # just below pi/2 the principal root has Re < 0, just above Re > 0
    with mp.workdps(30):
        f = sy.lambdified("scalar_delay_root")
        assert mp.re(f(mp.pi / 2 - mp.mpf("1e-6"), 0)) < 0 < mp.re(f(mp.pi / 2 + mp.mpf("1e-6"), 0))


# ---------------------------------------------------------------------------- lambdify
LAMBDA_POINTS = {
    "F": ("1.3", "0.7", "2.1", "0.45"),
    "dF_domega": ("1.3", "0.7", "2.1", "0.45"),
    "dF_dtau": ("1.3", "0.7", "2.1", "0.45"),
    "d2F_domega2": ("1.3", "0.7", "2.1", "0.45"),
    "d2F_domega_dtau": ("1.3", "0.7", "2.1", "0.45"),
    "gershgorin_first_zero": ("1.1", "1.0", "0.8"),
    "lambert_root": ("-1.5", "0.5", "2", 1),
    "scalar_delay_root": ("0.9", -1),
}


@pytest.mark.parametrize("name", sorted(sy.EXPRESSIONS))
def test_every_lambdified_function_matches_evalf(name):
    assert set(LAMBDA_POINTS) == set(sy.EXPRESSIONS)
    expr, args = sy.EXPRESSIONS[name]()
    point = LAMBDA_POINTS[name]
    got = sy.evaluate(name, *point, dps=50)   # strings: the same decimal point in both
    ref = sp.N(expr.subs({a: sp.Float(p, 60) if isinstance(p, str) else p
                          for a, p in zip(args, point)}), 50)
    # 50 digits in both: agreement to 1e-40 leaves 10 digits for rounding and cancellation
    with mp.workdps(50):
        ref_mp = mp.mpc(str(sp.re(ref)), str(sp.im(ref)))
        assert abs(mp.mpc(got) - ref_mp) <= mp.mpf("1e-40") * max(1, abs(ref_mp))


def test_lambdified_is_cached_and_evaluate_validates():
    assert sy.lambdified("F") is sy.lambdified("F")
    with pytest.raises(ParameterError, match="name"):
        sy.lambdified("nope")
    with pytest.raises(ParameterError, match="dps"):
        sy.evaluate("F", 1, 1, 1, 1, dps=0)
    before = mp.mp.dps
    sy.evaluate("F", 1, 1, 1, 1, dps=60)
    assert mp.mp.dps == before          # never assigns mp.dps
