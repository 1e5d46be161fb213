"""The model, its characteristic equation (chpintransdelay), Proposition 1's ``F`` and Lemma 1."""

from __future__ import annotations

import sympy as sp

from .symbols import (c, l, lam, omega, t, tau, tau_p, tau_r)

__all__ = ['example_network', 'characteristic_matrix', 'characteristic_equation', 'gershgorin_F', 'gershgorin_first_zero', 'gershgorin_tangency', 'determinant_lemma']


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
