"""A table as one self-contained HTML page: what Snakemake's report shows for a table (its viewer displays
HTML and images, and offers any other file, Markdown included, only as a download).

The page carries the table's title and its caption (what the cells are, what the marks mean, where the
paper's numbers come from), so it reads alone; a header row can group its columns (class over SR / MR, as
the paper's tables do), and rules separate groups of rows (booktabs' \\midrule).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from html import escape

STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.2em 1.2em 1.2em 3.4em; color: #111; }
/* the left margin keeps the title clear of the report's menu button, which floats over the viewer's corner */
h1 { font-size: 1.05em; margin: 0 0 0.3em 0; }
p.caption { font-size: 0.85em; max-width: 60em; margin: 0 0 0.8em 0; color: #333; }
table { border-collapse: collapse; font-size: 0.85em; }
th, td { padding: 0.25em 0.6em; text-align: right; white-space: nowrap; }
th { font-weight: 600; }
td:first-child, th:first-child { text-align: left; }
thead tr:first-child th { border-top: 2px solid #111; }
thead tr:last-child th { border-bottom: 1px solid #111; }
thead th.group { border-bottom: 1px solid #888; text-align: center; }
tbody tr:last-child td { border-bottom: 2px solid #111; }
tbody tr.break td { border-top: 1px solid #111; }
/* "monospace, monospace": without a second family browsers shrink monospace text to 13/16 of the table's size */
code { font-family: ui-monospace, Menlo, Consolas, monospace, monospace; font-size: 0.95em; color: #444; }
table.wrap td { white-space: normal; min-width: 6em; max-width: 36em; text-align: left; vertical-align: top; }
table.wrap th { text-align: left; }
.nowrap { white-space: nowrap; }
span.verdict { padding: 0.05em 0.4em; border-radius: 0.3em; font-weight: 600; white-space: nowrap; }
span.reproduced { background: #cdeccd; } span.contradicted { background: #f6cccc; }
span.inconclusive { background: #e8e8e8; } span.not-run { color: #666; font-weight: 400; }
/* A table wider than the window scrolls inside this box; shadows at its edges say there is more to see. */
div.scroll { overflow-x: auto; max-width: 100%;
  background: linear-gradient(to right, #fff 30%, rgba(255,255,255,0)),
              linear-gradient(to left, #fff 30%, rgba(255,255,255,0)) 100% 0,
              radial-gradient(farthest-side at 0 50%, rgba(0,0,0,.25), rgba(0,0,0,0)),
              radial-gradient(farthest-side at 100% 50%, rgba(0,0,0,.25), rgba(0,0,0,0)) 100% 0;
  background-repeat: no-repeat; background-size: 40px 100%, 40px 100%, 14px 100%, 14px 100%;
  background-attachment: local, local, scroll, scroll; }
"""


@dataclass(frozen=True)
class HtmlTable:
    """A table to render; every text is an HTML fragment (the callers mark cells with <b> / <u>, write the
    paper's notation with <sup> / <sub> and escape plain text)."""

    title: str
    caption: str
    columns: list[str]  # the last header row, the row label's column first
    rows: list[tuple[str, list[str]]]  # (row label, cells)
    groups: list[tuple[str, int]] = field(default_factory=list)  # a header row above: (name, columns spanned)
    breaks: list[int] = field(default_factory=list)  # row indices before which a rule is drawn
    wrap: bool = False  # cells of long text wrap (and align left); numeric tables keep each cell on one line


def render_page(table: HtmlTable) -> str:
    """The whole HTML document of `table`."""
    head = []
    if table.groups:
        cells = [f'<th class="group" colspan="{span}">{name}</th>' if name else f'<th colspan="{span}"></th>'
                 for name, span in table.groups]
        head.append("<tr>" + "".join(cells) + "</tr>")
    head.append("<tr>" + "".join(f"<th>{c}</th>" for c in table.columns) + "</tr>")
    body = []
    for i, (label, cells) in enumerate(table.rows):
        css = ' class="break"' if i in table.breaks and i > 0 else ""
        body.append(f"<tr{css}><td>{label}</td>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    table_tag = '<table class="wrap">' if table.wrap else "<table>"
    return ("<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{re.sub('<[^>]+>', '', table.title)}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
            f"<h1>{table.title}</h1>\n<p class=\"caption\">{table.caption}</p>\n"
            f"<div class=\"scroll\">\n{table_tag}\n<thead>\n" + "\n".join(head)
            + "\n</thead>\n<tbody>\n" + "\n".join(body) + "\n</tbody>\n</table>\n</div>\n</body>\n</html>\n")


def code(text: str) -> str:
    return f"<code>{escape(text)}</code>"
