"""The figures of ``raildamp explore`` (Plotly), from an :class:`~raildamp.explore.engine.Answer`.

Each function returns a ``plotly.graph_objects.Figure``; a pinned setting (:func:`pin`)
is drawn as faint dotted curves under the current ones. Passive, the reference, is grey
and dashed; every law keeps its colour across the views.
"""

from __future__ import annotations

import numpy as np

from .engine import REFERENCE_LAW, Answer

__all__ = ["pin", "transmissibility_figure", "rms_figure", "history_figure", "loop_figure",
           "ride_figure", "modes_figure", "RMS_COLUMNS", "law_colour"]

#: The r.m.s. view's panels: (column, title).
RMS_COLUMNS = (("rms_displacement_m", "r.m.s. displacement [m]"),
               ("rms_velocity_m_s", "r.m.s. velocity [m/s]"),
               ("rms_acceleration_m_s2", "r.m.s. acceleration [m/s²]"))
_PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2",
            "#17becf", "#bcbd22", "#7f7f7f")
_LAYOUT = dict(template="plotly_white", margin=dict(l=60, r=20, t=40, b=50), height=360,
               legend=dict(orientation="h", y=-0.22), uirevision="keep")


def law_colour(law: str) -> str:
    """The colour of a law in every view (passive grey).

    Parameters
    ----------
    law : str
        A law name.

    Returns
    -------
    str
        A CSS colour.
    """
    from .state import selectable_laws

    if law == REFERENCE_LAW:
        return "#555555"
    names = selectable_laws()
    return _PALETTE[names.index(law) % len(_PALETTE)] if law in names else "#000000"


def _line(law: str) -> dict:
    return dict(color=law_colour(law), width=2, dash="dash" if law == REFERENCE_LAW else "solid")


def pin(answer: Answer) -> dict:
    """A setting kept as a reference: its curves as plain lists (a page store holds it).

    Parameters
    ----------
    answer : Answer
        The setting to keep.

    Returns
    -------
    dict
        ``{"query", "frequency_hz", "curves": {law: {column: list}}}``.
    """
    columns = ("transmissibility",) + tuple(c for c, _ in RMS_COLUMNS)
    return {"query": answer.state.to_query(),
            "frequency_hz": answer.frequency_hz.tolist(),
            "curves": {law: {c: answer.metric(law, c).tolist() for c in columns}
                       for law in answer.laws}}


def _pinned_traces(fig, pinned: dict | None, column: str, **where) -> None:
    if not pinned:
        return
    f = pinned["frequency_hz"]
    for law, curves in pinned["curves"].items():
        fig.add_trace(dict(type="scatter", x=f, y=curves[column], mode="lines",
                           name=f"{law} (pinned)", legendgroup=f"pin-{law}",
                           showlegend="row" not in where or where.get("col") == 1,
                           line=dict(color=law_colour(law), width=1.5, dash="dot"),
                           opacity=0.45, hoverinfo="skip", meta="pinned"), **where)


def transmissibility_figure(answer: Answer, *, pinned: dict | None = None):
    """Transmissibility ``H`` of each law against passive over the band.

    Parameters
    ----------
    answer : Answer
        The computed setting.
    pinned : dict, optional
        A :func:`pin`'d setting drawn faintly.

    Returns
    -------
    plotly.graph_objects.Figure
        One curve per law (``meta`` = the law's name), pinned curves first.
    """
    import plotly.graph_objects as go

    fig = go.Figure()
    _pinned_traces(fig, pinned, "transmissibility")
    for law in answer.laws:
        fig.add_trace(go.Scatter(x=_list(answer.frequency_hz),
                                 y=_list(answer.metric(law, "transmissibility")),
                                 mode="lines", name=law, line=_line(law), meta=law))
    fig.update_layout(title="Transmissibility H = a_rms(carbody) / a_rms(track)",
                      xaxis_title="frequency [Hz]", yaxis_title="H [-]", yaxis_type="log",
                      **_LAYOUT)
    return fig


def rms_figure(answer: Answer, *, pinned: dict | None = None):
    """r.m.s. carbody displacement, velocity and acceleration against frequency.

    Parameters
    ----------
    answer : Answer
        The computed setting.
    pinned : dict, optional
        A :func:`pin`'d setting drawn faintly.

    Returns
    -------
    plotly.graph_objects.Figure
        Three panels.
    """
    from plotly.subplots import make_subplots

    fig = make_subplots(rows=1, cols=3, subplot_titles=[t for _, t in RMS_COLUMNS])
    for col, (column, _) in enumerate(RMS_COLUMNS, start=1):
        _pinned_traces(fig, pinned, column, row=1, col=col)
        for law in answer.laws:
            fig.add_trace(dict(type="scatter", x=_list(answer.frequency_hz),
                               y=_list(answer.metric(law, column)), mode="lines", name=law,
                               legendgroup=law, showlegend=col == 1, line=_line(law), meta=law),
                          row=1, col=col)
        fig.update_yaxes(type="log", row=1, col=col)
        fig.update_xaxes(title_text="frequency [Hz]", row=1, col=col)
    fig.update_layout(title="Carbody response", **_LAYOUT)
    return fig


def history_figure(answer: Answer):
    """The time histories at the history frequency: carbody and track displacement,
    damper velocity, damper force and stroke.

    Parameters
    ----------
    answer : Answer
        The computed setting.

    Returns
    -------
    plotly.graph_objects.Figure
        Four panels sharing the time axis.
    """
    from plotly.subplots import make_subplots

    panels = (("y1_m", "carbody y1 [m]"), ("vr_m_s", "damper velocity vr [m/s]"),
              ("force_n", "damper force c·vr [N]"), ("stroke_m", "stroke y1 − y2 [m]"))
    fig = make_subplots(rows=2, cols=2, subplot_titles=[t for _, t in panels],
                        shared_xaxes=True)
    for i, (signal, _) in enumerate(panels):
        row, col = divmod(i, 2)
        for law in answer.laws:
            h = answer.history[law]
            fig.add_trace(dict(type="scatter", x=_list(h["time_s"]), y=_list(h[signal]),
                               mode="lines",
                               name=law, legendgroup=law, showlegend=i == 0, line=_line(law),
                               meta=law), row=row + 1, col=col + 1)
        if signal == "y1_m":
            h = answer.history[answer.laws[0]]
            fig.add_trace(dict(type="scatter", x=_list(h["time_s"]), y=_list(h["yw_m"]),
                               mode="lines",
                               name="track yw", line=dict(color="#bbbbbb", width=1)),
                          row=1, col=1)
    for col in (1, 2):
        fig.update_xaxes(title_text="time [s]", row=2, col=col)
    f = answer.state.history_frequency_hz
    fig.update_layout(title=f"Time history at {f:g} Hz (last periods of the run)",
                      **(_LAYOUT | {"height": 480}))
    return fig


def loop_figure(answer: Answer):
    """The damper's force–velocity loop at the history frequency.

    Parameters
    ----------
    answer : Answer
        The computed setting.

    Returns
    -------
    plotly.graph_objects.Figure
        One loop per law.
    """
    import plotly.graph_objects as go

    fig = go.Figure()
    for law in answer.laws:
        h = answer.history[law]
        fig.add_trace(go.Scatter(x=_list(h["vr_m_s"]), y=_list(h["force_n"]), mode="lines",
                                 name=law,
                                 line=_line(law), meta=law))
    fig.update_layout(title=f"Force–velocity loop at {answer.state.history_frequency_hz:g} Hz",
                      xaxis_title="damper velocity vr [m/s]", yaxis_title="force [N]",
                      **_LAYOUT)
    return fig


def ride_figure(ride: dict, *, state=None):
    """Ride comfort per law: W_d r.m.s., Sperling W_z and the EN 12299 lateral term.

    Parameters
    ----------
    ride : dict
        :func:`~raildamp.explore.engine.ride_comfort`'s answer.
    state : ExploreState, optional
        The setting, for the title (track, speed).

    Returns
    -------
    plotly.graph_objects.Figure
        Three bar panels, one bar per law (lower is better).
    """
    from plotly.subplots import make_subplots

    from .engine import RIDE_METRICS

    fig = make_subplots(rows=1, cols=len(RIDE_METRICS), subplot_titles=[t for _, t in RIDE_METRICS])
    laws = list(ride["laws"])
    for col, (key, _) in enumerate(RIDE_METRICS, start=1):
        fig.add_trace(dict(type="bar", x=laws, y=_list(ride[key]), showlegend=False,
                           marker=dict(color=[law_colour(l) for l in laws]), meta=key,
                           texttemplate="%{y:.3g}", textposition="outside"), row=1, col=col)
    where = "" if state is None else (f" on {state.track} at {state.speed_kmh:g} km/h "
                                      f"(seed {state.track_seed}, {state.ride_duration_s:g} s)")
    fig.update_layout(title="Ride comfort" + where, **(_LAYOUT | {"height": 340}))
    return fig


def modes_figure(modes: dict):
    """The root locus of the linear modes with the dampers at a constant coefficient from
    ``cmin`` to ``cmax``, with passive, ``cmin`` and ``cmax`` marked.

    Parameters
    ----------
    modes : dict
        :func:`~raildamp.explore.engine.linear_modes`'s answer.

    Returns
    -------
    plotly.graph_objects.Figure
        Eigenvalues in the upper half plane (real part against imaginary part [1/s]).
    """
    import plotly.graph_objects as go

    fig = go.Figure()
    locus = modes["locus"]
    for i, (re, im) in enumerate(zip(locus["real"], locus["imag"]), start=1):
        fig.add_trace(go.Scatter(x=re, y=im, mode="lines", name=f"mode {i} (cmin → cmax)",
                                 line=dict(color="#999999", width=2),
                                 customdata=locus["c"],
                                 hovertemplate="c = %{customdata:.0f} N·s/m<extra></extra>"))
    symbols = {"passive": "diamond", "cmin": "circle-open", "cmax": "circle"}
    for mark in modes["marks"]:
        fig.add_trace(go.Scatter(
            x=[m["real"] for m in mark["modes"]], y=[m["imag"] for m in mark["modes"]],
            mode="markers+text", name=f"{mark['label']} (c = {mark['c']:g} N·s/m)",
            marker=dict(symbol=symbols.get(mark["label"], "x"), size=10),
            text=[f"{m['frequency_hz']:.3g} Hz, ζ {m['damping_ratio']:.3f}"
                  for m in mark["modes"]] if mark["label"] == "passive" else None,
            textposition="middle left"))
    fig.update_layout(title="Linear modes: root locus over the damper coefficient",
                      xaxis_title="real part [1/s]", yaxis_title="imaginary part [1/s]",
                      yaxis_type="log", **_LAYOUT)
    return fig


def _list(values) -> list:
    """Values as a plain list (sent as JSON numbers, not as a packed binary array: the page's
    curves hold the engine's float64 values as they are); NaN/inf as None."""
    arr = np.asarray(values, dtype=float)
    return [float(v) if np.isfinite(v) else None for v in arr]
