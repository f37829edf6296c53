"""The figures of ``raildamp explore`` (Plotly), from an :class:`~raildamp.explore.engine.Answer`.

Each function returns a Plotly figure as a plain dict (``{"data": [...], "layout": {...}}``,
what ``dcc.Graph`` and ``plotly.js`` take): built without ``plotly.graph_objects``'
validation, which would cost more than the engine call on every change. A pinned setting
(:func:`pin`) is drawn as faint dotted curves under the current ones. Passive, the
reference, is grey and dashed; every law keeps its colour across the views.
"""

from __future__ import annotations

import numpy as np

from .answer import Answer
from .ride import RIDE_METRICS
from .table import REFERENCE_LAW

__all__ = ["pin", "transmissibility_figure", "rms_figure", "history_figure", "loop_figure",
           "ride_figure", "modes_figure", "stability_figure", "RMS_COLUMNS", "law_colour"]

#: The r.m.s. view's panels: (column, title).
RMS_COLUMNS = (("rms_displacement_m", "r.m.s. displacement [m]"),
               ("rms_velocity_m_s", "r.m.s. velocity [m/s]"),
               ("rms_acceleration_m_s2", "r.m.s. acceleration [m/s²]"))
_PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2",
            "#17becf", "#bcbd22", "#7f7f7f")
_AXIS = {"gridcolor": "#e8e8e8", "zerolinecolor": "#cccccc", "linecolor": "#999999",
         "showline": True, "automargin": True}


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
    return {"color": law_colour(law), "width": 2,
            "dash": "dash" if law == REFERENCE_LAW else "solid"}


def _list(values) -> list:
    """Values as a plain list (sent as JSON numbers, not as a packed binary array: the page's
    curves hold the engine's float64 values as they are); NaN/inf as None."""
    arr = np.asarray(values, dtype=float)
    return [float(v) if np.isfinite(v) else None for v in arr]


def _layout(title: str, *, height: int = 360, **extra) -> dict:
    layout = {"title": {"text": title, "x": 0.02}, "height": height,
              "margin": {"l": 60, "r": 20, "t": 50, "b": 90},
              "legend": {"orientation": "h", "y": -0.22, "yanchor": "top"},
              "uirevision": "keep",
              "paper_bgcolor": "white", "plot_bgcolor": "white", "hovermode": "closest",
              "xaxis": dict(_AXIS), "yaxis": dict(_AXIS)}
    layout.update(extra)
    return layout


def _panels(layout: dict, rows: int, cols: int, titles, *, gap: float = 0.08,
            shared_x: bool = False) -> list[tuple[str, str]]:
    """Axes of a ``rows × cols`` grid in ``layout``; the (xref, yref) of each panel."""
    width = (1.0 - gap * (cols - 1)) / cols
    height = (1.0 - 1.6 * gap * (rows - 1)) / rows
    refs, notes = [], []
    for i in range(rows * cols):
        r, c = divmod(i, cols)
        n = "" if i == 0 else str(i + 1)
        x0 = c * (width + gap)
        y1 = 1.0 - r * (height + 1.6 * gap)
        layout[f"xaxis{n}"] = dict(_AXIS, domain=[x0, x0 + width], anchor=f"y{n}")
        layout[f"yaxis{n}"] = dict(_AXIS, domain=[y1 - height, y1], anchor=f"x{n}")
        if shared_x and r < rows - 1:
            layout[f"xaxis{n}"]["matches"] = f"x{(rows - 1) * cols + c + 1}"
        notes.append({"text": titles[i], "x": x0 + width / 2, "y": y1, "xref": "paper",
                      "yref": "paper", "xanchor": "center", "yanchor": "bottom",
                      "showarrow": False, "font": {"size": 13}})
        refs.append((f"x{n}", f"y{n}"))
    layout["annotations"] = notes
    return refs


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
            "frequency_hz": _list(answer.frequency_hz),
            "curves": {law: {c: _list(answer.metric(law, c)) for c in columns}
                       for law in answer.laws}}


def _pinned(pinned: dict | None, column: str, *, refs=("x", "y"), legend: bool = True) -> list:
    if not pinned:
        return []
    return [{"type": "scatter", "x": pinned["frequency_hz"], "y": curves[column],
             "mode": "lines", "name": f"{law} (pinned)", "legendgroup": f"pin-{law}",
             "showlegend": legend, "xaxis": refs[0], "yaxis": refs[1],
             "line": {"color": law_colour(law), "width": 1.5, "dash": "dot"},
             "opacity": 0.45, "hoverinfo": "skip", "meta": "pinned"}
            for law, curves in pinned["curves"].items()]


def transmissibility_figure(answer: Answer, *, pinned: dict | None = None) -> dict:
    """Transmissibility ``H`` of each law against passive over the band.

    Parameters
    ----------
    answer : Answer
        The computed setting.
    pinned : dict, optional
        A :func:`pin`'d setting drawn faintly.

    Returns
    -------
    dict
        The figure: pinned curves first, then one curve per law (``meta`` = its name).
    """
    f = _list(answer.frequency_hz)
    data = _pinned(pinned, "transmissibility")
    data += [{"type": "scatter", "x": f, "y": _list(answer.metric(law, "transmissibility")),
              "mode": "lines", "name": law, "line": _line(law), "meta": law}
             for law in answer.laws]
    layout = _layout("Transmissibility H = a_rms(carbody) / a_rms(track)")
    layout["xaxis"]["title"] = {"text": "frequency [Hz]"}
    layout["yaxis"].update(title={"text": "H [-]"}, type="log")
    return {"data": data, "layout": layout}


def rms_figure(answer: Answer, *, pinned: dict | None = None) -> dict:
    """r.m.s. carbody displacement, velocity and acceleration against frequency.

    Parameters
    ----------
    answer : Answer
        The computed setting.
    pinned : dict, optional
        A :func:`pin`'d setting drawn faintly.

    Returns
    -------
    dict
        The figure: three panels.
    """
    layout = _layout("Carbody response")
    refs = _panels(layout, 1, 3, [t for _, t in RMS_COLUMNS])
    f = _list(answer.frequency_hz)
    data: list = []
    for i, ((column, _), (xr, yr)) in enumerate(zip(RMS_COLUMNS, refs)):
        data += _pinned(pinned, column, refs=(xr, yr), legend=i == 0)
        data += [{"type": "scatter", "x": f, "y": _list(answer.metric(law, column)),
                  "mode": "lines", "name": law, "legendgroup": law, "showlegend": i == 0,
                  "line": _line(law), "meta": law, "xaxis": xr, "yaxis": yr}
                 for law in answer.laws]
        n = "" if i == 0 else str(i + 1)
        layout[f"yaxis{n}"]["type"] = "log"
        layout[f"xaxis{n}"]["title"] = {"text": "frequency [Hz]"}
    return {"data": data, "layout": layout}


def history_figure(answer: Answer) -> dict:
    """The time histories at the history frequency: the model's reference output with the
    track input, and of its reference damper the velocity, the delivered force with the
    commanded one (``c_cmd·vr``, dotted: a damper with dynamics delivers less, later) and
    the stroke.

    Parameters
    ----------
    answer : Answer
        The computed setting.

    Returns
    -------
    dict
        The figure: four panels sharing the time axis.
    """
    first = answer.history[answer.laws[0]]
    panels: tuple[tuple[str, str], ...] = (
        ("y_m", f"{answer.reference_output} and track yw [m]"),
        ("vr_m_s", "damper velocity vr [m/s]"),
        ("force_n", "damper force: delivered, commanded c_cmd·vr (dotted) [N]"),
        ("stroke_m", "damper stroke [m]"))
    f = answer.state.history_frequency_hz
    layout = _layout(f"Time history at {f:g} Hz (last periods of the run)", height=480)
    refs = _panels(layout, 2, 2, [t for _, t in panels], shared_x=True)
    data: list = []
    if "yw_m" in first:
        data.append({"type": "scatter", "x": _list(first["time_s"]), "y": _list(first["yw_m"]),
                     "mode": "lines", "name": "track yw",
                     "line": {"color": "#bbbbbb", "width": 1},
                     "xaxis": refs[0][0], "yaxis": refs[0][1]})
    for i, ((signal, _), (xr, yr)) in enumerate(zip(panels, refs)):
        for law in answer.laws:
            h = answer.history[law]
            data.append({"type": "scatter", "x": _list(h["time_s"]), "y": _list(h[signal]),
                         "mode": "lines", "name": law, "legendgroup": law,
                         "showlegend": i == 0, "line": _line(law), "meta": law,
                         "xaxis": xr, "yaxis": yr})
            if signal == "force_n":
                data.append({"type": "scatter", "x": _list(h["time_s"]),
                             "y": _list(h["force_cmd_n"]), "mode": "lines",
                             "name": f"{law} commanded", "legendgroup": law,
                             "showlegend": False, "meta": f"{law} commanded",
                             "line": dict(_line(law), dash="dot", width=1.5),
                             "xaxis": xr, "yaxis": yr})
    for xr, _ in refs[-2:]:
        layout["xaxis" + xr[1:]]["title"] = {"text": "time [s]"}
    return {"data": data, "layout": layout}


def loop_figure(answer: Answer) -> dict:
    """The damper's force–velocity loop at the history frequency.

    Parameters
    ----------
    answer : Answer
        The computed setting.

    Returns
    -------
    dict
        The figure: one loop per law.
    """
    data = [{"type": "scatter", "x": _list(answer.history[law]["vr_m_s"]),
             "y": _list(answer.history[law]["force_n"]), "mode": "lines", "name": law,
             "line": _line(law), "meta": law} for law in answer.laws]
    layout = _layout(f"Force–velocity loop at {answer.state.history_frequency_hz:g} Hz "
                     "(delivered force)")
    layout["xaxis"]["title"] = {"text": "damper velocity vr [m/s]"}
    layout["yaxis"]["title"] = {"text": "force [N]"}
    return {"data": data, "layout": layout}


def ride_figure(ride: dict, *, state=None) -> dict:
    """Ride comfort per law: W_d r.m.s., Sperling W_z and the EN 12299 lateral term.

    Parameters
    ----------
    ride : dict
        :func:`~raildamp.explore.engine.ride_comfort`'s answer.
    state : ExploreState, optional
        The setting, for the title (track, speed).

    Returns
    -------
    dict
        The figure: three bar panels, one bar per law (lower is better).
    """
    where = "" if state is None else (f" on {state.track} at {state.speed_kmh:g} km/h "
                                      f"(seed {state.track_seed}, {state.ride_duration_s:g} s)")
    layout = _layout("Ride comfort" + where, height=340)
    refs = _panels(layout, 1, len(RIDE_METRICS), [t for _, t in RIDE_METRICS])
    laws = list(ride["laws"])
    data = [{"type": "bar", "x": laws, "y": _list(ride[key]), "showlegend": False,
             "marker": {"color": [law_colour(l) for l in laws]}, "meta": key,
             "texttemplate": "%{y:.3g}", "textposition": "outside", "xaxis": xr, "yaxis": yr}
            for (key, _), (xr, yr) in zip(RIDE_METRICS, refs)]
    return {"data": data, "layout": layout}


def modes_figure(modes: dict) -> dict:
    """The root locus of the linear modes with the dampers at a constant coefficient from
    ``cmin`` to ``cmax``, with passive, ``cmin`` and ``cmax`` marked.

    Parameters
    ----------
    modes : dict
        :func:`~raildamp.explore.engine.linear_modes`'s answer.

    Returns
    -------
    dict
        The figure: eigenvalues in the upper half plane (real against imaginary part
        [1/s], log scale).
    """
    locus = modes["locus"]
    data = [{"type": "scatter", "x": re, "y": im, "mode": "lines",
             "name": f"mode {i} (cmin → cmax)", "line": {"color": "#999999", "width": 2},
             "customdata": locus["c"],
             "hovertemplate": "c = %{customdata:.0f} N·s/m<extra></extra>"}
            for i, (re, im) in enumerate(zip(locus["real"], locus["imag"]), start=1)]
    symbols = {"passive": "diamond", "cmin": "circle-open", "cmax": "circle"}
    for mark in modes["marks"]:
        trace = {"type": "scatter", "x": [m["real"] for m in mark["modes"]],
                 "y": [m["imag"] for m in mark["modes"]], "mode": "markers",
                 "name": f"{mark['label']} (c = {mark['c']:g} N·s/m)",
                 "marker": {"symbol": symbols.get(mark["label"], "x"), "size": 10}}
        if mark["label"] == "passive":
            trace.update(mode="markers+text", textposition="middle left",
                         text=[f"{m['frequency_hz']:.3g} Hz, ζ {m['damping_ratio']:.3f}"
                               for m in mark["modes"]])
        data.append(trace)
    layout = _layout("Linear modes: root locus over the damper coefficient"
                     + (f" at {modes['speed_kmh']:g} km/h" if modes.get("speed_kmh") else ""))
    layout["xaxis"]["title"] = {"text": "real part [1/s]"}
    layout["yaxis"].update(title={"text": "imaginary part [1/s]"}, type="log")
    return {"data": data, "layout": layout}


_SETTING_DASH = {"cmin": "dot", "passive": "solid", "cmax": "dash"}


def stability_figure(stability: dict, *, speed_kmh: float | None = None) -> dict:
    """Damping ratio of the least damped mode against speed, with the dampers at ``cmin``,
    passive and ``cmax``, and each setting's linear critical speed marked.

    Parameters
    ----------
    stability : dict
        :func:`~raildamp.explore.engine.stability_curve`'s answer (empty: the model does
        not depend on the speed).
    speed_kmh : float, optional
        The page's speed, drawn as a vertical line.

    Returns
    -------
    dict
        The figure.
    """
    if not stability:
        layout = _layout("Damping ratio against speed (not available: this model's "
                         "equations do not depend on the speed)", height=300)
        return {"data": [], "layout": layout}
    speeds = stability["speed_kmh"]
    data: list = []
    notes = []
    for s in stability["settings"]:
        label = f"{s['damping']} (c = {s['coefficient_n_s_m']:g} N·s/m)"
        data.append({"type": "scatter", "x": speeds, "y": _list(s["least_damping_ratio"]),
                     "mode": "lines", "name": label, "meta": s["damping"],
                     "customdata": s["least_mode"],
                     "hovertemplate": "%{x:g} km/h: ζ %{y:.4f} (%{customdata})<extra></extra>",
                     "line": {"color": "#1f77b4", "width": 2,
                              "dash": _SETTING_DASH.get(s["damping"], "solid")}})
        v = s["critical_speed_kmh"]
        if v is not None:
            # the three crossings often lie within a few km/h: named in the title and on
            # hover, not as labels that overlap
            data.append({"type": "scatter", "x": [v], "y": [0.0], "mode": "markers",
                         "name": f"critical speed, {s['damping']}", "showlegend": False,
                         "meta": f"critical-{s['damping']}",
                         "marker": {"symbol": "x", "size": 11, "color": "#d62728"},
                         "hovertemplate": f"{s['damping']}: critical speed {v:.1f} km/h "
                                          f"({s['critical_mode']})<extra></extra>"})
            notes.append(f"{s['damping']}: {v:.1f} km/h ({s['critical_mode']}, "
                         f"{s['critical_frequency_hz']:.3g} Hz)")
        else:
            notes.append(f"{s['damping']}: none below {max(speeds):g} km/h")
    layout = _layout("Least damping ratio against speed; linear critical speed: "
                     + "; ".join(notes), height=380)
    layout["title"]["font"] = {"size": 13}
    layout["xaxis"]["title"] = {"text": "speed [km/h]"}
    layout["yaxis"]["title"] = {"text": "least damping ratio ζ [-]"}
    shapes = [{"type": "line", "xref": "paper", "x0": 0, "x1": 1, "y0": 0, "y1": 0,
               "line": {"color": "#d62728", "width": 1}}]
    if speed_kmh is not None:
        shapes.append({"type": "line", "yref": "paper", "y0": 0, "y1": 1, "x0": speed_kmh,
                       "x1": speed_kmh, "line": {"color": "#999999", "width": 1,
                                                 "dash": "dash"}})
    layout["shapes"] = shapes
    return {"data": data, "layout": layout}
