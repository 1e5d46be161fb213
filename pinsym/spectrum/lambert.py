"""Zeros of the scalar delay factor ``lam + kk + c e^{-lam tp}`` in closed form (Lambert W).

Private module of :mod:`pinsym.spectrum`: the normalisers of the certificate
(:mod:`~pinsym.spectrum.normalisers`, :mod:`~pinsym.spectrum.lowrank`) divide ``det Delta`` by
products of such factors, whose zeros inside the contour are counted from these formulas.

===============================  ==================================================================
:func:`_scalar_zeros`            the zeros for one ``c``, right of a line and below a height
:func:`_scalar_zeros_many`       the same for many ``c`` at once, with the index of each zero's ``c``
===============================  ==================================================================

Examples
--------
One pinned node alone, ``y' = -y(t - 1)``, has its rightmost roots ``W_0(-1)`` and its conjugate:

>>> import numpy as np
>>> from scipy.special import lambertw
>>> z = _scalar_zeros(0.0, 1.0, 1.0, -1.0)
>>> bool(np.allclose(np.sort_complex(z), np.sort_complex([lambertw(-1.0, 0), lambertw(-1.0, -1)])))
True
"""

from __future__ import annotations

import numpy as np

__all__ = ["_scalar_zeros", "_scalar_zeros_many"]


def _scalar_zeros(kk, c, tp, alpha_low, im_max=np.inf):
    """Zeros of ``lam + kk + c e^{-lam tp}`` with ``Re lam > alpha_low`` and ``|Im lam| <= im_max``
    (Lambert W branches; see :func:`_scalar_zeros_many`)."""
    return _scalar_zeros_many(kk, [c], tp, alpha_low, im_max)[0]


def _scalar_zeros_many(kk, cs, tp, alpha_low, im_max):
    """Zeros of ``lam + kk + c e^{-lam tp}`` with ``Re lam > alpha_low`` and ``|Im lam| <= im_max``
    for many ``c`` at once: the zeros and, for each, the index of its ``c``.

    ``lam = -kk + W_j(-c tp e^{kk tp}) / tp`` over the Lambert W branches ``j``, vectorised over
    ``c``; branch ``j`` has ``|Im W_j| >= (2|j| - 2) pi``, which ends the enumeration.  Without a
    delay (or a negligible one) there is one zero near ``-(kk + c)``; the others have real
    parts of order ``log(c tp) / tp``."""
    from scipy.special import lambertw

    cs = np.asarray(cs, dtype=float)
    idx = np.arange(cs.size)
    flat = (cs == 0.0) | (tp * (abs(kk) + np.abs(cs)) <= 1e-12)
    zs, ids = [(-(kk + cs[flat])).astype(complex)], [idx[flat]]
    keep = zs[0].real > alpha_low
    zs[0], ids[0] = zs[0][keep], ids[0][keep]
    # log of the argument -c tp e^{kk tp}: e^{kk tp} overflows for kk tp > 709 (strong links with
    # a long delay), where W is evaluated from the logarithm instead
    with np.errstate(over="ignore"):
        arg = -cs[~flat] * tp * np.exp(kk * tp)
    logarg = np.log((-cs[~flat] * tp).astype(complex)) + kk * tp
    live = idx[~flat]
    j = 0
    while live.size:
        pos = np.searchsorted(idx[~flat], live)
        a, la = arg[pos], logarg[pos]
        for b in ([0] if j == 0 else [j, -j]):
            z = -kk + _lambertw_log(a, la, b, lambertw) / tp
            ok = (z.real > alpha_low) & (np.abs(z.imag) <= im_max)
            zs.append(z[ok])
            ids.append(live[ok])
        j += 1
        if j >= 2:
            # |W_j| >= (2|j| - 2) pi: Re W_j <= log|arg| - log((2j - 2) pi), |Im W_j| >= (2j - 2) pi
            done = ((-kk + (la.real - np.log((2 * j - 2) * np.pi)) / tp < alpha_low)
                    | ((2 * j - 2) * np.pi / tp > im_max))
            live = live[~done]
    return np.concatenate(zs), np.concatenate(ids)


def _lambertw_log(x, logx, b, lambertw):
    """``W_b(x)`` given ``x`` and ``log x`` (principal logarithm; arrays): scipy's ``lambertw`` of
    ``x`` where it is representable (``Re log x < 700``), else Newton on ``w + log w = log x + 2 pi i b``, the
    defining equation of branch ``b`` for large ``|x|`` (started from ``L - log L``,
    ``L = log x + 2 pi i b``; quadratic convergence, ``|L| > 700``).  At the branch point
    ``x = -1/e`` (where scipy returns NaN) from mpmath."""
    logx = np.asarray(logx, dtype=complex)
    out = np.empty(logx.shape, dtype=complex)
    small = logx.real < 700.0
    if np.any(small):
        out[small] = lambertw(np.asarray(x)[small], b)
        bad = small & ~np.isfinite(out)
        if np.any(bad):  # scipy gives NaN at (and within rounding of) the branch point -1/e
            import mpmath as mp

            out[bad] = [complex(mp.lambertw(complex(v), int(b))) for v in np.asarray(x, dtype=complex)[bad]]
    if np.any(~small):
        L = logx[~small] + 2j * np.pi * b
        w = L - np.log(L)
        for _ in range(60):
            step = (w + np.log(w) - L) / (1.0 + 1.0 / w)
            w = w - step
            if np.all(np.abs(step) <= 4e-16 * np.abs(w)):
                break
        out[~small] = w
    return out
