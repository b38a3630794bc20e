"""A VoD layout a small detector learns in seconds, and the configs that learn it (the engine tests' fixture).

Frames are written from the camera frame outwards, independently of `lerojd.data.boxes`: each object is a
KITTI label row (bottom centre `loc`, dims h w l, `ry` about camera y), its lidar and radar points lie
on the faces of that box in the camera frame (KITTI's convention: corners R_y(ry) @ local + loc) and
are moved into each sensor frame with the inverse of the sensor's calib. The radar is yawed by
RADAR_YAW (more than VoD's), so a box conversion that ignored the calibrated sensor yaw puts boxes
visibly off their points. Objects stand on a jittered lattice (no two overlap) on a flat road, seven
of each class per frame, headings drawn uniformly.

Six scenes make twelve frames (`write_learnable_vod`): the train frames are four scenes; the val frames
are the same four scenes a moment later (each object moved a few cm with its own surface points, a
fresh draw of road points); the test frames are two of them a moment later and two unseen scenes. A
model fitted on the train frames therefore scores well on val and clearly lower on test, so that a
model selected on one split is told apart from one selected on the other.

`MODEL` and `TRAIN` size a detector and a training that reach a val mAP near 50 (the R11 ceiling of
28 objects a class is 7 / 11 = 63.6) in about 15 epochs of 4 steps (~0.05 s a step on one thread);
the val score then drifts down as the model fits the train frames' exact points, and early stopping
ends the run 3 epochs after its peak. `write_configs` writes them as the YAML files the engine and
`lerojd train` read.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from lerojd.data.calib import SensorCalib
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import Labels, VodLayout, frame_id, write_frame_ids, write_labels
from tests.support.rig import P2, sensor_pose, write_sensor_files

REPO = Path(__file__).resolve().parents[2]
RADAR_YAW = 0.15  # rad; the radar's yaw against the camera
GROUND_Y = 1.4  # camera-frame height of the road (camera y points down), m: radar-frame z about -0.8
SIZES_HWL = {"Car": (1.56, 1.6, 3.9), "Pedestrian": (1.73, 0.6, 0.8), "Cyclist": (1.73, 0.6, 1.76)}
# camera-frame (x lateral, z depth) lattice, inside the camera's field of view and the MODEL's range
SPACING = 4.8  # m: more than a car's diagonal plus twice the jitter
LATTICE = [(x, z) for z in np.arange(5.0, 29.1, SPACING) for x in np.arange(-14.4, 14.5, SPACING)
           if abs(x) <= 0.55 * z - 1.0]  # 22 slots
JITTER = 0.2  # m, uniform in each lattice slot
PER_CLASS = 7  # objects of each class per frame
POINTS_PER_OBJECT = 200  # lidar points on the faces of each object

MODEL = {  # the `small` scale over the lattice's 32 x 38.4 m (an 80 x 96 grid of 0.4 m pillars)
    "point_cloud_range": [0.0, -19.2, -3.0, 32.0, 19.2, 2.0], "max_pillars_train": 4000, "max_pillars_eval": 4000,
    "bn_momentum": 0.1,  # BatchNorm statistics must catch up within a few dozen steps
    "anchors": [  # bottoms on the road (radar-frame z -0.8)
        {"name": "Car", "size": [3.9, 1.6, 1.56], "bottom_height": -0.8, "matched_threshold": 0.6,
         "unmatched_threshold": 0.45},
        {"name": "Pedestrian", "size": [0.8, 0.6, 1.73], "bottom_height": -0.8, "matched_threshold": 0.5,
         "unmatched_threshold": 0.35},
        {"name": "Cyclist", "size": [1.76, 0.6, 1.73], "bottom_height": -0.8, "matched_threshold": 0.5,
         "unmatched_threshold": 0.35},
    ],
}
TRAIN = {"batch_size": 1, "eval_batch_size": 4, "max_epochs_first": 30, "max_epochs_refine": 2,
         "patience": 3, "min_epochs": 12, "cache_frames": True, "weight_decay": 0.0,
         "ema_decay": 0.8,  # the engine's default path at small scale: val / test / outputs see a weight EMA
         "augment": {"flip_prob": 0.0, "scale_min": 1.0, "scale_max": 1.0},  # fit the 4 scenes fast
         "schedule": {"lr": 0.003, "div_factor": 1.01, "pct_start": 0.05, "cube_root": False, "final_div": 10.0}}


LIDAR = SensorCalib(P2=P2, R0=np.eye(3), Tr_velo_to_cam=sensor_pose(np.array([-0.3, 0.0, 0.3]), -0.05))
RADAR = SensorCalib(P2=P2, R0=np.eye(3), Tr_velo_to_cam=sensor_pose(np.array([2.2, 0.05, -0.6]),
                                                                         RADAR_YAW))


def _to_sensor(calib: SensorCalib, xyz_cam: np.ndarray) -> np.ndarray:
    T = np.linalg.inv(calib.Tr_velo_to_cam)
    return xyz_cam @ T[:3, :3].T + T[:3, 3]


def face_points(hwl: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """n points on the four sides and the top of a box of size `hwl`, in its own KITTI frame: origin at
    the bottom centre, x along the length, y down, z across."""
    h, w, l = hwl
    local = rng.uniform(-0.5, 0.5, (n, 3)) * np.array([l, h, w])
    local[:, 1] -= 0.5 * h  # camera y points down: the box spans y in [-h, 0]
    face = rng.integers(0, 5, n)  # 0/1: the length faces (+-x), 2/3: the width faces (+-z), 4: the top
    local[face == 0, 0], local[face == 1, 0] = l / 2, -l / 2
    local[face == 2, 2], local[face == 3, 2] = w / 2, -w / 2
    local[face == 4, 1] = -h
    return local


def place(local: np.ndarray, loc: np.ndarray, ry: float) -> np.ndarray:
    """Box-frame points -> camera frame of a label box at bottom centre `loc` turned by `ry` about y."""
    c, s = np.cos(ry), np.sin(ry)
    rot_y = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # heading (cos ry, 0, -sin ry)
    return local @ rot_y.T + loc


def image_box(loc: np.ndarray, hwl: np.ndarray, ry: float) -> np.ndarray:
    """The 2D box (left, top, right, bottom) px of the label box's 8 projected corners."""
    h, w, l = hwl
    local = np.array([[sx * l / 2, -h * sy, sz * w / 2] for sx in (-1, 1) for sy in (0, 1) for sz in (-1, 1)])
    c, s = np.cos(ry), np.sin(ry)
    corners = local @ np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]).T + loc
    uvw = corners @ P2[:, :3].T
    uv = uvw[:, :2] / uvw[:, 2:3]
    return np.array([uv[:, 0].min(), uv[:, 1].min(), uv[:, 0].max(), uv[:, 1].max()])


def frame_labels(rng: np.random.Generator) -> Labels:
    """PER_CLASS objects of each class on distinct lattice slots, camera-frame labels."""
    names = [name for name in SIZES_HWL for _ in range(PER_CLASS)]
    slots = rng.permutation(len(LATTICE))[:len(names)]
    loc, hwl, ry = [], [], []
    for slot, name in zip(slots, names, strict=True):
        x, z = np.asarray(LATTICE[slot]) + rng.uniform(-JITTER, JITTER, 2)
        loc.append([x, GROUND_Y, z])
        hwl.append(np.asarray(SIZES_HWL[name]) * rng.uniform(0.95, 1.05))
        ry.append(rng.uniform(-np.pi, np.pi))
    loc, hwl, ry = np.array(loc), np.array(hwl), np.array(ry)
    n = len(names)
    bbox = np.array([image_box(loc[i], hwl[i], ry[i]) for i in range(n)])
    return Labels(name=np.array(names, dtype=object), truncated=np.zeros(n), occluded=np.zeros(n, dtype=np.int64),
                  alpha=ry - np.arctan2(loc[:, 0], loc[:, 2]), bbox=bbox, dims_hwl=hwl, loc=loc, ry=ry,
                  score=np.ones(n))


def moved(labels: Labels, rng: np.random.Generator) -> Labels:
    """The same scene a moment later: every object shifted by ~5 cm and turned by ~0.02 rad (its surface
    points, drawn once per scene, move with it)."""
    n = len(labels)
    loc = labels.loc + rng.normal(0.0, 0.05, (n, 3)) * [1.0, 0.0, 1.0]
    ry = labels.ry + rng.normal(0.0, 0.02, n)
    bbox = np.array([image_box(loc[i], labels.dims_hwl[i], ry[i]) for i in range(n)])
    return Labels(**{**labels.__dict__, "loc": loc, "ry": ry, "bbox": bbox,
                     "alpha": ry - np.arctan2(loc[:, 0], loc[:, 2])})


def write_frame(layout: VodLayout, frame: str, labels: Labels, surfaces: list[np.ndarray],
                rng: np.random.Generator) -> None:
    """The point clouds, calib files and label file of one frame.

    Lidar: the objects' surface points and a fresh draw of ground points, intensity 0.6 on objects and
    0.1 on the road; radar: the first 10 surface points of each object, RCS 5 dBsm, static (v_r 0),
    spread over the 5 accumulated scans. Features that do not vary at random let a model fitted on one
    frame recognise the same objects in another.
    """
    objects = [place(local, labels.loc[i], labels.ry[i]) for i, local in enumerate(surfaces)]
    ground = np.column_stack([rng.uniform(-16, 16, 800), np.full(800, GROUND_Y), rng.uniform(3, 32, 800)])
    n_objects = sum(len(o) for o in objects)
    lidar = np.column_stack([_to_sensor(LIDAR, np.concatenate([*objects, ground])),
                             np.r_[np.full(n_objects, 0.6), np.full(len(ground), 0.1)]])
    radar_xyz = _to_sensor(RADAR, np.concatenate([o[:10] for o in objects]))
    n = len(radar_xyz)
    radar = np.column_stack([radar_xyz, np.full(n, 5.0), np.zeros(n), np.zeros(n), -(np.arange(n) % 5)])
    write_sensor_files(layout, frame, lidar, radar, LIDAR, RADAR)
    write_labels(layout.label(frame), labels, with_score=False)


def write_learnable_vod(root: Path, seed: int = 0) -> dict:
    """Write the 12 frames of 6 scenes (module docstring), their calib files and labels, the split files
    (train 4 frames, val 4, test 4) and the base index set (every lidar row); returns the paths."""
    rng = np.random.default_rng(seed)
    layout = VodLayout(root)
    scenes = [frame_labels(rng) for _ in range(6)]
    surfaces = [[face_points(hwl, POINTS_PER_OBJECT, rng) for hwl in s.dims_hwl] for s in scenes]
    plan = {"train": [(i, scenes[i]) for i in range(4)], "val": [(i, moved(scenes[i], rng)) for i in range(4)],
            "test": [(0, moved(scenes[0], rng)), (1, moved(scenes[1], rng)), (4, scenes[4]), (5, scenes[5])]}
    split_dir = Path(root) / "split"
    frames, index = {}, 0
    for name, labels_of_frames in plan.items():
        frames[name] = [frame_id(index + k) for k in range(len(labels_of_frames))]
        index += len(labels_of_frames)
        for frame, (scene, labels) in zip(frames[name], labels_of_frames, strict=True):
            write_frame(layout, frame, labels, surfaces[scene], rng)
        write_frame_ids(split_dir / f"{name}.txt", frames[name])
    every = [f for name in plan for f in frames[name]]
    base = IndexSet(every, [np.arange(len(np.fromfile(layout.lidar_bin(f), "<f4")) // 4) for f in every])
    base_path = Path(root) / "base.npz"
    base.save(base_path)
    return {"root": Path(root), "split_dir": split_dir, "base": base_path, "frames": frames, "layout": layout}


def write_configs(root: Path, model: dict | None = None, train: dict | None = None) -> tuple[Path, Path]:
    """The model YAML (scale `learnable`: `small` with MODEL, then `model`, on top) and the train YAML."""
    base = yaml.safe_load((REPO / "config/models/pointpillars.yaml").read_text())
    scale = {**base["scales"]["small"], **MODEL, **(model or {})}
    model_yaml, train_yaml = Path(root) / "model.yaml", Path(root) / "train.yaml"
    model_yaml.write_text(yaml.safe_dump({"base": base["base"], "scales": {"learnable": scale}}))
    train_yaml.write_text(yaml.safe_dump({**TRAIN, **(train or {})}))
    return model_yaml, train_yaml
