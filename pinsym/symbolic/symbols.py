"""The SymPy symbols shared by every derivation (see :mod:`pinsym.symbolic`)."""

from __future__ import annotations

import sympy as sp

__all__ = ["lam", "omega", "z", "t", "c", "l", "tau", "tau_r", "tau_p", "s", "w", "eps", "mu", "nu",
           "tau_pc", "k", "SMALL_C_FORMS"]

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

