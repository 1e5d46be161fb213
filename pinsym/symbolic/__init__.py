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

=============================  =================================================================
:mod:`~.symbols`               the symbols below
:mod:`~.model`                 the model, (chpintransdelay), Proposition 1's ``F``, Lemma 1
:mod:`~.single_pin`            Section IV: (eqnxx1), (chsing), (AB), (TT), (eqnx2)/(eqnx3), (eqnx22)
:mod:`~.perturbation`          Section V: (lambda11) and the second order, (large_tau_ch), (large_c_equ)
:mod:`~.lambdify`              :data:`EXPRESSIONS`, :func:`lambdified`, :func:`evaluate`
=============================  =================================================================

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

from .symbols import (SMALL_C_FORMS, c, eps, k, l, lam, mu, nu, omega, s, t, tau, tau_p, tau_pc, tau_r, w,
                      z)
from .model import (characteristic_equation, characteristic_matrix, determinant_lemma, example_network,
                    gershgorin_F, gershgorin_first_zero, gershgorin_tangency)
from .single_pin import (ab_functions, chsing_real_imag, lambert_root, lambert_substitution,
                         modal_sum, modal_weights_exact, resolvent_cramer, secular_equation,
                         secular_partial_fractions, secular_polynomial, single_pin_factorization,
                         tt_relations)
from .perturbation import (large_c_limit_determinant, large_c_reduced, large_c_rescaled,
                           scalar_delay_crossing, small_c_coefficients, small_c_implicit)
from .lambdify import EXPRESSIONS, evaluate, lambdified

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
