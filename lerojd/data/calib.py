"""KITTI-format calibration files of VoD and the transforms between lidar, radar and camera frames.

VoD ships one calib file per sensor and frame: `lidar/training/calib/<frame>.txt` maps lidar -> camera
and `radar*/training/calib/<frame>.txt` maps radar -> camera (`Tr_velo_to_cam` in both). The camera
intrinsics P2 are the same in both. All transforms here are 4x4 homogeneous matrices `T_dst_src`
that map points of frame `src` into frame `dst` (column vectors: p_dst = T_dst_src @ p_src).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lerojd.errors import DataError

IMAGE_SIZE = (1936, 1216)  # VoD camera image (width, height) in pixels
_KEYS_3X4 = ("P0", "P1", "P2", "P3", "Tr_velo_to_cam", "Tr_imu_to_velo")


@dataclass(frozen=True)
class SensorCalib:
    """One calib file: camera projection P2 (3x4), rectification R0 (3x3), sensor -> camera (4x4)."""

    P2: np.ndarray
    R0: np.ndarray
    Tr_velo_to_cam: np.ndarray

    @property
    def T_cam_sensor(self) -> np.ndarray:
        """Sensor -> rectified camera frame, 4x4 (R0_rect applied after Tr_velo_to_cam, as KITTI does)."""
        R0 = np.eye(4)
        R0[:3, :3] = self.R0
        return R0 @ self.Tr_velo_to_cam


@dataclass(frozen=True)
class FrameCalib:
    """Both calib files of one frame and the derived lidar <-> radar <-> camera transforms."""

    lidar: SensorCalib
    radar: SensorCalib

    @property
    def P2(self) -> np.ndarray:
        return self.radar.P2

    @property
    def T_cam_lidar(self) -> np.ndarray:
        return self.lidar.T_cam_sensor

    @property
    def T_cam_radar(self) -> np.ndarray:
        return self.radar.T_cam_sensor

    @property
    def T_radar_cam(self) -> np.ndarray:
        return np.linalg.inv(self.T_cam_radar)

    @property
    def T_radar_lidar(self) -> np.ndarray:
        # lidar -> camera -> radar, as the devkit composes t_lidar_radar (docs/vod.md, section 3)
        return self.T_radar_cam @ self.T_cam_lidar

    @property
    def T_lidar_radar(self) -> np.ndarray:
        return np.linalg.inv(self.T_radar_lidar)


def transform_points(T: np.ndarray, xyz: np.ndarray) -> np.ndarray:
    """Apply a 4x4 transform to (N, 3) points; returns (N, 3) in the input's float dtype."""
    xyz = np.asarray(xyz)
    out = xyz.astype(np.float64) @ T[:3, :3].T + T[:3, 3]
    return out.astype(xyz.dtype if np.issubdtype(xyz.dtype, np.floating) else np.float64)


def project_to_image(xyz_cam: np.ndarray, P2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Project (N, 3) camera-frame points with P2; returns pixel coordinates (N, 2) and depth (N,)."""
    xyz_cam = np.asarray(xyz_cam, dtype=np.float64)
    uvw = xyz_cam @ P2[:3, :3].T + P2[:3, 3]
    depth = uvw[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = uvw[:, :2] / depth[:, None]
    return uv, depth


def fov_mask(xyz_sensor: np.ndarray, T_cam_sensor: np.ndarray, P2: np.ndarray,
             image_size: tuple[int, int] = IMAGE_SIZE) -> np.ndarray:
    """Bool (N,): points in front of the camera whose projection falls inside the image."""
    uv, depth = project_to_image(transform_points(T_cam_sensor, xyz_sensor), P2)
    width, height = image_size
    with np.errstate(invalid="ignore"):
        return (depth > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < width) & (uv[:, 1] >= 0) & (uv[:, 1] < height)


def read_calib(path: str | Path) -> SensorCalib:
    """Read one KITTI calib file; a missing file or key, or a wrong value count, names the file and line."""
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: calibration file is missing")
    values: dict[str, np.ndarray] = {}
    for lineno, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip():
            continue
        key, sep, rest = line.partition(":")
        if not sep:
            raise DataError(f"{path}:{lineno}: expected 'key: values', got {line!r}")
        try:
            numbers = np.array([float(v) for v in rest.split()], dtype=np.float64)
        except ValueError as err:
            raise DataError(f"{path}:{lineno}: non-numeric value in {key!r} ({err})") from None
        expected = 9 if key == "R0_rect" else 12 if key in _KEYS_3X4 else None
        if expected is not None and numbers.size not in (0, expected):
            raise DataError(f"{path}:{lineno}: {key} has {numbers.size} values, expected {expected}")
        values[key.strip()] = numbers
    for key in ("P2", "R0_rect", "Tr_velo_to_cam"):
        if values.get(key) is None or values[key].size == 0:
            raise DataError(f"{path}: calibration key {key!r} is missing or empty")
    Tr = np.eye(4)
    Tr[:3, :] = values["Tr_velo_to_cam"].reshape(3, 4)
    return SensorCalib(P2=values["P2"].reshape(3, 4), R0=values["R0_rect"].reshape(3, 3), Tr_velo_to_cam=Tr)


def format_calib(calib: SensorCalib) -> str:
    """The KITTI text of a calib file (P0..P3 all set to P2, empty Tr_imu_to_velo, as VoD writes it)."""

    def row(key: str, m: np.ndarray) -> str:
        return f"{key}: " + " ".join(f"{v:.12e}" for v in np.asarray(m).ravel())

    lines = [row(f"P{i}", calib.P2) for i in range(4)]
    lines += [row("R0_rect", calib.R0), row("Tr_velo_to_cam", calib.Tr_velo_to_cam[:3, :]), "Tr_imu_to_velo:"]
    return "\n".join(lines) + "\n"
