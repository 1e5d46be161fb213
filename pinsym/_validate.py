"""The one set of validators for scalar arguments: every public function checks its numbers here.

=========================  ==================================================================
:func:`real`               a real number, finite unless ``finite=False``, optionally bounded
                           below (``>= minimum`` or ``> minimum``); mpmath ``mpf`` kept if asked
:func:`complex_number`     a finite complex number
:func:`integer`            an integer (not a bool), optionally ``>= minimum``
:func:`dps`                a number of decimal digits for mpmath, ``>= minimum``
:func:`choice`             one of a fixed set of strings
=========================  ==================================================================

Each raises :class:`pinsym.errors.ParameterError` whose message starts with the parameter's
name and says what was expected and what was given, e.g.
``"tau_p: expected a finite real number >= 0, got -1.0"``.  Booleans are refused wherever
a number is expected (``True`` is an ``int`` to Python, never a delay to a user).

Examples
--------
>>> real("c", 2)
2.0
>>> real("tau_p", -1.0, minimum=0.0)
Traceback (most recent call last):
...
pinsym.errors.ParameterError: tau_p: expected a finite real number >= 0, got -1.0
>>> integer("k", 3, minimum=1), dps(None, default=30)
(3, 30)
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .errors import ParameterError

__all__ = ["real", "complex_number", "integer", "dps", "choice"]


def real(name, value, *, minimum=None, strict=False, finite=True, keep_mpf=False):
    """``value`` as a float, checked.

    Parameters
    ----------
    name : str
        The parameter's name, for the message.
    value : object
        A real number (Python, numpy or mpmath).
    minimum : float, optional
        Lower bound: ``value >= minimum`` (``value > minimum`` if ``strict``).
    strict : bool
        Whether the bound is strict.
    finite : bool
        Refuse ``inf`` (NaN is always refused).
    keep_mpf : bool
        Return an mpmath ``mpf`` unchanged (after the same checks) instead of a float.

    Returns
    -------
    float (or mpmath.mpf)

    Raises
    ------
    ParameterError
        If ``value`` is not a real number, or is out of range.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name}: expected {_what(minimum, strict, finite)}, got {value!r} "
                             f"({type(value).__name__})")
    x = float(value)
    bad = math.isnan(x) or (finite and math.isinf(x))
    if minimum is not None and not bad:
        bad = x <= minimum if strict else x < minimum
    if bad:
        raise ParameterError(f"{name}: expected {_what(minimum, strict, finite)}, got {value!r}")
    if keep_mpf and type(value).__name__ == "mpf":
        return value
    return x


def complex_number(name, value):
    """``value`` as a finite Python complex.

    Raises
    ------
    ParameterError
        If ``value`` is not a number, or is not finite.

    >>> complex_number("lam", 1)
    (1+0j)
    """
    if isinstance(value, (bool, np.bool_, str, bytes)):
        raise ParameterError(f"{name}: expected a complex number, got {value!r}")
    try:
        z = complex(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: expected a complex number, got {value!r}") from None
    if not (math.isfinite(z.real) and math.isfinite(z.imag)):
        raise ParameterError(f"{name}: expected a finite complex number, got {value!r}")
    return z


def integer(name, value, *, minimum=None):
    """``value`` as a Python int, ``>= minimum`` if given.

    Raises
    ------
    ParameterError
        If ``value`` is not an integer (a bool is not), or is below ``minimum``.
    """
    want = "an integer" if minimum is None else f"an integer >= {minimum}"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise ParameterError(f"{name}: expected {want}, got {value!r} ({type(value).__name__})")
    if minimum is not None and value < minimum:
        raise ParameterError(f"{name}: expected {want}, got {value!r}")
    return int(value)


def dps(value, default=None, *, minimum=15, name="dps"):
    """A number of decimal digits: ``default`` for ``None``, else an integer ``>= minimum``.

    Raises
    ------
    ParameterError
        If ``value`` is not an integer ``>= minimum``.
    """
    if value is None and default is not None:
        return int(default)
    return integer(name, value, minimum=minimum)


def choice(name, value, options):
    """``value`` if it is one of ``options`` (strings).

    Raises
    ------
    ParameterError
        Naming the options, otherwise.

    >>> choice("parameter", "tau_p", ("tau_p", "tau_r"))
    'tau_p'
    """
    if not isinstance(value, str) or value not in options:
        raise ParameterError(f"{name}: expected one of {tuple(options)}, got {value!r}")
    return value


def _what(minimum, strict, finite):
    kind = "a finite real number" if finite else "a real number"
    if minimum is None:
        return kind
    m = int(minimum) if float(minimum).is_integer() else minimum
    return f"{kind} {'>' if strict else '>='} {m}"
