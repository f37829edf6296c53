"""The page of ``raildamp explore``: a Dash app over :mod:`.state`, :mod:`.engine` and
:mod:`.figures`.

The controls are grouped as the project's objects are (model, laws, law parameters,
damper, sensors, excitation, evaluation). Every change goes through one callback:
:func:`state_from_controls` builds the :class:`~raildamp.explore.state.ExploreState` (a
refused value shows its reason beside the controls, nothing is run), the shared
:class:`~raildamp.explore.engine.Engine` computes it (dropped if a newer change of the
same page arrived), and the views are drawn from the page's last answer, kept on the
server. The state's query string is written into the address bar (``history.replaceState``:
the only JavaScript of the app, three lines), and a page opened with a query starts from
it. Nothing from the page is ever evaluated: values are parsed as numbers and names
checked against the registries.
"""

from __future__ import annotations

import threading
import time
import uuid
from dataclasses import dataclass, field
from typing import Any

from ..errors import RaildampError
from .engine import REFERENCE_LAW, TABLE_METRICS, Answer, Engine, Superseded, best_laws
from .state import (DAMPERS, ESTIMATORS, EVALUATIONS, MAX_LAWS, MAX_SPEED_KMH, SENSOR_CHAINS,
                    ExploreState, explorable_models, parameter_controls, selectable_laws,
                    speed_band_hz, state_from_query)

__all__ = ["create_app", "state_from_controls", "controls_from_state", "disabled_reasons",
           "band_for",
           "error_targets", "Session", "table_rows"]

#: Defaults shown by controls whose state field is None (the damper's and chain's own).
_TAU_DEFAULT_S = 0.02
_NOISE_DEFAULT = 1.0
_SEED_DEFAULT = 0
_INVERSE_DEFAULT = "continuous"
_ESTIMATOR_DEFAULT = "integrate"
_SELECTORS = ("fc_hz", "fcn_hz")
_FIGURES = ("transmissibility", "rms", "history", "loop", "ride", "modes", "stability")


@dataclass
class Session:
    """What the server keeps of one page (a browser tab).

    Attributes
    ----------
    answer : Answer or None
        The last answer drawn.
    previous : list of dict or None
        The table of the setting before it (for the change column).
    ride : dict or None
        The last ride-comfort answer.
    tune : TuneJob or None
        The page's "tune from here" run.
    """

    answer: Answer | None = None
    previous: list[dict] | None = None
    ride: dict | None = None
    tune: Any = None
    lock: threading.Lock = field(default_factory=threading.Lock, repr=False)


def state_from_controls(*, laws, values: dict[str, Any], model: str = "quarter-lateral",
                        damper: str = "ideal", damper_tau_s=None, inverse=None,
                        sensors: str = "perfect", estimator=None, noise_scale=None,
                        sensor_seed=None, fmin_hz=0.1, fmax_hz=20.0, count=40, log=False,
                        amplitude_mm=5.0, duration_s=100.0, dt_ms=1.0, evaluation="stage",
                        controller_period_ms=None, history_frequency_hz=1.5,
                        track="german-low", speed_kmh=200.0, track_seed=1,
                        ride_duration_s=60.0, settle_s=10.0) -> ExploreState:
    """The state the page's controls describe; options that do not apply to the current
    choice (a time constant for the ideal damper ...) are left out.

    Parameters
    ----------
    laws : sequence of str or None
        The law selectors' values (empty or None: unused).
    values : dict of str to float
        The sliders' values by key; those equal to the default are not kept.
    model, damper, sensors, evaluation : str
        The dropdowns.
    damper_tau_s : float, optional
        The time-constant slider [s] (``lag``, ``bingham``).
    inverse, estimator : str, optional
        The inverse model (``bingham``, ``bouc-wen``) and estimator (``typical``).
    noise_scale : float, optional
        ``typical``'s noise factor.
    sensor_seed : int, optional
        ``typical``'s noise seed.
    fmin_hz, fmax_hz : float
        The band [Hz].
    count : int
        Frequencies in it.
    log : bool
        Log grid.
    amplitude_mm : float
        Sine amplitude [mm].
    duration_s : float
        Run length [s].
    dt_ms : float
        Step [ms].
    controller_period_ms : float, optional
        Controller period under ``sampled`` [ms].
    history_frequency_hz : float
        Frequency of the time views [Hz].
    track : str
        The ride's alignment spectrum.
    speed_kmh : float
        The ride's speed [km/h].
    track_seed : int
        The track's seed.
    ride_duration_s, settle_s : float
        The ride's length and the time left out of its metrics [s].

    Returns
    -------
    ExploreState
        The validated state.

    Raises
    ------
    RaildampError
        A value the state refuses (the message names it and says why).
    """
    from ..errors import ParameterError

    chosen = tuple(l for l in (laws or ()) if l)
    defaults = {c.key: c.default for c in parameter_controls()}
    kept = {}
    for key, value in values.items():
        if value is None:
            raise ParameterError(f"{key}: enter a number")
        if key in defaults and float(value) != defaults[key]:
            kept[key] = value
    numbers = {"fmin_hz": fmin_hz, "fmax_hz": fmax_hz, "count": count,
               "amplitude_mm": amplitude_mm, "duration_s": duration_s, "dt_ms": dt_ms,
               "history_frequency_hz": history_frequency_hz, "speed_kmh": speed_kmh,
               "track_seed": track_seed, "ride_duration_s": ride_duration_s,
               "settle_s": settle_s}
    for name, value in numbers.items():
        if value is None:
            raise ParameterError(f"{name}: enter a number")
    typical = sensors == "typical"
    return ExploreState(
        laws=chosen, values=kept, model=model, damper=damper,
        damper_tau_s=float(damper_tau_s) if damper in ("lag", "bingham") and
        damper_tau_s is not None else None,
        inverse=inverse if damper in ("bingham", "bouc-wen") else None,
        sensors=sensors, estimator=estimator if typical else None,
        noise_scale=float(noise_scale) if typical and noise_scale is not None else None,
        sensor_seed=int(sensor_seed) if typical and sensor_seed is not None else None,
        fmin_hz=float(fmin_hz), fmax_hz=float(fmax_hz), count=_whole("count", count),
        log=bool(log), amplitude_m=float(amplitude_mm) / 1000.0, duration_s=float(duration_s),
        dt_s=float(dt_ms) / 1000.0, evaluation=evaluation,
        controller_period_s=float(controller_period_ms) / 1000.0
        if evaluation == "sampled" and controller_period_ms is not None else None,
        history_frequency_hz=float(history_frequency_hz), track=track,
        speed_kmh=float(speed_kmh), track_seed=_whole("track_seed", track_seed),
        ride_duration_s=float(ride_duration_s), settle_s=float(settle_s))


def _whole(name: str, value) -> int:
    from ..errors import ParameterError

    number = float(value)
    if number != int(number):
        raise ParameterError(f"{name} must be a whole number, got {value!r}")
    return int(number)


def controls_from_state(state: ExploreState) -> dict[str, Any]:
    """The controls' values that show ``state`` (the inverse of :func:`state_from_controls`).

    Parameters
    ----------
    state : ExploreState
        The state.

    Returns
    -------
    dict
        Keyword arguments of :func:`state_from_controls`, ``laws`` padded to
        :data:`MAX_LAWS` with None.
    """
    return dict(
        laws=list(state.laws) + [None] * (MAX_LAWS - len(state.laws)),
        values={c.key: state.value(c.key) for c in parameter_controls()},
        model=state.model, damper=state.damper,
        damper_tau_s=_TAU_DEFAULT_S if state.damper_tau_s is None else state.damper_tau_s,
        inverse=state.inverse or _INVERSE_DEFAULT, sensors=state.sensors,
        estimator=state.estimator or _ESTIMATOR_DEFAULT,
        noise_scale=_NOISE_DEFAULT if state.noise_scale is None else state.noise_scale,
        sensor_seed=_SEED_DEFAULT if state.sensor_seed is None else state.sensor_seed,
        fmin_hz=state.fmin_hz, fmax_hz=state.fmax_hz, count=state.count, log=state.log,
        amplitude_mm=state.amplitude_m * 1000.0, duration_s=state.duration_s,
        dt_ms=state.dt_s * 1000.0, evaluation=state.evaluation,
        controller_period_ms=None if state.controller_period_s is None
        else state.controller_period_s * 1000.0,
        history_frequency_hz=state.history_frequency_hz, track=state.track,
        speed_kmh=state.speed_kmh, track_seed=state.track_seed,
        ride_duration_s=state.ride_duration_s, settle_s=state.settle_s)


def band_for(model: str, speed_kmh, fmin_hz, fmax_hz, history_frequency_hz, *, keep=None):
    """The sweep's band and the history frequency, moved inside the frequencies a
    sinusoidal alignment at ``speed_kmh`` can reach when ``model`` depends on the speed
    (:func:`~raildamp.explore.state.speed_band_hz`, rounded inwards to 1 mHz).

    Parameters
    ----------
    model : str
        The chosen model.
    speed_kmh : float
        The chosen speed [km/h].
    fmin_hz, fmax_hz, history_frequency_hz : float
        The current values [Hz].
    keep : object
        Returned for a value that stays as it is.

    Returns
    -------
    tuple
        ``(fmin_hz, fmax_hz, history_frequency_hz)``, each a new value or ``keep``.
    """
    import math

    from ..models import get_model

    if not get_model(model).speed_dependent:
        return keep, keep, keep
    low, high = speed_band_hz(float(speed_kmh))
    low, high = math.ceil(low * 1000.0) / 1000.0, math.floor(high * 1000.0) / 1000.0

    def inside(value):
        value = float(value)
        return keep if low <= value <= high else min(max(value, low), high)

    return inside(fmin_hz), inside(fmax_hz), inside(history_frequency_hz)


def disabled_reasons(*, laws, damper: str, sensors: str, evaluation: str) -> dict[str, str]:
    """Why each control that makes no sense for the current choice is disabled.

    Parameters
    ----------
    laws : sequence of str or None
        The chosen laws.
    damper, sensors, evaluation : str
        The damper model, sensor chain and evaluation mode.

    Returns
    -------
    dict of str to str
        Control key (a slider's key, or ``damper_tau_s``, ``inverse``, ``estimator``,
        ``noise_scale``, ``sensor_seed``, ``controller_period_ms``) to the reason; a control
        not named is enabled.
    """
    chosen = {REFERENCE_LAW, *(l for l in (laws or ()) if l)}
    out = {}
    for c in parameter_controls():
        if not chosen & set(c.laws):
            out[c.key] = f"read by {', '.join(c.laws)}: none of them is chosen"
    if damper not in ("lag", "bingham"):
        out["damper_tau_s"] = f"the {damper} damper has no time constant (lag, bingham)"
    if damper not in ("bingham", "bouc-wen"):
        out["inverse"] = f"the {damper} damper takes the coefficient as it is (no inverse model)"
    if sensors != "typical":
        for key in ("estimator", "noise_scale", "sensor_seed"):
            out[key] = "perfect sensors measure the true signals (choose typical)"
    if evaluation != "sampled":
        out["controller_period_ms"] = "stage evaluation runs the law at every RK4 stage"
    return out


def error_targets(message: str, keys) -> list[str]:
    """The controls a refusal names, so that its reason shows next to each of them.

    Parameters
    ----------
    message : str
        The error's text (it names the field: ``csky [N·s/m] must lie in ...``,
        ``alpha_thresholds_m_s must be strictly increasing``, ``fmin_hz (5) must be below
        fmax_hz (2)``).
    keys : iterable of str
        The page's control keys.

    Returns
    -------
    list of str
        The keys named, in the message's order (a tuple field's element when its index is
        given, ``alpha[2]``, else its first element).
    """
    import re

    keys = list(keys)
    fields = {c.field: c for c in parameter_controls()}
    found: list[tuple[int, str]] = []
    for name in set(fields) | {k for k in keys if k not in
                               {c.key for c in parameter_controls()}} | set(_CONTROL_OF_FIELD):
        for m in re.finditer(rf"(?<![\w\[]){re.escape(name)}(?:\[(\d+)\])?(?![\w])", message):
            if name in fields:
                c = fields[name]
                key = c.key if c.index is None else f"{name}_{m.group(1) or 0}"
            else:
                key = _CONTROL_OF_FIELD.get(name, name)
            if key in keys and key not in (k for _, k in found):
                found.append((m.start(), key))
    return [k for _, k in sorted(found)]


def table_rows(answer: Answer, previous: list[dict] | None) -> list[dict]:
    """The table's rows: the figures of each law, and their change against ``previous``.

    Parameters
    ----------
    answer : Answer
        The current setting.
    previous : list of dict, optional
        The table of the setting before.

    Returns
    -------
    list of dict
        ``{"law", key: value, key + "_change": relative change or None}``.
    """
    before = {r["law"]: r for r in previous or ()}
    rows = []
    for row in answer.table:
        out = dict(row)
        for key, *_ in TABLE_METRICS:
            old = before.get(row["law"], {}).get(key)
            out[key + "_change"] = None if not old else row[key] / old - 1.0
        rows.append(out)
    return rows


# -- the page ----------------------------------------------------------------------------------

_BOX = {"border": "1px solid #ddd", "borderRadius": "6px", "padding": "8px 10px",
        "marginBottom": "10px", "background": "#fafafa"}
_WHY = {"fontSize": "11px", "color": "#a05a00", "minHeight": "0px"}
_ERR = {"fontSize": "11px", "color": "#b00020", "fontWeight": "bold"}
#: State fields whose control shows them in other units (the page's key for each).
_CONTROL_OF_FIELD = {"amplitude_m": "amplitude_mm", "dt_s": "dt_ms",
                     "controller_period_s": "controller_period_ms", "laws": "law-0"}


def _group(title: str, *children):
    from dash import html

    return html.Fieldset([html.Legend(title, style={"fontWeight": "bold", "fontSize": "14px"}),
                          *children], style=_BOX)


def _labelled(label: str, control, key: str, title: str = ""):
    from dash import html

    return html.Div([html.Label(label, title=title, style={"fontSize": "12px"}), control,
                     html.Div(id={"type": "why", "key": key}, style=_WHY),
                     html.Div(id={"type": "err", "key": key}, style=_ERR, role="alert")],
                    style={"marginBottom": "6px"})


def _number_input(id_: str, value, *, low, high, step="any"):
    from dash import dcc

    return dcc.Input(id=id_, type="number", value=value, min=low, max=high, step=step,
                     debounce=True, style={"width": "100px"})


def _layout(initial: ExploreState, *, model_error: str | None = None):
    from dash import dcc, html

    from ..excitation.spectra import list_spectra
    from .export import TUNE_OBJECTIVES

    c = controls_from_state(initial)
    laws = selectable_laws()
    law_boxes = [dcc.Dropdown(id=f"law-{i}", options=[{"label": n, "value": n} for n in laws],
                              value=c["laws"][i], clearable=i > 0, placeholder="(none)")
                 for i in range(MAX_LAWS)]
    sliders = []
    for p in parameter_controls():
        slider = dcc.Slider(id={"type": "param", "key": p.key}, min=p.low, max=p.high,
                            step=p.step, value=c["values"][p.key], marks=None,
                            updatemode="drag", tooltip={"placement": "bottom"})
        extra = []
        if p.key in _SELECTORS:
            extra = [html.Button("crossover", id=f"cross-{p.key}", n_clicks=0,
                                 title="recompute the crossover of the component laws "
                                       "under the current parameters",
                                 style={"fontSize": "11px"})]
        sliders.append(html.Div(_labelled(f"{p.label}  ({', '.join(p.laws)})",
                                          html.Div([slider, *extra]), p.key,
                                          title=f"range {p.low:g} … {p.high:g} {p.unit}")))
    controls = html.Div([
        _group("model", dcc.Dropdown(id="model", options=[
            {"label": m, "value": m} for m in explorable_models()], value=c["model"],
            clearable=False),
               html.Div(model_error or "", id="model-error", role="alert",
                        style={"color": "#b00020", "fontSize": "12px"})),
        _group(f"laws (up to {MAX_LAWS}, each against passive)", *law_boxes),
        _group("law parameters", *sliders),
        _group("damper",
               _labelled("model", dcc.Dropdown(id="damper", options=list(DAMPERS),
                                               value=c["damper"], clearable=False), "damper"),
               _labelled("τ [s]", dcc.Slider(id="damper_tau_s", min=0.001, max=0.1, step=0.001,
                                             value=c["damper_tau_s"], marks=None,
                                             tooltip={"placement": "bottom"}), "damper_tau_s"),
               _labelled("inverse", dcc.Dropdown(id="inverse", options=["continuous", "clipped"],
                                                 value=c["inverse"], clearable=False), "inverse")),
        _group("sensors",
               _labelled("chain", dcc.Dropdown(id="sensors", options=list(SENSOR_CHAINS),
                                               value=c["sensors"], clearable=False), "sensors"),
               _labelled("estimator", dcc.Dropdown(id="estimator", options=list(ESTIMATORS),
                                                   value=c["estimator"], clearable=False),
                         "estimator"),
               _labelled("noise scale [-]", dcc.Slider(id="noise_scale", min=0.0, max=10.0,
                                                       step=0.1, value=c["noise_scale"],
                                                       marks=None), "noise_scale"),
               _labelled("seed", _number_input("sensor_seed", c["sensor_seed"], low=0,
                                               high=2**31 - 1, step=1), "sensor_seed")),
        _group("excitation: stepped sine",
               _labelled("fmin [Hz]", _number_input("fmin_hz", c["fmin_hz"], low=0.01, high=1000),
                         "fmin_hz"),
               _labelled("fmax [Hz]", _number_input("fmax_hz", c["fmax_hz"], low=0.01, high=1000),
                         "fmax_hz"),
               _labelled("frequencies", _number_input("count", c["count"], low=2, high=400,
                                                      step=1), "count"),
               dcc.Checklist(id="log", options=[{"label": " log grid", "value": "log"}],
                             value=["log"] if c["log"] else []),
               _labelled("amplitude [mm]", _number_input("amplitude_mm", c["amplitude_mm"],
                                                         low=0.001, high=100), "amplitude_mm"),
               _labelled("time views at [Hz]", dcc.Slider(
                   id="history_frequency_hz", min=0.2, max=20.0, step=0.1,
                   value=c["history_frequency_hz"], marks=None,
                   tooltip={"placement": "bottom"}), "history_frequency_hz")),
        _group("excitation: ride on track",
               _labelled("track spectrum", dcc.Dropdown(
                   id="track", options=list(list_spectra(component="alignment")),
                   value=c["track"], clearable=False), "track"),
               _labelled("speed [km/h]", dcc.Slider(id="speed_kmh", min=10.0, max=MAX_SPEED_KMH,
                                                    step=10.0, value=c["speed_kmh"], marks=None,
                                                    tooltip={"placement": "bottom"}),
                         "speed_kmh"),
               _labelled("track seed", _number_input("track_seed", c["track_seed"], low=0,
                                                     high=2**31 - 1, step=1), "track_seed"),
               _labelled("ride duration [s]", _number_input("ride_duration_s",
                                                            c["ride_duration_s"], low=1,
                                                            high=1000), "ride_duration_s"),
               _labelled("settle [s]", _number_input("settle_s", c["settle_s"], low=0,
                                                     high=1000), "settle_s")),
        _group("evaluation",
               dcc.RadioItems(id="evaluation", options=list(EVALUATIONS),
                              value=c["evaluation"], inline=True),
               _labelled("controller period [ms]", _number_input(
                   "controller_period_ms", c["controller_period_ms"], low=0.001, high=100),
                   "controller_period_ms"),
               _labelled("duration [s]", _number_input("duration_s", c["duration_s"], low=0.01,
                                                       high=1000), "duration_s"),
               _labelled("dt [ms]", _number_input("dt_ms", c["dt_ms"], low=0.001, high=10),
                         "dt_ms")),
    ], style={"width": "360px", "flex": "0 0 360px", "overflowY": "auto",
              "height": "calc(100vh - 70px)", "paddingRight": "8px"})
    graph_config: Any = {"displaylogo": False,
                    "toImageButtonOptions": {"format": "png", "filename": "raildamp-explore"}}
    views = html.Div([
        html.Div(id="error", role="alert",
                 style={"color": "#b00020", "fontWeight": "bold", "minHeight": "1em"}),
        html.Div([html.Button("pin", id="pin", n_clicks=0,
                              title="keep this setting as a faint reference curve"),
                  html.Button("clear pin", id="unpin", n_clicks=0),
                  html.Button("export", id="export", n_clicks=0,
                              title="the TOML parameter file and the raildamp sweep command"),
                  html.Span(" plot download format: ", style={"fontSize": "12px"}),
                  dcc.RadioItems(id="image-format", options=["png", "svg"], value="png",
                                 inline=True, style={"display": "inline-block"}),
                  html.Span(id="pin-label", style={"fontSize": "12px", "marginLeft": "8px"})],
                 style={"marginBottom": "6px"}),
        html.Div(id="table"),
        html.Details([
            html.Summary("tune from here", style={"fontWeight": "bold"}),
            html.Div([
                html.Span("law "),
                dcc.Dropdown(id="tune-law", options=[], value=None, clearable=False,
                             style={"width": "160px", "display": "inline-block",
                                    "verticalAlign": "middle"}),
                html.Span(" objective "),
                dcc.Dropdown(id="tune-objective", options=list(TUNE_OBJECTIVES),
                             value=TUNE_OBJECTIVES[0], clearable=False,
                             style={"width": "220px", "display": "inline-block",
                                    "verticalAlign": "middle"}),
                html.Span(" budget "),
                dcc.Input(id="tune-budget", type="number", value=60, min=1, max=100000, step=1,
                          style={"width": "80px"}),
                html.Button("start", id="tune-start", n_clicks=0,
                            title="raildamp tune from the current setting"),
                html.Button("stop", id="tune-stop", n_clicks=0),
                html.Button("apply the tuned values", id="tune-apply", n_clicks=0,
                            title="move the sliders to the best set found"),
            ]),
            html.Pre(id="tune-log", style={"background": "#f0f0f0", "padding": "6px",
                                           "maxHeight": "220px", "overflowY": "auto",
                                           "fontSize": "11px", "whiteSpace": "pre-wrap"}),
        ], id="tune-box", style=_BOX),
        html.Div([html.Div(id="export-area"),
                  html.Button("download raildamp-explore.toml", id="download-toml-button",
                              n_clicks=0),
                  dcc.Store(id="export-toml-text")],
                 id="export-box", style={"display": "none"}),
        *[dcc.Graph(id=f"graph-{name}", config=graph_config) for name in _FIGURES
          if name != "ride"],
        html.Div(id="ride-error", role="alert", style={"color": "#b00020"}),
        dcc.Graph(id="graph-ride", config=graph_config),
    ], style={"flex": "1 1 auto", "overflowY": "auto", "height": "calc(100vh - 70px)",
              "minWidth": "0"})
    return html.Div([
        dcc.Location(id="url", refresh=False),
        dcc.Store(id="client", data=uuid.uuid4().hex),
        dcc.Store(id="answer-token"), dcc.Store(id="query"), dcc.Store(id="pinned"),
        dcc.Store(id="url-done"), dcc.Store(id="query-echo"), dcc.Store(id="ride-done"),
        dcc.Interval(id="tick", interval=500),
        dcc.Download(id="download-toml"),
        html.Div([html.H3("raildamp explore", style={"margin": "0 16px 0 0"}),
                  html.Div(id="status", style={"fontSize": "13px", "color": "#333"})],
                 style={"display": "flex", "alignItems": "center", "height": "40px"}),
        html.Div([controls, views], style={"display": "flex", "gap": "12px"}),
    ], style={"fontFamily": "system-ui, sans-serif", "padding": "8px"})


def _fmt(value: float) -> str:
    return f"{value:.4g}"


def _table(rows: list[dict], best: dict[str, str]):
    from dash import html

    head = html.Tr([html.Th("law")] + [html.Th(label) for _, label, *_ in TABLE_METRICS])
    body = []
    for row in rows:
        cells = [html.Td(row["law"], style={"fontWeight": "bold"})]
        for key, *_ in TABLE_METRICS:
            change = row[key + "_change"]
            text = _fmt(row[key]) + ("" if change is None or abs(change) < 5e-13
                                     else f" ({100 * change:+.2f} %)")
            is_best = best[key] == row["law"]
            data: dict[str, Any] = {"data-value": repr(row[key]), "data-key": key}
            cells.append(html.Td(text, **data, style={"background": "#e6f4e6" if is_best else "none",
                                        "padding": "2px 8px", "textAlign": "right"}))
        body.append(html.Tr(cells, **{"data-law": row["law"]}))
    best_line = html.Div("best: " + "; ".join(f"{label}: {best[key]}"
                                              for key, label, *_ in TABLE_METRICS),
                         id="best", style={"fontSize": "12px", "margin": "4px 0"})
    return html.Div([html.Table([html.Thead(head), html.Tbody(body)], id="law-table",
                                style={"borderCollapse": "collapse", "fontSize": "13px"}),
                     best_line,
                     html.Div("(change against the previous setting in brackets; lowest of "
                              "each figure shaded)", style={"fontSize": "11px",
                                                            "color": "#666"})])


class _WarmUp:
    """The start-up compilation's state, shown in the page's status line."""

    def __init__(self):
        self.message = "starting"
        self.ready = False
        self.seconds = 0.0
        self.error: str | None = None


def create_app(*, engine: Engine | None = None, warm_up: bool = True, say=print,
               model_file: str | None = None):
    """The Dash app of ``raildamp explore``.

    Parameters
    ----------
    engine : Engine, optional
        The engine (default a new :class:`~raildamp.explore.engine.Engine`).
    warm_up : bool
        Whether the page waits for a start-up compilation: ``app._raildamp["start_warm_up"]()``
        then compiles the kernels in a background thread (progress in the page and through
        ``say``; requests wait for it). False: the page is ready at once.
    say : callable
        Where progress lines go (the terminal).
    model_file : str, optional
        A Python file of vehicle models (``--model-file``; the only path the app reads,
        given on the command line, never by the page). Its models join the model choice;
        a file that fails to load is reported in the page and the terminal, and the app
        runs without it.

    Returns
    -------
    dash.Dash
        The app; ``app.server`` is its Flask (WSGI) application.
    """
    import dash
    from dash import ALL, Input, Output, State, ctx, html, no_update
    from dash.exceptions import PreventUpdate

    from . import figures
    from .engine import recompute_selector, ride_comfort
    from .engine import warm_up as run_warm_up
    from .export import parameter_toml, ride_command, sweep_command

    engine = engine or Engine()
    sessions: dict[str, Session] = {}
    warm = _WarmUp()
    model_error = None
    if model_file is not None:
        from ..models import load_model_file

        try:
            loaded = load_model_file(model_file)
            say(f"raildamp explore: {model_file}: {', '.join(m.name for m in loaded)}")
        except (RaildampError, OSError, SyntaxError, ImportError) as exc:
            model_error = f"the model file {model_file} did not load: {exc}"
            say(f"raildamp explore: {model_error}")
    app = dash.Dash(__name__, title="raildamp explore", update_title=None,
                    assets_folder="_no_assets")
    app.layout = lambda: _layout(ExploreState(), model_error=model_error)
    keys = [c.key for c in parameter_controls()]

    def session(client: str) -> Session:
        return sessions.setdefault(client, Session())

    def start_warm_up() -> None:
        def step(text: str) -> None:
            warm.message = text
            say(f"raildamp explore: {text}")

        def work() -> None:
            t0 = time.perf_counter()
            try:
                engine.call("warm-up", engine.ticket("warm-up"), run_warm_up, say=step)
            except RaildampError as exc:  # the page says it; requests still run
                warm.error = str(exc)
            warm.seconds = time.perf_counter() - t0
            warm.ready = True
            say(f"raildamp explore: kernels ready in {warm.seconds:.1f} s")

        threading.Thread(target=work, name="raildamp-explore-warm-up", daemon=True).start()

    if not warm_up:
        warm.ready = True
        warm.message = "ready"
    # the CLI starts the warm-up once the port is bound; tests read the engine and sessions
    parts = {"engine": engine, "sessions": sessions, "warm": warm,
             "start_warm_up": start_warm_up, "model_error": model_error}
    app._raildamp = parts  # type: ignore[attr-defined]

    control_inputs = [Input(f"law-{i}", "value") for i in range(MAX_LAWS)] + [
        Input({"type": "param", "key": ALL}, "value"),
        Input("model", "value"), Input("damper", "value"), Input("damper_tau_s", "value"),
        Input("inverse", "value"), Input("sensors", "value"), Input("estimator", "value"),
        Input("noise_scale", "value"), Input("sensor_seed", "value"), Input("fmin_hz", "value"),
        Input("fmax_hz", "value"), Input("count", "value"), Input("log", "value"),
        Input("amplitude_mm", "value"), Input("duration_s", "value"), Input("dt_ms", "value"),
        Input("evaluation", "value"), Input("controller_period_ms", "value"),
        Input("history_frequency_hz", "value"), Input("track", "value"),
        Input("speed_kmh", "value"), Input("track_seed", "value"),
        Input("ride_duration_s", "value"), Input("settle_s", "value")]
    scalar_ids = ["model", "damper", "damper_tau_s", "inverse", "sensors", "estimator",
                  "noise_scale", "sensor_seed", "fmin_hz", "fmax_hz", "count", "log",
                  "amplitude_mm", "duration_s", "dt_ms", "evaluation", "controller_period_ms",
                  "history_frequency_hz", "track", "speed_kmh", "track_seed", "ride_duration_s",
                  "settle_s"]

    def kwargs_of(args) -> dict:
        laws = list(args[:MAX_LAWS])
        values = dict(zip(keys, args[MAX_LAWS]))
        named = dict(zip(scalar_ids, args[MAX_LAWS + 1:]))
        named["log"] = bool(named["log"])
        return dict(laws=laws, values=values, **named)

    # the URL, once at load: every control from the query (or an error, and the defaults)
    @app.callback(
        [Output(f"law-{i}", "value") for i in range(MAX_LAWS)]
        + [Output({"type": "param", "key": ALL}, "value")]
        + [Output(i, "value") for i in scalar_ids] + [Output("url-done", "data")],
        Input("url", "search"), State("url-done", "data"))
    def from_url(search, done):
        if done:
            raise PreventUpdate
        try:
            state = state_from_query(search or "")
            error = None
        except RaildampError as exc:
            state, error = ExploreState(), f"the link's state was refused: {exc}"
        c = controls_from_state(state)
        c["log"] = ["log"] if c["log"] else []
        return (*c["laws"], [c["values"][k] for k in keys], *[c[i] for i in scalar_ids],
                {"error": error})

    # a model that depends on the speed sweeps an alignment: its band follows the speed
    @app.callback(Output("fmin_hz", "value", allow_duplicate=True),
                  Output("fmax_hz", "value", allow_duplicate=True),
                  Output("history_frequency_hz", "value", allow_duplicate=True),
                  Input("model", "value"), Input("speed_kmh", "value"),
                  State("fmin_hz", "value"), State("fmax_hz", "value"),
                  State("history_frequency_hz", "value"), prevent_initial_call=True)
    def band_at_speed(model, speed, fmin, fmax, f_history):
        try:
            return band_for(model, speed, fmin, fmax, f_history, keep=no_update)
        except (RaildampError, TypeError, ValueError):
            return no_update, no_update, no_update  # the update reports a bad speed

    @app.callback(
        [Output({"type": "param", "key": ALL}, "disabled"),
         Output({"type": "why", "key": ALL}, "children")]
        + [Output(i, "disabled") for i in ("damper_tau_s", "inverse", "estimator",
                                           "noise_scale", "sensor_seed",
                                           "controller_period_ms")],
        [Input(f"law-{i}", "value") for i in range(MAX_LAWS)]
        + [Input("damper", "value"), Input("sensors", "value"), Input("evaluation", "value")],
        State({"type": "why", "key": ALL}, "id"))
    def disable(*args):
        laws, (damper, sensors, evaluation), why_ids = (args[:MAX_LAWS],
                                                        args[MAX_LAWS:MAX_LAWS + 3], args[-1])
        reasons = disabled_reasons(laws=laws, damper=damper, sensors=sensors,
                                   evaluation=evaluation)
        why = [reasons.get(i["key"], "") for i in why_ids]
        return ([k in reasons for k in keys], why,
                *[k in reasons for k in ("damper_tau_s", "inverse", "estimator", "noise_scale",
                                         "sensor_seed", "controller_period_ms")])

    @app.callback(Output("answer-token", "data"), Output("query", "data"),
                  Output("error", "children"), Output({"type": "err", "key": ALL}, "children"),
                  control_inputs, State("client", "data"), State("url-done", "data"),
                  State({"type": "err", "key": ALL}, "id"))
    def update(*args):
        client, url_done, err_ids = args[-3], args[-2], args[-1]
        err_keys = [i["key"] for i in err_ids]
        clear = [""] * len(err_keys)
        if not url_done:  # the controls are not yet those of the link
            raise PreventUpdate
        url_error = url_done.get("error") if isinstance(url_done, dict) else None
        try:
            state = state_from_controls(**kwargs_of(args[:-3]))
        except (RaildampError, ValueError, TypeError) as exc:
            named = set(error_targets(str(exc), err_keys))
            return (no_update, no_update, f"not run: {exc}",
                    [str(exc) if k in named else "" for k in err_keys])
        ticket = engine.ticket(client)
        try:
            answer = engine.compute(client, ticket, state)
        except Superseded:
            raise PreventUpdate from None
        except RaildampError as exc:
            named = set(error_targets(str(exc), err_keys))
            return (no_update, no_update, f"the engine refused this setting: {exc}",
                    [str(exc) if k in named else "" for k in err_keys])
        s = session(client)
        with s.lock:
            s.previous = s.answer.table if s.answer is not None else None
            s.answer = answer
        return ({"ticket": ticket, "seconds": answer.elapsed_s}, state.to_query(), url_error,
                clear)

    app.clientside_callback(
        """function (query) {
            if (query === null || query === undefined) { return window.dash_clientside.no_update; }
            window.history.replaceState(null, "", query ? "?" + query : window.location.pathname);
            return query;
        }""",
        Output("query-echo", "data"), Input("query", "data"), prevent_initial_call=True)

    def last_answer(client: str) -> tuple[Answer, list[dict] | None]:
        s = session(client)
        with s.lock:
            answer, previous = s.answer, s.previous
        if answer is None:
            raise PreventUpdate
        return answer, previous

    # one callback per group of views: each is drawn as soon as it is ready, the
    # transmissibility and the table first
    @app.callback(Output("graph-transmissibility", "figure"), Output("table", "children"),
                  Input("answer-token", "data"), Input("pinned", "data"),
                  State("client", "data"), prevent_initial_call=True)
    def draw_main(token, pinned, client):
        answer, previous = last_answer(client)
        rows = table_rows(answer, previous)
        table = _table(rows, best_laws(answer.table))
        token_div = html.Div(id="answer-id", **{"data-ticket": str(token["ticket"]),
                                                "data-query": answer.state.to_query()})
        return (figures.transmissibility_figure(answer, pinned=pinned),
                html.Div([table, token_div]))

    @app.callback(Output("graph-rms", "figure"), Input("answer-token", "data"),
                  Input("pinned", "data"), State("client", "data"), prevent_initial_call=True)
    def draw_rms(_token, pinned, client):
        return figures.rms_figure(last_answer(client)[0], pinned=pinned)

    @app.callback(Output("graph-history", "figure"), Output("graph-loop", "figure"),
                  Output("graph-modes", "figure"), Output("graph-stability", "figure"),
                  Input("answer-token", "data"), State("client", "data"),
                  prevent_initial_call=True)
    def draw_time(_token, client):
        answer = last_answer(client)[0]
        speed = answer.state.speed_kmh if answer.stability else None
        return (figures.history_figure(answer), figures.loop_figure(answer),
                figures.modes_figure(answer.modes),
                figures.stability_figure(answer.stability, speed_kmh=speed))

    @app.callback(Output("graph-ride", "figure"), Output("ride-done", "data"),
                  Output("ride-error", "children"),
                  Input("answer-token", "data"), State("client", "data"),
                  prevent_initial_call=True)
    def ride(token, client):
        s = session(client)
        with s.lock:
            answer = s.answer
        if answer is None or token is None:
            raise PreventUpdate
        try:
            data = engine.run(client, token["ticket"], ride_comfort, answer.state, job="ride")
        except Superseded:
            raise PreventUpdate from None
        except RaildampError as exc:
            return (no_update, {"ticket": token["ticket"], "error": str(exc)},
                    f"ride comfort not run: {exc}")
        s.ride = data
        return (figures.ride_figure(data, state=answer.state),
                {"ticket": token["ticket"], "values": data}, "")

    @app.callback(Output("pinned", "data"), Output("pin-label", "children"),
                  Input("pin", "n_clicks"), Input("unpin", "n_clicks"), State("client", "data"),
                  prevent_initial_call=True)
    def pin(_pin, _unpin, client):
        if ctx.triggered_id == "unpin":
            return None, ""
        answer = session(client).answer
        if answer is None:
            raise PreventUpdate
        data = figures.pin(answer)
        return data, f"pinned: {data['query'] or 'the default setting'}"

    for selector in _SELECTORS:
        def recompute(n, *args, selector=selector):
            if not n:
                raise PreventUpdate
            client = args[-1]
            try:
                state = state_from_controls(**kwargs_of(args[:-1]))
                ticket = engine.ticket(client + "-selector")
                return engine.call(client + "-selector", ticket, recompute_selector, state,
                                   selector), ""
            except (RaildampError, ValueError) as exc:
                return no_update, f"crossover not found: {exc}"

        app.callback(Output({"type": "param", "key": selector}, "value", allow_duplicate=True),
                     Output({"type": "why", "key": selector}, "children", allow_duplicate=True),
                     Input(f"cross-{selector}", "n_clicks"),
                     [State(i.component_id, i.component_property) for i in control_inputs],
                     State("client", "data"), prevent_initial_call=True)(recompute)

    @app.callback(Output("export-area", "children"), Output("export-toml-text", "data"),
                  Output("export-box", "style"), Input("export", "n_clicks"),
                  State("client", "data"), prevent_initial_call=True)
    def export(_n, client):
        answer = session(client).answer
        if answer is None:
            raise PreventUpdate
        text = parameter_toml(answer.state)
        return html.Div([
            html.H4("Export", style={"margin": "2px 0"}),
            html.Div("Save the parameter file as raildamp-explore.toml (button below), then "
                     "run:"),
            html.Pre(sweep_command(answer.state, model_file=model_file), id="export-command",
                     style={"whiteSpace": "pre-wrap", "background": "#f0f0f0",
                            "padding": "6px"}),
            html.Div("and for the ride-comfort view:"),
            html.Pre(ride_command(answer.state, model_file=model_file),
                     id="export-ride-command",
                     style={"whiteSpace": "pre-wrap", "background": "#f0f0f0",
                            "padding": "6px"}),
            html.Pre(text, id="export-toml", style={"maxHeight": "240px", "overflowY": "auto",
                                                    "background": "#f0f0f0", "padding": "6px"}),
            html.Div("Each plot downloads as PNG or SVG from its camera button (format "
                     "above).", style={"fontSize": "12px"}),
        ]), text, _BOX

    @app.callback(Output("download-toml", "data"), Input("download-toml-button", "n_clicks"),
                  State("export-toml-text", "data"), prevent_initial_call=True)
    def download(_n, text):
        return {"content": text, "filename": "raildamp-explore.toml"}

    @app.callback(Output("tune-law", "options"), Output("tune-law", "value"),
                  [Input(f"law-{i}", "value") for i in range(MAX_LAWS)],
                  State("tune-law", "value"))
    def tune_laws(*args):
        chosen = [l for l in args[:MAX_LAWS] if l]
        current = args[-1]
        return chosen, current if current in chosen else (chosen[0] if chosen else None)

    @app.callback(Output("tune-log", "children", allow_duplicate=True),
                  Input("tune-start", "n_clicks"), Input("tune-stop", "n_clicks"),
                  State("tune-law", "value"), State("tune-objective", "value"),
                  State("tune-budget", "value"), State("client", "data"),
                  prevent_initial_call=True)
    def tune_start(_start, _stop, law, objective, budget, client):
        from .tune import TuneJob

        s = session(client)
        if ctx.triggered_id == "tune-stop":
            if s.tune is not None:
                s.tune.stop()
            return "stopping …"
        if s.answer is None:
            raise PreventUpdate
        if s.tune is not None and s.tune.running:
            return "a tuning runs already (stop it first)\n" + "\n".join(s.tune.tail())
        try:
            job = TuneJob(s.answer.state, law=law, objective=objective,
                          budget=_whole("budget", budget if budget is not None else 0),
                          model_file=model_file)
        except (RaildampError, ValueError) as exc:
            return f"not started: {exc}"
        if s.tune is not None:
            s.tune.close()
        s.tune = job
        return "started: " + " ".join(job.command[:4]) + " …"

    @app.callback(Output("tune-log", "children"), Input("tick", "n_intervals"),
                  State("client", "data"), prevent_initial_call=True)
    def tune_log(_n, client):
        job = session(client).tune
        if job is None:
            raise PreventUpdate
        head = "$ " + " ".join(job.command) + "\n"
        state = ("running …" if job.running else "stopped" if job.stopped
                 else f"finished (exit code {job.returncode})")
        return head + "\n".join(job.tail()) + "\n" + state

    @app.callback(Output({"type": "param", "key": ALL}, "value", allow_duplicate=True),
                  Output("error", "children", allow_duplicate=True),
                  Input("tune-apply", "n_clicks"), State("client", "data"),
                  prevent_initial_call=True)
    def tune_apply(_n, client):
        job = session(client).tune
        if job is None or job.running:
            return [no_update] * len(keys), "no finished tuning to apply"
        try:
            values = job.tuned_values()
        except RaildampError as exc:
            return [no_update] * len(keys), f"tuned values not applied: {exc}"
        return [values[k] for k in keys], ""

    @app.callback([Output(f"graph-{n}", "config") for n in _FIGURES],
                  Input("image-format", "value"))
    def image_format(fmt):
        config = {"displaylogo": False, "toImageButtonOptions": {
            "format": fmt if fmt in ("png", "svg") else "png", "filename": "raildamp-explore"}}
        return [config] * len(_FIGURES)

    @app.callback(Output("status", "children"), Input("tick", "n_intervals"),
                  State("client", "data"), State("answer-token", "data"))
    def status(_n, client, token):
        if not warm.ready:
            return html.Span(f"compiling: {warm.message} …", id="status-text",
                             **{"data-ready": "0"})
        job, done, total = engine.progress.get(client, ("sweep", 0, 0))
        if total and done < total:
            text = f"computing the {job} {done}/{total} …"
        elif token is None:
            text = "computing …"
        else:
            text = f"curves updated in {token['seconds']:.2f} s (engine)"
        if warm.error:
            text += f" (start-up: {warm.error})"
        return html.Span(f"{text} · kernels ready ({warm.seconds:.1f} s at start)",
                         id="status-text", **{"data-ready": "1"})

    return app
