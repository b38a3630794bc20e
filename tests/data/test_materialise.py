"""The data stages as commands on a small hand-made VoD tree: dedup, thin chain, manifests, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lerojd.cli import main as lerojd
from lerojd.data import thinout
from lerojd.data.calib import format_calib, transform_points
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import VodLayout, read_lidar, read_radar, write_frame_ids, write_points

FRAMES = ["00000", "00001", "00002", "00003"]


@pytest.fixture
def vod_root(tmp_path, frame_calib):
    """Four frames: lidar stored twice per point (as VoD), 5-scan radar, both calib files."""
    root = tmp_path / "vod"
    layout = VodLayout(root)
    rng = np.random.default_rng(0)
    for frame in FRAMES:
        xyz = np.column_stack([rng.uniform(1, 50, 3000), rng.uniform(-20, 20, 3000), rng.uniform(-2, 1, 3000)])
        lidar = np.column_stack([xyz, rng.uniform(0, 1, 3000)]).astype(np.float32)
        write_points(layout.lidar_bin(frame), np.concatenate([lidar, lidar]))
        radar = np.column_stack([rng.uniform(2, 40, 60), rng.uniform(-10, 10, (60, 2)), np.zeros((60, 4))])
        write_points(layout.radar_bin(frame), radar.astype(np.float32))
        calibs = ((layout.lidar_calib(frame), frame_calib.lidar), (layout.radar_calib(frame), frame_calib.radar))
        for path, calib in calibs:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(format_calib(calib))
    split = tmp_path / "split"
    write_frame_ids(split / "train.txt", FRAMES[:2])
    write_frame_ids(split / "val.txt", FRAMES[2:3])
    write_frame_ids(split / "test.txt", FRAMES[3:])
    return root


def run_dedup(vod_root, out):
    assert lerojd(["dedup", "--data-root", str(vod_root), "--split-dir", str(vod_root.parent / "split"),
                   "--out", str(out / "base.npz"), "--manifest", str(out / "base.json")]) == 0
    return IndexSet.load(out / "base.npz"), json.loads((out / "base.json").read_text())


def run_thin(vod_root, out, strategy, den, parent=None, *extra):
    args = ["thin", "--data-root", str(vod_root), "--base", str(out / "base.npz"), "--strategy", strategy,
            "--denominator", str(den), "--out", str(out / f"{strategy}{den}.npz"),
            "--manifest", str(out / f"{strategy}{den}.json"), *extra]
    if parent:
        args += ["--parent", str(out / f"{strategy}{parent}.npz")]
    return lerojd(args)


def test_dedup_removes_the_doubled_points(vod_root, tmp_path):
    base, manifest = run_dedup(vod_root, tmp_path)
    assert base.frames == FRAMES
    t = manifest["totals"]
    assert t["raw"] == 4 * 6000 and t["duplicates"] + t["kept"] + t["cropped_out"] == t["raw"]
    assert t["duplicates"] == t["kept"]  # every point inside the crop was stored exactly twice
    assert manifest["sha256"] and len(manifest["frames"]) == 4
    raw = read_lidar(VodLayout(vod_root).lidar_bin("00000"))
    assert len(np.unique(raw[base["00000"]], axis=0)) == len(base["00000"])


@pytest.mark.parametrize("strategy", thinout.STRATEGIES)
def test_thin_chain_nested_exact_counts_and_matches_thin(vod_root, tmp_path, strategy):
    base, _ = run_dedup(vod_root, tmp_path)
    parent = None
    sets = {}
    for den in (2, 4, 8):
        assert run_thin(vod_root, tmp_path, strategy, den, parent) == 0
        sets[den] = IndexSet.load(tmp_path / f"{strategy}{den}.npz")
        manifest = json.loads((tmp_path / f"{strategy}{den}.json").read_text())
        assert manifest["denominator"] == den and manifest["strategy"] == strategy
        parent = den
    layout = VodLayout(vod_root)
    for frame in FRAMES:
        n = len(base[frame])
        assert len(sets[8][frame]) == n // 8
        assert set(sets[8][frame]) <= set(sets[4][frame]) <= set(sets[2][frame])
    if strategy == "knn":  # the chain equals one thin() on the full cloud, radar through the calibration
        calib = layout.calib("00001")
        lidar = read_lidar(layout.lidar_bin("00001"))[base["00001"], :3]
        radar = transform_points(calib.T_lidar_radar, read_radar(layout.radar_bin("00001"))[:, :3])
        expected = thinout.thin("knn", lidar, 1 / 8, radar_xyz=radar)
        np.testing.assert_array_equal(np.sort(sets[8]["00001"]), np.sort(expected))


def test_thin_is_deterministic_and_seeded(vod_root, tmp_path):
    run_dedup(vod_root, tmp_path)
    run_thin(vod_root, tmp_path, "random", 2)
    first = IndexSet.load(tmp_path / "random2.npz")
    run_thin(vod_root, tmp_path, "random", 2)
    np.testing.assert_array_equal(IndexSet.load(tmp_path / "random2.npz").indices, first.indices)
    run_thin(vod_root, tmp_path, "random", 2, None, "--workers", "2")  # the workers do not change the draw
    np.testing.assert_array_equal(IndexSet.load(tmp_path / "random2.npz").indices, first.indices)
    run_thin(vod_root, tmp_path, "random", 2, None, "--seed", "1")
    assert not np.array_equal(IndexSet.load(tmp_path / "random2.npz").indices, first.indices)


def test_bad_frame_stops_without_partial_output(vod_root, tmp_path, capsys):
    run_dedup(vod_root, tmp_path)
    bad = VodLayout(vod_root).lidar_bin("00002")
    bad.write_bytes(bad.read_bytes()[:-6])  # truncated
    assert run_thin(vod_root, tmp_path, "voxel", 2) == 2
    assert "00002.bin" in capsys.readouterr().err
    assert not (tmp_path / "voxel2.npz").exists() and not (tmp_path / "voxel2.json").exists()
    assert not list(tmp_path.glob(".*tmp*"))


def test_thin_rejects_bad_requests(vod_root, tmp_path, capsys):
    run_dedup(vod_root, tmp_path)
    assert run_thin(vod_root, tmp_path, "layer", 2) == 2
    assert "unknown strategy 'layer'" in capsys.readouterr().err
    assert run_thin(vod_root, tmp_path, "random", 6) == 2
    assert "not 2^-k" in capsys.readouterr().err
    assert run_thin(vod_root, tmp_path, "random", 4) == 2  # 1/4 needs its parent 1/2
    assert "--parent is required" in capsys.readouterr().err


def test_each_frame_draws_from_its_own_seed(vod_root, tmp_path):
    # docs/conventions.md, section 4: the materialiser passes seed = (config seed, frame id) and step s, so a
    # frame's set is the halving of its own base cloud under that seed, whatever the other frames are
    base, _ = run_dedup(vod_root, tmp_path)
    assert run_thin(vod_root, tmp_path, "random", 2, None, "--seed", "7") == 0
    assert run_thin(vod_root, tmp_path, "random", 4, 2, "--seed", "7") == 0
    half, quarter = IndexSet.load(tmp_path / "random2.npz"), IndexSet.load(tmp_path / "random4.npz")
    layout = VodLayout(vod_root)
    for frame in FRAMES:
        lidar = read_lidar(layout.lidar_bin(frame))[base[frame], :3]
        kept = thinout.halve("random", lidar, seed=(7, int(frame)), step=1)
        np.testing.assert_array_equal(half[frame], kept)
        np.testing.assert_array_equal(quarter[frame], kept[thinout.halve("random", lidar[kept], seed=(7, int(frame)),
                                                                          step=2)])


def test_each_manifest_names_its_parent(vod_root, tmp_path):
    run_dedup(vod_root, tmp_path)
    assert run_thin(vod_root, tmp_path, "voxel", 2) == 0
    assert run_thin(vod_root, tmp_path, "voxel", 4, 2) == 0
    assert json.loads((tmp_path / "voxel2.json").read_text())["parent"] == "base"
    assert json.loads((tmp_path / "voxel4.json").read_text())["parent"] == str(tmp_path / "voxel2.npz")
