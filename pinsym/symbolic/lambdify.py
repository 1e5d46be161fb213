"""The expressions that the numerical code evaluates, lambdified to mpmath once per name."""

from __future__ import annotations

import functools

import mpmath as mp
import sympy as sp

from .. import _validate as _v
from ..errors import ParameterError
from .model import gershgorin_F, gershgorin_first_zero
from .single_pin import lambert_root
from .symbols import (c, k, l, mu, omega, tau)

__all__ = ['EXPRESSIONS', 'lambdified', 'evaluate']


EXPRESSIONS = {
    "F": lambda: _F_derivs()["F"],
    "dF_domega": lambda: _F_derivs()["dF_domega"],
    "dF_dtau": lambda: _F_derivs()["dF_dtau"],
    "d2F_domega2": lambda: _F_derivs()["d2F_domega2"],
    "d2F_domega_dtau": lambda: _F_derivs()["d2F_domega_dtau"],
    "gershgorin_first_zero": lambda: _expr_first_zero(),
    "lambert_root": lambda: _expr_lambert(),
    "scalar_delay_root": lambda: _expr_scalar(),
}


@functools.lru_cache(maxsize=None)


def lambdified(name):
    """The mpmath function of ``EXPRESSIONS[name]`` (built once, cached).

    Examples
    --------
    >>> lambdified("F") is lambdified("F")
    True
    """
    if name not in EXPRESSIONS:
        raise ParameterError(f"name: unknown expression {name!r}; known: {sorted(EXPRESSIONS)}")
    expr, args = EXPRESSIONS[name]()
    return sp.lambdify(args, expr, modules="mpmath")


def evaluate(name, *args, dps=None):
    """Evaluate the lambdified ``EXPRESSIONS[name]`` at ``args`` with ``dps`` decimal digits.

    Parameters
    ----------
    name : str
    *args : numbers
        In the order of the expression's argument symbols (see ``EXPRESSIONS``).
    dps : int, optional
        Working precision (default: the current ``mp.dps``).

    Examples
    --------
    >>> with mp.workdps(25):
    ...     print(evaluate("scalar_delay_root", 1, 0, dps=25))   # W_0(-1)
    (-0.3181315052047641353126542 + 1.337235701430689408901162j)
    """
    f = lambdified(name)
    if dps is None:
        dps = mp.mp.dps
    dps = _v.dps(dps, minimum=1)
    with mp.workdps(dps):
        conv = [mp.mpmathify(a) for a in args]
        return f(*conv)


def _F_derivs():
    F = gershgorin_F()
    return {
        "F": (F, (omega, c, l, tau)),
        "dF_domega": (sp.diff(F, omega), (omega, c, l, tau)),
        "dF_dtau": (sp.diff(F, tau), (omega, c, l, tau)),
        "d2F_domega2": (sp.diff(F, omega, 2), (omega, c, l, tau)),
        "d2F_domega_dtau": (sp.diff(F, omega, tau), (omega, c, l, tau)),
    }


def _expr_first_zero():
    return gershgorin_first_zero(), (omega, c, l)


def _expr_lambert():
    return lambert_root(), (mu, tau, l, k)


def _expr_scalar():
    # root of mu + exp(-mu tau) = 0: lambert_root with l = 0 and mu -> -1
    return lambert_root().subs({l: 0, mu: -1}), (tau, k)
