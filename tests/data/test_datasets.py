"""Sample assembly (L / RL / R, frames, thinning, FOV, ground truth) and augmentation."""

from __future__ import annotations

import numpy as np
import pytest

from lerojd.data import augment
from lerojd.data.boxes import points_in_boxes
from lerojd.data.calib import fov_mask
from lerojd.data.dataset import (
    AssemblyConfig,
    DetectionDataset,
    FrameAssembler,
    epoch_batches,
    range_mask_boxes,
    range_mask_points,
)
from lerojd.data.features import COLUMN
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import VodLayout, read_lidar, read_radar
from lerojd.errors import ConfigError
from tests.support.tiny_vod import RADAR, T_LIDAR_RADAR, write_tiny_vod

NO_FOV = AssemblyConfig(fov_only=False)


@pytest.fixture(scope="module")
def vod(tmp_path_factory):
    return write_tiny_vod(tmp_path_factory.mktemp("vod"), n_frames=4, split=(2, 1, 1))


def assembler(vod, modality, config=NO_FOV, thin=None):
    base = IndexSet.load(vod["base"]) if "L" in modality else None
    return FrameAssembler(VodLayout(vod["root"]), modality, base=base, thin=thin, config=config)


@pytest.mark.parametrize("modality, radar, lidar",
                         [("L", False, True), ("RL", True, True), ("R", True, False)])
def test_modalities_have_the_right_sensors(vod, modality, radar, lidar):
    frame = vod["frames"][0]
    points = assembler(vod, modality).points(frame)
    is_radar = points[:, COLUMN["is_radar"]]
    n_radar = len(read_radar(VodLayout(vod["root"]).radar_bin(frame)))
    n_lidar = len(read_lidar(VodLayout(vod["root"]).lidar_bin(frame)))
    assert (is_radar == 1).sum() == (n_radar if radar else 0)
    assert (is_radar == 0).sum() == (n_lidar if lidar else 0)
    if radar and lidar:  # radar rows first
        assert is_radar[:n_radar].all() and not is_radar[n_radar:].any()


def test_single_scan_radar_is_configurable(vod):
    frame = vod["frames"][0]
    five = assembler(vod, "R").points(frame)
    one = assembler(vod, "R", AssemblyConfig(radar_scans=1, fov_only=False)).points(frame)
    assert len(one) < len(five)
    assert (one[:, COLUMN["time"]] == 0).all()


def test_lidar_rows_are_moved_into_the_radar_frame(vod):
    frame = vod["frames"][1]
    raw = read_lidar(VodLayout(vod["root"]).lidar_bin(frame))
    points = assembler(vod, "L").points(frame)
    expected = raw[:, :3] @ np.linalg.inv(T_LIDAR_RADAR)[:3, :3].T + np.linalg.inv(T_LIDAR_RADAR)[:3, 3]
    np.testing.assert_allclose(points[:, :3], expected, atol=1e-4)
    np.testing.assert_array_equal(points[:, COLUMN["intensity"]], raw[:, 3])
    assert not points[:, COLUMN["rcs"]:COLUMN["time"] + 1].any()


def test_base_and_thin_index_sets_select_rows(vod):
    frame = vod["frames"][0]
    raw = read_lidar(VodLayout(vod["root"]).lidar_bin(frame))
    base_rows = np.arange(0, len(raw), 2)  # keep every other raw row
    thin_rows = np.arange(0, len(base_rows), 3)  # then every third base row
    base = IndexSet([frame], [base_rows])
    thin = IndexSet([frame], [thin_rows])
    a = FrameAssembler(VodLayout(vod["root"]), "L", base=base, thin=thin, config=NO_FOV)
    np.testing.assert_array_equal(a.lidar_rows(frame), raw[base_rows[thin_rows]])
    full = FrameAssembler(VodLayout(vod["root"]), "L", base=base, config=NO_FOV).points(frame)
    assert len(a.points(frame)) < len(full) < len(raw)


def test_thin_set_for_radar_only_is_an_error(vod):
    with pytest.raises(ConfigError, match="thinned"):
        FrameAssembler(VodLayout(vod["root"]), "R", thin=IndexSet.load(vod["base"]))
    with pytest.raises(ConfigError, match="unknown modality"):
        FrameAssembler(VodLayout(vod["root"]), "X")


def test_fov_filter_drops_points_outside_the_camera_view(vod):
    frame = vod["frames"][0]
    all_points = assembler(vod, "RL").points(frame)
    in_fov = assembler(vod, "RL", AssemblyConfig()).points(frame)
    keep = fov_mask(all_points[:, :3], RADAR.T_cam_sensor, RADAR.P2)
    assert 0 < keep.sum() < len(all_points)  # the fixture has ground points behind the camera
    np.testing.assert_array_equal(in_fov, all_points[keep])


def test_ground_truth_boxes_are_in_the_radar_frame(vod):
    frame = vod["frames"][2]
    boxes, labels = assembler(vod, "R").ground_truth(frame)
    truth, names = vod["truth"][frame]
    np.testing.assert_allclose(boxes[:, :6], truth[:, :6], atol=1e-3)
    yaw_err = np.angle(np.exp(1j * (boxes[:, 6] - truth[:, 6])))
    np.testing.assert_allclose(yaw_err, 0, atol=1e-3)
    assert labels.tolist() == [("Car", "Pedestrian", "Cyclist").index(n) for n in names]
    # the fixture's radar points were drawn inside the boxes: they must still be inside
    radar = read_radar(VodLayout(vod["root"]).radar_bin(frame))
    assert points_in_boxes(radar[:, :3], boxes).any(axis=1).all()


def test_epoch_batches_are_a_seeded_permutation():
    a = epoch_batches(10, 4, seed=3, epoch=1)
    assert [len(b) for b in a] == [4, 4, 2]
    assert sorted(i for b in a for _, i in b) == list(range(10))
    assert a == epoch_batches(10, 4, seed=3, epoch=1)
    assert a != epoch_batches(10, 4, seed=3, epoch=2) and a != epoch_batches(10, 4, seed=4, epoch=1)
    assert [len(b) for b in epoch_batches(10, 4, 0, 0, drop_last=True)] == [4, 4]


def test_training_samples_are_reproducible_and_consistent(vod):
    rl = assembler(vod, "RL")
    ds = DetectionDataset(rl, vod["frames"], augment_config=augment.AugmentConfig(flip_prob=0.5), seed=1,
                          point_range=(0, -25.6, -3, 51.2, 25.6, 2), training=True,
                          teacher=assembler(vod, "L"))
    keys = [(e, i) for e in range(4) for i in range(len(ds))]
    samples = [ds[k] for k in keys]
    again = ds[keys[5]]
    np.testing.assert_array_equal(again["points"], samples[5]["points"])
    assert again["aug"] == samples[5]["aug"]
    assert {s["aug"]["flip"] for s in samples} == {True, False}
    for s in samples:  # every augmented radar point stays inside its augmented box
        radar = s["points"][s["points"][:, COLUMN["is_radar"]] == 1]
        assert points_in_boxes(radar[:, :3], s["gt_boxes"]).any(axis=1).mean() > 0.95
        assert "teacher_points" in s and not s["teacher_points"][:, COLUMN["is_radar"]].any()
    plain = ds[0]  # an integer key: no augmentation
    assert plain["aug"] == augment.IDENTITY.as_dict()


def test_teacher_sees_the_students_augmentation(vod):
    student, teacher = assembler(vod, "R"), assembler(vod, "L")
    cfg = augment.AugmentConfig(flip_prob=1.0, scale_min=1.05, scale_max=1.05, shuffle_points=False)
    ds = DetectionDataset(student, vod["frames"], augment_config=cfg, training=True, teacher=teacher)
    s = ds[(0, 0)]
    raw_teacher = teacher.points(vod["frames"][0])
    np.testing.assert_allclose(s["teacher_points"][:, 1], -1.05 * raw_teacher[:, 1], rtol=1e-6)


def test_range_mask_drops_boxes_with_no_corner_inside():
    boxes = np.array([[10, 0, 0, 4, 2, 1.5, 0], [-5, 0, 0, 4, 2, 1.5, 0], [-1.0, 0, 0, 4, 2, 1.5, 0]])
    assert range_mask_boxes(boxes, (0, -25.6, -3, 51.2, 25.6, 2)).tolist() == [True, False, True]


# ------------------------------------------------------------------------------------------- augmentation


def test_flip_and_scale_apply_consistently_to_points_and_boxes():
    rng = np.random.default_rng(0)
    boxes = np.array([[10.0, 3.0, 0.2, 3.9, 1.6, 1.5, 0.4], [20.0, -6.0, 0.0, 0.8, 0.6, 1.7, -2.0]])
    points = np.zeros((200, 9), dtype=np.float32)
    for k, b in enumerate(boxes):
        local = (rng.random((100, 3)) - 0.5) * b[3:6] * 0.9
        c, s = np.cos(b[6]), np.sin(b[6])
        points[k * 100:(k + 1) * 100, :3] = np.column_stack([c * local[:, 0] - s * local[:, 1] + b[0],
                                                             s * local[:, 0] + c * local[:, 1] + b[1],
                                                             local[:, 2] + b[2]])
    points[:, 3:8] = rng.normal(size=(200, 5))
    params = augment.AugParams(flip=True, scale=1.04)
    p, b = augment.apply_points(params, points), augment.apply_boxes(params, boxes)
    inside = points_in_boxes(p[:, :3], b)
    assert inside[:100, 0].all() and inside[100:, 1].all() and not inside[:100, 1].any()
    np.testing.assert_allclose(p[:, 1], -1.04 * points[:, 1], rtol=1e-6)
    np.testing.assert_allclose(b[:, 3:6], 1.04 * boxes[:, 3:6], rtol=1e-6)
    np.testing.assert_allclose(b[:, 6], -boxes[:, 6], rtol=1e-6)
    np.testing.assert_array_equal(p[:, 3:], points[:, 3:])  # radar / lidar attributes untouched
    assert points[0, 1] != p[0, 1]  # inputs are not modified in place


def test_same_generator_same_draw():
    cfg = augment.AugmentConfig()
    a = [augment.draw(cfg, np.random.default_rng(7)) for _ in range(3)]
    assert a[0] == a[1] == a[2]
    draws = [augment.draw(cfg, np.random.default_rng(s)) for s in range(200)]
    scales = np.array([d.scale for d in draws])
    assert 0.95 <= scales.min() and scales.max() <= 1.05
    assert 60 < sum(d.flip for d in draws) < 140
    assert augment.draw(augment.AugmentConfig(flip_prob=0.0), np.random.default_rng(0)).flip is False


def test_each_draw_depends_on_seed_epoch_and_sample(vod):
    # docs/conventions.md, section 9: every augmentation and shuffle comes from (seed, epoch, sample index)
    ds = DetectionDataset(assembler(vod, "R"), vod["frames"], augment_config=augment.AugmentConfig(), seed=1,
                          training=True)
    scale = {(s, e, i): DetectionDataset(ds.assembler, ds.frames, augment_config=ds.augment_config, seed=s,
                                         training=True)[(e, i)]["aug"]["scale"]
             for s in (1, 2) for e in (0, 1) for i in (0, 1)}
    assert len(set(scale.values())) == len(scale)  # continuous draws: any change of the key changes them
    assert ds[(1, 1)]["aug"]["scale"] == scale[(1, 1, 1)]


def test_the_point_range_mask_is_inclusive_in_x_and_y_only():
    points = np.array([[0.0, -25.6, 9.0], [51.2, 25.6, -9.0], [30.0, 0.0, 0.0], [51.3, 0.0, 0.0],
                       [-0.1, 0.0, 0.0], [10.0, 25.7, 0.0], [10.0, -25.7, 0.0]])
    keep = range_mask_points(points, (0.0, -25.6, -3.0, 51.2, 25.6, 2.0))
    assert keep.tolist() == [True, True, True, False, False, False, False]


def test_drop_last_drops_only_a_short_last_batch():
    assert [len(b) for b in epoch_batches(8, 4, 0, 0, drop_last=True)] == [4, 4]
    assert [len(b) for b in epoch_batches(9, 4, 0, 0, drop_last=True)] == [4, 4]
    assert [len(b) for b in epoch_batches(3, 4, 0, 0, drop_last=True)] == []


def test_scaling_scales_every_coordinate_about_the_sensor():
    points = np.array([[10.0, -2.0, 1.5, 7.0, 1.0, 2.0, -1.0, 0.0, 1.0]], dtype=np.float32)
    out = augment.apply_points(augment.AugParams(flip=False, scale=0.95), points)
    np.testing.assert_allclose(out[0, :3], [9.5, -1.9, 1.425], rtol=1e-6)
    np.testing.assert_array_equal(out[0, 3:], points[0, 3:])
    box = augment.apply_boxes(augment.AugParams(flip=True, scale=1.05), np.array([[10.0, 2.0, -0.5, 4, 2, 1.5, 0.3]]))
    np.testing.assert_allclose(box[0], [10.5, -2.1, -0.525, 4.2, 2.1, 1.575, -0.3], rtol=1e-6)


def test_the_loader_order_is_redrawn_every_epoch():
    # the keys carry the epoch; the order itself must also change with it (docs/conventions.md, section 9)
    def order(seed, epoch):
        return [i for batch in epoch_batches(50, 8, seed, epoch) for _, i in batch]

    assert order(3, 1) == order(3, 1) and sorted(order(3, 1)) == list(range(50))
    assert len({tuple(order(3, e)) for e in range(5)}) == 5
    assert order(3, 1) != order(4, 1)
