"""The engine's output columns: one layout for every kernel, declared here and read by name.

A result's ``raw`` array has one row of metric sums per scenario, in this layout whatever
kernel ran it (the hand-scheduled quarter-vehicle block kernel writes it too):

1. the base columns :data:`BASE_COLUMNS`: the sweep's sums and peaks of the model's
   reference outputs (carbody displacement, velocity, acceleration), of track input 0 and
   of damper 0 (its stroke and force; the shares at ``cmin``/``cmax`` count every damper),
   the dissipated energy of all dampers, the number of samples summed, the status and the
   failure step;
2. per model output, :data:`SIGNAL_COLUMNS` (its sum of squares and its largest ``|value|``);
3. per damper, :data:`DAMPER_COLUMNS` (energy, ``Σd²``, ``max|d|``, ``ΣF²`` and the samples
   at ``cmin`` and ``cmax``).

Sums and counts of consecutive chunks add; peaks and the status take the largest; the
failure step is the first non-zero one (:meth:`OutputLayout.merge`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BASE_COLUMNS", "SIGNAL_COLUMNS", "DAMPER_COLUMNS", "HISTORY_DAMPER_SIGNALS",
           "damper_history_names", "history_signal_names", "OutputLayout",
           "STATUS_OK", "STATUS_DIVERGED", "STATUS_NONFINITE", "STATUS_TEXT"]

#: The base columns, in order (``sum_*``: sums of squares over the samples after settling;
#: ``max_*``: largest ``|value|``; ``n_*``: counts).
BASE_COLUMNS = ("sum_y1_sq", "sum_v1_sq", "sum_a1_sq", "sum_aw_sq", "sum_yw_sq", "energy",
                "n_cmin", "n_cmax", "max_y1", "max_v1", "max_a1", "sum_d_sq", "max_d",
                "sum_f_sq", "n_samples", "status", "fail_step")
#: The columns of each model output.
SIGNAL_COLUMNS = ("sum_sq", "max")
#: The columns of each damper.
DAMPER_COLUMNS = ("energy", "sum_d_sq", "max_d", "sum_f_sq", "n_cmin", "n_cmax")

#: The time-history signals of each damper, after the time and the model's outputs (a
#: model with one damper names them so; with several, ``c_<damper>_n_s_m``,
#: ``force_<damper>_n`` …): the coefficient it delivers (force over velocity), the one the
#: law commands, the force it delivers, its stroke and its velocity, at the end of each
#: recorded step. The commanded force is ``c_cmd · vr``.
_HISTORY_DAMPER = (("c", "n_s_m"), ("c_cmd", "n_s_m"), ("force", "n"), ("stroke", "m"),
                   ("vr", "m_s"))
HISTORY_DAMPER_SIGNALS = tuple(f"{stem}_{unit}" for stem, unit in _HISTORY_DAMPER)


def damper_history_names(dampers, j: int) -> dict[str, str]:
    """The history columns of damper ``j``: each of :data:`HISTORY_DAMPER_SIGNALS` to its
    name in a run of a model with ``dampers`` (with several dampers the damper's name sits
    before the unit, ``force_<damper>_n``).

    Parameters
    ----------
    dampers : sequence of str
        The model's damper names.
    j : int
        The damper.

    Returns
    -------
    dict of str to str
        ``{"c_n_s_m": ..., "c_cmd_n_s_m": ..., "force_n": ..., ...}``.
    """
    dampers = tuple(dampers)
    if len(dampers) == 1:
        return dict(zip(HISTORY_DAMPER_SIGNALS, HISTORY_DAMPER_SIGNALS))
    return {f"{stem}_{unit}": f"{stem}_{dampers[j]}_{unit}" for stem, unit in _HISTORY_DAMPER}


def history_signal_names(outputs, dampers) -> tuple[str, ...]:
    """The columns of a run's time histories, in order: ``time_s``, the model's outputs,
    then :func:`damper_history_names` of each damper, damper by damper.

    Parameters
    ----------
    outputs : sequence of str
        The model's output names.
    dampers : sequence of str
        The model's damper names.

    Returns
    -------
    tuple of str
        The names.
    """
    dampers = tuple(dampers)
    return ("time_s",) + tuple(outputs) + tuple(
        name for j in range(len(dampers)) for name in damper_history_names(dampers, j).values())


STATUS_OK = 0
STATUS_DIVERGED = 1  #: a state became NaN/Inf or exceeded the divergence bounds
#: the state stayed bounded but a metric is NaN/Inf (a sum of squares overflowed: an
#: input amplitude far beyond physical ones); set after the kernel, by the entry point
STATUS_NONFINITE = 2
#: What each status means, for messages and docs.
STATUS_TEXT = {STATUS_OK: "ok", STATUS_DIVERGED: "diverged",
               STATUS_NONFINITE: "non-finite metric"}

# the indexes the compiled kernels write (module constants: numba freezes them)
(OUT_SUM_Y1_SQ, OUT_SUM_V1_SQ, OUT_SUM_A1_SQ, OUT_SUM_AW_SQ, OUT_SUM_YW_SQ, OUT_ENERGY,
 OUT_N_CMIN, OUT_N_CMAX, OUT_MAX_Y1, OUT_MAX_V1, OUT_MAX_A1, OUT_SUM_D_SQ, OUT_MAX_D,
 OUT_SUM_F_SQ, OUT_N_SAMPLES, OUT_STATUS, OUT_FAIL_STEP) = range(len(BASE_COLUMNS))
N_OUT = len(BASE_COLUMNS)
SIG_SUM_SQ, SIG_MAX = range(len(SIGNAL_COLUMNS))
N_SIG_COLS = len(SIGNAL_COLUMNS)
(DAMP_ENERGY, DAMP_SUM_D_SQ, DAMP_MAX_D, DAMP_SUM_F_SQ, DAMP_N_CMIN,
 DAMP_N_CMAX) = range(len(DAMPER_COLUMNS))
N_DAMP_COLS = len(DAMPER_COLUMNS)
N_HIST_DAMP = len(HISTORY_DAMPER_SIGNALS)  #: history columns of each damper


@dataclass(frozen=True)
class OutputLayout:
    """The columns of a run's results: the base columns, then per model output and per
    damper theirs.

    Parameters
    ----------
    signals : tuple of str
        The model's output names, in order.
    dampers : tuple of str
        The model's damper names, in order.
    """

    signals: tuple[str, ...]
    dampers: tuple[str, ...]

    @property
    def width(self) -> int:
        """Number of columns."""
        return N_OUT + N_SIG_COLS * len(self.signals) + N_DAMP_COLS * len(self.dampers)

    def base(self, name: str) -> int:
        """Index of base column ``name`` (:data:`BASE_COLUMNS`)."""
        if name not in BASE_COLUMNS:
            from ..errors import did_you_mean

            raise did_you_mean(name, BASE_COLUMNS, what="result column")
        return BASE_COLUMNS.index(name)

    def signal(self, name: str, column: str) -> int:
        """Index of column ``column`` (:data:`SIGNAL_COLUMNS`) of model output ``name``."""
        from ..errors import did_you_mean

        if name not in self.signals:
            raise did_you_mean(name, self.signals, what="output signal in this result")
        return N_OUT + N_SIG_COLS * self.signals.index(name) + SIGNAL_COLUMNS.index(column)

    def damper(self, j: int, column: str) -> int:
        """Index of column ``column`` (:data:`DAMPER_COLUMNS`) of damper ``j``."""
        if column not in DAMPER_COLUMNS:
            from ..errors import did_you_mean

            raise did_you_mean(column, DAMPER_COLUMNS, what="damper column")
        return (N_OUT + N_SIG_COLS * len(self.signals) + N_DAMP_COLS * int(j)
                + DAMPER_COLUMNS.index(column))

    def names(self) -> tuple[str, ...]:
        """Every column's name: ``sum_y1_sq`` …, ``<signal>.sum_sq`` …, ``<damper>.energy``."""
        return (BASE_COLUMNS + tuple(f"{s}.{c}" for s in self.signals for c in SIGNAL_COLUMNS)
                + tuple(f"{d}.{c}" for d in self.dampers for c in DAMPER_COLUMNS))

    def peaks(self) -> list[int]:
        """The columns that hold a largest value (the rest are sums and counts)."""
        return [i for i, n in enumerate(self.names())
                if n.split(".")[-1].startswith("max")]

    def merge(self, parts: list[np.ndarray]) -> np.ndarray:
        """The columns of consecutive chunks of one run as those of the whole run: sums and
        counts add, peaks and the status take the largest, the failure step the first."""
        if len(parts) == 1:
            return parts[0]
        stack = np.stack(parts)
        out = stack.sum(axis=0)
        peaks = self.peaks() + [OUT_STATUS]
        out[..., peaks] = stack[..., peaks].max(axis=0)
        fail = stack[..., OUT_FAIL_STEP]
        first = np.argmax(fail != 0, axis=0)
        out[..., OUT_FAIL_STEP] = np.take_along_axis(fail, first[None], axis=0)[0]
        return out
