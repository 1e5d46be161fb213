"""The audit's record: :class:`Claim`, the verdict rule, the text table and the flat record.

=================================  ==========================================================
:class:`Claim`, :func:`verdict`    one row of the audit; the verdict rule
:func:`format_audit`               the claims as a text table
:func:`audit_record`,              the claims as the flat values of
:func:`claims_from_record`         :func:`pinsym.reproduce.record`, and back
=================================  ==========================================================
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ... import _validate as _v
from ...errors import ParameterError

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping

__all__ = ["HOLDS", "FAILS", "CONDITIONAL", "VERDICTS", "ENSEMBLE_MAJORITY", "DERIVED_COND", "PRINTED_COND", "Claim",
           "verdict", "format_audit", "audit_record", "claims_from_record"]

HOLDS = "holds"
FAILS = "fails"
CONDITIONAL = "holds only under a condition"
#: The three verdicts, in the order of increasing trouble.
VERDICTS = (HOLDS, CONDITIONAL, FAILS)

#: An ensemble trend "holds" when at least this fraction of the draws shows it (and the
#: ensemble mean does): the paper states trends of a random graph model, not of every draw.
ENSEMBLE_MAJORITY = 0.9

#: The conditions of a claim that is true under one reading of eq. (eqnx11) only.
DERIVED_COND = ("with the derived weights of (chsing) (q-th components of the i-th eigenvectors, "
                "zeta^T = u_q^T Q^{-1}, xi = Q u_q), not with (eqnx11) as printed")
PRINTED_COND = ("with (eqnx11) as printed (zeta the left Perron vector, xi = 1: weights 1/n on an "
                "undirected graph), which does not give (chsing) = (eqnx1)")


@dataclass(frozen=True)
class Claim:
    """One row of the audit: a statement of the paper, its computed verdict and the evidence.

    Attributes
    ----------
    id : str
        Short name, e.g. ``"remark-pinned-node"``.
    where : str
        Where it is in the paper (labels of the LaTeX source), e.g. ``"Remark after Prop. single_pin_thm1"``.
    statement : str
        The statement, with its reading where the paper is ambiguous.
    verdict : str
        One of :data:`VERDICTS`.
    condition : str or None
        With ``"holds only under a condition"``: the condition; else ``None``.
    evidence : str
        Short text with the numbers that decide the verdict.
    values : dict
        The key numbers (``str`` -> real number, bool or short str).
    """

    id: str
    where: str
    statement: str
    verdict: str
    condition: str | None
    evidence: str
    values: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ParameterError(f"verdict: expected one of {VERDICTS}, got {self.verdict!r}")
        if (self.verdict == CONDITIONAL) != (self.condition is not None):
            raise ParameterError(f"condition: a claim that {self.verdict!r} must "
                                 f"{'name' if self.verdict == CONDITIONAL else 'not have'} a condition, "
                                 f"got {self.condition!r}")
        values = {}
        for k, v in dict(self.values).items():
            if isinstance(v, (bool, np.bool_)):
                values[str(k)] = bool(v)
            elif isinstance(v, (int, np.integer)):
                values[str(k)] = int(v)
            elif isinstance(v, (float, np.floating)):
                values[str(k)] = float(v)
            elif isinstance(v, str):
                values[str(k)] = v
            else:
                raise ParameterError(f"values: {k!r} must be a real number, bool or str, got {v!r}")
        object.__setattr__(self, "values", values)


def verdict(holds: bool, holds_under_condition: bool | None = None) -> str:
    """The verdict rule: ``"holds"``, else ``"holds only under a condition"`` if that holds, else ``"fails"``.

    Parameters
    ----------
    holds : bool
        Whether the statement, as read, is true in every case computed.
    holds_under_condition : bool or None
        Whether it is true under the condition the claim names (``None``: no condition).

    Returns
    -------
    str
        One of :data:`VERDICTS`.

    Raises
    ------
    ParameterError
        If ``holds`` is not a bool.

    Examples
    --------
    >>> verdict(True), verdict(False, True), verdict(False), verdict(False, False)
    ('holds', 'holds only under a condition', 'fails', 'fails')
    """
    if not isinstance(holds, (bool, np.bool_)):
        raise ParameterError(f"holds: expected a bool, got {holds!r}")
    if holds:
        return HOLDS
    return CONDITIONAL if holds_under_condition else FAILS


def format_audit(claims: Iterable[Claim], width: int = 118) -> str:
    """The claims as a text table: number, id, where, verdict, then the evidence (and condition) wrapped.

    Parameters
    ----------
    claims : iterable of Claim
    width : int
        Line width of the wrapped evidence.

    Returns
    -------
    str

    Raises
    ------
    ParameterError
        If ``width`` is below 40.
    """
    width = _v.integer("width", width, minimum=40)
    claims = list(claims)
    wi = max([len("claim")] + [len(c.id) for c in claims])
    ww = max([len("where")] + [len(c.where) for c in claims])
    lines = [f" # | {'claim':<{wi}} | {'where':<{ww}} | verdict", f"---+-{'-' * wi}-+-{'-' * ww}-+-{'-' * 28}"]
    indent = "   | "
    for k, c in enumerate(claims, 1):
        lines.append(f"{k:2d} | {c.id:<{wi}} | {c.where:<{ww}} | {c.verdict}")
        if c.condition:
            lines += textwrap.wrap(f"condition: {c.condition}", width, initial_indent=indent,
                                   subsequent_indent=indent + "  ")
        lines += textwrap.wrap(f"evidence: {c.evidence}", width, initial_indent=indent,
                               subsequent_indent=indent + "  ")
    counts = {v: sum(c.verdict == v for c in claims) for v in VERDICTS}
    lines += ["", f"{len(claims)} claims: " + ", ".join(f"{n} {v}" for v, n in counts.items())]
    return "\n".join(lines)


_FIELDS = ("where", "statement", "verdict", "condition", "evidence")


def audit_record(claims: Iterable[Claim]) -> dict:
    """The claims as the flat ``{name: value}`` of :func:`pinsym.reproduce.record`.

    Names are ``"NN id: field"`` for the fields and ``"NN id: value: name"`` for the key
    numbers, ``NN`` the claim's place in the audit (so the record's sorted keys keep paper order).

    Parameters
    ----------
    claims : iterable of Claim

    Returns
    -------
    dict

    Raises
    ------
    ParameterError
        If two claims share an id.
    """
    out, seen = {}, set()
    for k, c in enumerate(claims, 1):
        if c.id in seen:
            raise ParameterError(f"claims: the id {c.id!r} appears twice")
        seen.add(c.id)
        for f in _FIELDS:
            v = getattr(c, f)
            if v is not None:
                out[f"{k:02d} {c.id}: {f}"] = v
        for name, v in c.values.items():
            if isinstance(v, float) and not math.isfinite(v):
                v = "n/a"
            out[f"{k:02d} {c.id}: value: {name}"] = v
    return out


def claims_from_record(values: Mapping[str, object]) -> tuple[Claim, ...]:
    """The claims of a record written from :func:`audit_record` (numbers as rounded there).

    Parameters
    ----------
    values : mapping
        ``pinsym.reproduce.read_record("07-claims-audit")``.

    Returns
    -------
    tuple of Claim
        In the audit's order.

    Raises
    ------
    ParameterError
        If a name is not of the form ``"NN id: field"`` or a claim lacks its verdict.
    """
    rows = {}
    for key, v in values.items():
        head, sep, rest = key.partition(": ")
        num, _sp, cid = head.partition(" ")
        if not sep or not num.isdigit() or not cid:
            raise ParameterError(f"values: {key!r} is not a name of an audit record ('NN id: field')")
        row = rows.setdefault((int(num), cid), {"values": {}})
        if rest.startswith("value: "):
            row["values"][rest[len("value: "):]] = v
        elif rest in _FIELDS:
            row[rest] = v
        else:
            raise ParameterError(f"values: unknown field {rest!r} in {key!r}")
    out = []
    for (_num, cid), row in sorted(rows.items()):
        if "verdict" not in row:
            raise ParameterError(f"values: claim {cid!r} has no verdict")
        out.append(Claim(id=cid, where=row.get("where", ""), statement=row.get("statement", ""),
                         verdict=row["verdict"], condition=row.get("condition"), evidence=row.get("evidence", ""),
                         values=row["values"]))
    return tuple(out)


# ------------------------------------------------------------------ helpers of the checks
def _claim(id, where, statement, holds, evidence, values, condition=None, holds_under_condition=None):
    """The :class:`Claim` of a check: its verdict by :func:`verdict`, the condition only if it is needed."""
    v = verdict(bool(holds), None if condition is None else bool(holds_under_condition))
    return Claim(id=id, where=where, statement=statement, verdict=v,
                 condition=condition if v == CONDITIONAL else None, evidence=evidence, values=values)


def _per_reading(derived_ok, printed_ok, derived_cond, printed_cond):
    """``(holds, holds_under_condition, condition)`` of a claim checked under both readings."""
    if derived_ok and printed_ok:
        return True, None, None
    if derived_ok:
        return False, True, derived_cond
    if printed_ok:
        return False, True, printed_cond
    return False, False, None


def _g(x, digits=4):
    """``x`` to ``digits`` significant digits, for the evidence."""
    return f"{float(x):.{digits}g}"


def _below(x, floor):
    """``x`` for a record or a printout: ``"< floor"`` when it is below ``floor``.

    For differences at the level of rounding, whose digits vary with the BLAS and the machine:
    the floor is what the method guarantees, so the text and the record are byte-stable.
    """
    x = float(x)
    return f"< {floor:.0e}" if abs(x) < floor else float(f"{x:.3g}")


def _is(x, floor):
    """``"< floor"`` or ``"= x"`` (3 digits): :func:`_below` for a sentence."""
    v = _below(x, floor)
    return v if isinstance(v, str) else f"= {v:.3g}"
