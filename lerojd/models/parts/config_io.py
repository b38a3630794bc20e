"""What every detector config shares: its plain-dict form for checkpoints and metrics JSON, and back; the
grid and point-layout arithmetic; the reading of YAML values into a config dataclass (`build_config`, with
`tuple_value` and `scalar_value` for nested entries); and, for the anchor-based detectors, the anchor classes
(`AnchorClass`, `anchor_class`) and their per-class counts.

A detector's frozen config dataclass inherits `DetectorConfigIO`, sets the class attribute DETECTOR (its name
in lerojd.models.registry) and defines `from_yaml(merged, where)`, its validating constructor from YAML
values. The point layout (`feature_columns`) is fixed by the package, so it is not written.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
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


@dataclass(frozen=True)
class AnchorClass:
    """One detection class of the anchor head (sizes in m, radar frame)."""

    name: str  # class name as in the labels: "Car", "Pedestrian", "Cyclist"
    size: tuple[float, float, float]  # anchor (l, w, h) in m, e.g. Car (3.9, 1.6, 1.56)
    bottom_height: float  # anchor bottom z in m, radar frame: the ground, about -0.8 m in the mini-VoD
    matched_threshold: float  # nearest-BEV IoU at or above which an anchor is positive (Car 0.6)
    unmatched_threshold: float  # IoU below which an anchor is background (Car 0.45); between: ignored


# VoD / OpenPCDet anchor sizes and IoU thresholds, with radar-frame bottom heights (the YAML says why)
DEFAULT_ANCHORS = (
    AnchorClass("Car", (3.9, 1.6, 1.56), -0.8, 0.6, 0.45),
    AnchorClass("Pedestrian", (0.8, 0.6, 1.73), -0.7, 0.5, 0.35),
    AnchorClass("Cyclist", (1.76, 0.6, 1.73), -0.8, 0.5, 0.35),
)


def tuple_value(value: Any, key: str, kind: type, length: int | None = None) -> tuple:
    """A YAML list as a tuple of `kind` (of `length` values, when given); ConfigError naming the key."""
    if not isinstance(value, list | tuple):
        raise ConfigError(f"model config key {key!r}: expected a list, got {value!r}")
    if length is not None and len(value) != length:
        raise ConfigError(f"model config key {key!r}: expected {length} values, got {len(value)}")
    try:
        return tuple(scalar_value(v, kind, key) for v in value)
    except (TypeError, ValueError) as err:
        raise ConfigError(f"model config key {key!r}: {err}") from None


def scalar_value(value: Any, kind: type, key: str) -> Any:
    """`kind(value)`, refusing to truncate a non-integer to an int."""
    if kind is int and (isinstance(value, bool) or float(value) != int(float(value))):
        raise ConfigError(f"model config key {key!r}: expected an integer, got {value!r}")
    return kind(value)


_ANCHOR_KEYS = {f.name for f in dataclasses.fields(AnchorClass)}


def anchor_class(d: Any, i: int) -> AnchorClass:
    """Entry i of an `anchors` list -> AnchorClass, its IoU thresholds ordered."""
    if not isinstance(d, dict) or set(d) != _ANCHOR_KEYS:
        raise ConfigError(f"model config key 'anchors[{i}]': expected exactly the keys {sorted(_ANCHOR_KEYS)}")
    a = AnchorClass(
        name=str(d["name"]), size=tuple_value(d["size"], f"anchors[{i}].size", float, 3),
        bottom_height=float(d["bottom_height"]), matched_threshold=float(d["matched_threshold"]),
        unmatched_threshold=float(d["unmatched_threshold"]),
    )
    if not 0.0 < a.unmatched_threshold <= a.matched_threshold <= 1.0:
        raise ConfigError(f"model config key 'anchors[{i}]': need 0 < unmatched <= matched <= 1")
    return a


def build_config(cls: type, d: dict[str, Any], where: str, *, structured: dict[str, Any],
                 fixed_length: dict[str, int]) -> Any:
    """Dict of YAML values -> `cls(**values)`, each value checked against its field's default: tuples element
    by element (`fixed_length` names the keys of a set length), booleans, scalars. `structured` maps the keys
    that hold a non-empty list of entries to the maker of one entry, called as maker(entry, index). Unknown
    keys are errors; the point layout `feature_columns` is fixed."""
    fields = {f.name: f for f in dataclasses.fields(cls) if f.name != "feature_columns"}
    unknown = sorted(set(d) - set(fields))
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {unknown}; known: {sorted(fields)}")
    kw: dict[str, Any] = {}
    for name, value in d.items():
        default = fields[name].default
        if name in structured:
            if not isinstance(value, list | tuple) or not value:
                raise ConfigError(f"{where}: {name!r} must be a non-empty list")
            kw[name] = tuple(structured[name](a, i) for i, a in enumerate(value))
        elif isinstance(default, tuple):
            kind = str if name == "vfe_features" else type(default[0]) if default else float
            kw[name] = tuple_value(value, name, kind, fixed_length.get(name))
        elif isinstance(default, bool):
            if not isinstance(value, bool):
                raise ConfigError(f"{where}: key {name!r} must be true or false, got {value!r}")
            kw[name] = value
        else:
            try:
                kw[name] = scalar_value(value, type(default), name)
            except (TypeError, ValueError):
                raise ConfigError(f"{where}: key {name!r} must be a {type(default).__name__}, got {value!r}") from None
    return cls(**kw)
