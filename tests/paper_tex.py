"""An independent reader of the paper's LaTeX tables and Fig. 3 plot data (for the paper-numbers test)."""

from __future__ import annotations

import re

NUMBER = re.compile(r"-?\d+(?:\.\d+)?")


def _environment(tex: str, label: str, begin: str, end: str) -> str:
    """The text of the environment (e.g. table*) that holds `\\label{label}`."""
    at = tex.index(f"\\label{{{label}}}")
    start = tex.rindex(begin, 0, at)
    return tex[start:tex.index(end, at)]


def _cell_number(cell: str) -> float | None:
    cell = re.sub(r"\\hspace\{[^}]*\}", "", cell)
    cell = re.sub(r"\\textcolor\{[^}]*\}", "", cell)
    found = NUMBER.findall(re.sub(r"\\[a-zA-Z]+", "", cell))
    return float(found[0]) if found else None


def table_rows(tex: str, label: str) -> list[list[float]]:
    """Numeric rows (body rows between \\midrule and \\bottomrule) of the table labelled `label`."""
    body = _environment(tex, label, "\\begin{table", "\\end{table")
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
