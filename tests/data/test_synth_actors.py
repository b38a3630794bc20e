"""The mini-VoD's actor bodies (lerojd/data/synth/actors.py, scene.py): every part lies inside its label box,
also for a turned actor, and sizes follow the class's (l, w, h)."""

from __future__ import annotations

import numpy as np
import pytest

from lerojd.data.boxes import box_corners, points_in_boxes
from lerojd.data.synth.actors import SIZES, parts, sample_size
from lerojd.data.synth.scene import Actors

CLASSES = sorted(SIZES) + ["bicycle_rack"]


def part_corners(part_list) -> np.ndarray:
    """Corners (8 P, 3) of parts given as (centre, half size, reflectance), actor frame (heading 0)."""
    boxes = np.array([[*c, *(2 * np.asarray(h)), 0.0] for c, h, _ in part_list])
    return box_corners(boxes).reshape(-1, 3)


@pytest.mark.parametrize("name", CLASSES)
def test_every_part_lies_inside_the_label_box(name):
    rng = np.random.default_rng(0)
    for _ in range(20):
        size = sample_size(rng, name) if name in SIZES else np.array([2.2, 1.8, 1.1])
        label = np.array([[0.0, 0.0, size[2] / 2, *size, 0.0]])  # bottom at z = 0
        corners = part_corners(parts(name, size, 0.5))
        shrunk = label[0].copy()
        shrunk[3:6] += 1e-9  # corners on the label's faces count as inside
        assert points_in_boxes(corners, shrunk[None]).all(), name


def test_sizes_follow_the_class_means():
    rng = np.random.default_rng(1)
    for name, (mean, _, low, high) in SIZES.items():
        sizes = np.array([sample_size(rng, name) for _ in range(400)])
        assert np.all(sizes >= low) and np.all(sizes <= high)
        np.testing.assert_allclose(np.median(sizes, axis=0), mean, rtol=0.1)


def test_a_turned_actors_parts_turn_with_it():
    size = np.array([4.0, 1.8, 1.5])
    body = parts("Car", size, 0.5)
    yaw = 0.7
    actors = Actors(name=np.array(["Car"], dtype=object), size=size[None], bottom=np.array([[10.0, -3.0, 0.0]]),
                    velocity=np.zeros((1, 3)), yaw=np.array([yaw]), part_owner=np.zeros(len(body), np.int64),
                    part_centre=np.array([c for c, _, _ in body]), part_half=np.array([h for _, h, _ in body]),
                    part_refl=np.array([r for _, _, r in body]))
    world = actors.parts_at(0.0)
    boxes = np.column_stack([world.centre, 2 * world.half, world.yaw])
    label = actors.boxes_at(0.0)[0].copy()
    label[3:6] += 1e-9
    assert points_in_boxes(box_corners(boxes).reshape(-1, 3), label[None]).all()
