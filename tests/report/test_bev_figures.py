"""The BEV figures seen from above as the paper draws them (lerojd/report/fig_frame.py, fig_qualitative.py):
x forward is up and y left is left; ground truth in orange. Checked on the rendered pixels."""

from __future__ import annotations

import numpy as np
from matplotlib.image import imread

from lerojd.report.fig_frame import render_frame
from lerojd.report.fig_qualitative import render_detections
from lerojd.report.figures import CLASS_COLOURS


def columns_rows(mask: np.ndarray) -> tuple[float, float]:
    rows, cols = np.nonzero(mask)
    assert len(rows) > 3, "the marker is not in the image"
    return float(cols.mean()), float(rows.mean())


def frame_image(tmp_path, radar_xy, name) -> np.ndarray:
    radar = np.array([[*radar_xy, 0.0]])
    render_frame(np.zeros((0, 3)), radar, np.zeros((0, 7)), [], tmp_path / f"{name}.png", extent=(0, 50, -30, 30))
    return imread(tmp_path / f"{name}.png")[..., :3]


def test_render_frame_puts_left_on_the_left_and_forward_up(tmp_path):
    far_left, near_right = frame_image(tmp_path, (45.0, 20.0), "a"), frame_image(tmp_path, (5.0, -20.0), "b")
    col_a, row_a = columns_rows((near_right - far_left).sum(axis=2) > 1.0)  # only the first has a marker there
    col_b, row_b = columns_rows((far_left - near_right).sum(axis=2) > 1.0)
    assert col_a < col_b and row_a < row_b


def qualitative_image(tmp_path, name, radar_xy=None, gt=None, gt_names=None) -> np.ndarray:
    radar = np.zeros((0, 3)) if radar_xy is None else np.array([[*radar_xy, 0.0]])
    gt = np.zeros((0, 7)) if gt is None else np.asarray(gt, dtype=float)
    panel = {"radar": radar, "gt": gt, "gt_names": gt_names or ["Car"] * len(gt), "boxes": np.zeros((0, 7)),
             "names": []}
    render_detections([[panel]], ["frame 00001"], ["R^SSTM"], tmp_path / f"{name}.png", tmp_path / f"{name}.pdf")
    return imread(tmp_path / f"{name}.png")[..., :3]


def test_qualitative_panels_put_left_on_the_left_and_forward_up(tmp_path):
    far_left = qualitative_image(tmp_path, "a", (45.0, 20.0))
    near_right = qualitative_image(tmp_path, "b", (5.0, -20.0))
    col_a, row_a = columns_rows((far_left - near_right).sum(axis=2) > 1.0)  # radar points: white on dark grey
    col_b, row_b = columns_rows((near_right - far_left).sum(axis=2) > 1.0)
    assert col_a < col_b and row_a < row_b


def test_ground_truth_is_filled_in_its_class_colour(tmp_path):
    from matplotlib.colors import to_rgb

    box = [[25.0, 0.0, -0.5, 8.0, 6.0, 1.5, 0.3]]
    images = {cls: qualitative_image(tmp_path, cls, gt=box, gt_names=[cls]) for cls in ("Car", "Pedestrian")}
    without = qualitative_image(tmp_path, "none")
    for cls, image in images.items():
        # the fill: 45 % of the class colour over the panel's dark grey (0.1)
        fill = 0.45 * np.array(to_rgb(CLASS_COLOURS[cls])) + 0.55 * 0.1
        count = [int((np.abs(img - fill).sum(axis=2) < 0.08).sum()) for img in (without, image)]
        assert count[1] > count[0] + 200, cls
        other = "Pedestrian" if cls == "Car" else "Car"
        assert int((np.abs(images[other] - fill).sum(axis=2) < 0.08).sum()) < count[1] / 4, cls
