"""pinsym: stability of pinning-controlled networks with transmission and pinning delays.

A symbolic-numeric companion to W. Lu and F. M. Atay, *Local pinning of networks of
multi-agent systems with transmission and pinning delays* (IEEE Trans. Automat. Control):
the model and hypothesis (H), certified rightmost characteristic roots, the paper's
criteria derived in SymPy and evaluated in mpmath, simulation, and the paper's figures.

>>> import networkx as nx, pinsym as ps
>>> net = ps.PinnedNetwork.from_graph(nx.cycle_graph(10), pinned=[0], c=1.0, tau_r=0.1, tau_p=0.2)
>>> ps.is_stable(net)
True
"""

from .errors import (AssumptionError, ConvergenceError, GraphFormatError, HypothesisViolation, LaplacianError,
                     ParameterError, PinnedSetError, PinsymError)
from .model import PinnedNetwork
from ._run import BudgetExceeded
from .spectrum import (CertificateTooCostly, CertificateWarning, Root, characteristic_matrix,
                       count_roots_right_of, dominant_root, is_stable, refine, rightmost_roots, root_bound)
from .criteria import (SinglePinBound, SinglePinCurve, gershgorin_delay_bound, lambert_w_roots, large_c_limit,
                       single_pin_delay_bound, single_pin_delay_curve, single_pin_modal_weights,
                       small_c_coefficients, small_c_estimate, small_c_slope, tau_p_star)
from .simulate import LyapunovEstimate, Trajectory, default_dt, lyapunov_exponent, simulate
from .margins import Crossing, DelayMargin, delay_margin
from .sensitivity import root_sensitivity
from .boundaries import StabilityBoundary, stability_boundary
from .charts import ChartInconsistency, CrossingCurve, CrossingCurves, StabilityChart, crossing_curves, stability_chart
from .design import PinRanking, PinSelection, evaluate_pin_sets, evaluate_pins, rank_pins, select_pins
from .graphs import connected_gnp, pin_every, pin_random, read_edgelist
from . import boundaries, charts, design, graphs, margins, paper, parallel, plotting, reproduce, sensitivity, sweeps



def __getattr__(name):
    """``pinsym.symbolic`` (the SymPy derivations) is imported on first use: SymPy takes about
    0.7 s to import, which a command-line call that needs no derivation should not pay."""
    if name == "symbolic":
        import importlib

        return importlib.import_module(".symbolic", __name__)
    raise AttributeError(f"module 'pinsym' has no attribute {name!r}")


__version__ = "0.1.0"  # the one place of the version (pyproject.toml reads it)

__citation__ = """W. Lu and F. M. Atay, "Local pinning of networks of multi-agent systems with
transmission and pinning delays", IEEE Transactions on Automatic Control."""

__all__ = [
    "PinnedNetwork",
    "Root", "characteristic_matrix", "rightmost_roots", "dominant_root", "count_roots_right_of",
    "is_stable", "refine", "root_bound",
    "gershgorin_delay_bound", "tau_p_star", "SinglePinBound", "SinglePinCurve", "single_pin_delay_bound",
    "single_pin_delay_curve", "single_pin_modal_weights", "lambert_w_roots", "small_c_slope",
    "small_c_coefficients", "small_c_estimate", "large_c_limit",
    "Trajectory", "LyapunovEstimate", "simulate", "lyapunov_exponent", "default_dt",
    "delay_margin", "Crossing", "DelayMargin", "stability_boundary", "StabilityBoundary", "root_sensitivity",
    "crossing_curves", "stability_chart", "CrossingCurve", "CrossingCurves", "StabilityChart",
    "rank_pins", "select_pins", "evaluate_pins", "evaluate_pin_sets", "PinRanking", "PinSelection",
    "connected_gnp", "pin_every", "pin_random", "read_edgelist",
    "PinsymError", "ParameterError", "GraphFormatError", "LaplacianError", "PinnedSetError", "HypothesisViolation",
    "AssumptionError", "ConvergenceError", "CertificateTooCostly", "CertificateWarning", "BudgetExceeded",
    "ChartInconsistency",
]
