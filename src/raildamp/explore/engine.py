"""The engine calls of ``raildamp explore``: a state in, the numbers of every view out.

:func:`compute` runs the stepped-sine sweep of passive and the state's laws (exactly what
``raildamp sweep`` runs for the same options: :func:`~raildamp.excitation.frequency_grid`,
:func:`~raildamp.simulate.simulate` with the state's parameter set) and one run at the
state's history frequency with time histories. :class:`Engine` serialises the calls (one
compiled batch at a time: numba's thread pool is not re-entrant) and drops superseded
work: each change of a page takes a ticket, and a call whose ticket is no longer its page's
latest stops at its next chunk (:class:`Superseded`) and returns nothing, so a stale result
never overwrites a newer one.
"""

from __future__ import annotations

import functools
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..errors import RaildampError
from .state import MAX_SPEED_KMH, ExploreState, selectable_laws

__all__ = ["REFERENCE_LAW", "TABLE_METRICS", "RIDE_METRICS", "Answer", "Superseded", "Engine",
           "compute", "ride_comfort", "linear_modes", "stability_curve", "STABILITY_SPEEDS_KMH",
           "law_table", "best_laws", "recompute_selector", "warm_up", "HISTORY_PERIODS"]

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
#: The time-history views show the last this many periods of their run.
HISTORY_PERIODS = 3
#: The history run lasts this long before those periods (at most the state's duration) [s].
_HISTORY_LEAD_S = 20.0
#: Most points kept per history signal.
_HISTORY_POINTS = 400
#: Chunks of a sweep (a superseded call stops between two).
_CHUNKS = 4


class Superseded(RaildampError):
    """A newer change of the same page arrived; this call's result is not wanted."""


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
        ``progress(done, total)`` between chunks; raising in it (e.g. :class:`Superseded`)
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


#: The ride view's figures: (key, label) of :class:`~raildamp.studies.ride.RideResult` metrics.
RIDE_METRICS = (("wd_rms_m_s2", "W_d r.m.s. [m/s²]"), ("sperling_wz", "Sperling W_z [-]"),
                ("en12299_lateral", "EN 12299 lateral 6·a_YP95 [-]"))


def ride_comfort(state: ExploreState, *, progress: Callable[[int, int], None] | None = None
                 ) -> dict:
    """Ride comfort of passive and the state's laws on the state's track at its speed:
    :func:`~raildamp.studies.ride.run_ride`, as ``raildamp ride`` runs it.

    Parameters
    ----------
    state : ExploreState
        The setting (``track``, ``speed_kmh``, ``track_seed``, ``ride_duration_s``,
        ``settle_s`` and the simulation settings).
    progress : callable, optional
        ``progress(done, total)`` between time chunks; raising in it stops the ride.

    Returns
    -------
    dict
        ``{"laws": [...], key: [value per law] for key in RIDE_METRICS, "track_rms_m"}``.
    """
    from ..studies.ride import run_ride

    laws = [REFERENCE_LAW, *state.laws]
    result = run_ride(laws, [state.speed_kmh], track=state.track, params=state.parameters(),
                      duration=state.ride_duration_s, dt=state.dt_s, settle=state.settle_s,
                      evaluation=state.evaluation, controller_period=state.controller_period_s,
                      seed=state.track_seed, model=state.model, progress=progress)
    out: dict = {"laws": laws}
    for key, _ in RIDE_METRICS:
        out[key] = [float(v) for v in np.asarray(result.metric(key))[:, 0]]
    return out


#: Coefficients of the root locus between cmin and cmax.
_LOCUS_POINTS = 41


def linear_modes(state: ExploreState) -> dict:
    """The linear modes of the state's model with its dampers at a constant coefficient:
    the root locus from ``cmin`` to ``cmax`` and the modes at passive, ``cmin`` and ``cmax``.

    Parameters
    ----------
    state : ExploreState
        The setting (its parameter set).

    Returns
    -------
    dict
        ``{"locus": {"c": [...], "real": [[...] per mode], "imag": [...]},
        "marks": [{"label", "c", "modes": [{"frequency_hz", "damping_ratio", "dominant",
        "real", "imag"}]}], "speed_kmh"}`` (real and imaginary parts of the eigenvalues
        [1/s]; ``speed_kmh``: the speed of the linearisation, None on a model that does not
        depend on the speed).
    """
    from ..models import get_model

    params = state.parameters()
    model = get_model(state.model).for_parameters(params)
    d = params.damper
    speed = state.speed_kmh / 3.6 if state.speed_dependent else None

    def modes_at(c: float) -> list[dict]:
        out = []
        for m in model.linearise(params, float(c), speed_m_s=speed).modes():
            omega_n = 2 * np.pi * m.undamped_frequency_hz
            out.append({"frequency_hz": float(m.frequency_hz),
                        "damping_ratio": float(m.damping_ratio), "dominant": m.dominant,
                        "real": float(-m.damping_ratio * omega_n),
                        "imag": float(2 * np.pi * m.frequency_hz)})
        return out

    cs = np.linspace(d.cmin, d.cmax, _LOCUS_POINTS)
    rows = [modes_at(c) for c in cs]
    n = min(len(r) for r in rows)
    locus = {"c": cs.tolist(), "real": [[r[i]["real"] for r in rows] for i in range(n)],
             "imag": [[r[i]["imag"] for r in rows] for i in range(n)]}
    marks = [{"label": label, "c": float(c), "modes": modes_at(c)}
             for label, c in (("passive", model.passive_damping(params)), ("cmin", d.cmin),
                              ("cmax", d.cmax))]
    return {"locus": locus, "marks": marks, "speed_kmh": state.speed_kmh if speed else None}


#: The speeds of the stability view [km/h].
STABILITY_SPEEDS_KMH = tuple(float(v) for v in np.arange(10.0, MAX_SPEED_KMH + 1.0, 5.0))


def stability_curve(state: ExploreState) -> dict:
    """Damping ratio of the least damped mode against speed, with every damper at ``cmin``,
    at the passive coefficient and at ``cmax``, and the linear critical speed of each:
    :func:`~raildamp.studies.stability.stability_sweep`, as ``raildamp stability`` runs it.

    Parameters
    ----------
    state : ExploreState
        The setting (a model that depends on the speed; its parameter set).

    Returns
    -------
    dict
        ``{"speed_kmh": [...], "settings": [{"damping", "coefficient_n_s_m",
        "least_damping_ratio": [...], "least_mode": [...], "critical_speed_kmh" (None if
        none in the range), "critical_mode", "critical_frequency_hz"}]}``.
    """
    from ..parameters import LawParameters

    # the modes do not depend on the laws' parameters: a slider of a law reuses the curve
    return _stability_of(state.model, state.parameters().replace(control=LawParameters()))


@functools.lru_cache(maxsize=16)
def _stability_of(model_name: str, params) -> dict:
    """:func:`stability_curve` of a model and a parameter set (cached on both)."""
    from ..models import get_model
    from ..studies.stability import DAMPING_SETTINGS, stability_sweep

    model = get_model(model_name)
    settings = []
    for damping in DAMPING_SETTINGS:
        r = stability_sweep(model, params, STABILITY_SPEEDS_KMH, damping=damping)
        settings.append({"damping": damping, "coefficient_n_s_m": r.coefficient_n_s_m,
                         "least_damping_ratio": r.least_damping_ratio.tolist(),
                         "least_mode": list(r.least_mode),
                         "critical_speed_kmh": r.critical_speed_kmh,
                         "critical_mode": r.critical_mode,
                         "critical_frequency_hz": r.critical_frequency_hz})
    return {"speed_kmh": list(STABILITY_SPEEDS_KMH), "settings": settings}


def recompute_selector(state: ExploreState, selector: str) -> float:
    """The crossover of a mixed law's component laws under the state's parameters (the
    one policy of :mod:`raildamp.studies.selector`: the paper's protocol).

    Parameters
    ----------
    state : ExploreState
        The current setting.
    selector : {"fc_hz", "fcn_hz"}
        The selector frequency to recompute.

    Returns
    -------
    float
        The crossover [Hz].

    Raises
    ------
    ParameterError
        No crossover in the protocol's band (the selector module's message).
    """
    from ..control import get_law, list_laws
    from ..errors import ParameterError
    from ..studies.selector import PAPER_SELECTOR_FREQUENCIES_HZ, resolve_selector_frequencies

    if selector not in PAPER_SELECTOR_FREQUENCIES_HZ:
        raise ParameterError(f"{selector!r} is not a selector frequency set by a crossover "
                             f"({', '.join(PAPER_SELECTOR_FREQUENCIES_HZ)} are)")
    users = [l for l in list_laws() if l.selector == selector]
    params = state.parameters().replace(**{selector: None})
    resolved, _ = resolve_selector_frequencies([get_law(users[0].name)], params,
                                               model=state.model)
    return float(getattr(resolved.control, selector))


def warm_up(*, say: Callable[[str], None] = lambda text: None) -> float:
    """Compile (or load from numba's cache) the kernels the page runs: the sweep and the
    history kernels of every built-in law on the default setting.

    Parameters
    ----------
    say : callable
        Called with a line of progress.

    Returns
    -------
    float
        The time it took [s].
    """
    t0 = time.perf_counter()
    laws = [REFERENCE_LAW, *selectable_laws()]
    state = ExploreState()
    from ..excitation import SteppedSine, frequency_grid
    from ..simulate import simulate

    params = state.parameters()
    say(f"compiling the sweep kernels of {len(laws)} laws (once; cached on disk)")
    simulate(laws, SteppedSine(frequency_grid(1.0, 2.0, 8)), params=params, duration=0.01)
    say("compiling the time-history kernels")
    simulate(laws, SteppedSine([1.5]), params=params, duration=0.01, history_every=1)
    say("compiling the ride kernels")
    ride_comfort(state.replace(ride_duration_s=6.0, settle_s=1.0))
    say("running the default view")
    compute(state)
    return time.perf_counter() - t0


class Engine:
    """One engine shared by the page's requests: one call at a time, superseded calls
    dropped (module docstring).

    Parameters
    ----------
    runner : callable, optional
        ``runner(state, progress=...) -> Answer`` (default :func:`compute`).
    """

    def __init__(self, *, runner: Callable[..., Answer] = compute):
        self._runner = runner
        self._lock = threading.Lock()
        self._guard = threading.Lock()
        self._latest: dict[str, int] = {}
        self._count = 0
        #: Per page: (job, done, total) of the call that runs now.
        self.progress: dict[str, tuple[str, int, int]] = {}

    def ticket(self, client: str) -> int:
        """A new ticket for ``client``'s latest change (older tickets become stale).

        Parameters
        ----------
        client : str
            The page's id.

        Returns
        -------
        int
            The ticket.
        """
        with self._guard:
            self._count += 1
            self._latest[client] = self._count
            return self._count

    def is_latest(self, client: str, ticket: int) -> bool:
        """Whether ``ticket`` is still ``client``'s latest.

        Parameters
        ----------
        client : str
            The page's id.
        ticket : int
            A ticket of :meth:`ticket`.

        Returns
        -------
        bool
            True if no newer change of that page arrived.
        """
        return self._latest.get(client) == ticket

    def call(self, client: str, ticket: int, function: Callable, *args, **kwargs):
        """Run ``function(*args, **kwargs)`` alone, unless superseded first.

        Parameters
        ----------
        client : str
            The page's id.
        ticket : int
            The change's ticket.
        function : callable
            What to run (it may take ``progress=``).
        *args, **kwargs
            Its arguments.

        Returns
        -------
        object
            What it returns.

        Raises
        ------
        Superseded
            A newer change of the page arrived before or while it ran.
        """
        with self._lock:
            if not self.is_latest(client, ticket):
                raise Superseded("a newer change arrived")
            return function(*args, **kwargs)

    def run(self, client: str, ticket: int, function: Callable, *args, job: str = "sweep"):
        """``function(*args, progress=...)`` under :meth:`call`, stopped between its chunks
        when superseded; its progress is kept in :attr:`progress` under ``client``.

        Parameters
        ----------
        client : str
            The page's id.
        ticket : int
            The change's ticket.
        function : callable
            The work (:func:`compute`, :func:`ride_comfort`); it takes ``progress=``.
        *args
            Its arguments.
        job : str
            What it is, for :attr:`progress` (``"sweep"``, ``"ride"``).

        Returns
        -------
        object
            What it returns.

        Raises
        ------
        Superseded
            A newer change arrived; nothing is returned.
        """
        def progress(done: int, total: int) -> None:
            self.progress[client] = (job, done, total)
            if not self.is_latest(client, ticket):
                raise Superseded("a newer change arrived")

        try:
            result = self.call(client, ticket, function, *args, progress=progress)
        finally:  # done, stopped or superseded: no progress left to show
            self.progress.pop(client, None)
        if not self.is_latest(client, ticket):
            raise Superseded("a newer change arrived")
        return result

    def compute(self, client: str, ticket: int, state: ExploreState) -> Answer:
        """:meth:`run` of this engine's runner (default :func:`compute`) for ``state``.

        Parameters
        ----------
        client : str
            The page's id.
        ticket : int
            The change's ticket.
        state : ExploreState
            What to compute.

        Returns
        -------
        Answer
            The numbers.

        Raises
        ------
        Superseded
            A newer change arrived; nothing is returned.
        """
        return self.run(client, ticket, self._runner, state)
