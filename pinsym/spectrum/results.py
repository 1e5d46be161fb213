"""What the engine returns and raises: the :class:`Root` and :class:`Count` records and the
certificate's exceptions.

Private module of :mod:`pinsym.spectrum` (which re-exports ``Root`` and the exceptions); it sits
below every other module of the package, so that the search, the polish and the certificate
share them.

===============================  ==================================================================
:class:`Root`                    a characteristic root: value, residual, multiplicity, iterations,
                                 method
:class:`Count`                   an argument-principle count and what it rests on: the normaliser,
                                 its zeros, the known roots divided out, the contour samples
:class:`CertificateTooCostly`    the argument-principle contour would need too many samples
:class:`CertificateWarning`      roots returned without the certificate
===============================  ==================================================================
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ConvergenceError

__all__ = ["Root", "Count", "CertificateTooCostly", "CertificateWarning"]


@dataclass(frozen=True)
class Root:
    """A characteristic root.

    Attributes
    ----------
    value : complex
        The root ``lam``.
    residual : float
        Normwise backward error ``||Delta(lam) v|| / ((|lam| + ||K|| + |e^{-lam tau_r}| ||A||
        + c |e^{-lam tau_p}|) ||v||)`` with ``v`` the computed null vector (infinity norms);
        of order machine epsilon when converged.
    multiplicity : int
        Algebraic multiplicity (how many collocation eigenvalues converge to it;
        the total is confirmed by the argument-principle count).
    iterations : int
        Newton iterations used by the polish.
    method : str
        How it was obtained, e.g. ``"collocation+newton"`` or ``"eig"``.
    certified : bool
        Whether an argument-principle count (or, for ``"eig"``, the complete eigenvalue set of
        the delay-free network) proves that no root to its right was missed and that its
        multiplicity is right.
    """

    value: complex
    residual: float
    multiplicity: int = 1
    iterations: int = 0
    method: str = "collocation+newton"
    certified: bool = False

    def __complex__(self):
        return complex(self.value)

    @property
    def real(self):
        return self.value.real

    @property
    def imag(self):
        return self.value.imag


@dataclass(frozen=True)
class Count:
    """An argument-principle count of the roots in a box ``[alpha, X] x [-Y, Y]``.

    ``count = normaliser_zeros + known_inside + winding``.

    Attributes
    ----------
    count : int
        Roots with ``Re lam > alpha``, with multiplicity.
    points : int
        Contour samples taken (each a factorisation of ``Delta``, or for ``"low-rank"`` an
        ``m x m`` determinant); 0 when no contour was walked.
    normaliser : str
        ``"low-rank"``, ``"delay-free"`` or ``"diagonal"``; ``"none"`` when the box is empty.
    normaliser_zeros : int
        Zeros of the normaliser inside the box (for ``"low-rank"``, of ``prod_i b_i``).
    known_inside : int
        Orders of the points divided out (known roots; for ``"low-rank"`` also poles of ``g``,
        with negative orders) that lie inside the box.
    winding : int
        Winding number of the normalised, deflated determinant around the box.
    """

    count: int
    points: int = 0
    normaliser: str = "none"
    normaliser_zeros: int = 0
    known_inside: int = 0
    winding: int = 0


class CertificateTooCostly(ConvergenceError):
    """The argument-principle certificate would need more contour samples (or, by default, more
    seconds: ``pinsym.spectrum.CERTIFY_MAX_SECONDS``) than allowed."""


class CertificateWarning(UserWarning):
    """Roots returned without the argument-principle certificate (see the message)."""
