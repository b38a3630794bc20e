"""The one point-feature layout shared by every modality (docs/conventions.md, section 2).

Columns: x y z rcs v_r v_r_comp time intensity is_radar. Lidar points carry zeros in the radar
columns and radar points a zero intensity; `is_radar` is an explicit flag, never inferred from zero
columns (the release inferred it and inserted current-scan radar points twice).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lerojd.errors import ConfigError

MODALITIES = ("L", "RL", "R")  # the clouds a model is trained on: lidar only, radar + lidar, radar only
FEATURES = ("x", "y", "z", "rcs", "v_r", "v_r_comp", "time", "intensity", "is_radar")
COLUMN = {name: i for i, name in enumerate(FEATURES)}


def lidar_features(xyz: np.ndarray, intensity: np.ndarray) -> np.ndarray:
    """Lidar points (already in the common radar frame) -> (N, 9) float32 in the shared layout."""
    out = np.zeros((len(xyz), len(FEATURES)), dtype=np.float32)
    out[:, 0:3] = xyz
    out[:, COLUMN["intensity"]] = intensity
    return out


def radar_features(radar: np.ndarray) -> np.ndarray:
    """Radar rows (N, 7: x y z rcs v_r v_r_comp time, radar frame) -> (N, 9) float32, is_radar = 1."""
    out = np.zeros((len(radar), len(FEATURES)), dtype=np.float32)
    out[:, 0:7] = radar
    out[:, COLUMN["is_radar"]] = 1.0
    return out


@dataclass(frozen=True)
class AssemblyConfig:
    """How a frame's point cloud is put together from the files on disk."""

    radar_scans: int = 5  # radar scans accumulated: 5 (`radar_5frames`, paper Sec. 4.1) or 1 (`radar`)
    fov_only: bool = True  # keep only points that project into the camera image (release: True)


def modality_sensors(modality: str) -> tuple[bool, bool]:
    """(uses lidar, uses radar) of a modality; an unknown name is a ConfigError."""
    if modality not in MODALITIES:
        raise ConfigError(f"unknown modality {modality!r}; expected one of {', '.join(MODALITIES)}")
    return "L" in modality, "R" in modality
