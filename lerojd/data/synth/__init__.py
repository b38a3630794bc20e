"""The embedded mini-VoD: a generator that writes the exact View-of-Delft layout that `VodLayout` reads.

`generate(out_root, n_frames=400, seed=0)` lays out sequences of consecutive frames (one Delft-like
street each, with ego motion; about 30 % of the frames, by whole sequences, form the official "val"
set that our pipeline uses as test), simulates per frame a 64-beam lidar sweep (`lidar.py`), a 5-scan
imaging radar (`radar.py`) and KITTI labels (`labels.py`) with the VoD-like rig of `sensors.py`, and
writes `lidar/`, `radar/`, `radar_5frames/` (each with `ImageSets/{train,val}.txt` and
`training/{velodyne,calib,label_2}`) plus `lidar/training/pose/<frame>.json` and `synth.json` (the
parameters and summary). The tree is written under a temporary sibling and renamed into place, so an
interrupted run leaves no half-written tree. Same seed and parameters -> byte-identical files.
"""

from __future__ import annotations

import os
import shutil
import time
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from lerojd.data.calib import format_calib
from lerojd.data.synth.frame import Frame, simulate_frame, write_frame
from lerojd.data.synth.scene import SceneSpec, build_scene
from lerojd.data.synth.sensors import LidarSpec, RadarSpec, Rig
from lerojd.data.vod import VOD_CLASSES, VodLayout, frame_id, write_frame_ids
from lerojd.errors import LerojdError
from lerojd.io import write_json
from lerojd.runtime.parallel import map_frames

SENSOR_DIRS = ("lidar", "radar", "radar_5frames")
SEQUENCE_SPACING = 1000.0  # m between sequences' origins in the odometry frame: poses never join two

__all__ = ["SynthSpec", "generate", "plan_sequences", "simulate_frame"]


@dataclass(frozen=True)
class SynthSpec:
    """Everything a generated tree depends on besides the seed and the frame count."""

    mean_sequence_frames: int = 30  # frames per sequence on average (VoD's sequences are longer)
    # share of frames, by whole sequences, in the official val (our test) set: VoD's is about 20 %; the
    # mini-VoD's is larger so that its few test sequences give a steadier mAP (docs/vod.md, section 8)
    val_share: float = 0.3
    scene: SceneSpec = field(default_factory=SceneSpec)
    lidar: LidarSpec = field(default_factory=LidarSpec)
    radar: RadarSpec = field(default_factory=RadarSpec)


@dataclass(frozen=True)
class SequencePlan:
    index: int  # sequence number
    first: int  # frame number of its first frame
    length: int  # frames
    split: str  # "train" or "val" (VoD's official training / val sets)


def plan_sequences(n_frames: int, rng: np.random.Generator, spec: SynthSpec) -> list[SequencePlan]:
    """Cut n_frames consecutive frame numbers into sequences of varied length and draw whole sequences
    into the official val set until it holds about spec.val_share of the frames. At least two sequences
    stay in the training set when there are three or more (the split stage re-splits it by sequence)."""
    if n_frames < 1:
        raise LerojdError(f"synth: the number of frames must be at least 1, got {n_frames}")
    n_seq = 1 if n_frames < 3 else min(n_frames, max(3, round(n_frames / spec.mean_sequence_frames)))
    weights = rng.uniform(0.6, 1.4, n_seq)
    raw = weights / weights.sum() * (n_frames - n_seq)
    lengths = 1 + np.floor(raw).astype(int)
    lengths[np.argsort(raw - np.floor(raw))[::-1][: n_frames - lengths.sum()]] += 1
    val: set[int] = set()
    target, held = spec.val_share * n_frames, 0
    for i in rng.permutation(n_seq) if n_seq >= 3 else []:
        if n_seq - len(val) <= 2:
            break
        if abs(held + lengths[i] - target) < abs(held - target):
            val.add(int(i))
            held += int(lengths[i])
    if not val and n_seq >= 3:
        val.add(int(np.argmin(lengths)))
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    return [SequencePlan(i, int(starts[i]), int(lengths[i]), "val" if i in val else "train") for i in range(n_seq)]


def _frame_stats(data: Frame) -> dict:
    return {"lidar": len(data.lidar), "radar5": len(data.radar), "radar1": int(np.sum(data.radar[:, 6] == 0)),
            "names": list(data.labels.name)}


def _run_sequence(job: tuple) -> dict:
    """Build one sequence's scene and write all its frames (a top-level function, for worker processes)."""
    root, seed, plan, spec = job
    scene_rng = np.random.default_rng([seed, 1, plan.index])
    origin = (SEQUENCE_SPACING * (plan.index + 1), 0.0) + scene_rng.uniform(-200, 200, 2)
    scene = build_scene(scene_rng, plan.length, origin, scene_rng.uniform(-np.pi, np.pi), spec.scene)
    rig = Rig()
    calib_text = {sensor: format_calib(rig.calib(sensor)) for sensor in ("lidar", "radar")}
    layout = VodLayout(root)
    stats = []
    for i in range(plan.length):
        number = plan.first + i
        data = simulate_frame(scene, i, np.random.default_rng([seed, 2, number]), rig, spec.lidar, spec.radar)
        write_frame(layout, frame_id(number), data, calib_text)
        stats.append(_frame_stats(data))
    return {"mode": scene.mode, "frames": stats}


def _tree_bytes(root: Path) -> int:
    return sum(p.stat().st_size for p in root.rglob("*") if p.is_file())


def generate(out_root: str | os.PathLike, n_frames: int = 400, seed: int = 0, *, spec: SynthSpec | None = None,
             workers: int = 1, overwrite: bool = False) -> dict:
    """Write a mini-VoD tree at out_root; returns the summary (also stored in out_root/synth.json).

    workers > 1 simulates sequences in that many processes; the files do not depend on it. An existing
    out_root is an error unless overwrite is set, in which case it is replaced only once the new tree
    is complete.
    """
    spec = spec or SynthSpec()
    out_root = Path(out_root)
    if out_root.exists() and not overwrite:
        raise LerojdError(f"{out_root}: already exists (remove it, or overwrite)")
    start = time.perf_counter()
    plan = plan_sequences(n_frames, np.random.default_rng([seed, 0]), spec)
    out_root.parent.mkdir(parents=True, exist_ok=True)
    for stale in out_root.parent.glob(f".{out_root.name}.tmp-*"):  # left by a killed run
        shutil.rmtree(stale, ignore_errors=True)
    tmp = out_root.parent / f".{out_root.name}.tmp-{os.getpid()}"
    try:
        results = map_frames(_run_sequence, [(tmp, seed, p, spec) for p in plan], workers=workers,
                             desc="synth sequences")
        layout = VodLayout(tmp)
        for split in ("train", "val"):
            ids = [frame_id(p.first + i) for p in plan if p.split == split for i in range(p.length)]
            for sensor in SENSOR_DIRS:
                write_frame_ids(layout.image_set(split, sensor), ids)
        summary = _summary(plan, results, seed, n_frames)
        summary["bytes"] = _tree_bytes(tmp)
        write_json(tmp / "synth.json", {"generator": "lerojd.data.synth", "seed": seed, "n_frames": n_frames,
                                        "spec": asdict(spec), "summary": summary})
        if out_root.exists():
            trash = out_root.parent / f".{out_root.name}.old-{os.getpid()}"
            out_root.rename(trash)
            tmp.rename(out_root)
            shutil.rmtree(trash)
        else:
            tmp.rename(out_root)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    summary["seconds"] = round(time.perf_counter() - start, 2)
    return summary


def _summary(plan: list[SequencePlan], results: list[dict], seed: int, n_frames: int) -> dict:
    frames = [f for r in results for f in r["frames"]]
    counts = Counter(name for f in frames for name in f["names"])
    return {
        "seed": seed,
        "frames": n_frames,
        "sequences": len(plan),
        "sequence_list": [{"first": frame_id(p.first), "frames": p.length, "split": p.split, "ego": r["mode"]}
                          for p, r in zip(plan, results, strict=True)],
        "ego_modes": dict(sorted(Counter(r["mode"] for r in results).items())),
        "splits": {s: sum(p.length for p in plan if p.split == s) for s in ("train", "val")},
        "objects_per_class": {c: counts[c] for c in VOD_CLASSES if counts[c]},
        "objects_per_frame": round(sum(counts.values()) / n_frames, 2),
        "lidar_points_per_frame": round(float(np.mean([f["lidar"] for f in frames])), 1),
        "lidar_rows_per_frame": round(2 * float(np.mean([f["lidar"] for f in frames])), 1),
        "radar_points_per_frame": {"1_scan": round(float(np.mean([f["radar1"] for f in frames])), 1),
                                   "5_scans": round(float(np.mean([f["radar5"] for f in frames])), 1)},
    }
