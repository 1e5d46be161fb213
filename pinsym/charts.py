"""Deprecated home of the delay margins and stability boundaries (until 0.1).

=================================  ==========================================================
``delay_margin``, ``solve_crossing``  now :mod:`pinsym.margins` (``delay_margin`` has a
``Crossing``, ``DelayMargin``         ``method=`` keyword: ``"march"`` is the algorithm
and the constants                     that lived here)
``stability_boundary``,               now :mod:`pinsym.boundaries`
``StabilityBoundary``
=================================  ==========================================================

Every name still resolves here for one release, to the same object, with a
:class:`DeprecationWarning` on access (``import pinsym`` does not warn).  The module name is
kept for the parameter-plane charts of the design (crossing curves and regions).

Examples
--------
>>> import warnings
>>> from pinsym import charts, margins
>>> with warnings.catch_warnings(record=True) as caught:
...     warnings.simplefilter("always")
...     f = charts.delay_margin
>>> f is margins.delay_margin, caught[0].category.__name__
(True, 'DeprecationWarning')
"""

from __future__ import annotations

import importlib
import warnings

#: Where each name of this module went.
MOVED = {name: "margins" for name in (
    "delay_margin", "solve_crossing", "Crossing", "DelayMargin", "PARAMETERS", "VERIFY_DELTA",
    "MAX_VERIFY_DELTA", "GROWTH", "BRACKET_RATIO", "UPPER_SCALE", "MAX_EVALUATIONS",
    "NEWTON_MAXIT")}
MOVED.update(stability_boundary="boundaries", StabilityBoundary="boundaries")

__all__ = ["PARAMETERS", "Crossing", "DelayMargin", "StabilityBoundary", "solve_crossing",
           "delay_margin", "stability_boundary"]


def __getattr__(name):
    home = MOVED.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    warnings.warn(f"pinsym.charts.{name} is deprecated; use pinsym.{home}.{name}",
                  DeprecationWarning, stacklevel=2)
    return getattr(importlib.import_module(f"pinsym.{home}"), name)
