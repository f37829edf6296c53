"""The table beside the plots of ``raildamp explore``: the reference law every view compares
against, the figures of each law over the band (:data:`TABLE_METRICS`) and the best law of
each.
"""

from __future__ import annotations

import numpy as np

from ..errors import RaildampError

__all__ = ["REFERENCE_LAW", "TABLE_METRICS", "law_table", "best_laws"]

#: Every view compares against this law.
REFERENCE_LAW = "passive"
#: The table's figures: (key, label, column, reduction over the band). Lower is better.
TABLE_METRICS = (
    ("mean_transmissibility", "mean H", "transmissibility", "mean"),
    ("max_transmissibility", "peak H", "transmissibility", "max"),
    ("mean_rms_acceleration_m_s2", "mean a rms [m/s²]", "rms_acceleration_m_s2", "mean"),
    ("max_rms_displacement_m", "peak y rms [m]", "rms_displacement_m", "max"),
    ("max_rms_stroke_m", "peak stroke rms [m]", "rms_stroke_m", "max"),
)


def law_table(columns: dict, laws) -> list[dict]:
    """The table beside the plots: per law, the figures of :data:`TABLE_METRICS`.

    Parameters
    ----------
    columns : dict of str to array_like
        Sweep columns (``law`` and the metric columns), e.g. ``SweepResult.columns()`` or
        the rows of ``raildamp sweep --out x.json`` turned into columns.
    laws : sequence of str
        The laws, in the table's order.

    Returns
    -------
    list of dict
        ``{"law": name, key: value, ...}`` per law.

    Raises
    ------
    RaildampError
        A law has no rows.
    """
    names = np.asarray(columns["law"])
    out = []
    for law in laws:
        mask = names == law
        if not mask.any():
            raise RaildampError(f"no rows for law {law!r}")
        row: dict = {"law": law}
        for key, _, column, how in TABLE_METRICS:
            values = np.asarray(columns[column], dtype=float)[mask]
            row[key] = float(values.mean() if how == "mean" else values.max())
        out.append(row)
    return out


def best_laws(table: list[dict]) -> dict[str, str]:
    """The law with the lowest value of each figure.

    Parameters
    ----------
    table : list of dict
        :func:`law_table`'s rows.

    Returns
    -------
    dict of str to str
        Figure key to law name.
    """
    return {key: min(table, key=lambda r: r[key])["law"] for key, *_ in TABLE_METRICS}
