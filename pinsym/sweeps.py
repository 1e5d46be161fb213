"""Deprecated: the names of ``pinsym.sweeps`` moved to :mod:`pinsym.parallel` and :mod:`pinsym.paper`.

Every name below still works from here for one release, with a :class:`DeprecationWarning`
on each use; importing pinsym does not warn.

=============================  ==============================================================
``map_tasks``,                 :func:`pinsym.parallel.map_tasks`,
``POOL_STARTUP_SECONDS``       :data:`pinsym.parallel.POOL_STARTUP_SECONDS`
``small_c_panel``,             :func:`pinsym.paper.small_c_panel`,
``large_c_panel``,             :func:`pinsym.paper.large_c_panel`,
``SmallCPanel``,               :class:`pinsym.paper.SmallCPanel`,
``LargeCPanel``,               :class:`pinsym.paper.LargeCPanel`,
``SMALL_C_PARAMETERS``,        :data:`pinsym.paper.SMALL_C_PARAMETERS`,
``loglog_slope``               :func:`pinsym.paper.loglog_slope` (the same objects)
``er_network``                 :func:`pinsym.paper.network` with the old signature and defaults,
                               ``er_network(n=100, mean_degree=3.4, f=0.3, ...)``
=============================  ==============================================================

The panels' default network is now the paper's, :func:`pinsym.paper.network` (``p = 0.03``,
realised mean degree 3.24); ``er_network`` keeps its old default ``mean_degree=3.4``
(``G(100, 3.4 / 99)``, realised mean degree 3.6), so its callers get the numbers they got.
"""

from __future__ import annotations

import importlib
import warnings

__all__ = ["SMALL_C_PARAMETERS", "POOL_STARTUP_SECONDS", "SmallCPanel", "LargeCPanel", "er_network",
           "small_c_panel", "large_c_panel", "loglog_slope", "map_tasks"]

#: Old name -> (new module, new name).
_MOVED = {
    "map_tasks": ("pinsym.parallel", "map_tasks"),
    "POOL_STARTUP_SECONDS": ("pinsym.parallel", "POOL_STARTUP_SECONDS"),
    "small_c_panel": ("pinsym.paper", "small_c_panel"),
    "large_c_panel": ("pinsym.paper", "large_c_panel"),
    "SmallCPanel": ("pinsym.paper", "SmallCPanel"),
    "LargeCPanel": ("pinsym.paper", "LargeCPanel"),
    "SMALL_C_PARAMETERS": ("pinsym.paper", "SMALL_C_PARAMETERS"),
    "loglog_slope": ("pinsym.paper", "loglog_slope"),
    "er_network": ("pinsym.paper", "network"),
}


def __getattr__(name):
    """The moved object ``name``, with a DeprecationWarning naming its new home."""
    if name not in _MOVED:
        raise AttributeError(f"module 'pinsym.sweeps' has no attribute {name!r}")
    module, new = _MOVED[name]
    hint = " (mean_degree=3.4 for the old default; its default is the paper's p = 0.03)" if name == "er_network" else ""
    warnings.warn(f"pinsym.sweeps.{name} is deprecated and will be removed in the next release; "
                  f"use {module}.{new}{hint}", DeprecationWarning, stacklevel=2)
    if name == "er_network":
        return _er_network
    return getattr(importlib.import_module(module), new)


def _er_network(n=100, mean_degree=3.4, f=0.3, *, c=0.1, tau_r=0.1, tau_p=0.1, graph_seed=0, pin_seed=0):
    """Deprecated: :func:`pinsym.paper.network` ``(n, mean_degree=mean_degree, f=f, ...)``.

    Keeps the old signature and its default ``mean_degree=3.4`` (``G(100, 3.4 / 99)``,
    realised mean degree 3.6), not the paper's ``p = 0.03`` of :func:`pinsym.paper.network`.

    Returns
    -------
    (PinnedNetwork, int)
        The network and the seed that drew the graph.

    Raises
    ------
    ParameterError
        As :func:`pinsym.paper.network`.
    """
    from .paper import network

    return network(n, mean_degree=mean_degree, f=f, c=c, tau_r=tau_r, tau_p=tau_p,
                   graph_seed=graph_seed, pin_seed=pin_seed)
