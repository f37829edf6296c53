"""Figures like the paper's (Shiao & Huynh 2024, Figs. 2–9), plus the damping-coefficient
and sensitivity figures of the reproduction report.

Every function takes plain arrays (SI units), builds a :class:`matplotlib.figure.Figure`
without pyplot (no global state, no display needed) and returns ``(fig, axes)``; none calls
``show``. :func:`figure_bytes` renders a figure as PNG or SVG. matplotlib is imported only
when a function is called.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Mapping, Sequence

import numpy as np

from .style import RC, law_style

__all__ = ["transmissibility_figure", "rms_figure", "regions_figure", "damping_history_figure",
           "sensitivity_figure", "figure_bytes", "law_label"]


@contextmanager
def _rc():
    import matplotlib as mpl

    with mpl.rc_context(RC):
        yield


def _figure(width_in: float, height_in: float, nrows: int = 1, ncols: int = 1, *,
            left: float = 0.75, right: float = 0.2, top: float = 0.35, bottom: float = 0.5,
            hspace: float = 0.45, **kw):
    """A figure with fixed margins [in] (faster to render than a layout engine)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in))
    axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    gap = hspace / ((height_in - top - bottom) / nrows - hspace) if nrows > 1 else 0.0
    fig.subplots_adjust(left=left / width_in, right=1 - right / width_in,
                        top=1 - top / height_in, bottom=bottom / height_in, hspace=gap)
    return fig, axes


def law_label(law: str) -> str:
    """The paper's name of ``law`` for legends (e.g. ``new mixed SH–DV``)."""
    from ..control import get_law

    try:
        return get_law(law).label
    except KeyError:
        return str(law)


def _frequency_axis(ax, frequency_hz, log_frequency: bool, *, label: bool = True) -> None:
    f = np.asarray(frequency_hz, dtype=float)
    if log_frequency:
        ax.set_xscale("log")
        ax.set_xlim(f.min(), f.max())
    else:
        ax.set_xlim(0.0, f.max())
    if label:
        ax.set_xlabel("excitation frequency $f$ [Hz]")


def _marks(ax, marks: Sequence[float]) -> None:
    """Thin dotted lines at the paper's frequencies, labelled at the top of the axes."""
    for m in marks:
        ax.axvline(m, color="#8a8a8a", linestyle=":", linewidth=0.8, zorder=0)
        ax.annotate(f"{m:g} Hz", xy=(m, 0.0), xycoords=("data", "axes fraction"),
                    xytext=(2, 3), textcoords="offset points", ha="left", va="bottom",
                    fontsize=7, color="#666666")


def _plot_laws(ax, frequency_hz, curves: Mapping[str, np.ndarray], scale: float = 1.0) -> None:
    for law, y in curves.items():
        ax.plot(frequency_hz, np.asarray(y) * scale, label=law_label(law), **law_style(law))


def transmissibility_figure(frequency_hz, curves: Mapping[str, np.ndarray], *, title: str = "",
                            unit: str = "-", log_frequency: bool = False,
                            marks: Sequence[float] = (14.6,)):
    """Transmissibility ``H`` over frequency (paper Figs. 3, 6, 8).

    Parameters
    ----------
    frequency_hz : array_like, shape (n,)
    curves : mapping of law name to array of shape (n,)
        Legend order is the mapping's order.
    unit : str
        ``"-"`` (``H = RMS ÿ1 / RMS ÿw``) or ``"s⁻²"`` (literal Eq. 2).
    log_frequency : bool
        Log frequency axis (default linear, as the paper).
    marks : sequence of float
        Frequencies [Hz] marked with a dotted line.

    Returns
    -------
    fig, ax
    """
    with _rc():
        fig, axes = _figure(6.4, 3.9, top=0.35 if title else 0.2)
        ax = axes[0, 0]
        _plot_laws(ax, frequency_hz, curves)
        ax.set_yscale("log")
        _frequency_axis(ax, frequency_hz, log_frequency)
        ax.set_ylabel("transmissibility $H$ [-]" if unit in ("-", "") else
                      f"transmissibility $H$ (literal Eq. 2) [{unit}]")
        _marks(ax, marks)
        ax.legend(loc="upper right")
        if title:
            ax.set_title(title, loc="left")
    return fig, ax


def rms_figure(frequency_hz, displacement_m: Mapping[str, np.ndarray],
               velocity_m_s: Mapping[str, np.ndarray],
               acceleration_m_s2: Mapping[str, np.ndarray], *, title: str = "",
               log_frequency: bool = False, marks: Sequence[float] = (14.6,)):
    """RMS carbody displacement, velocity and acceleration over frequency (Figs. 4, 7, 9).

    Returns
    -------
    fig, axes : Figure, ndarray of three Axes (displacement, velocity, acceleration)
    """
    with _rc():
        fig, axes = _figure(6.4, 7.4, 3, 1, sharex=True, top=0.55 if title else 0.3)
        axes = axes[:, 0]
        panels = ((displacement_m, 1e3, "RMS $y_1$ [mm]", "RMS carbody displacement"),
                  (velocity_m_s, 1.0, "RMS $\\dot{y}_1$ [m/s]", "RMS carbody velocity"),
                  (acceleration_m_s2, 1.0, "RMS $\\ddot{y}_1$ [m/s²]",
                   "RMS carbody acceleration"))
        for k, (ax, (curves, scale, ylabel, name)) in enumerate(zip(axes, panels)):
            _plot_laws(ax, frequency_hz, curves, scale)
            ax.set_yscale("log")
            ax.set_ylabel(ylabel)
            _frequency_axis(ax, frequency_hz, log_frequency, label=(k == 2))
            _marks(ax, marks)
            ax.set_title(f"({'abc'[k]}) {name}", loc="left", fontsize=9)
        axes[0].legend(loc="upper right")
        fig.align_ylabels(axes)
        if title:
            fig.suptitle(title, x=0.02, ha="left", fontsize=10.5)
    return fig, axes


def regions_figure(frequency_hz, passive_velocity_m_s, thresholds_m_s: Sequence[float],
                   gains: Sequence[float], *, symbol: str = "α", law: str = "new-sh",
                   threshold_symbol: str = "T", log_frequency: bool = False):
    """Velocity regions and coefficients of a new law over the passive carbody velocity curve
    (paper Figs. 2 and 5).

    Panel (a): RMS carbody velocity of the passive suspension over frequency, the region
    thresholds as horizontal lines, and the points where the curve crosses them (A, B, …).
    Panel (b): the coefficient (α or β) against the carbody speed ``|ẏ1|``.

    Returns
    -------
    fig, axes : Figure, ndarray of two Axes
    """
    from ..metrics.crossover import all_crossings

    f = np.asarray(frequency_hz, dtype=float)
    v = np.asarray(passive_velocity_m_s, dtype=float)
    thr = [float(t) for t in thresholds_m_s]
    g = [float(x) for x in gains]
    with _rc():
        fig, axes = _figure(6.4, 6.6, 2, 1, height_ratios=(1.35, 1.0), right=0.75, top=0.3,
                            bottom=0.55, hspace=0.8)
        ax, bx = axes[:, 0]
        ax.plot(f, v, label="passive: RMS carbody velocity", **law_style("passive"))
        ax.set_yscale("log")
        lo = min(v.min(), thr[0]) / 1.6
        hi = max(v.max(), thr[-1]) * 1.6
        ax.set_ylim(lo, hi)
        edges = [lo, *thr, hi]
        shades = ("#fff4e6", "#fde0c5", "#f9c59f", "#f5a97a", "#ef8f5c", "#e8743f", "#e05a2b",
                  "#d44117")
        for k in range(len(g)):
            ax.axhspan(edges[k], edges[k + 1], color=shades[k % len(shades)], alpha=0.55,
                       zorder=0, linewidth=0)
            mid = np.sqrt(edges[k] * edges[k + 1])
            ax.annotate(f"{symbol}$_{k + 1}$ = {g[k]:g}", xy=(1.0, mid),
                        xycoords=("axes fraction", "data"), xytext=(4, 0),
                        textcoords="offset points", va="center", fontsize=8)
        _frequency_axis(ax, f, log_frequency)
        letters = iter("ABCDEFGHIJKLMNOPQRSTUVWXYZ")
        points = []
        for k, t in enumerate(thr):
            ax.axhline(t, color="#555555", linewidth=0.8, linestyle="--")
            crossings = list(all_crossings(f, v, np.full_like(v, t)))
            for fx in crossings:
                rising = np.interp(fx + 1e-3, f, v) > t
                points.append((fx, t, rising))
            # the label sits on the line where no crossing point (and its letter) is near
            ax.annotate(f"{threshold_symbol}$_{k + 1}$ = {t:g} m/s",
                        xy=(_clear_of(ax, crossings), t), xycoords=("axes fraction", "data"),
                        xytext=(0, 2), textcoords="offset points", fontsize=7.5,
                        color="#333333", ha="center", va="bottom")
        for fx, t, rising in sorted(points):
            name = next(letters, "")
            ax.plot([fx], [t], "o", color="#222222", markersize=3.5, zorder=5)
            ax.annotate(name, xy=(fx, t), xytext=(-3 if rising else 3, 3),
                        textcoords="offset points", ha="right" if rising else "left",
                        fontsize=8, fontweight="bold")
        ax.set_ylabel("RMS carbody velocity $|\\dot{y}_1|$ [m/s]")
        ax.legend(loc="lower left")
        ax.set_title(f"(a) speed regions of {law_label(law)} over the passive velocity curve",
                     loc="left", fontsize=9)

        vmax = max(thr[-1] * 1.5, float(v.max()) * 1.1)
        xs = [0.0, *thr, vmax]
        for k in range(len(g)):
            bx.fill_between([xs[k], xs[k + 1]], 0, g[k], step="pre",
                            color=shades[k % len(shades)], alpha=0.9, linewidth=0)
            bx.plot([xs[k], xs[k + 1]], [g[k], g[k]], color=law_style(law)["color"],
                    linewidth=2.0)
            if k + 1 < len(g):
                bx.plot([xs[k + 1]] * 2, [g[k], g[k + 1]], color=law_style(law)["color"],
                        linewidth=1.0, linestyle=":")
            bx.annotate(f"{symbol}$_{k + 1}$ = {g[k]:g}", xy=(0.5 * (xs[k] + xs[k + 1]), g[k]),
                        xytext=(0, 3), textcoords="offset points", ha="center", fontsize=8)
        bx.set_xscale("symlog", linthresh=thr[0])
        bx.set_xlim(0.0, vmax)
        bx.set_ylim(0.0, max(g) * 1.25)
        bx.set_xlabel("carbody speed $|\\dot{y}_1|$ [m/s] (linear below "
                      f"{thr[0]:g} m/s, log above)")
        bx.set_ylabel(f"coefficient {symbol} [-]")
        bx.set_title(f"(b) {symbol} of {law_label(law)} by carbody speed (raildamp's reading)",
                     loc="left", fontsize=9)
    return fig, axes[:, 0]


def _clear_of(ax, crossings_hz: Sequence[float], *, half_width: float = 0.12) -> float:
    """An x position (axes fraction) for a label ``2·half_width`` wide on a horizontal line,
    as far as possible from the points where the curve crosses that line."""
    to_axes = ax.transAxes.inverted()
    xs = [to_axes.transform(ax.transData.transform((fx, 1.0)))[0] for fx in crossings_hz]
    candidates = np.linspace(half_width, 1.0 - half_width, 25)
    if not xs:
        return 0.45
    distance = [min(abs(c - x) for x in xs) for c in candidates]
    return float(candidates[int(np.argmax(distance))])


def damping_history_figure(histories: Mapping[str, Mapping[str, np.ndarray]], *,
                           frequency_hz: float, cmin: float, cmax: float,
                           notes: Mapping[str, str] | None = None):
    """Damping coefficient, relative velocity, stroke and carbody acceleration over a few
    periods.

    Parameters
    ----------
    histories : mapping of law name to signals
        Each with ``time_s``, ``c_n_s_m``, ``vr_m_s``, ``a1_m_s2`` and optionally
        ``stroke_m`` (suspension stroke y1 − y2, drawn in mm; same time base).
    frequency_hz : float
        Excitation frequency of the run [Hz] (for the title).
    cmin, cmax : float
        MR damper limits [N·s/m], drawn as lines.
    notes : mapping of law name to str, optional
        One line per law printed under the title (e.g. the share of each speed region).

    Returns
    -------
    fig, axes : Figure, ndarray of three Axes (four with ``stroke_m``)
    """
    with_stroke = all("stroke_m" in h for h in histories.values())
    rows = 4 if with_stroke else 3
    with _rc():
        fig, axes = _figure(6.4, 6.8 + (1.6 if with_stroke else 0.0), rows, 1, sharex=True,
                            right=0.5, top=0.35 + 0.18 * (len(notes or {}) + 1))
        axes = axes[:, 0]
        for law, h in histories.items():
            st = law_style(law)
            kw = dict(color=st["color"], linestyle=st["linestyle"], linewidth=1.2,
                      label=law_label(law))
            axes[0].plot(h["time_s"], np.asarray(h["c_n_s_m"]) / 1e3, **kw)
            axes[1].plot(h["time_s"], h["vr_m_s"], **kw)
            if with_stroke:
                axes[2].plot(h["time_s"], 1e3 * np.asarray(h["stroke_m"]), **kw)
            axes[-1].plot(h["time_s"], h["a1_m_s2"], **kw)
        for c, name in ((cmin, "$c_{min}$"), (cmax, "$c_{max}$")):
            axes[0].axhline(c / 1e3, color="#777777", linewidth=0.8, linestyle=":")
            axes[0].annotate(name, xy=(1.0, c / 1e3), xycoords=("axes fraction", "data"),
                             xytext=(3, 0), textcoords="offset points", va="center", fontsize=8)
        axes[0].set_ylabel("$c$ [kN·s/m]")
        axes[0].set_ylim(0, cmax / 1e3 * 1.08)
        axes[1].set_ylabel("$\\dot{y}_1-\\dot{y}_2$ [m/s]")
        if with_stroke:
            axes[2].set_ylabel("$y_1-y_2$ [mm]")
        axes[-1].set_ylabel("$\\ddot{y}_1$ [m/s²]")
        axes[-1].set_xlabel("time $t$ [s]")
        names = ("damping coefficient", "relative velocity across the damper",
                 *(("suspension stroke (5 mm input)",) if with_stroke else ()),
                 "carbody acceleration")
        for k, ax in enumerate(axes):
            ax.set_title(f"({'abcd'[k]}) {names[k]}", loc="left", fontsize=9)
        fig.align_ylabels(axes)
        axes[0].legend(loc="upper left", ncols=2)
        title = f"Damping coefficient over the last periods of the {frequency_hz:g} Hz run"
        if notes:
            title += "\n" + "\n".join(f"{law_label(k)}: {v}" for k, v in notes.items())
        fig.suptitle(title, x=0.02, ha="left", fontsize=9.5)
    return fig, axes


def sensitivity_figure(frequency_hz, panels: Sequence[Mapping], *, title: str = "",
                       log_frequency: bool = False, marks: Sequence[float] = (14.6,)):
    """Curves of several readings, one panel each.

    Parameters
    ----------
    panels : sequence of mappings
        Each with ``ylabel`` (str), ``scale`` (float, default 1), ``series``: a list of
        ``(label, law, linestyle, y)``; the colour follows the law, the line style the reading.

    Returns
    -------
    fig, axes
    """
    with _rc():
        fig, axes = _figure(6.4, 2.7 * len(panels) + 0.4, len(panels), 1, sharex=True,
                            top=0.55 if title else 0.3)
        axes = axes[:, 0]
        for k, (ax, panel) in enumerate(zip(axes, panels)):
            for label, law, linestyle, y in panel["series"]:
                st = law_style(law)
                ax.plot(frequency_hz, np.asarray(y) * panel.get("scale", 1.0), label=label,
                        color=st["color"], linestyle=linestyle, linewidth=1.3)
            ax.set_yscale("log")
            ax.set_ylabel(panel["ylabel"])
            _frequency_axis(ax, frequency_hz, log_frequency, label=(k == len(panels) - 1))
            _marks(ax, marks)
            if panel.get("legend", True):
                ax.legend(loc=panel.get("legend_loc", "upper right"), fontsize=7.5)
            ax.set_title(f"({'abcdef'[k]}) {panel.get('title', '')}", loc="left", fontsize=9)
        fig.align_ylabels(axes)
        if title:
            fig.suptitle(title, x=0.02, ha="left", fontsize=10.5)
    return fig, axes


def figure_bytes(fig, fmt: str) -> bytes:
    """Render ``fig`` as ``"png"`` or ``"svg"`` (deterministic metadata)."""
    import io

    if fmt not in ("png", "svg"):
        raise ValueError(f"format must be 'png' or 'svg', got {fmt!r}")
    buf = io.BytesIO()
    metadata = {"Date": None} if fmt == "svg" else {"Software": None}
    with _rc():
        fig.savefig(buf, format=fmt, metadata=metadata)
    return buf.getvalue()
