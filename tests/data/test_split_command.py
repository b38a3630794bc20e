"""`lerojd split` on a hand-made layout: the official val set is the test split, sequences are cut where the
camera jumps (its position from the pose files' odomToCamera), and ranges may not overlap."""

from __future__ import annotations

import json

import numpy as np

from lerojd.cli import main as lerojd
from lerojd.data.vod import VodLayout, read_frame_ids, write_frame_ids, write_pose
from tests.support.rig import rot_z


def ids(a, b):
    return [f"{i:05d}" for i in range(a, b)]


def write_layout(root):
    """Official train 00000-00029 in three drives (the camera jumps 200 m at 00010 and 00020), val 00030-00034.
    odomToCamera maps the camera frame into the odometry frame, as VoD's (docs/vod.md, section 5): its
    translation is the camera's position, while the camera turns as it drives."""
    layout = VodLayout(root)
    for i, frame in enumerate(ids(0, 35)):
        T_odom_cam = np.eye(4)
        T_odom_cam[:3, :3] = rot_z(0.3 * i)
        T_odom_cam[:3, 3] = [1.0 * i + 200.0 * (i // 10), 50.0, 0.0]
        write_pose(layout.pose(frame), {"odomToCamera": T_odom_cam})
    write_frame_ids(layout.image_set("train"), ids(0, 30))
    write_frame_ids(layout.image_set("val"), ids(30, 35))
    return layout


def test_sequences_split_and_the_official_val_is_test(tmp_path):
    write_layout(tmp_path / "vod")
    out = tmp_path / "split"
    assert lerojd(["split", "--data-root", str(tmp_path / "vod"), "--val-fraction", "0.3", "--out-dir", str(out)]) == 0
    record = json.loads((out / "split.json").read_text())
    assert [(s["first"], s["frames"]) for s in record["sequences"]] == [("00000", 10), ("00010", 10), ("00020", 10)]
    assert read_frame_ids(out / "test.txt") == ids(30, 35)
    train, val = read_frame_ids(out / "train.txt"), read_frame_ids(out / "val.txt")
    assert len(val) == 10 and len(train) == 20 and not set(train) & set(val)


def test_ranges_must_not_overlap(tmp_path, capsys):
    write_layout(tmp_path / "vod")
    args = ["split", "--data-root", str(tmp_path / "vod"), "--method", "ranges", "--out-dir", str(tmp_path / "s")]
    assert lerojd([*args, "--train-ranges", "0-19", "--val-ranges", "15-29"]) == 2
    assert "overlap" in capsys.readouterr().err
    assert lerojd([*args, "--train-ranges", "0-19", "--val-ranges", "20-29"]) == 0
    assert read_frame_ids(tmp_path / "s" / "val.txt") == ids(20, 30)
