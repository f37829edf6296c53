"""How a claim reads in a report: the paper's value and ours formatted with their units
and a true minus sign (:func:`paper_text`, :func:`ours_text`), the difference and the
verdict, the claims table (:func:`claims_markdown`) and the short cells of the sensitivity
table.
"""

from __future__ import annotations

import math
from typing import Sequence

from ._document import Document, to_markdown
from .claims import ClaimResult

__all__ = ["CLAIM_HEADERS", "claims_markdown", "paper_text", "ours_text"]


def _minus(text: str) -> str:
    return text.replace("-", "−")


def _value(v: float | str | None, unit: str, *, signed: bool = False) -> str:
    if v is None:
        return "–"
    if isinstance(v, str):
        return _minus(f"{v} {unit}".strip()) if unit not in ("ratio", "factor") else v
    if not math.isfinite(v):
        return "n/a"
    if unit == "%":
        return _minus(f"{v:+.2f} %" if signed else f"{v:.2f} %")
    if unit == "Hz":
        return _minus(f"{v:.3f} Hz")
    if unit in ("% of grid", "% of band"):
        return f"{v:.1f} {unit}"
    return _minus(f"{v:.3f}")


def _difference(c: ClaimResult) -> str:
    if c.difference is None:
        return "–"
    if c.unit == "%":
        return _minus(f"{c.difference:+.2f} pp")
    return _minus(f"{c.difference:+.3f} {c.unit}")


def paper_text(c: ClaimResult) -> str:
    """The paper's value of a claim as the report shows it."""
    if isinstance(c.paper, str):
        return _value(c.paper, c.unit)
    if c.unit == "Hz":
        return f"{float(c.paper):g} Hz"
    return _value(float(c.paper), c.unit, signed=c.unit == "%")


def ours_text(c: ClaimResult) -> str:
    """Our value of a claim as the report shows it."""
    return _value(c.ours, c.unit, signed=c.unit == "%" and not isinstance(c.paper, str))


def _holds(c: ClaimResult) -> str:
    return c.verdict


def _row_class(c: ClaimResult) -> str:
    return "holds-no" if not c.holds else "holds-sign" if c.sign_only else "holds-yes"


# -- claims tables ---------------------------------------------------------------------------
CLAIM_HEADERS = ("id", "claim", "paper", "ours", "difference", "holds", "numbers used")


def _claim_rows(claims: Sequence[ClaimResult]) -> list[list[str]]:
    return [[c.id, c.statement, paper_text(c), ours_text(c), _difference(c), _holds(c),
             c.numbers] for c in claims]


def claims_markdown(claims: Sequence[ClaimResult]) -> str:
    """The claims table as markdown, exactly as ``report.md`` shows it."""
    doc = Document()
    doc.table(CLAIM_HEADERS, _claim_rows(claims), "claims")
    return to_markdown(doc).strip() + "\n"


def _short(c: ClaimResult) -> str:
    v = c.ours
    if not math.isfinite(v):
        text = "n/a"
    elif c.unit == "%":
        text = _minus(f"{v:+.1f} %" if not isinstance(c.paper, str) else f"{v:.1f} %")
    elif c.unit == "Hz":
        text = f"{v:.3f}"
    elif c.unit in ("% of grid", "% of band"):
        text = f"{v:.0f} %"
    else:
        text = _minus(f"{v:.3g}")
    return f"{text} {'✓' if c.holds else '✗'}"
