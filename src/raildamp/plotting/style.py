"""Line styles per law and the rc settings of raildamp's figures (matplotlib not imported here).

In every figure of the paper's groups the passive suspension is black, a conventional law is
blue and dashed, its new (velocity-region) variant red and solid, so the same role looks the
same across figures.
"""

from __future__ import annotations

from typing import Any

__all__ = ["LAW_STYLE", "law_style", "RC", "PNG_DPI"]

_PASSIVE = {"color": "#222222", "linestyle": "-", "linewidth": 1.3}
_CONVENTIONAL = {"color": "#1f5fa8", "linestyle": "--", "linewidth": 1.5}
_NEW = {"color": "#c62828", "linestyle": "-", "linewidth": 1.6}

#: Style of each of the paper's laws (matplotlib Line2D keywords).
LAW_STYLE: dict[str, dict[str, Any]] = {
    "passive": _PASSIVE,
    "sh": _CONVENTIONAL, "dv": _CONVENTIONAL, "sh-dv": _CONVENTIONAL,
    "new-sh": _NEW, "new-dv": _NEW, "new-sh-dv": _NEW,
}

#: PNG resolution [dots per inch].
PNG_DPI = 200

#: rc parameters applied (in a context) while a figure is drawn and saved.
RC: dict[str, Any] = {
    "font.size": 9.5,
    "axes.titlesize": 10.5,
    "axes.labelsize": 9.5,
    "legend.fontsize": 8.5,
    "xtick.labelsize": 8.5,
    "ytick.labelsize": 8.5,
    "axes.grid": True,
    "grid.color": "#d9d9d9",
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.frameon": False,
    "figure.dpi": 100,
    "savefig.dpi": PNG_DPI,
    "svg.fonttype": "path",
    "svg.hashsalt": "raildamp",
    "mathtext.default": "it",
}


def law_style(law: str) -> dict[str, Any]:
    """Line keywords for ``law`` (a neutral grey for laws outside the paper's seven)."""
    return dict(LAW_STYLE.get(law, {"color": "#777777", "linestyle": "-", "linewidth": 1.2}))
