"""Paper Figure 2 style thin-out examples: one frame, rows = strategies, columns = fractions, in BEV.

The lidar is the subject: its points are coloured by the distance from the ego vehicle (planar range
sqrt(x^2 + y^2)) and drawn on top, larger as the cloud thins; the radar is context, small grey dots below.
Panels keep the data's aspect, so the figure's height follows the scene's extent. Rendered with
matplotlib's `Figure` (Agg canvas; pyplot's global state is not touched), written atomically as PNG and PDF.
"""

from __future__ import annotations

import os

import numpy as np
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from lerojd.data.thinout import STRATEGIES, fraction_denominator
from lerojd.errors import ConfigError, DataError
from lerojd.report.figures import fit_title, save_figure

STRATEGY_LABELS = {"random": "random", "knn": "k-nearest neighbour", "voxel": "voxel-based"}
CMAP = "turbo"
RADAR_SIZE = 2.0  # marker area [pt^2] of the (grey, underneath) radar points; lidar markers grow as it thins


def render_thinout_examples(
    lidar_xyz,
    radar_xyz,
    kept: dict[tuple[str, int], np.ndarray],
    out_png: str | os.PathLike,
    out_pdf: str | os.PathLike,
    title: str | None = None,
) -> None:
    """Grid of BEV scatters of the kept lidar points per (strategy, fraction), radar in grey underneath.

    Args:
        lidar_xyz: (N, 3) lidar x, y, z [m] in one sensor frame (x forward, y left; radar or lidar frame).
        radar_xyz: (M, 3) radar x, y, z [m] in the same frame; M may be 0.
        kept: {(strategy, denominator): indices into lidar_xyz}, e.g. {("voxel", 16): thin("voxel", ...)}.
            Rows follow `lerojd.data.thinout.STRATEGIES` order, columns ascending denominators; a missing
            (strategy, denominator) cell is left blank. The denominator may be any spelling
            `fraction_denominator` accepts ("f16", 16, 1/16).
        out_png, out_pdf: output paths; both are written, each atomically, or neither.
        title: optional figure title.
    """
    lidar = _xyz(lidar_xyz, "lidar_xyz")
    save_figure(thinout_figure(lidar, _xyz(radar_xyz, "radar_xyz"), _cells(kept, len(lidar)), title), out_png, out_pdf)


def thinout_figure(lidar: np.ndarray, radar: np.ndarray, cells: dict[tuple[str, int], np.ndarray],
                   title: str | None = None) -> Figure:
    """The grid of validated cells ({(strategy, denominator): kept indices}; see render_thinout_examples)."""
    strategies = [s for s in STRATEGIES if any(s == key[0] for key in cells)]
    denominators = sorted({d for _, d in cells})

    # One colour scale and one view for all panels, from the full lidar cloud, so panels compare directly.
    # The lidar is the subject: the view is its extent (the dedup crop keeps it to the detection range),
    # not the radar's, whose returns reach far wider and would leave most of each panel empty.
    lidar_range = np.hypot(lidar[:, 0], lidar[:, 1])
    norm = Normalize(vmin=0.0, vmax=max(float(lidar_range.max(initial=0.0)), 1.0))
    (x_lo, y_lo), (x_hi, y_hi) = view_extent(lidar)

    # Panels at the data's aspect (BEV: y across, x up), no wasted bands: the figure's size follows it.
    n_rows, n_cols = len(strategies), len(denominators)
    panel_w = 2.2
    panel_h = panel_w * (x_hi - x_lo) / max(y_hi - y_lo, 1e-6)
    fig = Figure(figsize=(panel_w * n_cols + 0.6, panel_h * n_rows + 1.1 + (0.3 if title else 0.0)),
                 layout="compressed")
    fig.get_layout_engine().set(w_pad=0.02, h_pad=0.02, wspace=0.01, hspace=0.01)
    axes = fig.subplots(n_rows, n_cols, squeeze=False, sharex=True, sharey=True)
    mappable = None
    for r, strategy in enumerate(strategies):
        for c, denominator in enumerate(denominators):
            ax = axes[r, c]
            ax.set_xlim(y_hi, y_lo)  # y points left: larger y is drawn further left, as seen from above
            ax.set_ylim(x_lo, x_hi)
            ax.set_aspect("equal", adjustable="box")
            ax.tick_params(labelsize=6)
            if r == 0:
                ax.set_title(f"1/{denominator}" if denominator > 1 else "full cloud", fontsize=9)
            if c == 0:  # the row's strategy, bold and set apart to the left of the axis label (never run into it)
                ax.set_ylabel("x [m]", fontsize=8)
                ax.annotate(STRATEGY_LABELS.get(strategy, strategy), xy=(0, 0.5), xycoords="axes fraction",
                            xytext=(-40, 0), textcoords="offset points", rotation=90, ha="center", va="center",
                            fontsize=9, fontweight="bold")
            if r == n_rows - 1:
                ax.set_xlabel("y [m]", fontsize=8)
            index = cells.get((strategy, denominator))
            if index is None:
                ax.text(0.5, 0.5, "not thinned", ha="center", va="center", transform=ax.transAxes, fontsize=7)
                continue
            # The lidar is the subject: drawn on top, its markers growing as the cloud thins so that 1/256
            # stays visible; the radar is context, small grey dots underneath.
            ax.scatter(radar[:, 1], radar[:, 0], s=RADAR_SIZE, c="0.72", linewidths=0, zorder=1, rasterized=True)
            size = min(0.2 * np.sqrt(denominator), 3.0)
            mappable = ax.scatter(lidar[index, 1], lidar[index, 0], c=lidar_range[index], s=size, cmap=CMAP,
                                  norm=norm, linewidths=0, zorder=2, rasterized=True)
            ax.text(0.02, 0.98, f"{len(index)} pts", ha="left", va="top", transform=ax.transAxes, fontsize=6,
                    zorder=4, bbox={"facecolor": "white", "alpha": 0.8, "linewidth": 0, "pad": 1.0})
    if mappable is not None:  # below the panels: its label then runs along the figure's width, never cut
        bar = fig.colorbar(mappable, ax=axes, location="bottom", shrink=min(0.6, 0.3 * n_cols), aspect=30)
        bar.set_label("lidar point's distance from the ego vehicle [m]", fontsize=8)
        bar.ax.tick_params(labelsize=7)
    if title:
        fit_title(fig, title)
    return fig


def view_extent(lidar: np.ndarray, margin: float = 1.0) -> tuple[tuple[float, float], tuple[float, float]]:
    """((x_lo, y_lo), (x_hi, y_hi)) of the panels: forward from the lidar's nearest to its farthest point,
    sideways symmetric about the ego vehicle (y = 0) out to its widest point, `margin` [m] around."""
    if not len(lidar):
        return (-margin, -margin), (margin, margin)
    half = float(np.abs(lidar[:, 1]).max()) + margin
    return (float(lidar[:, 0].min()) - margin, -half), (float(lidar[:, 0].max()) + margin, half)


def _cells(kept, n: int) -> dict[tuple[str, int], np.ndarray]:
    """Validated {(strategy, denominator): (K,) int64 indices}; ConfigError / DataError otherwise."""
    if not kept:
        raise ConfigError("render_thinout_examples needs at least one (strategy, fraction) to draw")
    cells = {}
    for key, index in kept.items():
        if not (isinstance(key, tuple) and len(key) == 2):
            raise ConfigError(f"kept keys must be (strategy, denominator) pairs, got {key!r}")
        strategy, denominator = key
        if strategy not in STRATEGIES:
            raise ConfigError(f"unknown thin-out strategy {strategy!r} (known: {', '.join(STRATEGIES)})")
        index = np.asarray(index)
        if index.ndim != 1 or (index.size and not np.issubdtype(index.dtype, np.integer)):
            raise DataError(f"kept[{key!r}] must be a 1-D integer index array, got shape {index.shape}")
        if index.size and (index.min() < 0 or index.max() >= n):
            raise DataError(f"kept[{key!r}] has indices outside 0..{n - 1}")
        cells[(strategy, fraction_denominator(denominator))] = index.astype(np.int64)
    return cells


def _xyz(xyz, name: str) -> np.ndarray:
    array = np.asarray(xyz, dtype=np.float64)
    if array.ndim != 2 or array.shape[1] != 3:
        raise DataError(f"{name} must be an (n, 3) array of x, y, z, got shape {array.shape}")
    return array
