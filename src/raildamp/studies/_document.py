"""A tiny document model for the reproduction report, rendered to markdown and to one
self-contained HTML file (figures embedded as base64 PNG, inline CSS, no external resource)."""

from __future__ import annotations

import base64
import html
import re
from dataclasses import dataclass, field
from typing import Sequence

__all__ = ["Document", "to_markdown", "to_html"]


@dataclass
class Document:
    """Blocks in order: headings, paragraphs, lists, tables, figures, preformatted text.

    Inline markup in text: ``code``, **bold** and ``[text](target)`` links only.
    """

    blocks: list[tuple] = field(default_factory=list)

    def h(self, level: int, text: str, anchor: str | None = None):
        self.blocks.append(("h", level, text, anchor))

    def p(self, text: str, cls: str | None = None):
        self.blocks.append(("p", text, cls))

    def ul(self, items: Sequence[str]):
        self.blocks.append(("ul", list(items)))

    def table(self, headers: Sequence[str], rows: Sequence[Sequence[str]], table_id: str,
              row_classes: Sequence[str] | None = None, caption: str | None = None):
        self.blocks.append(("table", list(headers), [list(r) for r in rows], table_id,
                            list(row_classes or []), caption))

    def figure(self, fig_id: str, png: bytes, md_path: str, caption: str, alt: str):
        self.blocks.append(("figure", fig_id, png, md_path, caption, alt))

    def pre(self, text: str):
        self.blocks.append(("pre", text))


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def to_markdown(doc: Document) -> str:
    out: list[str] = []
    for b in doc.blocks:
        kind = b[0]
        if kind == "h":
            out.append("#" * b[1] + " " + b[2])
        elif kind == "p":
            out.append(b[1])
        elif kind == "ul":
            out.append("\n".join(f"- {i}" for i in b[1]))
        elif kind == "table":
            _, headers, rows, _, _, caption = b
            lines = ["| " + " | ".join(_md_cell(h) for h in headers) + " |",
                     "|" + "|".join("---" for _ in headers) + "|"]
            lines += ["| " + " | ".join(_md_cell(c) for c in r) + " |" for r in rows]
            if caption:
                lines.insert(0, caption + "\n")
            out.append("\n".join(lines))
        elif kind == "figure":
            _, fig_id, _, md_path, caption, alt = b
            out.append(f"![{alt}]({md_path})\n\n*{caption}*")
        elif kind == "pre":
            out.append("```\n" + b[1] + "\n```")
    return "\n\n".join(out) + "\n"


_LINK = re.compile(r"\[([^\]]+)\]\(([^)\s]+)\)")


def _inline(text: str) -> str:
    """Escape, then ``code``, **bold** and ``[text](target)`` (the report's only markup)."""
    t = html.escape(text, quote=False)
    t = _LINK.sub(lambda m: f'<a href="{html.escape(m.group(2), quote=True)}">{m.group(1)}</a>',
                  t)
    t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
    t = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", t)
    return t


_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;
 max-width:64rem;margin:2rem auto;padding:0 1.2rem;line-height:1.5;color:#1d1d1d}
h1{font-size:1.6rem;margin-bottom:.3rem}h2{font-size:1.25rem;margin-top:2.2rem;
 border-bottom:1px solid #ddd;padding-bottom:.2rem}h3{font-size:1.05rem;margin-top:1.6rem}
table{border-collapse:collapse;margin:.8rem 0;font-size:.86rem;width:100%}
th,td{border:1px solid #d0d0d0;padding:.3rem .45rem;vertical-align:top;text-align:left}
th{background:#f3f3f3}td.num{text-align:right;white-space:nowrap}
tr.holds-no td{background:#fdecea}tr.holds-yes td:nth-child(6){color:#1b6e20;font-weight:600}
tr.holds-no td:nth-child(6){color:#b3261e;font-weight:600}
tr.holds-sign td:nth-child(6){color:#8a5a00;font-weight:600;font-style:italic}
figure{margin:1.4rem 0}figure img{max-width:100%;height:auto;border:1px solid #eee}
figcaption{font-size:.88rem;color:#444;margin-top:.3rem}
code,pre{font-family:ui-monospace,"DejaVu Sans Mono",monospace;font-size:.85rem}
pre{background:#f6f6f6;padding:.6rem;overflow-x:auto}
p.banner{background:#fff3cd;border:1px solid #e0c36a;padding:.5rem .7rem}
p.note{color:#444;font-size:.9rem}
"""


def to_html(doc: Document, title: str) -> str:
    out = ["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
           '<meta name="viewport" content="width=device-width, initial-scale=1">',
           f"<title>{html.escape(title)}</title>", f"<style>{_CSS}</style>", "</head>",
           "<body>"]
    for b in doc.blocks:
        kind = b[0]
        if kind == "h":
            _, level, text, anchor = b
            ident = f' id="{html.escape(anchor)}"' if anchor else ""
            out.append(f"<h{level}{ident}>{_inline(text)}</h{level}>")
        elif kind == "p":
            cls = f' class="{b[2]}"' if b[2] else ""
            out.append(f"<p{cls}>{_inline(b[1])}</p>")
        elif kind == "ul":
            out.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in b[1]) + "</ul>")
        elif kind == "table":
            _, headers, rows, table_id, classes, caption = b
            cap = f"<caption>{_inline(caption)}</caption>" if caption else ""
            head = "".join(f"<th>{_inline(h)}</th>" for h in headers)
            body = []
            for k, r in enumerate(rows):
                cls = f' class="{classes[k]}"' if k < len(classes) and classes[k] else ""
                cells = "".join(
                    f'<td class="num">{_inline(c)}</td>' if _numeric_cell(c) else
                    f"<td>{_inline(c)}</td>" for c in r)
                body.append(f"<tr{cls}>{cells}</tr>")
            out.append(f'<table id="{table_id}">{cap}<thead><tr>{head}</tr></thead><tbody>'
                       + "".join(body) + "</tbody></table>")
        elif kind == "figure":
            _, fig_id, png, _, caption, alt = b
            data = base64.b64encode(png).decode("ascii")
            out.append(f'<figure id="{fig_id}"><img alt="{html.escape(alt)}" '
                       f'src="data:image/png;base64,{data}"><figcaption>{_inline(caption)}'
                       f"</figcaption></figure>")
        elif kind == "pre":
            out.append(f"<pre>{html.escape(b[1])}</pre>")
    out += ["</body>", "</html>"]
    return "\n".join(out) + "\n"


def _numeric_cell(text: str) -> bool:
    return bool(re.fullmatch(r"[−+\-]?[\d.]+( ?(%|Hz|pp|mm|s))?( [✓✗])?", str(text).strip()))
