"""The page of ``raildamp explore`` as Dash components: its layout (the control groups, the
plots, the table's place, the export and tune boxes) and the law table drawn from an answer
(:func:`table_rows`: each law's figures and their change against the previous setting).
"""

from __future__ import annotations

import uuid
from typing import Any

from .answer import Answer
from .controls import controls_from_state
from .sliders import parameter_controls
from .state import (DAMPERS, ESTIMATORS, EVALUATIONS, MAX_LAWS, MAX_SPEED_KMH, SENSOR_CHAINS,
                    ExploreState, explorable_models, selectable_laws)
from .table import TABLE_METRICS

__all__ = ["table_rows"]

#: The sliders with a "crossover" button.
_SELECTORS = ("fc_hz", "fcn_hz")
#: The plots (``graph-<name>``).
_FIGURES = ("transmissibility", "rms", "history", "loop", "ride", "modes", "stability")
_BOX = {"border": "1px solid #ddd", "borderRadius": "6px", "padding": "8px 10px",
        "marginBottom": "10px", "background": "#fafafa"}
_WHY = {"fontSize": "11px", "color": "#a05a00", "minHeight": "0px"}
_ERR = {"fontSize": "11px", "color": "#b00020", "fontWeight": "bold"}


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
