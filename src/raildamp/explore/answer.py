"""The numbers of every view of ``raildamp explore`` for one state: :func:`compute` runs the
stepped-sine sweep of passive and the state's laws (exactly what ``raildamp sweep`` runs for
the same options: :func:`~raildamp.excitation.frequency_grid`,
:func:`~raildamp.simulate.simulate` with the state's parameter set) and one run at the
state's history frequency with time histories, and gathers them, the table and the linear
views into an :class:`Answer`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .modes import linear_modes, stability_curve
from .state import ExploreState
from .table import REFERENCE_LAW, law_table

__all__ = ["Answer", "compute", "HISTORY_PERIODS"]

#: The time-history views show the last this many periods of their run.
HISTORY_PERIODS = 3
#: The history run lasts this long before those periods (at most the state's duration) [s].
_HISTORY_LEAD_S = 20.0
#: Most points kept per history signal.
_HISTORY_POINTS = 400
#: Chunks of a sweep (a superseded call stops between two).
_CHUNKS = 4


@dataclass
class Answer:
    """The numbers of every view for one state.

    Attributes
    ----------
    state : ExploreState
        What was computed.
    laws : tuple of str
        The rows: passive, then the state's laws.
    frequency_hz : ndarray
        The sweep's frequencies [Hz].
    columns : dict of str to ndarray
        The sweep's columns (as ``raildamp sweep`` writes them), one row per law and
        frequency.
    history : dict of str to dict
        Per law, over the last :data:`HISTORY_PERIODS` periods at
        ``state.history_frequency_hz``: ``time_s``, ``y_m`` (the model's reference output,
        :attr:`reference_output`), ``yw_m`` (track input 0, when the model records it),
        and of the reference damper (damper 0) the delivered and commanded coefficients
        ``c_n_s_m``, ``c_cmd_n_s_m``, the delivered force ``force_n``, the commanded force
        ``force_cmd_n = c_cmd·vr``, ``stroke_m`` and ``vr_m_s``.
    table : list of dict
        :func:`law_table` of the columns.
    modes : dict
        :func:`linear_modes` of the state.
    elapsed_s : float
        Wall time of the engine calls [s].
    reference_output : str
        The model's output shown as ``y_m`` in :attr:`history`.
    stability : dict
        :func:`stability_curve` of the state (empty on a model that does not depend on the
        speed).
    """

    state: ExploreState
    laws: tuple[str, ...]
    frequency_hz: np.ndarray
    columns: dict[str, np.ndarray]
    history: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    table: list[dict] = field(default_factory=list)
    modes: dict = field(default_factory=dict)
    elapsed_s: float = 0.0
    reference_output: str = "y1_m"
    stability: dict = field(default_factory=dict)

    def metric(self, law: str, column: str) -> np.ndarray:
        """One column of one law over the band.

        Parameters
        ----------
        law : str
            A row's law.
        column : str
            A sweep column (``transmissibility``, ``rms_velocity_m_s`` ...).

        Returns
        -------
        ndarray
            Its values, in the order of :attr:`frequency_hz`.
        """
        mask = self.columns["law"] == law
        return np.asarray(self.columns[column][mask], dtype=float)


def _simulation_kwargs(state: ExploreState) -> dict[str, Any]:
    return dict(duration=state.duration_s, dt=state.dt_s, evaluation=state.evaluation,
                controller_period=state.controller_period_s, model=state.model)


def compute(state: ExploreState, *, progress: Callable[[int, int], None] | None = None
            ) -> Answer:
    """Run every view's engine call for ``state``.

    Parameters
    ----------
    state : ExploreState
        What to compute.
    progress : callable, optional
        ``progress(done, total)`` between chunks; raising in it (e.g.
        :class:`~raildamp.explore.engine.Superseded`)
        stops the call.

    Returns
    -------
    Answer
        The sweep's columns, the histories and the table.
    """
    from ..excitation import frequency_grid
    from ..simulate import simulate
    from ..studies.sweep import SweepResult, refuse_unstable_speed

    t0 = time.perf_counter()
    laws = (REFERENCE_LAW, *state.laws)
    params = state.parameters()
    freqs = frequency_grid(state.fmin_hz, state.fmax_hz, state.count, log=state.log)
    total = _CHUNKS + 1
    step = progress or (lambda done, total: None)
    if state.speed_dependent:  # as raildamp sweep --speed-kmh: refused where a mode grows
        refuse_unstable_speed(state.model, params, state.speed_kmh)

    result = simulate(list(laws), _excitation(state, freqs), params=params,
                      chunks=_CHUNKS, progress=lambda done, n: step(done * _CHUNKS // n, total),
                      **_simulation_kwargs(state))
    columns = SweepResult(result=result, params=params, selectors={}).columns()
    history = _histories(state, laws, params)
    step(total, total)
    return Answer(state=state, laws=laws, frequency_hz=np.asarray(freqs), columns=columns,
                  history=history, table=law_table(columns, laws),
                  modes=linear_modes(state), elapsed_s=time.perf_counter() - t0,
                  reference_output=_reference_output(state),
                  stability=stability_curve(state) if state.speed_dependent else {})


def _excitation(state: ExploreState, frequency_hz):
    """The sweep's input at ``frequency_hz``: the paper's stepped sine under every track
    input at once, or on a model that depends on the speed a sinusoidal alignment run over
    at the state's speed (each input delayed by its distance behind the first), as
    ``raildamp sweep`` without and with ``--speed-kmh``."""
    from ..excitation import SinusoidalAlignment, SteppedSine

    if state.speed_dependent:
        return SinusoidalAlignment(speed_kmh=state.speed_kmh, frequency_hz=frequency_hz,
                                   amplitude=state.amplitude_m)
    return SteppedSine(frequency_hz, amplitude=state.amplitude_m)


def _histories(state: ExploreState, laws, params) -> dict[str, dict[str, np.ndarray]]:
    """The last periods of a run at the history frequency, per law: the model's reference
    output and its reference damper's (damper 0) signals, whatever the model."""
    from ..simulate import simulate
    from ..simulate.columns import damper_history_names

    f = state.history_frequency_hz
    window_s = HISTORY_PERIODS / f
    duration = min(state.duration_s, _HISTORY_LEAD_S + window_s)
    window_s = min(window_s, duration)
    kwargs: dict[str, Any] = {**_simulation_kwargs(state), "duration": duration}
    n_window = max(1, round(window_s / state.dt_s))
    every = max(1, n_window // _HISTORY_POINTS)
    result = simulate(list(laws), _excitation(state, [f]), params=params,
                      history_every=every, **kwargs)
    damper0 = damper_history_names(result.dampers, 0)
    reference = _reference_output(state)
    out = {}
    for law in laws:
        h = result.history_of(law)
        keep = h["time_s"] >= h["time_s"][-1] - window_s
        views = {"time_s": h["time_s"], "y_m": h[reference]}
        views.update({key: h[name] for key, name in damper0.items()})
        views["force_cmd_n"] = views["c_cmd_n_s_m"] * views["vr_m_s"]
        if "yw_m" in h:
            views["yw_m"] = h["yw_m"]
        out[law] = {k: np.asarray(x)[keep] for k, x in views.items()}
    return out


def _reference_output(state: ExploreState) -> str:
    """The name of the model's reference output (its carbody lateral displacement)."""
    from ..models import get_model

    return get_model(state.model).reference_outputs[0]
