"""What every figure of lerojd.report shares: one colour per class, the name of the data shown, the frame
the example figures show, a figure-level legend that fits the figure, and how a figure is written.

The class colours are the paper's qualitative figures' (its supplementary Figs. 4-5: Car blue, Cyclist
red, Pedestrian green), so the example frame and the qualitative BEV read alike.
"""

from __future__ import annotations

import json
import os
import textwrap
from contextlib import ExitStack
from pathlib import Path

from matplotlib.figure import Figure

from lerojd.data.vod import read_frame_ids
from lerojd.errors import LerojdError
from lerojd.io import atomic_path

CLASS_COLOURS = {"Car": "tab:blue", "Pedestrian": "tab:green", "Cyclist": "tab:red"}
OTHER_COLOUR = "0.45"  # classes the evaluation ignores


def dataset_name(root: str | Path) -> str:
    """'generated mini-VoD (seed 1)' for a root that `lerojd synth` wrote (its synth.json), else
    'View-of-Delft' (a root in the VoD layout: docs/vod.md)."""
    summary = Path(root) / "synth.json"
    if summary.is_file():
        seed = json.loads(summary.read_text()).get("seed")
        return "generated mini-VoD" + (f" (seed {seed})" if seed is not None else "")
    return "View-of-Delft"


FIRST_FRAME = "first"  # --frame first: the first frame of the image set (the workflow's `figures.frame: null`)


def chosen_frame(frame: str | None, test: Path | None) -> str:
    """The frame given, else (None or "first") the first frame of the test image set."""
    if frame and frame != FIRST_FRAME:
        return frame
    if test is None:
        raise LerojdError("no frame given and no image set to take the first frame of (--frame or --frames)")
    frames = read_frame_ids(test)
    if not frames:
        raise LerojdError(f"{test}: no frames")
    return frames[0]


def fit_legend(fig: Figure, handles: list, labels: list[str], fontsize: float = 8) -> None:
    """A legend below the panels in as many columns as fit the figure's width (one row where it can):
    a legend wider than the figure would be cut at both sides (outside the saved canvas). Its handles are
    long enough to show a dashed line's gaps beside its marker."""
    for ncol in range(len(labels), 0, -1):
        legend = fig.legend(handles, labels, loc="outside lower center", ncol=ncol, fontsize=fontsize,
                            frameon=False, handlelength=3.5)
        fig.draw_without_rendering()
        if legend.get_window_extent().width <= fig.bbox.width * 0.98 or ncol == 1:
            return
        legend.remove()


def fit_title(fig: Figure, text: str, fontsize: float = 10) -> None:
    """The figure's title, broken into as many lines as it needs to fit the figure's width (a title wider
    than the figure is cut at both sides, like a legend)."""
    width = max(len(line) for line in text.splitlines())
    while True:
        title = fig.suptitle(text, fontsize=fontsize)
        fig.draw_without_rendering()
        extent = title.get_window_extent()
        if extent.width <= fig.bbox.width * 0.98 or width <= 20:
            return
        width = int(width * fig.bbox.width * 0.95 / extent.width)
        text = "\n".join(textwrap.fill(line, width) for line in text.splitlines())


def save_figure(fig: Figure, out_png: str | os.PathLike, out_pdf: str | os.PathLike | None = None, *,
                tight: bool = False) -> None:
    """PNG (150 dpi) and PDF (rasterised parts at 150 dpi), each written atomically: both appear, or neither.
    `tight` crops the page to what is drawn (a figure whose equal-aspect panel cannot fill its canvas)."""
    crop = {"bbox_inches": "tight", "pad_inches": 0.05} if tight else {}
    with ExitStack() as stack:
        tmp_png = stack.enter_context(atomic_path(out_png))
        tmp_pdf = stack.enter_context(atomic_path(out_pdf)) if out_pdf is not None else None
        fig.savefig(tmp_png, format="png", dpi=150, **crop)
        if tmp_pdf is not None:
            fig.savefig(tmp_pdf, format="pdf", dpi=150, **crop)
