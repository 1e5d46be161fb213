"""Results kept between calls on the same network: the certified root regions and the roots.

Private module of :mod:`pinsym.spectrum`.  A user asks ``dominant_root(net)`` and then
``is_stable(net)``, the CLI lists the roots and then counts those right of 0, a notebook cell is
run twice: each call used to repeat the search and the argument-principle count of the one
before.  The results of a call are a pure function of the network's arrays and parameters, so
they are kept under the network's fingerprint
(:meth:`~pinsym._delta.CharacteristicMatrix.fingerprint`, a digest of ``k``, ``A``, ``d``, ``c``,
``tau_r``, ``tau_p``): a changed network, even one changed in place, is a new entry.

What is kept is small (a few :class:`~pinsym.spectrum.results.Root` records per entry, never
a factorisation), for the :data:`MEMO_SIZE` networks used last:

* the roots returned by :func:`~pinsym.spectrum.rightmost_roots` for each ``(k, verify, scope,
  extra discs)`` asked;
* the *certified regions*: a line ``alpha`` and every root right of it, with multiplicity, as
  established by a certificate whose count equalled the roots found there.  Any count right of
  a line ``alpha' >= alpha`` then follows without a contour: the roots of the region right of
  ``alpha'`` (unless one lies within rounding of ``alpha'``).

================================  ==============================================================
:func:`entry`                     the memo entry of a kit (created on first use)
:func:`cache_clear`               forget every entry (exported as ``pinsym.spectrum.cache_clear``)
:class:`_Entry`                   the results of one network
:data:`MEMO_SIZE`                 how many networks are remembered
================================  ==============================================================

Examples
--------
>>> from pinsym._delta import CharacteristicMatrix
>>> from pinsym.spectrum.results import Root
>>> kit = CharacteristicMatrix.from_arrays([0.0], [[0.0]], [1.0], c=1.0, tau_p=1.0)
>>> e = entry(kit)
>>> pair = [Root(complex(-0.3181315, s * 1.3372357), 0.0, 1, 0, "newton") for s in (1, -1)]
>>> e.add_region(-1.0, pair)
>>> e.count_right_of(0.0, kit.scale()), e.count_right_of(-0.5, kit.scale()), e.count_right_of(-2.0, kit.scale())
(0, 2, None)
"""

from __future__ import annotations

import threading
from collections import OrderedDict

__all__ = ["MEMO_SIZE", "entry", "cache_clear"]

#: networks whose results are remembered (the most recently used ones)
MEMO_SIZE = 8

_LOCK = threading.Lock()
_ENTRIES: OrderedDict = OrderedDict()


class _Entry:
    """The results of one network: roots per request, certified regions, counts per line."""

    def __init__(self):
        self.results = {}
        self.regions = []  # (alpha, every root right of alpha: both members of a pair)
        self.counts = {}  # alpha -> count (of count_roots_right_of)

    def add_region(self, alpha, roots):
        """Record that ``roots`` (Root records, both members of a conjugate pair) are *all* the
        roots right of ``alpha``, with multiplicity (more roots, left of ``alpha``, may be in
        the list)."""
        self.regions.append((float(alpha), tuple(roots)))

    def count_right_of(self, alpha, scale):
        """The number of roots right of ``alpha`` from a certified region, or ``None`` when no
        region reaches ``alpha`` or a root of the region lies within ``1e-9`` (relative) of it."""
        if alpha in self.counts:
            return self.counts[alpha]
        for a, roots in self.regions:
            if a > alpha:
                continue
            total = 0
            for r in roots:
                lam = r.value
                if abs(lam.real - alpha) <= 1e-9 * max(scale, abs(lam)):
                    return None
                if lam.real > alpha:
                    total += r.multiplicity
            return total
        return None


def entry(kit):
    """The memo entry of the characteristic-matrix kit ``kit`` (an :class:`_Entry`)."""
    key = kit.fingerprint()
    with _LOCK:
        e = _ENTRIES.pop(key, None) or _Entry()
        _ENTRIES[key] = e
        while len(_ENTRIES) > MEMO_SIZE:
            _ENTRIES.popitem(last=False)
    return e


def cache_clear():
    """Forget the results kept between calls (every network), and the modal normaliser's kept
    eigendecompositions."""
    from . import normalisers

    with _LOCK:
        _ENTRIES.clear()
    with normalisers._MODES_LOCK:
        normalisers._MODES.clear()
