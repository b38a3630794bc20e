"""Qualitative BEV figure (the paper's supplementary Figs. 4-5): radar points, ground truth and the
detections of selected radar-only models, one row per test frame and one column per model.

Radar points (5 scans) in white on dark grey; both ground truth and detections in their class's colour (Car
blue, Cyclist red, Pedestrian green: lerojd.report.figures, every figure's colours), the ground truth as a
filled, translucent box and a detection as a thin outline, so that the class of a missed or a found object
can be read (the paper draws every ground-truth box in one colour). The legend lists the classes drawn
only. Everything in the
radar frame, x forward (up), y left. Column titles are the models' names in the paper's notation, typeset
by matplotlib's mathtext (lerojd.study.notation, style "mathtext").
"""

from __future__ import annotations

import os

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon

from lerojd.data.boxes import box_corners
from lerojd.report.figures import CLASS_COLOURS, OTHER_COLOUR, fit_legend, save_figure

EXTENT = (0.0, 51.2, -25.6, 25.6)  # x_min, x_max, y_min, y_max [m]: the detection range (radar frame)


def _outline(ax, boxes: np.ndarray, colours, lw: float, ls: str = "-") -> None:
    for box, colour in zip(boxes, colours, strict=True):
        corners = box_corners(box[None])[0, [0, 1, 2, 3, 0], :2]
        ax.plot(corners[:, 1], corners[:, 0], color=colour, lw=lw, ls=ls)


def _filled(ax, boxes: np.ndarray, colours) -> None:
    for box, colour in zip(boxes, colours, strict=True):
        corners = box_corners(box[None])[0, :4, :2]
        ax.add_patch(Polygon(corners[:, ::-1], closed=True, facecolor=colour, alpha=0.45, edgecolor=colour, lw=0.6))


def render_detections(panels: list[list[dict]], row_titles: list[str], column_titles: list[str],
                      out_png: str | os.PathLike, out_pdf: str | os.PathLike) -> None:
    """panels[row][col] = {"radar": (M, 3), "gt": (G, 7), "gt_names": (G,), "boxes": (K, 7), "names": (K,)} in
    the radar frame (boxes x, y, z, l, w, h, yaw [m, rad]); rows are frames, columns models (titles in mathtext)."""
    save_figure(detections_figure(panels, row_titles, column_titles), out_png, out_pdf)


def detections_figure(panels: list[list[dict]], row_titles: list[str], column_titles: list[str]) -> Figure:
    x_min, x_max, y_min, y_max = EXTENT
    n_rows, n_cols = len(panels), len(column_titles)
    width = 3.6
    fig = Figure(figsize=(width * n_cols + 0.4, width * (x_max - x_min) / (y_max - y_min) * n_rows + 0.8),
                 layout="constrained")
    axes = fig.subplots(n_rows, n_cols, squeeze=False, sharex=True, sharey=True)
    drawn: set[str] = set()
    for r, row in enumerate(panels):
        for c, panel in enumerate(row):
            ax = axes[r, c]
            ax.set_facecolor("0.1")
            ax.set_xlim(y_max, y_min)
            ax.set_ylim(x_min, x_max)
            ax.set_aspect("equal")
            ax.tick_params(labelsize=6)
            radar = np.asarray(panel["radar"]).reshape(-1, 3)
            ax.scatter(radar[:, 1], radar[:, 0], s=2.0, c="white", linewidths=0, rasterized=True)
            _filled(ax, np.asarray(panel["gt"]).reshape(-1, 7), [CLASS_COLOURS.get(n, OTHER_COLOUR)
                                                                 for n in panel["gt_names"]])
            drawn.update(panel["gt_names"], panel["names"])
            boxes = np.asarray(panel["boxes"]).reshape(-1, 7)
            _outline(ax, boxes, [CLASS_COLOURS.get(n, OTHER_COLOUR) for n in panel["names"]], lw=0.9)
            ax.text(0.02, 0.98, f"{len(boxes)} detections", transform=ax.transAxes, va="top", fontsize=6,
                    color="white")
            if r == 0:
                ax.set_title(column_titles[c], fontsize=9)
            if c == 0:
                ax.set_ylabel(f"{row_titles[r]}\nx [m]", fontsize=8)
            if r == n_rows - 1:
                ax.set_xlabel("y [m]", fontsize=8)
    handles = [Patch(facecolor="0.5", alpha=0.45, edgecolor="0.5", label="ground truth (filled)"),
               Line2D([], [], color="0.5", lw=0.9, label="detection (outline)")]
    handles += [Patch(facecolor=c, edgecolor=c, label=n) for n, c in CLASS_COLOURS.items() if n in drawn]
    fit_legend(fig, handles, [h.get_label() for h in handles])
    return fig
