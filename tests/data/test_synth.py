"""The embedded mini-VoD generator: layout read back by the VoD readers, sensor physics, labels, determinism,
atomic output, the CLI and the frame figure."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lerojd import cli
from lerojd.data.boxes import box_corners, camera_to_sensor, points_in_boxes
from lerojd.data.calib import IMAGE_SIZE, project_to_image, transform_points
from lerojd.data.split import find_sequences
from lerojd.data.synth import SynthSpec, generate, plan_sequences
from lerojd.data.synth.lidar import scan
from lerojd.data.synth.scene import BUILDING, BoxSet
from lerojd.data.synth.sensors import FX, LidarSpec, pose
from lerojd.data.vod import VOD_CLASSES, VodLayout, read_frame_ids, read_labels, read_lidar, read_pose, read_radar
from lerojd.errors import LerojdError
from lerojd.report.fig_frame import render_frame

N_FRAMES, SEED = 12, 2  # seed 2 gives a standing and a driving sequence among its three


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    out = tmp_path_factory.mktemp("synth") / "vod"
    summary = generate(out, n_frames=N_FRAMES, seed=SEED)
    return out, summary


def frames(root_dir) -> list[str]:
    layout = VodLayout(root_dir)
    return sorted(read_frame_ids(layout.image_set("train")) + read_frame_ids(layout.image_set("val")))


def label_boxes(layout: VodLayout, frame: str, sensor: str):
    """Labels of a frame and their boxes (K, 7) in the lidar or radar frame."""
    labels, calib = read_labels(layout.label(frame)), layout.calib(frame)
    T = calib.T_radar_lidar if sensor == "radar" else np.eye(4)
    return labels, camera_to_sensor(labels.loc, labels.dims_hwl, labels.ry, calib.T_cam_lidar, T)


# ------------------------------------------------------------------------------------------------ layout


def test_layout_reads_back(root):
    out, summary = root
    layout = VodLayout(out)
    ids = frames(out)
    assert ids == [f"{i:05d}" for i in range(N_FRAMES)]  # consecutive frame ids
    train, val = (read_frame_ids(layout.image_set(s)) for s in ("train", "val"))
    assert not set(train) & set(val) and train and val
    for sensor in ("radar", "radar_5frames"):  # every sensor folder carries the same image sets
        assert read_frame_ids(layout.image_set("train", sensor)) == train
        assert read_frame_ids(layout.image_set("val", sensor)) == val
    n_labels = 0
    for frame in ids:
        assert read_lidar(layout.lidar_bin(frame)).shape[1] == 4
        for scans in (1, 5):
            assert read_radar(layout.radar_bin(frame, scans)).shape[1] == 7
        calib = layout.calib(frame)
        assert calib.P2[0, 0] == pytest.approx(1495.47, abs=0.01) and calib.P2[1, 2] == pytest.approx(624.90, abs=0.01)
        np.testing.assert_allclose(calib.lidar.R0, np.eye(3))
        # the radar sits ~2.5 m ahead of the lidar and ~0.9 m lower (VoD's rig)
        ahead, left, up = calib.T_lidar_radar[:3, 3]
        assert 2.3 < ahead < 2.7 and abs(left) < 0.4 and -1.0 < up < -0.8
        assert "odomToCamera" in read_pose(layout.pose(frame))
        n_labels += len(read_labels(layout.label(frame)))
    assert n_labels == sum(summary["objects_per_class"].values())
    manifest = json.loads((out / "synth.json").read_text())
    assert manifest["seed"] == SEED and manifest["n_frames"] == N_FRAMES


def test_every_lidar_point_is_written_twice(root):
    layout = VodLayout(root[0])
    for frame in frames(root[0]):
        points = read_lidar(layout.lidar_bin(frame))
        _, counts = np.unique(points, axis=0, return_counts=True)
        assert len(points) > 10_000 and np.all(counts == 2)


def test_radar_time_columns(root):
    layout = VodLayout(root[0])
    for frame in frames(root[0]):
        five, one = read_radar(layout.radar_bin(frame, 5)), read_radar(layout.radar_bin(frame, 1))
        assert set(np.unique(five[:, 6])) == {0.0, -1.0, -2.0, -3.0, -4.0}
        assert np.all(one[:, 6] == 0) and not np.signbit(one[:, 6]).any()  # 0.0 as VoD writes, not -0.0
        np.testing.assert_array_equal(one, five[five[:, 6] == 0])  # radar/ is the current scan of radar_5frames/
        assert 50 < len(five) < 1000


# ------------------------------------------------------------------------------------------------ labels


def test_labels_are_vod_like(root):
    layout = VodLayout(root[0])
    sizes = {"Car": [], "Pedestrian": [], "Cyclist": []}
    for frame in frames(root[0]):
        lines = layout.label(frame).read_text().splitlines()
        assert all(len(line.split()) == 16 and line.split()[-1].startswith("1") for line in lines)
        labels, boxes = label_boxes(layout, frame, "lidar")
        assert set(labels.name) <= set(VOD_CLASSES)
        assert set(labels.occluded) <= {0, 1, 2}
        assert np.all(np.hypot(boxes[:, 0], boxes[:, 1]) <= 50.5)
        assert np.all(labels.loc[:, 2] > 0)
        for name, l_w_h in zip(labels.name, boxes[:, 3:6], strict=True):
            if name in sizes:
                sizes[name].append(l_w_h)
    for name, expected in (("Car", (3.9, 1.65, 1.5)), ("Pedestrian", (0.55, 0.6, 1.72)), ("Cyclist", (1.8, 0.6, 1.72))):
        assert len(sizes[name]) >= 5, name
        np.testing.assert_allclose(np.mean(sizes[name], axis=0), expected, atol=0.3)


def test_2d_boxes_are_projected_3d_corners(root):
    """Corners of the label's box, upright in the lidar frame as VoD defines it, projected through P2."""
    layout = VodLayout(root[0])
    checked = 0
    for frame in frames(root[0]):
        labels, boxes = label_boxes(layout, frame, "lidar")
        corners = transform_points(layout.calib(frame).T_cam_lidar, box_corners(boxes).reshape(-1, 3))
        uv, depth = project_to_image(corners, layout.calib(frame).P2)
        assert np.all(depth > 0)
        uv = uv.reshape(-1, 8, 2)
        w, h = IMAGE_SIZE
        expected = np.column_stack([np.clip(uv[..., 0].min(1), 0, w - 1), np.clip(uv[..., 1].min(1), 0, h - 1),
                                    np.clip(uv[..., 0].max(1), 0, w - 1), np.clip(uv[..., 1].max(1), 0, h - 1)])
        np.testing.assert_allclose(labels.bbox, expected, atol=0.05)  # written with 2 decimals
        checked += len(labels)
    assert checked > 50


def test_near_cars_hold_radar_points(root):
    layout = VodLayout(root[0])
    counts = []
    for frame in frames(root[0]):
        labels, boxes = label_boxes(layout, frame, "radar")
        radar = read_radar(layout.radar_bin(frame, 5))
        near = (labels.name == "Car") & (labels.loc[:, 2] < 20) & (labels.occluded == 0)
        grown = boxes[near] + np.array([0, 0, 0, 0.6, 0.6, 1.0, 0])  # radar's angular noise scatters points
        counts += list(points_in_boxes(radar[:, :3], grown).sum(axis=0))
    assert len(counts) >= 5
    assert np.mean(np.array(counts) >= 5) >= 0.8 and np.median(counts) >= 10


def test_poses_follow_ego_motion_and_separate_sequences(root):
    out, summary = root
    layout = VodLayout(out)
    ids = frames(out)
    camera = np.array([read_pose(layout.pose(f))["odomToCamera"][:3, 3] for f in ids])
    sequences = find_sequences(ids, camera, max_step=5.0)
    assert [len(s) for s in sequences] == [s["frames"] for s in summary["sequence_list"]]
    steps = np.linalg.norm(np.diff(camera, axis=0), axis=1)
    assert steps.max() > 100  # a new sequence: the odometry jumps
    assert np.all(steps[steps < 100] < 1.5)  # <= 15 m/s at 10 Hz


def test_compensated_velocity_matches_ego_speed_from_poses(root):
    """Static radar returns have v_r_compensated ~ 0, and v_r_comp - v_r = the radar's own radial speed,
    which must agree with the speed the pose files imply."""
    out, _ = root
    layout = VodLayout(out)
    ids = frames(out)
    camera = np.array([read_pose(layout.pose(f))["odomToCamera"][:3, 3] for f in ids])
    moving = 0
    for i in range(len(ids) - 1):
        speed = np.linalg.norm(camera[i + 1] - camera[i]) / 0.1
        if not 1.0 < speed < 20:  # standing, or a sequence boundary
            continue
        radar = read_radar(layout.radar_bin(ids[i], 1))
        static = np.abs(radar[:, 5]) < 0.3
        cos_x = radar[static, 0] / np.linalg.norm(radar[static, :3], axis=1)
        # a radar driving forward at `speed` sees static targets approach at speed * cos(angle to its x axis)
        np.testing.assert_allclose(np.median((radar[static, 5] - radar[static, 4]) / cos_x), speed, rtol=0.1)
        moving += 1
    assert moving >= 2


# ------------------------------------------------------------------------------------------------ lidar physics


def test_lidar_density_falls_with_range(root):
    layout = VodLayout(root[0])
    points = np.concatenate([read_lidar(layout.lidar_bin(f))[:, :3] for f in frames(root[0])])
    rho = np.hypot(points[:, 0], points[:, 1])
    density = [np.count_nonzero((rho >= lo) & (rho < hi)) / (hi**2 - lo**2) for lo, hi in ((5, 10), (15, 20), (30, 40))]
    assert density[0] > 3 * density[1] > 3 * density[2] > 0


def _boxes(rows) -> BoxSet:
    """Static boxes from rows (x, y, z centre, l, w, h) in the world frame, heading 0."""
    rows = np.asarray(rows, dtype=np.float64)
    n = len(rows)
    return BoxSet(rows[:, :3], rows[:, 3:6] / 2, np.zeros(n), np.full(n, 0.3), np.full(n, BUILDING))


def test_lidar_occlusion_by_hand():
    """A box 10 m ahead of a wall 30 m ahead: no return from the wall inside the box's shadow."""
    spec = LidarSpec()
    world = _boxes([[30.0, 0.0, 5.0, 1.0, 40.0, 10.0], [10.0, 0.0, 1.0, 1.0, 2.0, 2.0]])
    empty = BoxSet(*(np.zeros((0, 3)),) * 2, *(np.zeros(0),) * 2, np.zeros(0, dtype=np.int64))
    sweep = scan(pose([0.0, 0.0, 1.8]), world, empty, np.zeros(0, dtype=np.int64), np.zeros((0, 7)),
                 np.random.default_rng(0), spec)
    xyz = sweep.world
    az = np.arctan2(xyz[:, 1], xyz[:, 0])
    el = np.arctan2(xyz[:, 2] - 1.8, np.hypot(xyz[:, 0], xyz[:, 1]))
    # directions strictly inside the near box's silhouette (x from 9.5 m, |y| < 1, z in [0, 2])
    shadow = (np.abs(az) < np.arctan(0.9 / 10.5)) & (el < np.arctan(0.1 / 10.5)) & (el > np.arctan(-1.7 / 9.5))
    assert shadow.sum() > 50
    assert np.all(xyz[shadow, 0] < 10.6)  # all on the near box
    wall = (xyz[:, 0] > 29.4) & (xyz[:, 2] > 0.1) & (np.abs(az) < np.deg2rad(30))
    assert wall.sum() > 200 and np.all(sweep.static[wall] == 0)
    assert np.all(sweep.static[shadow] == 1)


def test_lidar_occlusion_in_generated_frames(root):
    """Along the ray of a lidar point on a labelled car, no other point lies farther away."""
    layout = VodLayout(root[0])
    step = np.deg2rad(LidarSpec().azimuth_step_deg)
    checked = 0
    for frame in frames(root[0]):
        points = np.unique(read_lidar(layout.lidar_bin(frame)), axis=0)[:, :3].astype(np.float64)
        labels, boxes = label_boxes(layout, frame, "lidar")
        on_car = points_in_boxes(points, boxes[labels.name == "Car"]).any(axis=1)
        unit = points / np.linalg.norm(points, axis=1, keepdims=True)
        r = np.linalg.norm(points, axis=1)
        for i in np.nonzero(on_car)[0][::25]:
            same_ray = unit @ unit[i] > np.cos(step / 4)  # rays are >= one azimuth step apart
            assert not np.any(same_ray & (r > r[i] + 0.5))
            checked += 1
    assert checked > 20


# ------------------------------------------------------------------------------------------------ determinism


def test_same_seed_same_bytes_other_seed_other_data(tmp_path):
    a = tmp_path / "a"
    b = tmp_path / "b"
    c = tmp_path / "c"
    generate(a, n_frames=4, seed=7)
    generate(b, n_frames=4, seed=7)
    generate(c, n_frames=4, seed=8)
    files = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    assert len(files) > 4 * 10
    for rel in files:
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel
    rel = "lidar/training/velodyne/00000.bin"
    assert (a / rel).read_bytes() != (c / rel).read_bytes()


def test_plan_keeps_whole_sequences_and_two_training_sequences():
    for n in (3, 12, 100, 320):
        plan = plan_sequences(n, np.random.default_rng([0, 0]), SynthSpec())
        assert sum(p.length for p in plan) == n and all(p.length >= 1 for p in plan)
        assert [p.first for p in plan] == list(np.cumsum([0] + [p.length for p in plan])[:-1])
        assert sum(p.split == "train" for p in plan) >= 2 and any(p.split == "val" for p in plan)
    val = sum(p.length for p in plan if p.split == "val")
    assert 0.2 < val / 320 < 0.4  # SynthSpec.val_share 0.3


# ------------------------------------------------------------------------------------------------ output, CLI


def test_interrupted_run_leaves_nothing(tmp_path, monkeypatch):
    import lerojd.data.synth as synth

    def fail(*args, **kwargs):
        raise RuntimeError("interrupted")

    monkeypatch.setattr(synth, "write_frame_ids", fail)
    with pytest.raises(RuntimeError, match="interrupted"):
        generate(tmp_path / "vod", n_frames=2, seed=0)
    assert list(tmp_path.iterdir()) == []


def test_existing_tree_is_not_overwritten(tmp_path):
    (tmp_path / "vod").mkdir()
    with pytest.raises(LerojdError, match="already exists"):
        generate(tmp_path / "vod", n_frames=1)


def test_cli_synth_and_fig_frame(tmp_path, capsys):
    out, summary_path, png = tmp_path / "vod", tmp_path / "summary.json", tmp_path / "frame.png"
    assert cli.main(["synth", "--out", str(out), "--frames", "3", "--seed", "1", "--summary", str(summary_path)]) == 0
    printed = capsys.readouterr().out
    assert "3 frames" in printed and "radar points per frame" in printed
    summary = json.loads(summary_path.read_text())
    assert summary["frames"] == 3
    assert summary["lidar_rows_per_frame"] == pytest.approx(2 * summary["lidar_points_per_frame"], abs=0.1)
    assert cli.main(["synth", "--out", str(out), "--frames", "3"]) == 2  # exists, no --force
    assert cli.main(["fig-frame", "--data-root", str(out), "--frame", "00001", "--out-png", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_render_frame_writes_png_and_pdf(tmp_path):
    rng = np.random.default_rng(0)
    boxes = np.array([[10.0, 2.0, 0.0, 3.9, 1.6, 1.5, 0.3], [15.0, -4.0, 0.0, 0.6, 0.6, 1.7, 0.0],
                      [20.0, 5.0, 0.0, 1.7, 0.5, 1.0, 1.0]])
    render_frame(rng.uniform(0, 40, (500, 3)), rng.uniform(0, 40, (30, 3)), boxes, ["Car", "Pedestrian", "bicycle"],
                 tmp_path / "f.png", tmp_path / "f.pdf", radar_velocity=rng.normal(0, 3, 30), fov_deg=60)
    assert (tmp_path / "f.png").stat().st_size > 1000 and (tmp_path / "f.pdf").read_bytes()[:4] == b"%PDF"
    with pytest.raises(ValueError, match="names"):
        render_frame(np.zeros((1, 3)), np.zeros((0, 3)), boxes, ["Car"], tmp_path / "g.png")


def test_focal_length_is_vods():
    assert FX == pytest.approx(1495.47, abs=0.01)
