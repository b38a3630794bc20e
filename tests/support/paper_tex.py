"""An independent reader of the paper's LaTeX tables and Fig. 3 plot data (for the paper-numbers test)."""

from __future__ import annotations

import re

NUMBER = re.compile(r"-?\d+(?:\.\d+)?")


def _environment(tex: str, label: str, begin: str, end: str, containing: str | None = None) -> str:
    """The text of the environment (e.g. table*) that holds `\\label{label}` (and the phrase `containing`:
    the source gives two tables the same label)."""
    found = []
    at = tex.find(f"\\label{{{label}}}")
    while at >= 0:
        start = tex.rindex(begin, 0, at)
        found.append(tex[start:tex.index(end, at)])
        at = tex.find(f"\\label{{{label}}}", at + 1)
    found = [f for f in found if containing is None or containing in f]
    if len(found) != 1:
        phrase = f" and {containing!r}" if containing else ""
        raise ValueError(f"{len(found)} environments hold \\label{{{label}}}{phrase}")
    return found[0]


def _cell_number(cell: str) -> float | None:
    cell = re.sub(r"\\hspace\{[^}]*\}", "", cell)
    cell = re.sub(r"\\textcolor\{[^}]*\}", "", cell)
    found = NUMBER.findall(re.sub(r"\\[a-zA-Z]+", "", cell))
    return float(found[0]) if found else None


def table_rows(tex: str, label: str, containing: str | None = None) -> list[list[float]]:
    """Numeric rows (body rows between \\midrule and \\bottomrule) of the table labelled `label` (whose text
    holds `containing`, where the label is not unique)."""
    body = _environment(tex, label, "\\begin{table", "\\end{table", containing)
    body = body[body.index("\\midrule"):body.index("\\bottomrule")]
    rows = []
    for line in body.split("\\\\"):
        cells = line.split("&")
        if len(cells) < 3:
            continue
        values = [_cell_number(c) for c in cells[1:]]
        rows.append(values)
    return rows


def figure_curves(tex: str, label: str) -> list[list[list[float]]]:
    """Per group plot, per \\addplot, the y values of its `table {...}` (Fig. 3: 3 panels x 4 curves)."""
    body = _environment(tex, label, "\\begin{figure", "\\end{figure")
    panels = []
    for panel in body.split("\\nextgroupplot")[1:]:
        curves = []
        for block in re.findall(r"\\addplot[^\n]*\n\s*table \{%(.*?)\};", panel, flags=re.S):
            curves.append([float(line.split()[1]) for line in block.strip().splitlines() if line.strip()])
        panels.append(curves)
    return panels
