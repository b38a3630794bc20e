"""Detector output -> KITTI prediction labels (camera frame, 2D box, score) and label folders on disk.

The VoD protocol ignores every detection whose 2D box is lower than 40 px, so a prediction needs a
realistic image box (docs/evaluation.md, sections 1 and 2): the 8 corners of the 3D box
projected through P2, their min / max, clipped to the image as OpenPCDet does ([0, W-1] x [0, H-1]).
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np

from lerojd.data.boxes import box_corners, radar_boxes_to_camera
from lerojd.data.calib import IMAGE_SIZE, FrameCalib, project_to_image, transform_points
from lerojd.data.vod import DETECTION_CLASSES, Labels, format_labels, read_labels
from lerojd.errors import DataError
from lerojd.io import write_folder_manifest, write_text

FRAME_FILE = re.compile(r"^\d{5}\.txt$")  # the devkit's frame file names


def project_boxes_2d(boxes: np.ndarray, T_cam_sensor: np.ndarray, P2: np.ndarray,
                     image_size: tuple[int, int] = IMAGE_SIZE) -> np.ndarray:
    """Image boxes (K, 4) left top right bottom px of sensor-frame boxes (K, 7), clipped to the image.

    Corners behind the camera are left out; a box with none in front gets an empty box at 0.
    """
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
    if len(boxes) == 0:
        return np.zeros((0, 4))
    corners = transform_points(T_cam_sensor, box_corners(boxes).reshape(-1, 3))
    uv, depth = project_to_image(corners, P2)
    uv, front = uv.reshape(-1, 8, 2), (depth > 0).reshape(-1, 8)
    lo = np.where(front[..., None], uv, np.inf).min(axis=1)
    hi = np.where(front[..., None], uv, -np.inf).max(axis=1)
    width, height = image_size
    limit = np.array([width - 1, height - 1], dtype=np.float64)
    lo, hi = np.clip(lo, 0, limit), np.clip(hi, 0, limit)
    none = ~front.any(axis=1)
    lo[none], hi[none] = 0.0, 0.0
    return np.column_stack([lo, hi])


def detections_to_labels(boxes: np.ndarray, scores: np.ndarray, class_ids: np.ndarray,
                         calib: FrameCalib) -> Labels:
    """Radar-frame detections -> KITTI camera-frame prediction Labels of one frame.

    boxes (K, 7) float (x, y, z, l, w, h, yaw) in the radar frame; scores (K,); class_ids (K,) int
    in 0..2 (Car, Pedestrian, Cyclist). alpha = ry - atan2(x, z), wrapped to [-pi, pi); 2D box from
    `project_boxes_2d`; truncated and occluded 0; the score goes to the 16th column.
    """
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
    scores = np.asarray(scores, dtype=np.float64).reshape(-1)
    class_ids = np.asarray(class_ids).reshape(-1)
    if not len(boxes) == len(scores) == len(class_ids):
        raise ValueError(f"boxes, scores, class_ids disagree in length: {len(boxes)}, {len(scores)}, "
                         f"{len(class_ids)}")
    if len(class_ids) and (class_ids.min() < 0 or class_ids.max() >= len(DETECTION_CLASSES)):
        raise ValueError(f"class ids must lie in 0..{len(DETECTION_CLASSES) - 1}, got {np.unique(class_ids)}")
    loc, dims_hwl, ry = radar_boxes_to_camera(boxes, calib)
    alpha = ry - np.arctan2(loc[:, 0], loc[:, 2])
    alpha = (alpha + np.pi) % (2 * np.pi) - np.pi
    k = len(boxes)
    return Labels(
        name=np.array([DETECTION_CLASSES[int(c)] for c in class_ids], dtype=object),
        truncated=np.zeros(k), occluded=np.zeros(k, dtype=np.int64), alpha=alpha,
        bbox=project_boxes_2d(boxes, calib.T_cam_radar, calib.P2), dims_hwl=dims_hwl, loc=loc, ry=ry,
        score=scores,
    )


def write_prediction_file(path: str | Path, labels: Labels) -> None:
    """Write one frame's predictions (16 columns, the score last), atomically; empty file if none."""
    score = np.asarray(labels.score, dtype=np.float64)
    if len(labels) and not np.all(np.isfinite(score)):
        raise DataError(f"{path}: every prediction needs a finite score")
    write_text(path, format_labels(labels, with_score=True))


def write_prediction_folder(out_dir: str | Path, frames, labels: dict[str, Labels]) -> None:
    """One prediction file per frame (empty when nothing was detected) and the folder's manifest, which
    `lerojd evaluate` checks the files against; `out_dir` appears whole or not at all."""
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        for frame in frames:
            write_prediction_file(tmp / f"{frame}.txt", labels[frame])
        write_folder_manifest(tmp)
        if out_dir.exists():
            shutil.rmtree(out_dir)
        os.replace(tmp, out_dir)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)


def frame_files(folder: str | Path) -> dict[str, Path]:
    """Frame id -> path of the `<5 digits>.txt` files of a label folder (others are not frames)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise DataError(f"{folder}: label folder is missing")
    return {p.stem: p for p in sorted(folder.iterdir()) if FRAME_FILE.match(p.name) and p.is_file()}


def read_prediction_file(path: str | Path) -> Labels:
    """One prediction file: KITTI lines with the 16th column (score); errors name the file and line."""
    path = Path(path)
    labels = read_labels(path)
    missing = ~np.isfinite(labels.score)
    if missing.any():
        text = path.read_text()
        row = int(np.nonzero(missing)[0][0])
        lineno = [n for n, line in enumerate(text.splitlines(), start=1) if line.split()][row]
        raise DataError(f"{path}:{lineno}: a prediction needs 16 fields (the score last), got 15")
    return labels


def read_prediction_dir(folder: str | Path, frames=None) -> dict[str, Labels]:
    """Frame id -> predictions of every frame file in `folder` (or of `frames` that have one)."""
    files = frame_files(folder)
    wanted = files if frames is None else {f: files[f] for f in frames if f in files}
    return {frame: read_prediction_file(path) for frame, path in wanted.items()}
