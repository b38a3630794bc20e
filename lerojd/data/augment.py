"""Training-time augmentation: random flip about the x axis and global scaling, as pure functions.

The VoD PointPillars configuration keeps only these two of OpenPCDet's augmentations (gt-sampling and
world rotation disabled; docs/pointpillars.md, section 5). Drawing and applying are
separate on purpose: `draw` turns a generator into an `AugParams` record, `apply` maps any cloud and
box set with it. A knowledge-distillation teacher can then be shown the very same flip and scale as its
student (the release fed its teacher un-augmented points: docs/deviations.md, section 1.4).

Points use the common 9-column layout (lerojd/data/features.py), radar frame; boxes are (N, 7)
(x, y, z, l, w, h, yaw), metres and radians, radar frame (x forward, y left, z up).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class AugmentConfig:
    """What `draw` samples from (OpenPCDet's random_world_flip / random_world_scaling)."""

    flip_prob: float = 0.5  # probability of mirroring the scene across the x axis (y -> -y); VoD: 0.5
    scale_min: float = 0.95  # lower bound of the uniform global scale factor; VoD: 0.95
    scale_max: float = 1.05  # upper bound of the uniform global scale factor; VoD: 1.05
    shuffle_points: bool = True  # shuffle point order (which points fill a full pillar); OpenPCDet: True

    def __post_init__(self):
        if not 0.0 <= self.flip_prob <= 1.0:
            raise ValueError(f"flip_prob must lie in [0, 1], got {self.flip_prob}")
        if not 0.0 < self.scale_min <= self.scale_max:
            raise ValueError(f"need 0 < scale_min <= scale_max, got {self.scale_min}, {self.scale_max}")


@dataclass(frozen=True)
class AugParams:
    """One draw: whether to flip (y -> -y, yaw -> -yaw), then the scale factor about the sensor origin."""

    flip: bool = False
    scale: float = 1.0

    def as_dict(self) -> dict:
        return {"flip": self.flip, "scale": self.scale}


IDENTITY = AugParams()


def draw(config: AugmentConfig, rng: np.random.Generator) -> AugParams:
    """Sample one flip decision and one scale factor from `rng` (two draws, always in this order)."""
    flip = bool(rng.random() < config.flip_prob)
    scale = float(rng.uniform(config.scale_min, config.scale_max))
    return AugParams(flip=flip, scale=scale)


def apply_points(params: AugParams, points: np.ndarray) -> np.ndarray:
    """Points (N, C >= 3) -> a new array: y negated if flipped, then x y z scaled. Other columns untouched.

    Radial velocities (v_r, v_r_comp) are scalars along the line of sight: a mirror and a uniform scale
    about the sensor leave them unchanged, as OpenPCDet does.
    """
    out = np.array(points, dtype=np.float32, copy=True)
    if params.flip:
        out[:, 1] = -out[:, 1]
    out[:, :3] *= np.float32(params.scale)
    return out


def apply_boxes(params: AugParams, boxes: np.ndarray) -> np.ndarray:
    """Boxes (N, 7) -> a new array: centre y and yaw negated if flipped, then centre and size scaled."""
    out = np.array(boxes, dtype=np.float32, copy=True).reshape(-1, 7)
    if params.flip:
        out[:, 1] = -out[:, 1]
        out[:, 6] = -out[:, 6]
    out[:, :6] *= np.float32(params.scale)
    return out


def shuffle(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A row permutation of `points` drawn from `rng`."""
    return points[rng.permutation(len(points))]
