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

The controls' translation to and from the state is :mod:`.controls`', the page's components
and the law table are :mod:`.layout`'s; their names are re-exported here.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Any

from ..errors import RaildampError
from .answer import Answer
from .controls import _whole
from .controls import band_for as band_for, controls_from_state as controls_from_state
from .controls import disabled_reasons as disabled_reasons, error_targets as error_targets
from .controls import state_from_controls as state_from_controls
from .engine import Engine, Superseded
from .layout import _BOX, _FIGURES, _SELECTORS, _layout, _table
from .layout import table_rows as table_rows
from .sliders import parameter_controls
from .state import MAX_LAWS, ExploreState, state_from_query
from .table import best_laws

__all__ = ["create_app", "state_from_controls", "controls_from_state", "disabled_reasons",
           "band_for",
           "error_targets", "Session", "table_rows"]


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
