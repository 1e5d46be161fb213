"""How a characteristic root moves with the parameters: ``d lam / d p`` for ``p`` = ``c``,
``tau_r`` or ``tau_p``.

For a simple root ``lam`` of ``det Delta(lam; p) = 0`` with right and left null vectors ``v``,
``w`` (``Delta v = 0``, ``w^H Delta = 0``), differentiating ``Delta(lam(p); p) v(p) = 0`` and
multiplying by ``w^H`` gives

    d lam / d p = - (w^H (d Delta / d p) v) / (w^H Delta'(lam) v),

with ``d Delta / d c = D e^{-lam tau_p}``, ``d Delta / d tau_p = -c lam e^{-lam tau_p} D`` and
``d Delta / d tau_r = lam e^{-lam tau_r} A``.  The denominator vanishes exactly at a multiple
root, which has no derivative (it splits).  ``Re(d lam / d p)`` is the rate at which the decay
rate ``-Re lam`` is lost, and at a crossing ``lam = j omega`` its sign is the crossing's
direction.

Examples
--------
One pinned node, ``lam + c e^{-lam tau_p} = 0``: ``d lam / d c = -e^{-lam tau} / (1 - c tau e^{-lam tau})``.

>>> import numpy as np
>>> from pinsym import PinnedNetwork, dominant_root
>>> net = PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=1.0)
>>> r = dominant_root(net)
>>> e = np.exp(-r.value)
>>> bool(abs(root_sensitivity(net, r, "c") - (-e / (1 - e))) < 1e-12)
True
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from . import _validate as _v
from ._crossing import root_speed
from ._delta import CharacteristicMatrix
from .errors import AssumptionError, ParameterError

if TYPE_CHECKING:
    from .model import PinnedNetwork
    from .spectrum import Root

__all__ = ["root_sensitivity", "SENSITIVITY_PARAMETERS", "ROOT_BACKWARD_ERROR"]

#: The parameters :func:`root_sensitivity` differentiates by.
SENSITIVITY_PARAMETERS = ("c", "tau_r", "tau_p")

#: Largest backward error (:meth:`~pinsym._delta.CharacteristicMatrix.backward_error`) at which a
#: point is taken as a characteristic root: far above the ~1e-16 of a polished root, far below
#: anything that is not one.
ROOT_BACKWARD_ERROR = 1e-8


def root_sensitivity(net: PinnedNetwork, root: Root | complex, wrt: str = "tau_p") -> complex:
    """``d lam / d p`` of a simple characteristic root, ``p`` one of ``c``, ``tau_r``, ``tau_p``.

    Parameters
    ----------
    net : PinnedNetwork
    root : Root or complex
        A characteristic root of ``net``, e.g. from :func:`pinsym.dominant_root`, polished to
        a backward error below :data:`ROOT_BACKWARD_ERROR`.
    wrt : {"c", "tau_r", "tau_p"}
        The parameter.

    Returns
    -------
    complex
        ``d lam / d p`` at the network's parameters (of a root ``Im lam < 0``, the conjugate of
        its partner's).

    Raises
    ------
    ParameterError
        If ``wrt`` is not one of :data:`SENSITIVITY_PARAMETERS`, or ``root`` is not a
        characteristic root of ``net`` (its backward error is named).
    AssumptionError
        If the root is multiple (``Root.multiplicity > 1``, two independent null vectors, or
        ``w^H Delta'(lam) v`` vanishing to rounding: a Jordan chain): it has no derivative.
    """
    from .spectrum import Root

    if wrt not in SENSITIVITY_PARAMETERS:
        raise ParameterError(f"wrt: expected one of {SENSITIVITY_PARAMETERS}, got {wrt!r}")
    if isinstance(root, Root):
        if root.multiplicity > 1:
            raise AssumptionError(f"root_sensitivity needs a simple root; lam = {root.value:.6g} has "
                                  f"multiplicity {root.multiplicity}, which splits under a change of {wrt}")
        lam = root.value
    else:
        lam = _v.complex_number("root", root)
    kit = net if isinstance(net, CharacteristicMatrix) else CharacteristicMatrix.from_network(net)
    v, w = kit.null_vectors(lam, refine=2)
    eta = kit.backward_error(lam, v)
    if not eta <= ROOT_BACKWARD_ERROR:
        raise ParameterError(f"root: lam = {lam:.6g} is not a characteristic root of this network "
                             f"(backward error {eta:.3g} > ROOT_BACKWARD_ERROR = {ROOT_BACKWARD_ERROR:g}); "
                             "pass a root from rightmost_roots or dominant_root")
    if kit.n >= 2:  # a second null vector (geometric multiplicity >= 2: twins, symmetric copies)
        bases = kit.null_spaces(lam, 2, iters=3)
        if bases is not None and max(kit.backward_error(lam, bases[0][:, j]) for j in range(2)) <= ROOT_BACKWARD_ERROR:
            raise AssumptionError(f"root_sensitivity needs a simple root; lam = {lam:.6g} has two independent "
                                  f"null vectors (a multiple root), which splits under a change of {wrt}")
    den = np.vdot(w, kit.d_lam(lam, v))
    size = np.linalg.norm(v) * np.linalg.norm(w) * max(1.0, np.abs(kit.d_lam(lam, v)).max())
    if not abs(den) > 1e-10 * size:
        raise AssumptionError(f"root_sensitivity needs a simple root; at lam = {lam:.6g} w^H Delta'(lam) v "
                              f"= {abs(den):.3g} vanishes (a multiple root), which has no derivative")
    return root_speed(kit, wrt, lam, v, w)
