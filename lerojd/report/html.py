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
body { font-family: system-ui, sans-serif; margin: 1.2em; color: #111; }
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
code { font-size: 0.9em; color: #555; }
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
    return ("<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{re.sub('<[^>]+>', '', table.title)}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
            f"<h1>{table.title}</h1>\n<p class=\"caption\">{table.caption}</p>\n"
            "<table>\n<thead>\n" + "\n".join(head) + "\n</thead>\n<tbody>\n" + "\n".join(body)
            + "\n</tbody>\n</table>\n</body>\n</html>\n")


def code(text: str) -> str:
    return f"<code>{escape(text)}</code>"
