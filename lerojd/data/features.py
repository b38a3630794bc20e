"""The one point-feature layout shared by every modality (docs/conventions.md, section 2).

Columns: x y z rcs v_r v_r_comp time intensity is_radar. Lidar points carry zeros in the radar
columns and radar points a zero intensity; `is_radar` is an explicit flag, never inferred from zero
columns (the release inferred it and inserted current-scan radar points twice).
"""

from __future__ import annotations

import numpy as np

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
