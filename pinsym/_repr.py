"""Short representations of results that hold long arrays.

A result printed in a notebook or a terminal should fit on a few lines: arrays are shown by
shape and range, long tuples by length, multiprecision numbers to ten digits.

>>> import numpy as np
>>> from dataclasses import dataclass
>>> @dataclass(frozen=True, repr=False)
... class R:
...     t: np.ndarray
...     dt: float
...     __repr__ = short_repr
>>> R(np.linspace(0.0, 5.0, 1001), 0.005)
R(t=<1001 float64 in [0, 5]>, dt=0.005)
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["short_repr", "brief"]


def brief(value):
    """A short text for one attribute value."""
    if isinstance(value, np.ndarray):
        if value.size == 0:
            return f"<empty {value.dtype}>"
        shape = "x".join(map(str, value.shape)) if value.ndim != 1 else str(value.size)
        if value.size <= 4 and value.ndim == 1:
            return np.array2string(value, precision=6, separator=", ")
        if np.issubdtype(value.dtype, np.number) and not np.iscomplexobj(value):
            finite = value[np.isfinite(value)] if np.issubdtype(value.dtype, np.floating) else value
            if finite.size:
                return f"<{shape} {value.dtype} in [{finite.min():.6g}, {finite.max():.6g}]>"
        return f"<{shape} {value.dtype}>"
    if isinstance(value, (tuple, list)) and len(value) > 4:
        return f"<{len(value)} items>"
    if type(value).__module__.startswith("mpmath"):
        try:
            return f"{complex(value):.10g}" if getattr(value, "imag", 0) else f"{float(value):.10g}"
        except TypeError:
            return repr(value)
    return repr(value)


def short_repr(self):
    """``__repr__`` of a dataclass: every field through :func:`brief`."""
    parts = [f"{f.name}={brief(getattr(self, f.name))}" for f in dataclasses.fields(self) if f.repr]
    return f"{type(self).__name__}({', '.join(parts)})"
