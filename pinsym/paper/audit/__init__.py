"""The audit of the paper's claims: one computed verdict per checkable statement of Lu & Atay [1]_.

Each ``check_*`` function computes its evidence with pinsym's engine, criteria and derivations
and returns a :class:`Claim`: where the statement is in the paper (equation, proposition or
figure label of ``paper/local-pinning-delays.tex``), the statement with its reading where it
is ambiguous, a verdict -- ``"holds"``, ``"fails"`` or ``"holds only under a condition"``
(then the condition) -- decided by the computation (a counterexample found, a monotonicity
violated on a grid, an exact-to-bound ratio), never typed in, and the evidence as a short text
and a dict of its key numbers.  :func:`claims_audit` runs them all in paper order, notebook
``07-claims-audit`` shows them and writes the table to ``figures/07-claims-audit.json``, which
``pinsym reproduce`` prints after its quantity table.

=====================================  ====================================================
:class:`Claim`, :func:`verdict`        one row of the audit; the verdict rule
:func:`claims_audit`, :data:`CHECKS`   every check, in paper order
:func:`format_audit`                   the claims as a text table
:func:`audit_record`,                  the claims as flat ``record`` values and back (for
:func:`claims_from_record`             ``figures/07-claims-audit.json`` and ``pinsym reproduce``)
:func:`single_pin_comparison`,         the shared computations: ``tau_p^M(c)`` under both readings
:func:`pinned_node_scan`,              against the exact boundary; ``tau_p^M`` per pinned node;
:func:`prop4_ensemble`                 Proposition 4's trends on an ensemble of ``G(n, p)`` draws
``check_*``                            one function per claim
=====================================  ====================================================

Modules: :mod:`~pinsym.paper.audit.claims` (the record, the verdict rule, the table),
:mod:`~pinsym.paper.audit.shared` (the shared computations), and the checks by section of the
paper: :mod:`~pinsym.paper.audit.gershgorin` (III, Proposition 1), :mod:`~pinsym.paper.audit.single_pin`
(IV, one pinned node), :mod:`~pinsym.paper.audit.perturbation` (V, small and large ``c``).

The two readings of eq. (eqnx11)
--------------------------------
The paper defines ``zeta^T = u_q^T Q`` ("the q-th left eigenvector") and ``xi = Q^{-1} u_q``
("the q-th right eigenvector") with ``L = Q^{-1} J Q`` and ``theta_q = 0``; read literally,
``zeta`` is the left Perron vector (``sum zeta = 1``, Prop. single_pin_thm1) and ``xi = 1``,
so the weights of (chsing) are ``xi_i zeta_i = zeta_i`` (``1/n`` for an undirected graph):
``reading="printed"``.  What (chsing) needs to equal (eqnx1) is
``u_q^T (lam I + L)^{-1} u_q = (u_q^T Q^{-1}) (lam I + J)^{-1} (Q u_q)``: the ``q``-th
components of the ``i``-th right and left eigenvectors, ``reading="derived"``
(:func:`pinsym.criteria.single_pin_modal_weights`).  The claims that involve ``zeta, xi`` are
checked under both, and a claim true under one reading only "holds only under" it.

Verdict rules (stated once, used by every check)
------------------------------------------------
* ``"holds"``: the statement is true in every case computed (and, for an ensemble, in at least
  :data:`ENSEMBLE_MAJORITY` of the draws with the ensemble mean in the stated direction).
* ``"holds only under a condition"``: false as stated, true under a condition the paper does
  not state (a reading, a hypothesis), both computed; the condition says which.
* ``"fails"``: false as stated, no such condition found; the evidence gives the counterexample.

References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.

Examples
--------
>>> c = check_zeta_xi_positive()
>>> c.id, c.verdict
('zeta-xi-positive', 'holds only under a condition')
>>> print(format_audit([c]).splitlines()[0])
 # | claim            | where                               | verdict
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .claims import (CONDITIONAL, ENSEMBLE_MAJORITY, FAILS, HOLDS, VERDICTS, Claim, audit_record, claims_from_record,
                     format_audit, verdict)
from .gershgorin import check_degree_advice, check_h_decreasing, check_prop1_bound, check_prop1_sup
from .perturbation import (check_fig4_error_trends, check_fig5_caption, check_i_n_minus_m, check_mean_degree,
                           check_prop4_first_order, check_prop4_mean_degree, check_prop4_pinned, check_prop4_tau_r,
                           check_prop5_limit, check_prop5_pi_half, check_psi_phi_swap)
from .shared import (DIGRAPH_3Z_EDGES, DIRECTED_CHORDS_EDGES, EnsembleSweep, PinnedNodeScan, Prop4Ensemble,
                     SinglePinComparison, pinned_node_scan, prop4_ensemble, single_pin_comparison)
from .single_pin import (check_eqnx11_definitions, check_lambert, check_largest_z, check_remark_pinned_node,
                         check_secular_degree, check_single_pin_bound, check_single_region_offset,
                         check_tau_m_approximates, check_tau_m_decreasing, check_zeta_xi_positive)

if TYPE_CHECKING:
    from concurrent.futures import Executor

__all__ = ["HOLDS", "FAILS", "CONDITIONAL", "VERDICTS", "ENSEMBLE_MAJORITY", "DIGRAPH_3Z_EDGES",
           "DIRECTED_CHORDS_EDGES", "Claim", "verdict", "SinglePinComparison", "PinnedNodeScan",
           "EnsembleSweep", "Prop4Ensemble", "single_pin_comparison", "pinned_node_scan", "prop4_ensemble",
           "check_prop1_sup", "check_prop1_bound", "check_h_decreasing", "check_degree_advice",
           "check_eqnx11_definitions", "check_single_pin_bound", "check_zeta_xi_positive", "check_largest_z",
           "check_remark_pinned_node", "check_secular_degree", "check_tau_m_decreasing",
           "check_tau_m_approximates", "check_single_region_offset", "check_lambert", "check_psi_phi_swap",
           "check_prop4_first_order", "check_prop4_pinned", "check_prop4_tau_r", "check_prop4_mean_degree",
           "check_fig4_error_trends", "check_mean_degree", "check_prop5_pi_half", "check_prop5_limit",
           "check_i_n_minus_m", "check_fig5_caption", "CHECKS", "claims_audit", "format_audit",
           "audit_record", "claims_from_record"]


# ===================================================================== the audit as a whole
#: The checks in paper order; :func:`claims_audit` calls them with the shared computations.
CHECKS = (check_prop1_sup, check_prop1_bound, check_h_decreasing, check_degree_advice, check_eqnx11_definitions,
          check_single_pin_bound, check_zeta_xi_positive, check_largest_z, check_remark_pinned_node,
          check_secular_degree, check_tau_m_decreasing, check_tau_m_approximates, check_single_region_offset,
          check_lambert, check_psi_phi_swap, check_prop4_first_order, check_prop4_pinned, check_prop4_tau_r,
          check_prop4_mean_degree, check_fig4_error_trends, check_mean_degree, check_prop5_pi_half,
          check_prop5_limit, check_i_n_minus_m, check_fig5_caption)


def claims_audit(*, ensemble_size: int = 12, seed: int = 0, executor: Executor | str | None = None,
                 ensemble: Prop4Ensemble | None = None, curves: SinglePinComparison | None = None,
                 scan: PinnedNodeScan | None = None) -> tuple[Claim, ...]:
    """Every claim of :data:`CHECKS`, in paper order, with the shared computations done once.

    Parameters
    ----------
    ensemble_size : int
        Draws per point of Prop. 4's ensemble (:func:`prop4_ensemble`).
    seed : int
        Seed of the ensemble and of the Monte Carlo of :func:`check_mean_degree`.
    executor : concurrent.futures.Executor, "serial" or "processes", optional
        For the ensemble and the exact boundary (default: a process pool when it pays).
    ensemble, curves, scan : optional
        Results of :func:`prop4_ensemble`, :func:`single_pin_comparison` and
        :func:`pinned_node_scan` computed already (a notebook plots them too).

    Returns
    -------
    tuple of Claim

    Raises
    ------
    ParameterError
        For ``ensemble_size`` or ``seed`` out of range.

    Notes
    -----
    At the defaults it takes 35-55 s on a 2-core machine (measured under the load of other
    jobs): about a third is Proposition 4's ensemble (16 certified dominant roots per draw),
    a fifth the exact boundary and the single-pin curves of Fig. single_region, the rest the
    checks' own root counts.  ``executor`` speeds up the ensemble when cores are free.
    """
    ens = prop4_ensemble(ensemble_size, seed, executor=executor) if ensemble is None else ensemble
    curves = single_pin_comparison(executor=executor) if curves is None else curves
    scan = pinned_node_scan() if scan is None else scan
    shared = {check_degree_advice: {"scan": scan}, check_single_pin_bound: {"scan": scan},
              check_remark_pinned_node: {"scan": scan}, check_tau_m_decreasing: {"curves": curves},
              check_tau_m_approximates: {"curves": curves}, check_prop4_pinned: {"ensemble": ens},
              check_prop4_tau_r: {"ensemble": ens}, check_prop4_mean_degree: {"ensemble": ens},
              check_fig4_error_trends: {"ensemble": ens}, check_mean_degree: {"seed": seed}}
    return tuple(check(**shared.get(check, {})) for check in CHECKS)

