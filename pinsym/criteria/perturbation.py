"""Small and large pinning strengths (Section V of Lu & Atay [1]_): Propositions 4 and 5.

=================================  ==========================================================
:func:`small_c_slope`              ``lambda_1^1`` of eqs. (lambda11), (approxc)
:func:`small_c_coefficients`       ``(lambda_1^1, lambda_1^2)``, the second order not in [1]_
:func:`small_c_estimate`           eq. (est), optionally to second order
:func:`large_c_limit`              Proposition 5: dominant root of (large_c_equ)
=================================  ==========================================================


References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from __future__ import annotations

import numpy as np

from typing import TYPE_CHECKING

from ..errors import AssumptionError, ParameterError
from ._common import dense_A, dense_L, left_perron

__all__ = ["small_c_slope", "small_c_coefficients", "small_c_estimate", "large_c_limit"]

if TYPE_CHECKING:
    import mpmath

    from ..model import PinnedNetwork


def small_c_coefficients(net: PinnedNetwork) -> tuple[float, float]:
    """``(lambda_1^1, lambda_1^2)``: ``lambda_1(c) = lambda_1^1 c + lambda_1^2 c**2 + O(c**3)``.

    ``lambda_1^1 = -psi^T D phi / (1 + tau_r psi^T A phi)`` (eq. lambda11) and the second-order
    coefficient derived in :func:`pinsym.symbolic.small_c_coefficients`,
    ``lambda_1^2 = [psi^T B L^# B phi + (lambda_1^1 tau_r)**2 psi^T A phi / 2
    + lambda_1^1 tau_p psi^T D phi] / (1 + tau_r psi^T A phi)``, ``B = lambda_1^1 tau_r A + D``,
    ``phi = 1``, ``psi`` the left null vector of ``L`` with ``psi^T phi = 1``, ``L^#`` the group
    inverse.  ``net.c`` is not used.

    Parameters
    ----------
    net : PinnedNetwork
        Strongly connected, at least one pinned node.

    Returns
    -------
    (float, float)
        ``lambda_1^1`` and ``lambda_1^2``.

    Raises
    ------
    AssumptionError
        If no node is pinned or the graph is not strongly connected (Proposition 4).

    Examples
    --------
    >>> import numpy as np
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork(np.zeros((1, 1)), pinned=[0], tau_p=0.5)   # y' = -c y(t - 1/2)
    >>> small_c_coefficients(net)
    (-1.0, -0.5)
    """
    _check_small_c(net)
    L = dense_L(net)
    A = dense_A(net)
    n = net.n
    d = np.asarray(net.pinned_mask, dtype=float)
    phi = np.ones(n)
    psi = left_perron(L)
    pDp, pAp = psi @ d, psi @ (A @ phi)
    den = 1 + net.tau_r * pAp
    lam1 = -pDp / den
    Bphi = lam1 * net.tau_r * (A @ phi) + d
    x = np.linalg.solve(L + np.outer(phi, psi), Bphi)
    x -= phi * (psi @ Bphi)                       # L^# B phi
    quad = psi @ (lam1 * net.tau_r * (A @ x) + d * x)  # psi^T B L^# B phi
    lam2 = (quad + lam1**2 * net.tau_r**2 * pAp / 2 + lam1 * net.tau_p * pDp) / den
    return float(lam1), float(lam2)


def small_c_slope(net: PinnedNetwork) -> float:
    """``lambda_1^1`` of eqs. (lambda11)/(approxc): ``lambda_1(c) = lambda_1^1 c + o(c)``.

    (lambda11) prints ``psi^T A phi`` in the denominator and (approxc) ``psi^T K phi``; they are
    equal because ``psi^T L phi = 0``.  For directed graphs ``psi`` is the left Perron vector
    (``psi^T phi = 1``, ``phi = 1``).

    Parameters
    ----------
    net : PinnedNetwork
        Strongly connected, at least one pinned node (``net.c`` is not used).

    Returns
    -------
    float
        ``lambda_1^1``.

    Raises
    ------
    AssumptionError
        As :func:`small_c_coefficients`.

    Examples
    --------
    >>> import networkx as nx
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork.from_graph(nx.cycle_graph(4), pinned=[0], tau_r=0.5)
    >>> small_c_slope(net)        # -(1/4) / (1 + 0.5 * 2), eq. (approxc1)
    -0.125
    """
    return small_c_coefficients(net)[0]


def small_c_estimate(net: PinnedNetwork, order: int = 1) -> float:
    """Eq. (est): ``Re lambda_est = lambda_1^1 c`` (``order=2`` adds ``lambda_1^2 c**2``).

    Parameters
    ----------
    net : PinnedNetwork
        Strongly connected, at least one pinned node; ``c = net.c``.
    order : {1, 2}
        Order of the expansion in ``c``.

    Returns
    -------
    float
        The estimate of ``Re lambda_1``.

    Raises
    ------
    ParameterError
        If ``order`` is not 1 or 2.
    AssumptionError
        As :func:`small_c_coefficients`.

    Examples
    --------
    >>> import networkx as nx
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork.from_graph(nx.cycle_graph(4), pinned=[0], c=0.1, tau_r=0.5)
    >>> round(small_c_estimate(net), 12)
    -0.0125
    """
    if order not in (1, 2):
        raise ParameterError(f"order: expected 1 or 2, got {order!r}")
    l1, l2 = small_c_coefficients(net)
    return l1 * net.c + (l2 * net.c**2 if order == 2 else 0.0)


def large_c_limit(net: PinnedNetwork, method: str = "positive") -> complex:
    """Proposition 5: ``mu*``, the dominant root of ``y' = -K2 y + A22 y(t - tau_r)`` (large_c_equ).

    ``K2, A22`` are ``K, A`` on the unpinned nodes; ``lambda(c) -> mu*`` as ``c -> inf`` with
    ``tau_p c < pi/2``.

    Parameters
    ----------
    net : PinnedNetwork
        Strongly connected, ``1 <= m < n`` pinned nodes, ``tau_p c < pi/2``.
    method : {"positive", "engine"}
        ``"positive"`` (default, self-contained): (large_c_equ) is a positive delay system
        (``-K2`` diagonal, ``A22 >= 0``), so its rightmost root is real and is the unique
        real solution of ``s(-K2 + A22 e^{-mu tau_r}) = mu`` (``s`` = spectral abscissa, a
        Perron root), found by Brent's method on ``[-max K2, 0]``.  ``"engine"`` hands the
        reduced problem to :func:`pinsym.spectrum.dominant_root` (imported lazily).

    Returns
    -------
    complex
        ``mu*`` (imaginary part 0 by the positivity argument).

    Raises
    ------
    AssumptionError
        If no node or every node is pinned (then ``lambda(c) ~ c W_0(-tau_p c)/(tau_p c) -> -inf``,
        the roots of ``mu + e^{-mu tau_p c}`` scaled by ``c``), if the graph is not strongly
        connected, or if ``tau_p c >= pi/2``.

    Notes
    -----
    Proof of the ``"positive"`` method: if ``mu = alpha + j beta`` is a root with eigenvector
    ``v``, taking moduli row by row gives ``alpha |v| <= M(alpha) |v|`` with the Metzler
    matrix ``M(x) = -K2 + A22 e^{-x tau_r}``, so ``s(M(alpha)) >= alpha``
    (Collatz-Wielandt); ``x -> s(M(x)) - x`` is strictly decreasing, hence its zero ``mu*``
    is ``>= alpha``, and ``mu*`` is itself a root.  ``K2 - A22`` is not a Laplacian (rows of
    nodes linked to pinned nodes do not sum to zero), so it is not a :class:`PinnedNetwork`.

    Examples
    --------
    >>> import networkx as nx
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork.from_graph(nx.path_graph(2), pinned=[0])
    >>> large_c_limit(net)                      # y' = -y
    (-1+0j)
    """
    n, m = net.n, net.m
    if m == 0:
        raise AssumptionError("Proposition 5 needs at least one pinned node; got pinned = ()")
    if m == n:
        raise AssumptionError("Proposition 5 needs an unpinned node: with all nodes pinned "
                              "(large_c_equ) is empty and the dominant root tends to -inf like "
                              "c W_0(-tau_p c) / (tau_p c)")
    comps = net.source_components()
    if len(comps) != 1 or len(comps[0]) != n:
        raise AssumptionError("Proposition 5 needs a strongly connected graph; the source "
                              f"components are {comps[:5]}")
    if net.tau_p * net.c >= np.pi / 2:
        raise AssumptionError("Proposition 5 needs tau_p c < pi/2; got tau_p c = "
                              f"{net.tau_p * net.c!r}")
    free = [i for i in range(n) if i not in set(net.pinned)]
    K2 = np.asarray(net.degrees, dtype=float)[free]
    A22 = dense_A(net)[np.ix_(free, free)]
    tau = net.tau_r
    if method == "engine":
        from .._delta import CharacteristicMatrix
        from ..spectrum import dominant_root  # lazy: the engine is optional here
        return complex(dominant_root(CharacteristicMatrix.from_arrays(K2, A22, tau_r=tau)).value)
    if method != "positive":
        raise ParameterError(f"method: expected 'positive' or 'engine', got {method!r}")

    def s(x):
        return float(np.max(np.linalg.eigvals(-np.diag(K2) + A22 * np.exp(-x * tau)).real))

    if tau == 0:
        return complex(s(0.0), 0.0)
    import scipy.optimize as so
    lo, hi = -float(K2.max()), 0.0
    g = lambda x: s(x) - x  # noqa: E731
    if g(hi) >= 0:      # cannot happen under the checks above (L22 is a nonsingular M-matrix)
        return complex(hi, 0.0)
    root = so.brentq(g, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
    return complex(root, 0.0)


def _check_small_c(net):
    if net.m == 0:
        raise AssumptionError("Proposition 4 needs at least one pinned node; got pinned = ()")
    comps = net.source_components()
    if len(comps) != 1 or len(comps[0]) != net.n:
        raise AssumptionError("Proposition 4 needs a strongly connected graph; the source "
                              f"components are {comps[:5]}")
