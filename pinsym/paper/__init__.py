"""The paper-companion layer: the paper's parameters, printed numbers, network and panels.

Equation and figure labels are those of ``paper/local-pinning-delays.tex``.  Values
marked *instance* depend on the paper's random network, which the paper does not give;
they are kept to compare orders of magnitude, never as exact references.

===================================  =======================================================
:data:`ER_NETWORK`, ``FIG_*``,       the parameters of the paper's network and figures, as
:data:`LARGE_C_DELAY_LIMIT`          printed (one source of truth for notebooks and tests)
:data:`PRINTED`, :data:`REPRODUCED`  numbers the text prints; the paper's side of the table
                                     ``quantity | paper | this run`` of ``pinsym reproduce``
:func:`network`                      the paper's network: the first connected draw of
                                     ``G(100, 0.03)`` from seed 0, 30 % pinned
                                     (:mod:`pinsym.paper.instance`)
:func:`edge_probability`             ``p``, or ``p = d / (n - 1)`` from a mean degree ``d``
:func:`small_c_panel`,               the Section V panels, Figs. Fig4_small_c and Fig5, and
:func:`large_c_panel`,               the records they return (:mod:`pinsym.paper.panels`)
:class:`SmallCPanel`,
:class:`LargeCPanel`
:func:`loglog_slope`                 least-squares order ``p`` of ``err ~ C x**p``
:func:`gershgorin_margin_table`,     the tables of notebooks 01 and 03: ``H(c, l)`` against
:func:`degree_l_network`,            exact margins, Lambert-W roots against the engine
:func:`lambert_engine_comparison`    (:mod:`pinsym.paper.tables`)
:mod:`pinsym.paper.charts`           the paper's bounds over exact stability charts, the
                                     gap exact / bound, runs of root counts along a line, a
                                     directed weighted network (notebook 06)
:mod:`pinsym.paper.audit`            the audit of the paper's claims, one computed verdict per
                                     checkable statement (notebook 07)
:mod:`pinsym.paper.design`           which nodes to pin: exact single-pin rankings against the
                                     rules of thumb, greedy against exhaustive, degree and random
                                     sets, Prop. 4's small-c choice (notebook 08)
:mod:`pinsym.paper.ensembles`        Prop. 4's small-c claims on ensembles of paired random
                                     graphs: exact decay rates, bands, the fraction of draws
                                     in which each claim holds (notebook 09)
===================================  =======================================================

This layer sits on top of the library: it imports pinsym's engine, the library never imports
it (``tests/test_layers.py``).

>>> round(FIG_SINGLE_REGION["tau_p_stable"] / 0.9, 4), round(FIG_SINGLE_REGION["tau_p_unstable"] / 1.1, 4)
(0.8582, 0.8583)
"""

from __future__ import annotations

import math

__all__ = ["ER_NETWORK", "FIG_GERSHGORIN", "FIG_SINGLE_REGION", "FIG_SMALL_C", "FIG_LARGE_C",
           "LARGE_C_DELAY_LIMIT", "PRINTED", "REPRODUCED", "network", "edge_probability",
           "SMALL_C_PARAMETERS", "SmallCPanel", "LargeCPanel", "small_c_panel", "large_c_panel",
           "loglog_slope", "degree_l_network", "MarginRow", "gershgorin_margin_table", "LambertComparison",
           "lambert_engine_comparison", "charts", "audit", "design", "ensembles"]

#: The Erdos-Renyi network of Sections IV and V: n = 100 nodes, linking probability 0.03.
#: The paper does not give its instance; pinsym's is :func:`network`, the first connected draw
#: from seed 0 (:func:`pinsym.graphs.connected_gnp`; realised mean degree 3.24).  Fig. 4's
#: caption quotes a mean degree of 3.4 (of the paper's instance).
ER_NETWORK = {"n": 100, "p": 0.03, "mean_degree": 3.4}

#: Figure Fig1 (in the ``\\ignore{}`` block of Prop. 1): H(c, l) against c for l = 5, and
#: against the degree l for c = 1.
FIG_GERSHGORIN = {"l_fixed": 5.0, "c_fixed": 1.0}

#: Figure single_region: first node pinned, tau_r = 0; points (c, tau_p) = (4.48, 0.7724)
#: (stable, blue star) and (4.48, 0.9441) (unstable, red star), "+-10 % of tau_p^M".
FIG_SINGLE_REGION = {"pinned": 0, "tau_r": 0.0, "c": 4.48, "tau_p_stable": 0.7724,
                     "tau_p_unstable": 0.9441, "relative_offset": 0.10}

#: Figure Fig4_small_c: tau_p = 0.1 and the fixed values of its caption (its mean degree is the
#: caption's, of the paper's instance; passed to a panel it draws G(100, 3.4 / 99) instead of
#: the paper's network, whose realised mean degree is 3.24).
FIG_SMALL_C = {"tau_p": 0.1, "c": 0.1, "f": 0.3, "tau_r": 0.1, "mean_degree": 3.4}

#: Figure Fig5: n = 100, m = 30 pinned, tau_r = 0.1; the text takes tau_p = 1/c, the caption
#: says tau_r = tau_p = 0.1.
FIG_LARGE_C = {"n": 100, "m": 30, "f": 0.3, "tau_r": 0.1, "tau_p_text": "1/c", "tau_p_caption": 0.1,
               "mean_degree": 3.4}

#: Prop. 5 requires tau_p c < pi/2: the roots of mu + exp(-mu tau) have Re < 0 iff tau < pi/2.
LARGE_C_DELAY_LIMIT = math.pi / 2

#: Numbers printed in the text, with the quantity they are (instance-dependent where marked).
PRINTED = {
    "tau_p_M_at_c_4.48 (instance)": FIG_SINGLE_REGION["tau_p_stable"] / (1 - FIG_SINGLE_REGION["relative_offset"]),
    "tau_p c limit (Prop. 5)": LARGE_C_DELAY_LIMIT,
}

#: The paper's side of the table that ``pinsym reproduce`` prints: per notebook, the quantities
#: its last cell records (:func:`pinsym.reproduce.record`) and what the paper prints or claims
#: for them (a number, or a claim as a short str).  Quantities a notebook records that the paper
#: does not print follow in the table with a dash.  "(instance)" marks numbers of the paper's
#: random network, which the paper does not give; ours is a different draw.
REPRODUCED = {
    "01-gershgorin-delay-bound": {
        "min exact margin / H(c, l) (Prop. 1: >= 1)": ">= 1",
        "H(c, l) decreasing in c and in l": True,          # text of the \\ignore{} block
    },
    "02-single-node-pinning": {
        "tau_p^M at c = 4.48 (instance)": round(PRINTED["tau_p_M_at_c_4.48 (instance)"], 4),
        "stable star 0.9 tau_p^M (instance)": FIG_SINGLE_REGION["tau_p_stable"],
        "unstable star 1.1 tau_p^M (instance)": FIG_SINGLE_REGION["tau_p_unstable"],
        "verdict at 0.9 tau_p^M": "stable",
        "verdict at 1.1 tau_p^M": "unstable",
    },
    "03-lambert-w-homogeneous": {
        "Lambert-W verdict = engine verdict": "all",       # Prop. single_pin_thm2
    },
    "04-small-pinning-strength": {
        "mean degree (instance)": ER_NETWORK["mean_degree"],
        "pinned fraction m / n": FIG_SMALL_C["f"],
        "order of |est - exact| in c (c <= 0.2)": "o(c)",  # Prop. 4: lambda_1 = lambda_1^1 c + o(c)
    },
    "05-large-pinning-strength": {
        "c tau_p limit (Prop. 5)": LARGE_C_DELAY_LIMIT,
        "mean degree (instance)": FIG_LARGE_C["mean_degree"],
        "pinned nodes m": FIG_LARGE_C["m"],
        "order of |lambda_1 - mu*| in c (c >= 10)": "o(1)",  # eq. (lambda_large_c)
    },
    "06-exact-stability-charts": {
        "min exact / tau_p* (Prop. 1: >= 1)": ">= 1",     # Prop. 1: stable for tau_p < tau_p^*
        "exact / tau_p^M, one pinned node (Prop. single_pin_thm1: >= 1)": ">= 1",   # stable for tau_p < tau_p^M
    },
}


# The network and the panels come last: they read the parameters above.
from .instance import edge_probability, network  # noqa: E402
from .panels import (SMALL_C_PARAMETERS, LargeCPanel, SmallCPanel, large_c_panel,  # noqa: E402
                     loglog_slope, small_c_panel)
from .tables import (LambertComparison, MarginRow, degree_l_network, gershgorin_margin_table,  # noqa: E402
                     lambert_engine_comparison)
from . import charts  # noqa: E402  (the bounds over the exact charts of notebook 06)
from . import audit  # noqa: E402  (the audit of the claims, on top of the above)
from . import design  # noqa: E402  (the choice of the pinned nodes, notebook 08)
from . import ensembles  # noqa: E402  (Prop. 4's claims on ensembles of random graphs, notebook 09)
