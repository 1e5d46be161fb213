"""Paper-companion tables: the computations behind notebooks ``01-gershgorin-delay-bound`` and
``03-lambert-w-homogeneous``.

=================================  ==========================================================
:func:`degree_l_network`           one pinned node of degree ``l``: star hub or node of K_{l+1}
:func:`gershgorin_margin_table`    ``H(c, l)`` of Proposition 1 against exact margins
:func:`lambert_engine_comparison`  Proposition single_pin_thm2's Lambert-W roots vs the engine
=================================  ==========================================================

Until 0.1 these lived in :mod:`pinsym.margins`; the library does not import this module.

Examples
--------
>>> from pinsym.margins import delay_margin
>>> net = degree_l_network("star", 1, c=1.0)          # 2-node path, one end pinned
>>> round(delay_margin(net, method="sweep").value, 7)  # = tau_p^M of Prop. single_pin_thm1
3.2809586

References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._repr import short_repr
from .. import _validate as _v
from ..criteria import gershgorin_delay_bound, lambert_w_roots
from ..errors import ParameterError
from ..margins import delay_margin
from ..model import PinnedNetwork
from ..spectrum import is_stable, rightmost_roots

__all__ = ["degree_l_network", "MarginRow", "gershgorin_margin_table", "LambertComparison",
           "lambert_engine_comparison"]


def degree_l_network(kind, l, c=1.0, tau_r=0.0, tau_p=0.0):
    """A network whose single pinned node (index 0) has degree ``l``.

    Parameters
    ----------
    kind : {"star", "complete"}
        ``"star"``: the hub of a star with ``l`` leaves (``n = l + 1``); ``"complete"``: a
        node of the complete graph ``K_{l+1}`` (``l``-regular).  For ``l = 1`` both are the
        2-node path.
    l : int
        Degree ``>= 1`` of the pinned node.

    Examples
    --------
    >>> net = degree_l_network("complete", 3)
    >>> net.n, net.pinned, net.degrees.tolist()
    (4, (0,), [3.0, 3.0, 3.0, 3.0])
    """
    from ..graphs import builtin_graph

    kind = _v.choice("kind", kind, ("star", "complete"))
    l = _v.integer("l", l, minimum=1)
    spec = f"star:{l}" if kind == "star" else f"complete:{l + 1}"
    return PinnedNetwork.from_graph(builtin_graph(spec), pinned=[0], c=c, tau_r=tau_r, tau_p=tau_p)


@dataclass(frozen=True, repr=False)
class MarginRow:
    """One row of :func:`gershgorin_margin_table`: ``ratio = exact / H``."""

    kind: str
    l: int
    c: float
    tau_r: float
    H: float
    exact: float
    omega: float
    ratio: float


def gershgorin_margin_table(cases):
    """``H(c, l)`` (Proposition 1) against the exact margin, for many networks.

    Parameters
    ----------
    cases : iterable of (kind, l, c, tau_r)
        ``kind`` as in :func:`degree_l_network`.

    Returns
    -------
    list of MarginRow

    Examples
    --------
    >>> [(r.kind, r.l, round(r.ratio, 4)) for r in gershgorin_margin_table([("star", 1, 1.0, 0.0)])]
    [('star', 1, 2.9327)]
    """
    rows = []
    for kind, l, c, tau_r in cases:
        net = degree_l_network(kind, l, c=c, tau_r=tau_r)
        H = gershgorin_delay_bound(float(c), float(l))
        m = delay_margin(net, method="sweep")
        rows.append(MarginRow(kind=kind, l=int(l), c=float(c), tau_r=float(tau_r), H=H,
                              exact=m.value, omega=m.omega, ratio=m.value / H))
    return rows


@dataclass(frozen=True, repr=False)
class LambertComparison:
    """Result of :func:`lambert_engine_comparison`.

    Attributes
    ----------
    lambert : numpy.ndarray
        ``lambert_w_roots(net, branches)``, shape ``(len(branches), n)``.
    branches : tuple of int
    engine : tuple of complex
        ``rightmost_roots(net, k)`` values.
    branch_of : tuple of int
        For each engine root, the branch of its nearest Lambert root.
    distance : tuple of float
        ``|engine - nearest Lambert| / max(1, |engine|)``.
    rightmost_lambert : complex
        The finite Lambert root of largest real part (of a conjugate pair, ``Im >= 0``).
    lambert_stable, engine_stable : bool
        ``Re rightmost_lambert < 0`` and :func:`pinsym.spectrum.is_stable`.
    """

    lambert: np.ndarray
    branches: tuple
    engine: tuple
    branch_of: tuple
    distance: tuple
    rightmost_lambert: complex
    lambert_stable: bool
    engine_stable: bool

    @property
    def max_distance(self):
        return max(self.distance)


def lambert_engine_comparison(net, k=12, branches=range(-3, 4)):
    """Match the engine's ``k`` rightmost roots to the Lambert-W roots (Prop. single_pin_thm2).

    Parameters
    ----------
    net : PinnedNetwork
        ``tau_r = tau_p``, all ``L_ii`` equal (see :func:`pinsym.criteria.lambert_w_roots`).
    k : int
        Engine roots wanted (:func:`pinsym.spectrum.rightmost_roots`).
    branches : iterable of int

    Returns
    -------
    LambertComparison

    Notes
    -----
    The Lambert verdict "stable iff every Lambert root has ``Re < 0``" needs only the
    principal branch: for real or complex ``mu`` the root of largest real part of
    ``tau (lam + l) e^{tau (lam + l)} = mu tau e^{l tau}`` is ``W_0`` (branch 0 of the
    Lambert function has the largest real part), so ``branches`` must contain 0.

    Examples
    --------
    >>> net = PinnedNetwork([[1., -1.], [-1., 1.]], pinned=[0], c=1.0, tau_r=0.5, tau_p=0.5)
    >>> r = lambert_engine_comparison(net, k=4)
    >>> r.max_distance < 1e-12, r.lambert_stable == r.engine_stable == True
    (True, True)
    """
    branches = tuple(int(b) for b in branches)
    if 0 not in branches:
        raise ParameterError(f"branches: must contain the principal branch 0, got {branches}")
    W = lambert_w_roots(net, branches=branches)
    finite = np.isfinite(W)
    flat, bidx = W[finite], np.nonzero(finite)[0]
    eng = tuple(complex(r.value) for r in rightmost_roots(net, k))
    branch_of, dist = [], []
    for z in eng:
        j = int(np.argmin(np.abs(flat - z)))
        branch_of.append(branches[bidx[j]])
        dist.append(float(abs(flat[j] - z) / max(1.0, abs(z))))
    top = flat[np.isclose(flat.real, flat.real.max(), rtol=0, atol=1e-12 * max(1.0, abs(flat.real.max())))]
    right = complex(top[np.argmax(top.imag)])          # of a conjugate pair, Im >= 0
    return LambertComparison(lambert=W, branches=branches, engine=eng, branch_of=tuple(branch_of),
                             distance=tuple(dist), rightmost_lambert=right,
                             lambert_stable=bool(right.real < 0), engine_stable=is_stable(net))


# results print short: arrays by shape and range (pinsym._repr)
for _cls in (MarginRow, LambertComparison):
    _cls.__repr__ = short_repr
del _cls
