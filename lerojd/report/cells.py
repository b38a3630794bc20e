"""What every table of lerojd.report shares: how a cell is printed, how best and second best are ranked and
marked, what the table says its cells are, and the LaTeX packages a .tex table needs.

Ranking is on the printed value (one decimal), as a reader compares them: cells that print alike share a
mark, the second best is the next printed value below the best, and a column whose cells all print alike
marks nothing (nothing in it is better than the rest). The paper marks the best bold and the second best
underlined (its table captions, tests/support/data/lerojd_paper_excerpt.tex).
"""

from __future__ import annotations

import numpy as np

MARKS = {  # (best, second best) of each output style
    "md": ("**{}**", "<u>{}</u>"),
    "html": ("<b>{}</b>", "<u>{}</u>"),
    "tex": (r"\textbf{{{}}}", r"\underline{{{}}}"),
}
REGION_NAMES = {"entire": "entire", "sr": "SR", "mr": "MR"}
REGION_ORDER = ("entire", "sr", "mr")  # as the paper's Fig. 3 and tables read: the whole area, then the bins

# A command the .tex tables use -> the package that defines it (booktabs rules, xfrac's \sfrac in the
# notation, amsmath's \text, xcolor's \textcolor for Table 4's per-teacher marks).
TEX_PACKAGES = {r"\toprule": "booktabs", r"\sfrac": "xfrac", r"\text{": "amsmath", r"\textcolor": "xcolor"}


def printed(value: float) -> str:
    return f"{value:.1f}"


def fmt(mean: float, std: float) -> str:
    """'52.0 ± 2.8' with a std (two seeds or more), '52.0' with one, '-' where there is no run."""
    if not np.isfinite(mean):
        return "-"
    return printed(mean) if not np.isfinite(std) else f"{printed(mean)} ± {printed(std)}"


def ranks(values: list[float]) -> list[int]:
    """0 for the best, 1 for the second best, 2 otherwise, on the printed values (module docstring); NaN
    never ranks."""
    shown = [float(printed(v)) if np.isfinite(v) else None for v in values]
    distinct = sorted({v for v in shown if v is not None}, reverse=True)
    if len(distinct) < 2:
        return [2] * len(values)
    return [2 if v is None else min(distinct.index(v), 2) for v in shown]


def mark(text: str, rank: int, style: str) -> str:
    """The cell text bold (rank 0) or underlined (rank 1) in `style`; '-' (no run) is never marked."""
    if text == "-" or rank > 1:
        return text
    return MARKS[style][rank].format(text)


def statistic(seeds: int) -> str:
    """What a cell is: 'mean ± std over 3 seeds', or 'one seed' (no std to print)."""
    return f"mean ± std over {seeds} seeds" if seeds > 1 else "one seed"


def seeds_of(counts) -> int:
    """The most seeds behind any cell (the tables' statistic); 1 where there is no cell."""
    counts = [int(c) for c in counts if np.isfinite(c)]
    return max(counts, default=1)


def tex_comment(text: str, body: str) -> str:
    """`body` (a tabular) under a comment that says what it is and which packages it needs."""
    needed = sorted({package for command, package in TEX_PACKAGES.items() if command in body})
    lines = [f"% {text}"]
    if needed:
        lines.append(rf"% Needs \usepackage{{{','.join(needed)}}} in the preamble.")
    return "\n".join(lines) + "\n" + body

