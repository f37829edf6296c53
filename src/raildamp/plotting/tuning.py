"""Plots of tuning runs and grid studies.

matplotlib is imported inside the functions and only through its object API
(``matplotlib.figure.Figure`` with the Agg canvas): no pyplot, no global backend, no window.
Each function returns ``(figure, axes)``; save with ``figure.savefig(path)``.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

__all__ = ["plot_convergence", "plot_study_variable"]


def _figure(width: float = 6.4, height: float = 4.0):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot()


def plot_convergence(values: Sequence[float], *, generation: Sequence[int] | None = None,
                     objective: str = "objective", title: str | None = None):
    """Every evaluation and the best so far, against the evaluation number.

    Parameters
    ----------
    values : sequence of float
        Objective values in evaluation order; the first is the paper default.
    generation : sequence of int, optional
        Generation of each evaluation (colours the points).
    objective : str
        Axis label.
    title : str, optional

    Returns
    -------
    (matplotlib.figure.Figure, matplotlib.axes.Axes)
    """
    v = np.asarray(values, dtype=float)
    fig, ax = _figure()
    n = np.arange(v.size)
    c = None if generation is None else np.asarray(generation)
    shown = v < 0.5e6  # leave the divergence penalty off the scale
    ax.scatter(n[shown], v[shown], s=10, c=None if c is None else c[shown], cmap="viridis",
               alpha=0.7, label="evaluations")
    ax.plot(n, np.minimum.accumulate(v), color="C3", lw=1.8, label="best so far")
    if v.size:
        ax.axhline(v[0], color="0.3", ls="--", lw=1, label=f"paper default {v[0]:.4g}")
        ax.annotate(f"best {v.min():.4g}", xy=(int(np.argmin(v)), v.min()),
                    xytext=(6, -12), textcoords="offset points", color="C3", fontsize=8)
    ax.set_xlabel("evaluation")
    ax.set_ylabel(objective)
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig, ax


def plot_study_variable(x, series: dict[str, Sequence[float]], *, variable: str,
                        metric: str, note: str | None = None, log_x: bool = False,
                        log_y: bool = False):
    """One metric against one swept variable, one line per law (or other series).

    Parameters
    ----------
    x : sequence
        Values of the variable (numbers, or labels for a categorical variable).
    series : dict of str to sequence of float
        Line label → metric at each ``x``.
    variable, metric : str
        Axis labels.
    note : str, optional
        What the other variables are held at (shown under the title).
    log_x, log_y : bool
        Logarithmic axes (``log_x`` for a numeric variable only).

    Returns
    -------
    (matplotlib.figure.Figure, matplotlib.axes.Axes)
    """
    fig, ax = _figure()
    numeric = all(isinstance(v, (int, float, np.integer, np.floating)) for v in x)
    xs = np.asarray(x, dtype=float) if numeric else np.arange(len(x))
    for label, y in series.items():
        ax.plot(xs, np.asarray(y, dtype=float), marker="o", ms=4, label=label)
    if not numeric:
        ax.set_xticks(xs, [str(v) for v in x], rotation=20)
    if log_x and numeric:
        ax.set_xscale("log")
    if log_y:
        ax.set_yscale("log")
    ax.set_xlabel(variable)
    ax.set_ylabel(metric)
    ax.set_title(f"{metric.split(' [')[0]} vs {variable.split(' [')[0]}"
                 + (f"\n{note}" if note else ""), fontsize=10 if not note else 9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig, ax
