"""Sequence split (paper Sec. 4.1) and lidar de-duplication."""

from __future__ import annotations

import numpy as np
import pytest

from lerojd.data.dedup import base_indices, crop_mask, unique_rows
from lerojd.data.split import find_sequences, frames_in_ranges, split_sequences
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
