"""The contour walk of the argument-principle certificate: winding number around a box.

Private module of :mod:`pinsym.spectrum`.  The certificate (:mod:`~pinsym.spectrum.certificate`)
counts the roots in a box ``[alpha, X] x [-Y, Y]`` by the winding of a normalised ``det Delta``
around it; this module walks the box, given a function that returns the phase and a safe step
at a batch of points, and counts points inside the box.

===============================  ==================================================================
:func:`_winding`                 winding number of a conjugate-symmetric function around a box
:func:`_inside`                  how many points (with weights) lie inside a box
:func:`_wrap`                    an angle reduced to ``[-pi, pi)``
===============================  ==================================================================

Examples
--------
``lam - 0.5`` winds once around the box ``[0, 1] x [-1, 1]``; its phase moves at ``1/|lam - 0.5|``:

>>> import numpy as np
>>> def evaluate(z):
...     return np.angle(z - 0.5), np.clip(0.5 * np.abs(z - 0.5), 1e-9, 0.1)
>>> _winding(evaluate, (0.0, 1.0, 1.0), 0.1, 1e-9, 1000)[0]
1
"""

from __future__ import annotations

import numpy as np

from ..errors import ConvergenceError
from .results import CertificateTooCostly

__all__ = ["_winding", "_inside", "_wrap", "WALK_PER_ESTIMATE"]

#: how many samples a walk takes per a-priori sample (:func:`_winding`'s cost prediction):
#: 1.8-3.5 measured on E-R networks of 400-2000 nodes of mean degree 3.4-30 and a grid (more on
#: the larger ones, where the phase moves more between the grid's steps)
WALK_PER_ESTIMATE = 3.5


def _winding(evaluate, box, hmax, hmin, max_points, batch=True, max_seconds=None):
    """Winding number of a conjugate-symmetric function around the box ``(alpha, X, Y)``.

    ``evaluate(z)`` returns, for an array of points, the phase (mod 2 pi) and a safe step.
    The upper half of the boundary, ``X -> X + iY -> alpha + iY -> alpha``, is sampled on a
    uniform grid of steps <= ``hmax``, then refined until on every interval the step is
    within reach from either end (the smaller end step, at most tripled) and the phase moves
    by less than pi/4, also at the speed of either neighbouring interval: with ``batch``, in
    rounds that evaluate all their new points in one call (cheap vectorised samples); otherwise one point at a time, each placed with the
    latest step information (samples that cost a factorisation each; an ``evaluate`` with the
    attribute ``lanes = L > 1`` takes one new point in each of up to ``L`` unsafe intervals per
    call, which it may evaluate concurrently: the intervals are refined independently of one
    another, so the samples and the result are the same as one at a time).  The
    uniform grid also gives the a-priori cost: far to the left of the roots the box grows like
    ``e^{-alpha tau}`` and the phase winds with every unit of height, so a certificate can be
    out of reach; :class:`CertificateTooCostly` says so at once.  With ``max_seconds``, so
    does a walk predicted to take longer: :data:`WALK_PER_ESTIMATE` times the a-priori number
    of samples at the time per sample so far, checked after each edge's grid, the left edge's
    first.  Returns ``(winding, samples)``."""
    import time

    alpha = box[0]
    _, Xb, Yb = box
    t0 = time.perf_counter()

    def check(estimate, done):
        """Stop at once if the walk is predicted to take longer than ``max_seconds``:
        :data:`WALK_PER_ESTIMATE` times the a-priori samples so far at the time per sample so far
        (after the left edge's grid, a factorisation can take a second at n = 5000)."""
        if max_seconds is None:
            return
        per = (time.perf_counter() - t0) / max(done, 1)
        predicted = WALK_PER_ESTIMATE * max(estimate, done) * per
        if predicted > max_seconds:
            raise CertificateTooCostly(
                f"count_roots_right_of: the contour for alpha = {alpha:.6g} would take about {predicted:.3g} s "
                f"({per:.3g} s per sample, about {WALK_PER_ESTIMATE * max(estimate, done):.3g} samples; box [{alpha:.3g}, "
                f"{Xb:.3g}] x [-{Yb:.3g}, {Yb:.3g}]), more than the {max_seconds:g} s of "
                f"pinsym.spectrum.CERTIFY_MAX_SECONDS: verify=True certifies whatever it costs",
                {"alpha": alpha, "predicted_seconds": predicted, "seconds_per_sample": per, "estimate": estimate})

    edges, estimate, npts = _sample_edges(evaluate, box, hmax, check)
    if estimate > max_points:
        _, Xb, Yb = box
        raise CertificateTooCostly(
            f"count_roots_right_of: the contour for alpha = {alpha:.6g} would need about {estimate:.3g} "
            f"samples (box [{alpha:.3g}, {Xb:.3g}] x [-{Yb:.3g}, {Yb:.3g}]); more than max_points = {max_points}",
            {"alpha": alpha, "estimate": estimate, "X": Xb, "Y": Yb})
    total = 0.0
    for edge in edges:
        dphi, npts = _refine_edge(evaluate, edge, alpha, hmin, npts, max_points, batch)
        total += dphi
    winding = total / np.pi  # conjugate symmetry: full contour = 2 x upper half
    w = int(round(winding))
    if abs(winding - w) > 0.05:
        raise ConvergenceError(f"count_roots_right_of: non-integer winding {winding:.4f}",
                               {"alpha": alpha, "winding": winding})
    return w, npts


def _inside(z, box, weights=None):
    """How many of the points ``z`` lie inside the box ``(alpha, X, Y)`` (each counted with its
    weight, if given)."""
    alpha, Xb, Yb = box
    z = np.asarray(z, dtype=complex)
    ins = (z.real > alpha) & (z.real < Xb) & (np.abs(z.imag) < Yb)
    return int(np.count_nonzero(ins)) if weights is None else int(np.sum(np.asarray(weights)[ins]))


def _wrap(x):
    """``x`` reduced to ``[-pi, pi)``."""
    return (x + np.pi) % (2 * np.pi) - np.pi


def _sample_edges(evaluate, box, hmax, check=None):
    """The uniform grids on the three edges of the upper half of the box.

    The left edge, next to the roots and usually the dearest, is sampled first; after each
    edge ``check(estimate, samples)`` (if given) may stop the walk with its a-priori cost so
    far.  Returns ``(edges, estimate, samples)``: per edge ``(start, direction, length, ts,
    phases, steps)`` in the order of the walk, the a-priori number of samples the walk needs,
    and the samples taken."""
    alpha, Xb, Yb = box
    corners = [complex(Xb, 0.0), complex(Xb, Yb), complex(alpha, Yb), complex(alpha, 0.0)]
    edges, estimate, npts = [None] * 3, 0.0, 0
    grids = {i: np.linspace(0.0, abs(corners[i + 1] - corners[i]),
                            max(2, int(np.ceil(abs(corners[i + 1] - corners[i]) / hmax))) + 1) for i in range(3)}
    planned = sum(ts.size for ts in grids.values())
    for i in (2, 0, 1):
        a, b = corners[i], corners[i + 1]
        length = abs(b - a)
        u = (b - a) / length
        ts = grids[i]
        if check is not None and i == 2:  # one round first: the whole grid may already be too dear
            first = max(1, int(getattr(evaluate, "lanes", 1)))  # (samples taken at once in threads)
            ph0, hs0 = evaluate(a + ts[:first] * u)
            check(planned, first)
            ph1, hs1 = evaluate(a + ts[first:] * u)
            ph, hs = np.concatenate([ph0, ph1]), np.concatenate([hs0, hs1])
        else:
            ph, hs = evaluate(a + ts * u)
        npts += ts.size
        # (the larger end step of each interval: a singular point next to one grid point costs
        # only O(log) refinements, a phase that winds all along the edge costs length / step)
        estimate += float(np.sum(np.diff(ts) / np.maximum(hs[:-1], hs[1:])))
        edges[i] = (a, u, length, ts, ph, hs)
        if check is not None:
            check(estimate, npts)
    return edges, estimate, npts


def _refine_edge(evaluate, edge, alpha, hmin, npts, max_points, batch):
    """Refine the samples of one edge until every interval is safe (see :func:`_winding`).

    Returns the phase increment along the edge and the running number of samples."""
    a, u, length, ts, ph, hs = edge
    while True:
        dt = np.diff(ts)
        dphi = _wrap(np.diff(ph))
        # a step is safe from either end, but not where the safe step changes by more than
        # a factor 3 across it (the phase speed varies on a shorter scale than the step)
        reach = np.minimum(np.maximum(hs[:-1], hs[1:]), 3.0 * np.minimum(hs[:-1], hs[1:]))
        far = dt > reach + 1e-12 * length
        # nor where the phase would move by more than pi/4 at a neighbouring interval's speed: a
        # phase that winds a whole turn between two samples shows as no change there, but the
        # speed of the many roots together varies on a longer scale than a step
        with np.errstate(divide="ignore", invalid="ignore"):
            speed = np.abs(dphi) / dt
        nb = np.zeros_like(speed)
        if speed.size > 1:
            nb[1:] = speed[:-1]
            nb[:-1] = np.maximum(nb[:-1], speed[1:])
        bad = far | (np.abs(dphi) > np.pi / 4) | (dt * nb > np.pi / 4)
        if not bad.any():
            return float(dphi.sum()), npts
        stuck = bad & (dt <= hmin)
        if np.any(stuck):
            i = int(np.flatnonzero(stuck)[0])
            raise ConvergenceError(
                f"count_roots_right_of: a characteristic root lies on or within rounding of the "
                f"contour near lam = {a + ts[i] * u:.6g} (alpha = {alpha!r}); choose another alpha",
                {"alpha": alpha})
        new = _new_points(ts, hs, dt, reach, far, bad, batch, getattr(evaluate, "lanes", 1))
        npts += new.size
        if npts > max_points:
            raise ConvergenceError("count_roots_right_of: the contour needs too many points",
                                   {"alpha": alpha, "points": npts})
        nph, nhs = evaluate(a + new * u)
        order = np.argsort(np.concatenate([ts, new]), kind="stable")
        ts = np.concatenate([ts, new])[order]
        ph = np.concatenate([ph, nph])[order]
        hs = np.concatenate([hs, nhs])[order]


def _new_points(ts, hs, dt, reach, far, bad, batch, lanes=1):
    """Where to sample next on the intervals marked ``bad`` (only the first ``lanes`` of them
    unless ``batch``)."""
    new = []
    for i in np.flatnonzero(bad)[: None if batch else max(1, int(lanes))]:
        if far[i] and batch:  # in equal parts of at most the reach
            parts = int(min(np.ceil(dt[i] / reach[i]), 64))
            new.append(ts[i] + dt[i] * np.arange(1, parts) / parts)
        elif far[i]:  # one step in from the end with the smaller step, which is then re-measured
            part = dt[i] / np.ceil(dt[i] / reach[i])
            new.append([ts[i] + part if hs[i] <= hs[i + 1] else ts[i + 1] - part])
        else:  # the phase moved too much: bisect
            new.append([ts[i] + 0.5 * dt[i]])
    return np.concatenate(new)
