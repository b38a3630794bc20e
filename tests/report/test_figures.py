"""What a reader sees in the figures (lerojd.report.fig_*): legends, titles and colour bars inside the
figure, views that fit the data, one class-colour map, the paper's notation typeset, the data named."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.image import imread

from lerojd.errors import LerojdError
from lerojd.report import fig_frame, fig_mstm, fig_qualitative, fig_thinout
from lerojd.report.figures import CLASS_COLOURS, chosen_frame, dataset_name, fit_legend
from lerojd.study.notation import notation


def _inside(fig, artist) -> bool:
    """Whether the artist's drawn extent lies within the figure's canvas (what a saved PNG shows)."""
    fig.draw_without_rendering()
    box, canvas = artist.get_window_extent(), fig.bbox
    return box.x0 >= canvas.x0 - 0.5 and box.x1 <= canvas.x1 + 0.5 and box.y0 >= canvas.y0 - 0.5 and (
        box.y1 <= canvas.y1 + 0.5)


def _fig3_curves(strategies) -> pd.DataFrame:
    records = [{"region": region, "strategy": s, "modality": m, "method": method, "fraction": den,
                "mean": 30.0 + den, "std": np.nan, "seeds": 1}
               for region in ("entire", "sr", "mr") for s in strategies for m in ("L", "RL")
               for method in ("mstm", "sstm") for den in (1, 2, 4)]
    return pd.DataFrame(records)


@pytest.mark.parametrize("strategies", [["voxel"], ["knn", "random", "voxel"]])
def test_fig3_legend_holds_every_entry_inside_the_figure(strategies):
    fig = fig_mstm.figure(_fig3_curves(strategies))
    (legend,) = fig.legends
    labels = [t.get_text() for t in legend.get_texts()]
    assert labels == ["L$^{MSTM}$", "L$^{SSTM}$", "RL$^{MSTM}$", "RL$^{SSTM}$", "paper L", "paper RL"]
    assert _inside(fig, legend)  # one panel column is narrow: the legend wraps instead of being cut


def test_a_legend_that_fits_in_one_row_takes_one_row_and_a_wide_one_wraps():
    for width, rows in ((8.0, 1), (1.5, 3)):
        fig = Figure(figsize=(width, 3), layout="constrained")
        ax = fig.add_subplot()
        handles = [ax.plot([0, 1], [i, i])[0] for i in range(3)]
        fit_legend(fig, handles, ["first", "second", "third"])
        (legend,) = fig.legends
        fig.draw_without_rendering()
        assert len({round(t.get_window_extent().y0) for t in legend.get_texts()}) == rows, width
        assert _inside(fig, legend)


def _scene(rng, n=3000):
    """Lidar inside the detection range (|y| <= 25.6 m), radar returns reaching +-50 m sideways."""
    lidar = np.c_[rng.uniform(0.0, 51.2, n), rng.uniform(-25.6, 25.6, n), rng.normal(-1.0, 0.5, n)]
    radar = np.c_[rng.uniform(0.0, 60.0, 80), rng.uniform(-50.0, 50.0, 80), np.zeros(80)]
    return lidar, radar


def test_fig2_views_the_lidar_and_keeps_its_colour_bar_label_and_title_inside():
    lidar, radar = _scene(np.random.default_rng(0))
    cells = {("voxel", 1): np.arange(len(lidar)), ("voxel", 4): np.arange(0, len(lidar), 4)}
    fig = fig_thinout.thinout_figure(lidar, radar, cells, title="generated mini-VoD (seed 1), frame 00008: lidar "
                                     "thinned per strategy (radar in grey; lidar frame)")
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    for ax in panels:
        left, right = ax.get_xlim()  # y is drawn leftwards: (y_hi, y_lo)
        assert 25.6 <= left <= 27.0 and -27.0 <= right <= -25.6  # the lidar's extent, not the radar's +-50 m
    colour_bar = next(ax for ax in fig.axes if ax.get_label() == "<colorbar>")
    assert _inside(fig, colour_bar.xaxis.label) and _inside(fig, fig._suptitle)
    title_bottom = fig._suptitle.get_window_extent().y0
    assert all(ax.title.get_window_extent().y1 <= title_bottom for ax in panels)  # a wrapped title overlaps nothing


def test_example_frame_has_both_colour_bars_and_no_blank_band(tmp_path):
    lidar, radar = _scene(np.random.default_rng(1))
    boxes = np.array([[20.0, 2.0, -1.0, 4.0, 1.8, 1.5, 0.1], [12.0, -4.0, -1.0, 0.8, 0.6, 1.7, 0.0]])
    view = {"radar_velocity": np.linspace(-5, 5, len(radar)), "fov_deg": 60.0,
            "title": "generated mini-VoD (seed 1), frame 00008 (radar frame; 2 labels, 80 radar points over 5 scans)"}
    fig = fig_frame.frame_figure(lidar, radar, boxes, ["Car", "Pedestrian"], **view)
    labels = sorted(ax.get_ylabel() for ax in fig.axes if ax.get_label() == "<colorbar>")
    assert labels == ["lidar height z [m]", "radar radial velocity $v_r$, ego-motion compensated [m/s]"]
    fig_frame.render_frame(lidar, radar, boxes, ["Car", "Pedestrian"], tmp_path / "frame.png", **view)
    image = imread(tmp_path / "frame.png")[..., :3]
    blank_rows = np.flatnonzero(~(image.min(axis=(1, 2)) > 0.99))  # rows with anything drawn
    assert blank_rows[0] < 0.03 * len(image) and blank_rows[-1] > 0.97 * len(image)  # cropped to the drawing


def _legend_colours(legend) -> dict[str, tuple]:
    return {t.get_text(): to_rgba(h.get_color() if hasattr(h, "get_color") else h.get_facecolor())
            for t, h in zip(legend.get_texts(), legend.legend_handles, strict=True)}


def test_the_qualitative_legend_lists_the_classes_drawn_only():
    lidar, radar = _scene(np.random.default_rng(2))
    panel = {"radar": radar, "gt": np.array([[10.0, 0.0, -0.5, 4.0, 1.8, 1.5, 0.0]]), "gt_names": ["Car"],
             "boxes": np.array([[20.0, 0.0, -0.5, 0.8, 0.6, 1.7, 0.0]]), "names": ["Pedestrian"]}
    legend = fig_qualitative.detections_figure([[panel]], ["frame 00008"], ["R"]).legends[0]
    assert [t.get_text() for t in legend.get_texts()] == ["ground truth (filled)", "detection (outline)", "Car",
                                                           "Pedestrian"]


def test_every_figure_colours_a_class_alike_and_the_qualitative_titles_are_typeset():
    lidar, radar = _scene(np.random.default_rng(2))
    frame = fig_frame.frame_figure(lidar, radar, np.zeros((0, 7)), [])
    names = [notation(["R"], "sstm", "mathtext"),
             notation(["RL-f1", "RL-voxel-f2", "RL-voxel-f4", "R"], "mstm", "mathtext")]
    assert names == ["R$^{\\mathrm{SSTM}}$", "RL$^{\\mathrm{MSTM}}_{\\mathrm{1–1/4\\ /\\ vox}}$ → R"]
    three = np.array([[10.0 * k, 0.0, -0.5, 2.0, 1.0, 1.5, 0.0] for k in (1, 2, 3)])
    panel = {"radar": radar, "gt": three, "gt_names": ["Car", "Pedestrian", "Cyclist"], "boxes": np.zeros((0, 7)),
             "names": []}
    qualitative = fig_qualitative.detections_figure([[panel, panel]], ["frame 00008"], names)
    qualitative.draw_without_rendering()  # mathtext parses
    assert [ax.get_title() for ax in qualitative.axes] == names
    in_frame, in_qualitative = _legend_colours(frame.axes[0].get_legend()), _legend_colours(qualitative.legends[0])
    for cls, colour in CLASS_COLOURS.items():
        assert in_frame[cls] == in_qualitative[cls] == to_rgba(colour)
    assert CLASS_COLOURS == {"Car": "tab:blue", "Pedestrian": "tab:green", "Cyclist": "tab:red"}  # the paper's


def test_a_figure_names_its_data_and_frame(tmp_path):
    (tmp_path / "synth").mkdir()
    (tmp_path / "synth/synth.json").write_text(json.dumps({"generator": "lerojd.data.synth", "seed": 3}))
    (tmp_path / "vod").mkdir()
    assert dataset_name(tmp_path / "synth") == "generated mini-VoD (seed 3)"
    (tmp_path / "synth/synth.json").write_text(json.dumps({"generator": "lerojd.data.synth", "seed": 0}))
    assert dataset_name(tmp_path / "synth") == "generated mini-VoD (seed 0)"
    assert dataset_name(tmp_path / "vod") == "View-of-Delft"
    test = tmp_path / "test.txt"
    test.write_text("00007\n00003\n")
    assert chosen_frame(None, test) == "00007" and chosen_frame("00042", test) == "00042"
    with pytest.raises(LerojdError, match="no frame given"):
        chosen_frame(None, None)


def test_first_names_the_default_frame(tmp_path):
    from lerojd.report.figures import chosen_frame

    (tmp_path / "test.txt").write_text("00007\n00003\n")
    assert chosen_frame("first", tmp_path / "test.txt") == chosen_frame(None, tmp_path / "test.txt") == "00007"
    assert chosen_frame("00003", tmp_path / "test.txt") == "00003"
