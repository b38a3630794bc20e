"""Sequence split (paper Sec. 4.1) and lidar de-duplication."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lerojd.cli import main as lerojd
from lerojd.data.calib import format_calib, transform_points
from lerojd.data.dedup import DEFAULT_CROPS, base_indices, crop_mask, unique_rows
from lerojd.data.indexsets import IndexSet
from lerojd.data.split import find_sequences, frames_in_ranges, split_sequences
from lerojd.data.vod import VodLayout, read_lidar, write_frame_ids, write_points
from lerojd.errors import ConfigError


def ids(a, b):
    return [f"{i:05d}" for i in range(a, b)]


def test_sequences_break_on_gaps_and_jumps():
    frames = ids(0, 10) + ids(20, 25)
    positions = np.zeros((15, 3))
    positions[:, 0] = np.arange(15) * 1.0
    positions[6:10, 0] += 100.0  # odometry jump inside the consecutive ids 0..9
    sequences = find_sequences(frames, positions, max_step=5.0)
    assert [len(s) for s in sequences] == [6, 4, 5]
    assert sequences[2][0] == "00020"


def test_split_whole_sequences_near_target_and_seeded():
    rng = np.random.default_rng(0)
    sizes = rng.integers(20, 80, size=30)
    starts = np.concatenate([[0], np.cumsum(sizes)])
    sequences = [ids(a, b) for a, b in zip(starts[:-1], starts[1:], strict=True)]
    train, val = split_sequences(sequences, 0.2, seed=3)
    assert set(train).isdisjoint(val) and len(train) + len(val) == sizes.sum()
    assert abs(len(val) / sizes.sum() - 0.2) < 80 / sizes.sum()  # within one sequence of the target
    for s in sequences:  # whole sequences only
        assert set(s) <= set(val) or set(s) <= set(train)
    assert split_sequences(sequences, 0.2, seed=3) == (train, val)
    assert split_sequences(sequences, 0.2, seed=4) != (train, val)


def test_split_needs_two_sequences():
    with pytest.raises(ConfigError, match="cannot split 1 sequence"):
        split_sequences([ids(0, 10)], 0.2, 0)
    with pytest.raises(ConfigError, match=r"split\.val_fraction"):
        split_sequences([ids(0, 10), ids(10, 20)], 1.5, 0)


def test_ranges():
    assert frames_in_ranges(ids(0, 10), [[2, 3], [8, 20]], "k") == ["00002", "00003", "00008", "00009"]
    with pytest.raises(ConfigError, match=r"split\.ranges\.val\[0\]"):
        frames_in_ranges(ids(0, 10), [[5, 2]], "split.ranges.val")


def test_unique_rows_removes_exact_duplicates_only():
    rng = np.random.default_rng(0)
    points = rng.normal(size=(500, 4)).astype(np.float32)
    near = points[:10].copy()
    near[:, 3] += np.float32(1e-3)  # same xyz, other reflectance: not a duplicate
    doubled = np.concatenate([points, points, near])
    kept = unique_rows(doubled)
    assert len(kept) == 510
    np.testing.assert_array_equal(kept[:500], np.arange(500))  # first copies, file order kept
    assert len(np.unique(doubled[kept], axis=0)) == len(kept)


def test_base_indices_counts():
    points = np.array([[1, 0, 0, 1], [1, 0, 0, 1], [60, 0, 0, 1], [-1, 0, 0, 1], [5, 30, 0, 1], [5, 1, 0, 1]],
                      dtype=np.float32)
    kept, counts = base_indices(points, crop=(0.0, -25.6, 52.2, 25.6))
    np.testing.assert_array_equal(kept, [0, 5])
    assert counts == {"raw": 6, "cropped_out": 3, "duplicates": 1, "kept": 2}
    assert crop_mask(points[:, :3], None).all()


def doubled_cloud(seed: int = 0, n: int = 4000) -> np.ndarray:
    """Lidar-frame points over more than the radar view (x -5..60 m, |y| < 35 m), each stored twice (as VoD)."""
    rng = np.random.default_rng(seed)
    xyz = np.column_stack([rng.uniform(-5, 60, n), rng.uniform(-35, 35, n), rng.uniform(-2, 1, n)])
    lidar = np.column_stack([xyz, rng.uniform(0, 1, n)]).astype(np.float32)
    return np.concatenate([lidar, lidar])


def test_radar_frame_crop_keeps_exactly_the_detection_range(frame_calib):
    """Cropped in the radar frame: every kept point lies inside the crop there, and every distinct point
    inside it is kept; the release's lidar-frame crop instead drops points inside the detection range."""
    points = doubled_cloud()
    crop = DEFAULT_CROPS["radar"]
    radar_xyz = transform_points(frame_calib.T_radar_lidar, points[:, :3])
    kept, counts = base_indices(points, crop, frame_calib.T_radar_lidar)
    assert crop_mask(radar_xyz[kept], crop).all()
    inside = np.nonzero(crop_mask(radar_xyz, crop))[0]
    assert {tuple(r) for r in points[inside]} == {tuple(r) for r in points[kept]}  # nothing inside dropped
    assert counts["kept"] == len(kept) == len(inside) // 2 and counts["duplicates"] == len(kept)
    lidar_kept, _ = base_indices(points, DEFAULT_CROPS["lidar"])
    lost = set(map(tuple, points[kept])) - set(map(tuple, points[lidar_kept]))
    lost_xyz = transform_points(frame_calib.T_radar_lidar, np.array(sorted(lost), dtype=np.float32)[:, :3])
    far, side = lost_xyz[:, 0] > 49.0, np.abs(lost_xyz[:, 1]) > 24.0  # radar ~2.5 m ahead, slightly yawed
    assert far.sum() > 10 and (far | side).all()


def write_vod(root, frame_calib, frames=("00000", "00001", "00002")):
    layout = VodLayout(root / "vod")
    for i, frame in enumerate(frames):
        write_points(layout.lidar_bin(frame), doubled_cloud(seed=i, n=1500))
        calibs = ((layout.lidar_calib(frame), frame_calib.lidar), (layout.radar_calib(frame), frame_calib.radar))
        for path, calib in calibs:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(format_calib(calib))
    for name, frame in zip(("train", "val", "test"), frames, strict=True):
        write_frame_ids(root / "split" / f"{name}.txt", [frame])
    return layout


def dedup_cli(root, out, *extra):
    assert lerojd(["dedup", "--data-root", str(root / "vod"), "--split-dir", str(root / "split"),
                   "--out", str(out / "base.npz"), "--manifest", str(out / "base.json"), *extra]) == 0
    return IndexSet.load(out / "base.npz"), json.loads((out / "base.json").read_text())


def test_dedup_command_crops_in_the_radar_frame_and_keeps_the_release_crop_as_an_option(tmp_path, frame_calib):
    layout = write_vod(tmp_path, frame_calib)
    base, manifest = dedup_cli(tmp_path, tmp_path / "radar")
    assert manifest["crop_frame"] == "radar" and manifest["crop"] == list(DEFAULT_CROPS["radar"])
    release, release_manifest = dedup_cli(tmp_path, tmp_path / "lidar", "--crop-frame", "lidar")
    assert release_manifest["crop"] == [0.0, -25.6, 52.2, 25.6] and release_manifest["crop_frame"] == "lidar"
    for frame in base.frames:
        raw = read_lidar(layout.lidar_bin(frame))
        radar_xyz = transform_points(layout.calib(frame).T_radar_lidar, raw[:, :3])
        assert crop_mask(radar_xyz[base[frame]], DEFAULT_CROPS["radar"]).all()
        # the lidar option is the old result: crop the raw lidar-frame rows, then drop duplicates
        inside = np.nonzero(crop_mask(raw[:, :3], (0.0, -25.6, 52.2, 25.6)))[0]
        np.testing.assert_array_equal(release[frame], inside[unique_rows(raw[inside])])
    with pytest.raises(SystemExit):  # argparse names the bad choice
        dedup_cli(tmp_path, tmp_path / "camera", "--crop-frame", "camera")
    assert not (tmp_path / "camera" / "base.npz").exists()
