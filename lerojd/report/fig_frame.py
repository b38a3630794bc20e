"""One frame in bird's-eye view: lidar (small, coloured by height), radar (large, coloured by the
ego-compensated radial velocity) and 3D boxes outlined by class (lerojd.report.figures's colours), so a
person can judge a frame. Each colour scale has its colour bar beside the view (lidar height, then radar
velocity).

Rendered with matplotlib's `Figure` (Agg canvas; pyplot's global state is not touched) and written
atomically as PNG (and PDF when asked), cropped to what is drawn (the equal-aspect view leaves no band).
"""

from __future__ import annotations

import os

import numpy as np
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from lerojd.data.boxes import box_corners
from lerojd.report.figures import CLASS_COLOURS, OTHER_COLOUR, fit_title, save_figure

LIDAR_CMAP, RADAR_CMAP = "viridis", "coolwarm"


def render_frame(
    lidar_xyz: np.ndarray,
    radar_xyz: np.ndarray,
    boxes: np.ndarray,
    names,
    out_png: str | os.PathLike,
    out_pdf: str | os.PathLike | None = None,
    **view,
) -> None:
    """frame_figure(lidar_xyz, radar_xyz, boxes, names, **view) written to out_png (and out_pdf), each
    atomically, cropped to what is drawn."""
    save_figure(frame_figure(lidar_xyz, radar_xyz, boxes, names, **view), out_png, out_pdf, tight=True)


def frame_figure(
    lidar_xyz: np.ndarray,
    radar_xyz: np.ndarray,
    boxes: np.ndarray,
    names,
    *,
    radar_velocity: np.ndarray | None = None,
    extent: tuple[float, float, float, float] = (-5.0, 55.0, -28.0, 28.0),
    fov_deg: float | None = None,
    title: str | None = None,
) -> Figure:
    """BEV of one frame, everything in one sensor frame (x forward, y left, z up; e.g. the radar frame).

    Args:
        lidar_xyz: (N, >=3) lidar points [m]; drawn small, coloured by z.
        radar_xyz: (M, >=3) radar points [m]; drawn large.
        boxes: (K, 7) boxes (x, y, z, l, w, h, yaw) [m, rad] in the same frame, outlined by class.
        names: (K,) class names; Car / Pedestrian / Cyclist get colours, other classes are grey, dashed.
        radar_velocity: (M,) v_r_compensated [m/s] to colour radar points (black when None).
        extent: (x_min, x_max, y_min, y_max) of the view [m].
        fov_deg: draws the lines of a +-fov_deg horizontal field of view from the origin when given.
        title: optional title.
    """
    lidar = np.asarray(lidar_xyz, dtype=np.float64).reshape(-1, np.shape(lidar_xyz)[-1] if len(lidar_xyz) else 3)
    radar = np.asarray(radar_xyz, dtype=np.float64).reshape(-1, np.shape(radar_xyz)[-1] if len(radar_xyz) else 3)
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
    names = list(names)
    if len(names) != len(boxes):
        raise ValueError(f"{len(boxes)} boxes but {len(names)} names")
    x_min, x_max, y_min, y_max = extent

    fig = Figure(figsize=(8.0, 8.0 * (x_max - x_min) / (y_max - y_min) + 1.2), layout="compressed")
    ax = fig.subplots()
    ax.set_facecolor("white")
    ax.set_xlim(y_max, y_min)  # y points left: seen from above with x up, larger y is further left
    ax.set_ylim(x_min, x_max)
    ax.set_aspect("equal")
    ax.set_xlabel("y [m]")
    ax.set_ylabel("x [m]")
    if len(lidar):
        z = lidar[:, 2]
        lo, hi = np.percentile(z, [2, 98]) if len(z) > 10 else (z.min(), z.max() + 1e-3)
        sc = ax.scatter(lidar[:, 1], lidar[:, 0], s=0.6, c=z, cmap=LIDAR_CMAP, norm=Normalize(lo, hi),
                        linewidths=0, rasterized=True)
        fig.colorbar(sc, ax=ax, shrink=0.7, pad=0.01, label="lidar height z [m]")
    if fov_deg is not None:
        reach = max(abs(x_max), abs(y_max), abs(y_min)) * 2
        for sign in (-1, 1):
            a = np.deg2rad(fov_deg) * sign
            ax.plot([0, reach * np.sin(a)], [0, reach * np.cos(a)], color="0.6", lw=0.6, ls=":")
    for box, name in zip(boxes, names, strict=True):
        corners = box_corners(box[None])[0, [0, 1, 2, 3, 0], :2]
        colour = CLASS_COLOURS.get(name, OTHER_COLOUR)
        ls = "-" if name in CLASS_COLOURS else "--"
        ax.plot(corners[:, 1], corners[:, 0], color=colour, lw=1.0, ls=ls)
        heading = box[:2] + box[3] / 2 * np.array([np.cos(box[6]), np.sin(box[6])])
        ax.plot([box[1], heading[1]], [box[0], heading[0]], color=colour, lw=1.0, ls=ls)
    if len(radar):
        if radar_velocity is None:
            ax.scatter(radar[:, 1], radar[:, 0], s=9, c="black", marker="o", linewidths=0)
        else:
            v = np.asarray(radar_velocity, dtype=np.float64)
            vmax = max(1.0, float(np.percentile(np.abs(v), 98)))
            sc = ax.scatter(radar[:, 1], radar[:, 0], s=11, c=v, cmap=RADAR_CMAP, norm=Normalize(-vmax, vmax),
                            edgecolors="black", linewidths=0.3)
            fig.colorbar(sc, ax=ax, shrink=0.7, pad=0.01,
                         label="radar radial velocity $v_r$, ego-motion compensated [m/s]")
    handles = [Line2D([], [], color=c, label=n) for n, c in CLASS_COLOURS.items()]
    handles.append(Line2D([], [], color=OTHER_COLOUR, ls="--", label="other classes"))
    ax.legend(handles=handles, loc="upper right", fontsize=8, framealpha=0.85)
    if title:
        fit_title(fig, title)
    return fig
