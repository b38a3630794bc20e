"""What every detector config shares: its plain-dict form for checkpoints and metrics JSON, and back; the
grid and point-layout arithmetic; and, for the anchor-based detectors, the per-class anchor counts.

A detector's frozen config dataclass inherits `DetectorConfigIO`, sets the class attribute DETECTOR (its name
in lerojd.models.registry) and defines `from_yaml(merged, where)`, its validating constructor from YAML
values. The point layout (`feature_columns`) is fixed by the package, so it is not written.
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

from lerojd.data.vod import DETECTION_CLASSES
from lerojd.errors import ConfigError
from lerojd.io import plain


def check_class_order(names: tuple[str, ...], key: str) -> None:
    """ValueError unless the detector's classes are the data layer's, in its order: a class id is an index
    into lerojd.data.vod.DETECTION_CLASSES everywhere (ground truth, targets, prediction files), so another
    order or set would silently pair a class's boxes with another's anchors or name."""
    if tuple(names) != DETECTION_CLASSES:
        raise ValueError(f"key {key!r}: the classes must be {list(DETECTION_CLASSES)} in this order (class ids are "
                         f"indices into lerojd.data.vod.DETECTION_CLASSES), got {list(names)}")


def grid_size(point_cloud_range: tuple[float, ...], cell_size: tuple[float, ...]) -> tuple[int, int, int]:
    """Cells along (x, y, z): round((max - min) / size), as OpenPCDet (a size that does not divide the range
    drops the remainder, e.g. Voxel R-CNN's 0.036 m over 51.2 m gives 1422 voxels)."""
    r, s = point_cloud_range, cell_size
    return tuple(int(round((r[i + 3] - r[i]) / s[i])) for i in range(3))  # type: ignore[return-value]


class DetectorConfigIO:
    DETECTOR: ClassVar[str]
    vfe_features: tuple[str, ...]
    feature_columns: tuple[str, ...]

    @property
    def vfe_columns(self) -> tuple[int, ...]:
        """Indices of `vfe_features` in the common point layout."""
        return tuple(self.feature_columns.index(f) for f in self.vfe_features)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (lists, floats) with "detector": DETECTOR; `from_dict` inverts it."""
        d = dataclasses.asdict(self)  # type: ignore[call-overload]
        d.pop("feature_columns", None)
        return {"detector": self.DETECTOR, **plain(d)}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Any:
        """`to_dict`'s output (a dict without "detector" is taken as this detector's) -> the config."""
        d = dict(d)
        name = d.pop("detector", cls.DETECTOR)
        if name != cls.DETECTOR:
            raise ConfigError(f"model config: detector {name!r} is not {cls.DETECTOR!r}")
        return cls.from_yaml(d, where="model config")  # type: ignore[attr-defined]  (each detector's own)


class AnchorHeadConfig:
    """The derived counts of an anchor head: one anchor class per entry of `anchors` (in label order), each at
    every yaw of `anchor_rotations` (PointPillars' head, Voxel R-CNN's RPN)."""

    anchors: tuple[Any, ...]
    anchor_rotations: tuple[float, ...]

    @property
    def class_names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.anchors)

    @property
    def num_classes(self) -> int:
        return len(self.anchors)

    @property
    def anchors_per_location(self) -> int:
        return len(self.anchors) * len(self.anchor_rotations)
