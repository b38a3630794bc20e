"""`lerojd export`: one frame's point clouds and labelled boxes as PLY / PCD files for any point-cloud viewer.

Everything is written in the radar frame (x forward, y left, z up; m), the frame the detector sees
(docs/conventions.md, section 1): the lidar cloud (the rows of the base index set when one is given,
moved through the frame's calibration), the radar cloud (`radar_5frames` or the single scan), one
thinned lidar cloud per `--thin STRATEGY:D:PATH` index set, and the label boxes as a line set. Clouds
are coloured by sensor, boxes by class. open3d writes line sets only as PLY, so the boxes are PLY
whatever `--format` says. A `<frame>_export.json` lists every file with its point count and every box
with its class, since PLY line sets carry no names.

All inputs are read and checked before the first file is written; each file is written atomically.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lerojd.data.boxes import box_corners, label_boxes_in_radar
from lerojd.data.dataset import AssemblyConfig, FrameAssembler
from lerojd.data.indexsets import IndexSet
from lerojd.data.thinout import STRATEGIES, fraction_denominator
from lerojd.data.vod import VodLayout, read_labels
from lerojd.errors import ConfigError, DataError
from lerojd.io import atomic_path, write_json

FORMATS = ("ply", "pcd")
SENSOR_COLOURS = {"lidar": (0.55, 0.6, 0.65), "radar": (0.9, 0.1, 0.1)}  # RGB in [0, 1]
CLASS_COLOURS = {"Car": (0.1, 0.45, 1.0), "Pedestrian": (0.1, 0.8, 0.2), "Cyclist": (1.0, 0.6, 0.0)}
OTHER_CLASS_COLOUR = (0.6, 0.6, 0.6)
# Edges between the corners of `lerojd.data.boxes.box_corners` (bottom face 0-3 counter-clockwise, top face 4-7):
# the 12 box edges, then a cross on the front face (+x of the box, corners 0, 3, 4, 7) marking the heading.
BOX_EDGES = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4],
                      [0, 4], [1, 5], [2, 6], [3, 7], [0, 7], [3, 4]], dtype=np.int64)


@dataclass(frozen=True)
class ThinSpec:
    """One thinned index set to export: its strategy, the denominator D of the fraction 1/D, its file."""

    strategy: str
    denominator: int
    path: Path

    @property
    def name(self) -> str:
        return f"lidar_{self.strategy}_f{self.denominator}"


def parse_thin(text: str) -> ThinSpec:
    """'voxel:16:results/data/thin/voxel/f16/indices.npz' -> ThinSpec; bad parts are a ConfigError."""
    parts = text.split(":", 2)
    if len(parts) != 3 or not parts[2]:
        raise ConfigError(f"--thin expects STRATEGY:DENOMINATOR:PATH, got {text!r}")
    strategy, denominator, path = parts
    if strategy not in STRATEGIES:
        raise ConfigError(f"--thin {text!r}: unknown strategy {strategy!r} (known: {', '.join(STRATEGIES)})")
    return ThinSpec(strategy, fraction_denominator(denominator), Path(path))


def box_line_set(boxes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Boxes (N, 7) (x, y, z centre, l, w, h, yaw), sensor frame -> line-set vertices (8 N, 3) float64
    (each box's `box_corners`) and edges (14 N, 2) int64 indices into them (`BOX_EDGES` per box)."""
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
    vertices = box_corners(boxes).reshape(-1, 3)
    edges = (BOX_EDGES[None] + 8 * np.arange(len(boxes))[:, None, None]).reshape(-1, 2)
    return vertices, edges


def frame_contents(root: Path, frame: str, base: Path | None = None, thin: list[ThinSpec] = (),
                   radar_scans: int = 5, fov_only: bool = False) -> dict:
    """Read one frame: {"clouds": {name: (N, 3) float32 radar frame}, "boxes": (G, 7) radar frame,
    "classes": [G names]}. Clouds: "lidar", "radar" and one per thinned set (names of `ThinSpec.name`).

    The clouds are the ones `FrameAssembler` builds for training (same rows, same transform), without
    the camera field-of-view filter unless `fov_only`.
    """
    if not (frame.isdigit() and len(frame) == 5):
        raise ConfigError(f"--frame: expected a 5-digit frame id, got {frame!r}")
    layout = VodLayout(root, radar_scans=radar_scans)
    if not layout.lidar_bin(frame).is_file():
        raise DataError(f"frame {frame}: not in the VoD root {root} (no {layout.lidar_bin(frame)})")
    if thin and base is None:
        raise ConfigError("--thin needs --base: thinned index sets point into the base set's rows")
    config = AssemblyConfig(radar_scans=radar_scans, fov_only=fov_only)
    base_set = _load_for(base, frame) if base is not None else None
    clouds = {
        "lidar": FrameAssembler(layout, "L", base=base_set, config=config).points(frame)[:, :3],
        "radar": FrameAssembler(layout, "R", config=config).points(frame)[:, :3],
    }
    for spec in thin:
        if spec.name in clouds:
            raise ConfigError(f"--thin {spec.strategy}:{spec.denominator} is given twice")
        assembler = FrameAssembler(layout, "L", base=base_set, thin=_load_for(spec.path, frame), config=config)
        clouds[spec.name] = assembler.points(frame)[:, :3]
    labels = read_labels(layout.label(frame))
    boxes = label_boxes_in_radar(labels, layout.calib(frame))
    return {"clouds": clouds, "boxes": boxes.reshape(-1, 7), "classes": [str(n) for n in labels.name]}


def _load_for(path: Path, frame: str) -> IndexSet:
    """The index set at `path`, which must hold `frame`."""
    index_set = IndexSet.load(path)
    if frame not in index_set:
        raise DataError(f"{path}: frame {frame} is not in this index set")
    return index_set


def export_frame(*, root: Path, frame: str, out_dir: Path, base: Path | None = None, thin: list[ThinSpec] = (),
                 radar_scans: int = 5, fov_only: bool = False, fmt: str = "ply") -> dict:
    """Write `<frame>_<cloud>.<fmt>` per cloud, `<frame>_boxes.ply` and `<frame>_export.json` into
    `out_dir`; returns the JSON's content. An empty cloud (e.g. a frame without radar) or a frame without
    boxes gets no geometry file (open3d cannot write an empty one); the JSON records it with count 0."""
    import open3d as o3d  # here, not at import time: 0.5 s, and only this command needs it

    if fmt not in FORMATS:
        raise ConfigError(f"--format: expected one of {', '.join(FORMATS)}, got {fmt!r}")
    contents = frame_contents(root, frame, base, thin, radar_scans, fov_only)
    out_dir = Path(out_dir)
    record = {"frame": frame, "coordinate_frame": "radar (x forward, y left, z up; m)", "root": str(root),
              "radar_scans": radar_scans, "fov_only": fov_only, "clouds": {}, "boxes": None}
    for name, xyz in contents["clouds"].items():
        path = out_dir / f"{frame}_{name}.{fmt}"
        colour = SENSOR_COLOURS["radar" if name == "radar" else "lidar"]
        if len(xyz):
            cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(xyz.astype(np.float64)))
            cloud.paint_uniform_color(colour)
            _write(path, o3d.io.write_point_cloud, cloud)
        else:
            path.unlink(missing_ok=True)  # no stale file of an earlier export
        record["clouds"][name] = {"file": path.name if len(xyz) else None, "points": int(len(xyz)),
                                  "colour": list(colour)}
    boxes, classes = contents["boxes"], contents["classes"]
    path = out_dir / f"{frame}_boxes.ply"
    if len(boxes):
        vertices, edges = box_line_set(boxes)
        lines = o3d.geometry.LineSet(o3d.utility.Vector3dVector(vertices), o3d.utility.Vector2iVector(edges))
        lines.colors = o3d.utility.Vector3dVector(
            np.repeat([CLASS_COLOURS.get(c, OTHER_CLASS_COLOUR) for c in classes], len(BOX_EDGES), axis=0))
        _write(path, o3d.io.write_line_set, lines)
    else:
        path.unlink(missing_ok=True)
    record["boxes"] = {
        "file": path.name if len(boxes) else None,
        "layout": "8 corners per box (bottom face counter-clockwise, then top); 14 edges per box, the last "
                  "two a cross on the front face",
        "items": [{"class": c, "box": [round(float(v), 4) for v in b]} for c, b in zip(classes, boxes, strict=True)],
    }
    write_json(out_dir / f"{frame}_export.json", record)
    return record


def _write(path: Path, writer, geometry) -> None:
    """`writer(tmp, geometry)` (an open3d.io writer) on a temporary name beside `path`, then rename;
    open3d reports a failure by returning False."""
    with atomic_path(path) as tmp:
        if not writer(str(tmp), geometry):
            raise DataError(f"{path}: open3d could not write the file")


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data-root", "--root", type=Path, required=True, dest="data_root",
                        help="VoD root (lidar/, radar*/ inside)")
    parser.add_argument("--frame", required=True, help="5-digit frame id, e.g. 00042")
    parser.add_argument("--out-dir", type=Path, required=True, help="folder to write the files into")
    parser.add_argument("--base", type=Path, help="base lidar index set (lerojd dedup); default: every raw row")
    parser.add_argument("--thin", action="append", default=[], metavar="STRATEGY:D:PATH",
                        help="also export the lidar thinned by this index set (repeatable; needs --base)")
    parser.add_argument("--radar-scans", type=int, choices=(1, 5), default=5, help="radar/ (1) or radar_5frames/ (5)")
    parser.add_argument("--fov-only", action="store_true", help="only points inside the camera image, as training")
    parser.add_argument("--format", choices=FORMATS, default="ply", help="point cloud format (boxes: always PLY)")


def main(args: argparse.Namespace) -> None:
    record = export_frame(root=args.data_root, frame=args.frame, out_dir=args.out_dir, base=args.base,
                          thin=[parse_thin(t) for t in args.thin], radar_scans=args.radar_scans,
                          fov_only=args.fov_only, fmt=args.format)
    clouds = ", ".join(f"{name} {c['points']}" for name, c in record["clouds"].items())
    print(f"export {args.frame}: {clouds} points, {len(record['boxes']['items'])} boxes -> {args.out_dir}")
