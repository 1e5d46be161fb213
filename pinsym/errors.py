"""Exceptions raised by pinsym.

Every error that a user mistake can cause is a :class:`PinsymError`, which is
also a :class:`ValueError`, so ``except ValueError`` keeps working for callers
that do not know pinsym.  Messages name the offending parameter and its value.

Examples
--------
>>> from pinsym.errors import PinsymError, ParameterError
>>> issubclass(ParameterError, PinsymError) and issubclass(PinsymError, ValueError)
True
"""

__all__ = [
    "PinsymError",
    "ParameterError",
    "GraphFormatError",
    "LaplacianError",
    "PinnedSetError",
    "HypothesisViolation",
    "AssumptionError",
    "ConvergenceError",
]


class PinsymError(ValueError):
    """Base class of every error raised by pinsym for a bad input or a failed computation."""


class ParameterError(PinsymError):
    """A scalar parameter (``c``, ``tau_r``, ``tau_p``, ``k``, ``dps``, ...) is invalid."""


class GraphFormatError(PinsymError):
    """A graph file cannot be read as it stands: the message names the file, the line and its content."""


class LaplacianError(PinsymError):
    """The matrix given as ``L`` is not a valid (weighted, possibly directed) Laplacian."""


class PinnedSetError(PinsymError):
    """The set of pinned nodes is invalid (out of range, duplicated, wrong type)."""


class HypothesisViolation(PinsymError):
    """Hypothesis (H) of the paper fails: a source strongly connected component has no pinned node.

    Attributes
    ----------
    components : list of list of int
        The strongly connected components without incoming links that contain no pinned node
        (node indices).
    labels : list of list
        The same components by node label (equal to ``components`` for a network without labels).
    """

    def __init__(self, message, components=(), labels=None):
        super().__init__(message)
        self.components = [sorted(int(i) for i in comp) for comp in components]
        self.labels = [list(comp) for comp in labels] if labels is not None else [list(c) for c in self.components]


class AssumptionError(PinsymError):
    """A proposition of the paper is applied outside its hypotheses; the message names the one that fails."""


class ConvergenceError(PinsymError):
    """A numerical method did not converge.

    Attributes
    ----------
    diagnostics : dict
        What the method saw (iterations, last step, residuals, ...).
    """

    def __init__(self, message, diagnostics=None):
        super().__init__(message)
        self.diagnostics = dict(diagnostics or {})
