"""Overlap checks of a figure's text, for the figure tests.

matplotlib cannot say whether a figure "looks right", but it can say where every piece of
text was drawn: after a draw, each visible :class:`~matplotlib.text.Text` has a window
extent. :func:`text_problems` lists the pairs of texts whose boxes overlap, the texts a
legend covers, and the texts that stick out of the figure.
"""

from __future__ import annotations

from matplotlib.legend import Legend
from matplotlib.text import Text

#: Overlaps smaller than this [px] on either axis are not counted (anti-aliasing, kerning).
SLACK_PX = 1.0


def _texts(fig):
    """The texts that are drawn: tick labels inside the view, labels, titles, annotations,
    legend entries, figure texts."""
    found = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        for axis in (ax.xaxis, ax.yaxis):
            for tick in axis._update_ticks():  # the ticks inside the view, as drawn
                found += [tick.label1, tick.label2]
            found += [axis.label, axis.get_offset_text()]
        found += [ax.title, ax._left_title, ax._right_title, *ax.texts]
    for lg in fig.findobj(Legend):
        found += [*lg.get_texts(), lg.get_title()]
    found += [*fig.texts]
    if getattr(fig, "_suptitle", None) is not None:
        found.append(fig._suptitle)
    out, seen = [], set()
    for t in found:
        if id(t) in seen or not t.get_visible() or not t.get_text().strip():
            continue
        seen.add(id(t))
        out.append(t)
    return out


def _legend_of(text: Text, legends) -> Legend | None:
    for lg in legends:
        if text in lg.get_texts() or text is lg.get_title():
            return lg
    return None


def _overlap(a, b) -> bool:
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return w > SLACK_PX and h > SLACK_PX


def _name(t: Text) -> str:
    return repr(t.get_text()[:40])


def text_problems(fig) -> list[str]:
    """Every overlap of text with text, text under a legend, text outside the figure."""
    if not hasattr(fig.canvas, "get_renderer"):  # a bare Figure(): draw it with Agg
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(fig)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    texts = _texts(fig)
    legends = [lg for lg in fig.findobj(Legend) if lg.get_visible()]
    boxes = {id(t): t.get_window_extent(renderer) for t in texts}
    problems = []
    page = fig.bbox
    for t in texts:
        b = boxes[id(t)]
        if (b.x0 < page.x0 - SLACK_PX or b.y0 < page.y0 - SLACK_PX
                or b.x1 > page.x1 + SLACK_PX or b.y1 > page.y1 + SLACK_PX):
            problems.append(f"{_name(t)} sticks out of the figure")
    for i, a in enumerate(texts):
        for b in texts[i + 1:]:
            if _overlap(boxes[id(a)], boxes[id(b)]):
                problems.append(f"{_name(a)} overlaps {_name(b)}")
    for lg in legends:
        frame = lg.get_window_extent(renderer)
        for t in texts:
            if _legend_of(t, legends) is lg:
                continue
            if _overlap(frame, boxes[id(t)]):
                problems.append(f"the legend covers {_name(t)}")
    return problems
