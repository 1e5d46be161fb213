"""pinsym: stability of pinning-controlled networks with transmission and pinning delays."""

from .errors import (AssumptionError, ConvergenceError, HypothesisViolation, LaplacianError,
                     ParameterError, PinnedSetError, PinsymError)
from .model import PinnedNetwork

__version__ = "0.1.0"

__all__ = [
    "PinnedNetwork",
    "PinsymError", "ParameterError", "LaplacianError", "PinnedSetError", "HypothesisViolation",
    "AssumptionError", "ConvergenceError",
]
