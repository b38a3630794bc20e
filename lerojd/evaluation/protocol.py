"""What the evaluator measures: regions of the camera frame and IoU thresholds per class.

Regions (config key `evaluation.regions`; docs/evaluation.md, section 3). Each region bounds the
camera-frame box centre `location` (x lateral, right; y down; z depth, forward) per axis; `null` is
unbounded, an absent axis is not tested; bounds are half-open [lo, hi) unless `closed: true` makes
them [lo, hi]:

    regions:
      entire: {}
      corridor: {x: [-4.0, 4.0], z: [null, 25.0], closed: true}   # devkit: |x| <= 4 m and z <= 25 m
      sr: {z: [0.0, 30.0]}                                        # camera z in [0, 30) m
      mr: {z: [30.0, 50.0]}                                       # camera z in [30, 50) m

A ground-truth box outside a region is ignored there (neither counted nor missed), and so is a
detection whose centre lies outside it, exactly as the devkit's driving-corridor test does.

IoU sets: per class one threshold for BEV and one for 3D, compared with a strict `>`. VOD_IOU is the
VoD devkit's reported set (KITTI's second "loose" set), KITTI_IOU the strict KITTI set.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from lerojd.errors import ConfigError

AXES = ("x", "y", "z")  # camera frame: columns of `location`
METRICS = ("bev", "3d")
Bound = tuple[float | None, float | None]


@dataclass(frozen=True)
class Region:
    """Bounds on the camera-frame box centre; (None, None) is unbounded; half-open unless closed."""

    x: Bound = (None, None)
    y: Bound = (None, None)
    z: Bound = (None, None)
    closed: bool = False

    def contains(self, location: np.ndarray) -> np.ndarray:
        """Bool (N,): centres `location` (N, 3), camera frame, inside the region."""
        location = np.asarray(location, dtype=np.float64).reshape(-1, 3)
        inside = np.ones(len(location), dtype=bool)
        for axis, (lo, hi) in zip(range(3), (self.x, self.y, self.z), strict=True):
            v = location[:, axis]
            if lo is not None:
                inside &= v >= lo
            if hi is not None:
                inside &= (v <= hi) if self.closed else (v < hi)
        return inside

    def to_config(self) -> dict:
        out: dict = {axis: list(b) for axis, b in zip(AXES, (self.x, self.y, self.z), strict=True)
                     if b != (None, None)}
        if self.closed:
            out["closed"] = True
        return out


def _bound(value, where: str) -> Bound:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ConfigError(f"{where}: expected [lo, hi] (null for unbounded), got {value!r}")
    out = []
    for v in value:
        if v is None:
            out.append(None)
        elif isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ConfigError(f"{where}: bounds must be finite numbers or null, got {value!r}")
        else:
            out.append(float(v))
    if out[0] is not None and out[1] is not None and not out[0] < out[1]:
        raise ConfigError(f"{where}: lower bound must be below the upper bound, got {value!r}")
    return out[0], out[1]


def regions_from_config(mapping, where: str = "regions") -> dict[str, Region]:
    """Parse and validate a regions mapping (module docstring); errors name the bad key."""
    if not isinstance(mapping, Mapping) or not mapping:
        raise ConfigError(f"{where}: expected a non-empty mapping of region name -> bounds, got {mapping!r}")
    regions = {}
    for name, spec in mapping.items():
        key = f"{where}.{name}"
        if not isinstance(name, str) or not name:
            raise ConfigError(f"{where}: region names must be non-empty strings, got {name!r}")
        spec = {} if spec is None else spec
        if not isinstance(spec, Mapping):
            raise ConfigError(f"{key}: expected a mapping like {{z: [0.0, 30.0]}}, got {spec!r}")
        unknown = sorted(set(spec) - set(AXES) - {"closed"}, key=str)
        if unknown:
            raise ConfigError(f"{key}.{unknown[0]}: unknown key (allowed: x, y, z, closed)")
        closed = spec.get("closed", False)
        if not isinstance(closed, bool):
            raise ConfigError(f"{key}.closed: expected true or false, got {closed!r}")
        bounds = {axis: _bound(spec[axis], f"{key}.{axis}") for axis in AXES if axis in spec}
        regions[name] = Region(**bounds, closed=closed)
    return regions


DEFAULT_REGIONS: dict[str, Region] = regions_from_config({
    "entire": {},
    "corridor": {"x": [-4.0, 4.0], "z": [None, 25.0], "closed": True},
    "sr": {"z": [0.0, 30.0]},
    "mr": {"z": [30.0, 50.0]},
})


# ----------------------------------------------------------------------------------------------- IoU sets

IouSet = dict[str, dict[str, float]]  # class -> {"bev": threshold, "3d": threshold}


def _uniform(thresholds: dict[str, float]) -> IouSet:
    return {cls: {"bev": t, "3d": t} for cls, t in thresholds.items()}


VOD_IOU: IouSet = _uniform({"Car": 0.5, "Pedestrian": 0.25, "Cyclist": 0.25})
KITTI_IOU: IouSet = _uniform({"Car": 0.7, "Pedestrian": 0.5, "Cyclist": 0.5})
NAMED_IOU = {"vod": VOD_IOU, "kitti": KITTI_IOU}


def _threshold(value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value < 1.0:
        raise ConfigError(f"{where}: an IoU threshold must be a number in [0, 1), got {value!r}")
    return float(value)


def iou_set(spec, classes=("Car", "Pedestrian", "Cyclist")) -> IouSet:
    """IoU thresholds from "vod", "kitti", "Car=0.7,Pedestrian=0.5,Cyclist=0.5" or a mapping.

    A mapping gives per class one number (BEV and 3D) or {"bev": .., "3d": ..}; every class in
    `classes` needs one, and unknown classes are errors.
    """
    if isinstance(spec, str):
        if spec.lower() in NAMED_IOU:
            spec = NAMED_IOU[spec.lower()]
        else:
            parsed = {}
            for item in filter(None, (s.strip() for s in spec.split(","))):
                cls, sep, value = item.partition("=")
                if not sep:
                    raise ConfigError(f"iou: expected vod, kitti or Class=threshold,..., got {spec!r}")
                try:
                    parsed[cls.strip()] = float(value)
                except ValueError:
                    raise ConfigError(f"iou.{cls.strip()}: not a number: {value!r}") from None
            spec = parsed
    if not isinstance(spec, Mapping):
        raise ConfigError(f"iou: expected vod, kitti, Class=threshold,... or a mapping, got {spec!r}")
    unknown = [c for c in spec if c not in classes]
    if unknown:
        raise ConfigError(f"iou.{unknown[0]}: not an evaluated class ({', '.join(classes)})")
    out: IouSet = {}
    for cls in classes:
        if cls not in spec:
            raise ConfigError(f"iou.{cls}: missing threshold")
        value = spec[cls]
        if isinstance(value, Mapping):
            extra = sorted(set(value) - set(METRICS), key=str)
            if extra:
                raise ConfigError(f"iou.{cls}.{extra[0]}: unknown metric (allowed: bev, 3d)")
            missing = [m for m in METRICS if m not in value]
            if missing:
                raise ConfigError(f"iou.{cls}.{missing[0]}: missing threshold")
            out[cls] = {m: _threshold(value[m], f"iou.{cls}.{m}") for m in METRICS}
        else:
            t = _threshold(value, f"iou.{cls}")
            out[cls] = {"bev": t, "3d": t}
    return out


def load_regions_file(path) -> dict[str, Region]:
    """Regions from a YAML / JSON file: the mapping itself, or under `regions:` or `evaluation.regions`."""
    from pathlib import Path

    import yaml

    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: regions file is missing")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise ConfigError(f"{path}: not YAML ({err})") from None
    where = f"{path}: regions"
    if isinstance(data, Mapping) and isinstance(data.get("evaluation"), Mapping) and "regions" in data["evaluation"]:
        data, where = data["evaluation"]["regions"], f"{path}: evaluation.regions"
    elif isinstance(data, Mapping) and "regions" in data:
        data = data["regions"]
    return regions_from_config(data, where=where)
