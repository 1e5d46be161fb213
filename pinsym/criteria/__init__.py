"""The stability criteria and asymptotics of Lu & Atay [1]_ as functions of a network.

=================================  ==========================================================
:func:`gershgorin_delay_bound`     ``H(c, l)`` behind Proposition 1 (eqs. F, taup)
:func:`tau_p_star`                 Proposition 1's ``tau_p^*`` = min over pinned nodes of ``H``
:func:`single_pin_delay_bound`     Proposition single_pin_thm1: ``tau_p^M``, ``omega``, ``Z``
:func:`single_pin_delay_curve`     the same for many ``c`` (modal data computed once)
:func:`single_pin_delay_bounds`    the same for every node as the single pinned node
:func:`single_pin_modal_weights`   eigenvalues ``theta_i`` and weights ``xi_i zeta_i`` of (chsing)
:func:`lambert_w_roots`            Proposition single_pin_thm2 (``tau_r = tau_p``, ``L_ii = l``)
:func:`small_c_slope`              ``lambda_1^1`` of eqs. (lambda11), (approxc)
:func:`small_c_coefficients`       ``(lambda_1^1, lambda_1^2)``, the second order not in [1]_
:func:`small_c_estimate`           eq. (est), optionally to second order
:func:`large_c_limit`              Proposition 5: dominant root of (large_c_equ)
=================================  ==========================================================

Modules: :mod:`~pinsym.criteria.gershgorin` (Proposition 1), :mod:`~pinsym.criteria.single_pin`
(Section IV, Proposition single_pin_thm1), :mod:`~pinsym.criteria.lambert` (Proposition
single_pin_thm2), :mod:`~pinsym.criteria.perturbation` (Section V).

The formulas are derived and checked against the paper in :mod:`pinsym.symbolic`.

Examples
--------
>>> import networkx as nx
>>> from pinsym import PinnedNetwork
>>> from pinsym.criteria import gershgorin_delay_bound, single_pin_delay_bound
>>> round(gershgorin_delay_bound(1.0, 0.0), 12)          # l = 0: H = pi / (2 c)
1.570796326795
>>> net = PinnedNetwork.from_graph(nx.path_graph(2), pinned=[0], c=1.0)
>>> r = single_pin_delay_bound(net, dps=20)
>>> float(r.tau_p)    # c**2 (z + 1) = z (z + 4), tau = acos(-c/(z + 4)) / sqrt(z)
3.28095861998...

References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from .gershgorin import GERSHGORIN_SCAN, gershgorin_delay_bound, tau_p_star
from .lambert import lambert_w_roots
from .perturbation import large_c_limit, small_c_coefficients, small_c_estimate, small_c_slope
from .single_pin import (DIAGONALISABLE_COND, GROUP_RTOL, REAL_SPECTRUM_RTOL, WEIGHT_ATOL, SinglePinBound,
                         SinglePinCurve, single_pin_delay_bound, single_pin_delay_bounds,
                         single_pin_delay_curve, single_pin_modal_weights)

__all__ = [
    "GERSHGORIN_SCAN", "GROUP_RTOL", "WEIGHT_ATOL", "REAL_SPECTRUM_RTOL", "DIAGONALISABLE_COND",
    "gershgorin_delay_bound", "tau_p_star",
    "SinglePinBound", "SinglePinCurve", "single_pin_delay_bound", "single_pin_delay_bounds",
    "single_pin_delay_curve", "single_pin_modal_weights",
    "lambert_w_roots",
    "small_c_slope", "small_c_coefficients", "small_c_estimate",
    "large_c_limit",
]
