"""The layout of the quarter-vehicle block kernel (:mod:`raildamp.simulate._kernel`): the
state columns of a scenario, the lanes of a block, the history signals, the rows of a
block's scratch array (row ``r`` of lane ``l`` at ``z[r·W + l]``) and how a block's output
fills the engine's output columns (:func:`block_columns`).
"""

from __future__ import annotations

import numpy as np

# the status codes and the output columns are declared in .columns (one layout for both
# kernels); the block kernel writes the base columns and the extra sums below, which the
# batch maps into the layout (block_columns)
from .columns import (
    N_OUT, OUT_ENERGY, OUT_MAX_A1, OUT_MAX_D, OUT_MAX_V1, OUT_MAX_Y1, OUT_N_CMAX, OUT_N_CMIN,
    OUT_SUM_A1_SQ, OUT_SUM_D_SQ, OUT_SUM_F_SQ, OUT_SUM_V1_SQ, OUT_SUM_Y1_SQ, OUT_SUM_YW_SQ,
    history_signal_names,
)

N_ACC = 14  #: base columns 0..13 are accumulated per step
#: After them, the block's own sums of the quarter model's other outputs (columns
#: ``N_OUT + X_*`` of a block's output), so that its results fill the whole layout.
X_SUM_Y2_SQ, X_MAX_Y2, X_SUM_V2_SQ, X_MAX_V2, X_MAX_YW = range(5)
N_EXTRA = 5

# -- state columns -------------------------------------------------------------------------
S_Y1, S_V1, S_Y2, S_V2, S_A1, S_E, S_CHOLD = range(7)
N_STATE = 7

#: Scenarios advanced in lock-step by one block (same controller, different input cases).
LANES = 8

#: The quarter model's outputs, then its one ideal damper's (columns.history_signal_names).
HISTORY_SIGNALS = history_signal_names(("y1_m", "v1_m_s", "a1_m_s2", "y2_m", "v2_m_s", "yw_m"),
                                       ("secondary",))
N_HIST = len(HISTORY_SIGNALS)

# -- rows of a block's scratch array (row r of lane l at z[r·W + l], W the block width) --
R_Y1, R_V1, R_Y2, R_V2, R_EN, R_A1H = range(6)  # state
R_C_HOLD = 6  # coefficient held by sampled evaluation
R_C_LAW = 7  # the law at the current state (and held acceleration)
R_C_END = 8  # the coefficient at the end of the last step (law or held)
R_D = 9  # relative displacement at the end of the last step
R_VR = 10  # relative velocity at the end of the last step
R_YW0, R_YWM, R_YWE, R_AW = 11, 12, 13, 14  # input at t, t + dt/2, t + dt; ÿw(t + dt)
R_SIN, R_COS = 15, 16  # A·sin, A·cos of ω·t (rotation recurrence)
R_ROT_C, R_ROT_S = 17, 18  # cos, sin of ω·dt/2
R_AMP, R_NEG_W2 = 19, 20  # A and −ω²
R_FAIL = 21  # step (1-based, global) at which a lane diverged, 0 if it did not
R_ENERGY_K0 = 22  # energy at the start of the metric window
R_C_LO, R_C_HI = 23, 24  # a selector law's two coefficients at the current state
R_ACC = 25  # N_ACC rows of accumulated metrics (OUT_ columns 0..13)
R_EXTRA = R_ACC + N_ACC  # N_EXTRA rows of the other outputs' sums (X_ columns)
N_ROWS = R_EXTRA + N_EXTRA


#: Where a block's output holds each quarter-model output's (sum of squares, peak), and the
#: damper's columns: how :func:`block_columns` fills the layout.
_BLOCK_SIGNALS = {"y1_m": (OUT_SUM_Y1_SQ, OUT_MAX_Y1), "v1_m_s": (OUT_SUM_V1_SQ, OUT_MAX_V1),
                  "a1_m_s2": (OUT_SUM_A1_SQ, OUT_MAX_A1),
                  "y2_m": (N_OUT + X_SUM_Y2_SQ, N_OUT + X_MAX_Y2),
                  "v2_m_s": (N_OUT + X_SUM_V2_SQ, N_OUT + X_MAX_V2),
                  "yw_m": (OUT_SUM_YW_SQ, N_OUT + X_MAX_YW)}
_BLOCK_DAMPER = {"energy": OUT_ENERGY, "sum_d_sq": OUT_SUM_D_SQ, "max_d": OUT_MAX_D,
                 "sum_f_sq": OUT_SUM_F_SQ, "n_cmin": OUT_N_CMIN, "n_cmax": OUT_N_CMAX}


def block_columns(block_out, layout, *, extras: bool):
    """The block kernel's output rows (``N_OUT + N_EXTRA`` columns) in the engine's layout
    (:class:`~raildamp.simulate.columns.OutputLayout` of the quarter model), and the
    layout's columns it did not sum (NaN there): none with ``extras`` (the kernels for any
    input), else those of the ``X_*`` rows (the stage-evaluated sine's)."""
    out = np.zeros(block_out.shape[:-1] + (layout.width,))
    out[..., :N_OUT] = block_out[..., :N_OUT]
    missing = []
    for name in layout.signals:
        for column, source in zip(("sum_sq", "max"), _BLOCK_SIGNALS[name]):
            if source >= N_OUT and not extras:
                missing.append(f"{name}.{column}")
                out[..., layout.signal(name, column)] = np.nan
            else:
                out[..., layout.signal(name, column)] = block_out[..., source]
    for column, source in _BLOCK_DAMPER.items():
        out[..., layout.damper(0, column)] = block_out[..., source]
    return out, tuple(missing)
