"""The View-of-Delft layout on disk: point clouds, KITTI labels, calib, poses and image sets.

Layout under a VoD root (docs/vod.md, section 1):

    <root>/lidar/        ImageSets/{train,val}.txt  training/{velodyne,calib,label_2,pose}/<frame>.*
    <root>/radar/        ImageSets/  training/{velodyne,calib,label_2}   single radar scan
    <root>/radar_5frames/ImageSets/  training/{velodyne,calib,label_2}   5 scans accumulated

Lidar `.bin`: float32 N x 4 (x y z reflectance, lidar frame). Radar `.bin`: float32 N x 7
(x y z RCS v_r v_r_compensated time, radar frame; time 0 = current scan, -1 ... -4 older scans).
Frame ids are 5-digit strings ("00042").
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lerojd.data.calib import FrameCalib, read_calib
from lerojd.errors import DataError

LIDAR_COLUMNS = ("x", "y", "z", "reflectance")
RADAR_COLUMNS = ("x", "y", "z", "rcs", "v_r", "v_r_compensated", "time")
RADAR_DIRS = {1: "radar", 5: "radar_5frames"}  # radar scans accumulated -> folder name

# The 13 class names written in VoD's label files; only the first three are evaluated.
VOD_CLASSES = (
    "Car", "Pedestrian", "Cyclist", "rider", "bicycle", "bicycle_rack", "human_depiction",
    "moped_scooter", "motor", "truck", "ride_other", "vehicle_other", "ride_uncertain",
)
DETECTION_CLASSES = ("Car", "Pedestrian", "Cyclist")


# The parts of a VoD root that the workflow reads (docs/vod.md, section 1).
REQUIRED_PARTS = (
    "lidar/ImageSets/train.txt", "lidar/ImageSets/val.txt", "lidar/training/velodyne", "lidar/training/calib",
    "lidar/training/label_2", "lidar/training/pose", "radar/training/velodyne", "radar/training/calib",
    "radar_5frames/training/velodyne", "radar_5frames/training/calib",
)


def missing_parts(root: str | Path) -> list[str]:
    """The parts of REQUIRED_PARTS that `root` lacks."""
    root = Path(root)
    return [part for part in REQUIRED_PARTS if not (root / part).exists()]


def check_layout(root: str | Path) -> None:
    """DataError naming every missing part of the VoD layout under `root`."""
    if not Path(root).is_dir():
        raise DataError(f"{root}: no such folder (expected a View-of-Delft root, view_of_delft_PUBLIC; "
                        "environment.md)")
    missing = missing_parts(root)
    if missing:
        raise DataError(f"{root}: not a View-of-Delft root, missing: {', '.join(missing)} "
                        "(expected the view_of_delft_PUBLIC layout, see environment.md)")


def frame_id(index: int) -> str:
    """The 5-digit frame id VoD uses in file names."""
    return f"{index:05d}"


@dataclass(frozen=True)
class VodLayout:
    """Paths inside one VoD root; `radar_scans` picks `radar/` (1) or `radar_5frames/` (5)."""

    root: Path
    radar_scans: int = 5

    def __post_init__(self):
        object.__setattr__(self, "root", Path(self.root))
        if self.radar_scans not in RADAR_DIRS:
            raise DataError(f"radar_scans must be one of {sorted(RADAR_DIRS)}, got {self.radar_scans}")

    def _training(self, sensor: str) -> Path:
        return self.root / sensor / "training"

    @property
    def radar_dir(self) -> str:
        return RADAR_DIRS[self.radar_scans]

    def lidar_bin(self, frame: str) -> Path:
        return self._training("lidar") / "velodyne" / f"{frame}.bin"

    def radar_bin(self, frame: str, scans: int | None = None) -> Path:
        return self._training(RADAR_DIRS[scans or self.radar_scans]) / "velodyne" / f"{frame}.bin"

    def lidar_calib(self, frame: str) -> Path:
        return self._training("lidar") / "calib" / f"{frame}.txt"

    def radar_calib(self, frame: str, scans: int | None = None) -> Path:
        return self._training(RADAR_DIRS[scans or self.radar_scans]) / "calib" / f"{frame}.txt"

    def label(self, frame: str) -> Path:
        return self._training("lidar") / "label_2" / f"{frame}.txt"

    def pose(self, frame: str) -> Path:
        return self._training("lidar") / "pose" / f"{frame}.json"

    def image_set(self, name: str, sensor: str = "lidar") -> Path:
        return self.root / sensor / "ImageSets" / f"{name}.txt"

    def calib(self, frame: str) -> FrameCalib:
        lidar, radar = read_calib(self.lidar_calib(frame)), read_calib(self.radar_calib(frame))
        return FrameCalib(lidar=lidar, radar=radar)


# ----------------------------------------------------------------------------------------------- points


def read_points(path: str | Path, columns: int) -> np.ndarray:
    """Read a float32 `.bin` of `columns` columns; truncated files and NaN/inf values are errors."""
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: point cloud file is missing")
    raw = np.fromfile(path, dtype="<f4")
    if raw.size % columns:
        raise DataError(
            f"{path}: {path.stat().st_size} bytes is not a whole number of {columns}-column float32 rows "
            f"(truncated or not a {columns}-column cloud)"
        )
    points = raw.reshape(-1, columns)
    bad = ~np.isfinite(points)
    if bad.any():
        row = int(np.nonzero(bad.any(axis=1))[0][0])
        raise DataError(f"{path}: non-finite value (NaN or inf) in point {row} of {len(points)}")
    return points


def read_lidar(path: str | Path) -> np.ndarray:
    """Lidar cloud, float32 (N, 4): x y z reflectance in the lidar frame."""
    return read_points(path, len(LIDAR_COLUMNS))


def read_radar(path: str | Path) -> np.ndarray:
    """Radar cloud, float32 (N, 7): x y z RCS v_r v_r_compensated time in the radar frame."""
    return read_points(path, len(RADAR_COLUMNS))


def write_points(path: str | Path, points: np.ndarray) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # Python's write, not ndarray.tofile: tofile reports a full disk without its errno ("N requested and M written")
    with open(path, "wb") as fh:
        fh.write(np.ascontiguousarray(points, dtype="<f4").data)


# ----------------------------------------------------------------------------------------------- labels


@dataclass
class Labels:
    """KITTI label rows of one frame, camera frame, as arrays (N rows).

    dims_hwl: (N, 3) height, width, length in m (the file's order); loc: (N, 3) bottom centre in m;
    ry: (N,) rotation about camera y in rad; bbox: (N, 4) left top right bottom in px;
    score: (N,) the 16th column (1 in VoD ground truth, the confidence in predictions), NaN if absent.
    """

    name: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=object))
    truncated: np.ndarray = field(default_factory=lambda: np.zeros(0))
    occluded: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    alpha: np.ndarray = field(default_factory=lambda: np.zeros(0))
    bbox: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    dims_hwl: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    loc: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    ry: np.ndarray = field(default_factory=lambda: np.zeros(0))
    score: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __len__(self) -> int:
        return len(self.name)

    def select(self, mask: np.ndarray) -> Labels:
        return Labels(**{k: v[mask] for k, v in self.__dict__.items()})


def parse_labels(text: str, source: str = "<labels>") -> Labels:
    """Parse KITTI label text: 15 fields, or 16 with a score; errors name `source` and the line.

    Well-formed text (all lines the same width, numeric, finite, positive sizes) is converted in one numpy
    call; anything else is read line by line, which finds and names the first bad line.
    """
    split = [line.split() for line in text.splitlines()]
    rows = [r for r in split if r]
    if not rows:
        return Labels()
    width = len(rows[0])
    if width in (15, 16) and all(len(r) == width for r in rows):
        try:
            values = np.array([r[1:] for r in rows], dtype=np.float64)
        except ValueError:
            values = None
        if values is not None and np.isfinite(values).all() and (values[:, 7:10] > 0).all():
            if width == 15:
                values = np.column_stack([values, np.full(len(rows), np.nan)])
            return _labels_from_rows(np.array([r[0] for r in rows], dtype=object), values)
    return _parse_labels_by_line(text, source)


def _parse_labels_by_line(text: str, source: str) -> Labels:
    rows = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        fields = line.split()
        if not fields:
            continue
        if len(fields) not in (15, 16):
            raise DataError(f"{source}:{lineno}: expected 15 or 16 fields, got {len(fields)}: {line!r}")
        try:
            numbers = [float(v) for v in fields[1:]]
        except ValueError as err:
            raise DataError(f"{source}:{lineno}: non-numeric field ({err}): {line!r}") from None
        if not np.all(np.isfinite(numbers)):
            raise DataError(f"{source}:{lineno}: non-finite field: {line!r}")
        if min(numbers[7:10]) <= 0:
            raise DataError(f"{source}:{lineno}: box size h w l must be positive, got {numbers[7:10]}")
        rows.append((fields[0], numbers + [np.nan] * (15 - len(numbers))))
    if not rows:
        return Labels()
    names = np.array([name for name, _ in rows], dtype=object)
    return _labels_from_rows(names, np.array([v for _, v in rows], dtype=np.float64))


def _labels_from_rows(names: np.ndarray, values: np.ndarray) -> Labels:
    """(N,) class names and (N, 15) numeric fields (the 16th column of the file last, NaN if absent)."""
    return Labels(
        name=names, truncated=values[:, 0], occluded=values[:, 1].astype(np.int64), alpha=values[:, 2],
        bbox=values[:, 3:7], dims_hwl=values[:, 7:10], loc=values[:, 10:13], ry=values[:, 13],
        score=values[:, 14],
    )


def read_labels(path: str | Path) -> Labels:
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: label file is missing")
    return parse_labels(path.read_text(), source=str(path))


def format_labels(labels: Labels, with_score: bool = True) -> str:
    """KITTI label text; the 16th column (score) is written when `with_score` and present."""
    lines = []
    for i in range(len(labels)):
        fields = [
            str(labels.name[i]), f"{labels.truncated[i]:.2f}", str(int(labels.occluded[i])),
            f"{labels.alpha[i]:.4f}", *(f"{v:.2f}" for v in labels.bbox[i]),
            *(f"{v:.4f}" for v in labels.dims_hwl[i]), *(f"{v:.4f}" for v in labels.loc[i]),
            f"{labels.ry[i]:.4f}",
        ]
        if with_score and np.isfinite(labels.score[i]):
            fields.append(f"{labels.score[i]:.6f}")
        lines.append(" ".join(fields))
    return "".join(line + "\n" for line in lines)


def write_labels(path: str | Path, labels: Labels, with_score: bool = True) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(format_labels(labels, with_score))


# ----------------------------------------------------------------------------------------------- poses, sets


POSE_KEYS = ("odomToCamera", "mapToCamera", "UTMToCamera")  # one JSON object a line, in this order


def read_pose(path: str | Path) -> dict[str, np.ndarray]:
    """A VoD pose file: one JSON object a line, each {name: 16 numbers} of a 4x4 transform (docs/vod.md, section
    5). `odomToCamera` maps camera coordinates into the odometry frame (the devkit's t_odom_camera): its
    translation is the camera's position. Returns {name: (4, 4) float64}; errors name the file and line."""
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: pose file is missing")
    transforms: dict[str, np.ndarray] = {}
    for lineno, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip():
            continue
        try:
            entry = json.loads(line)
            items = entry.items()
            parsed = {key: np.asarray(value, dtype=np.float64).reshape(4, 4) for key, value in items}
        except (json.JSONDecodeError, ValueError, TypeError, AttributeError) as err:
            raise DataError(f"{path}:{lineno}: not a JSON object of 4x4 transforms ({err})") from None
        for key, matrix in parsed.items():
            if key in transforms:
                raise DataError(f"{path}:{lineno}: transform {key!r} is given twice")
            if not np.isfinite(matrix).all():
                raise DataError(f"{path}:{lineno}: transform {key!r} has a non-finite value")
            transforms[key] = matrix
    return transforms


def write_pose(path: str | Path, transforms: dict[str, np.ndarray]) -> None:
    """Write transforms as VoD does: one JSON object a line, VoD's keys first in VoD's order."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    order = [k for k in POSE_KEYS if k in transforms] + [k for k in transforms if k not in POSE_KEYS]
    path.write_text("".join(json.dumps({k: np.asarray(transforms[k]).ravel().tolist()}) + "\n" for k in order))


def camera_position(pose: dict[str, np.ndarray], path: str | Path) -> np.ndarray:
    """The camera's position (3,) in the odometry frame: the translation of `odomToCamera` (camera -> odom)."""
    if "odomToCamera" not in pose:
        raise DataError(f"{path}: no 'odomToCamera' transform")
    return pose["odomToCamera"][:3, 3].copy()


def read_frame_ids(path: str | Path) -> list[str]:
    """An image set file: one frame id per line; ids that are not 5-digit numbers are errors."""
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: image set file is missing")
    ids = []
    for lineno, line in enumerate(path.read_text().splitlines(), start=1):
        token = line.strip()
        if not token:
            continue
        if not (token.isdigit() and len(token) == 5):
            raise DataError(f"{path}:{lineno}: expected a 5-digit frame id, got {token!r}")
        ids.append(token)
    return ids


def write_frame_ids(path: str | Path, ids: list[str]) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(f"{i}\n" for i in ids))
