"""The crop's open bounds (docs/conventions.md, section 5) and the split's guarantee of a train split."""

from __future__ import annotations

import numpy as np

from lerojd.data.dedup import DEFAULT_CROPS, base_indices, crop_mask
from lerojd.data.split import split_sequences


def test_the_crop_box_is_open_on_every_side():
    # 0 < x < 51.2 m, |y| < 25.6 m: a point on an edge is outside, a point just inside is kept
    edge = [[0.0, 0.0], [51.2, 0.0], [10.0, -25.6], [10.0, 25.6]]
    inside = [[1e-3, 0.0], [51.199, 0.0], [10.0, -25.599], [10.0, 25.599]]
    xyz = np.array([[x, y, 0.0] for x, y in edge + inside])
    assert crop_mask(xyz, DEFAULT_CROPS["radar"]).tolist() == [False] * 4 + [True] * 4


def test_base_indices_are_raw_rows_in_file_order():
    points = np.array([[60, 0, 0, 1], [5, 1, 0, 1], [3, 0, 0, 1], [5, 1, 0, 1], [3, 0, 0, 0.5]], dtype=np.float32)
    kept, counts = base_indices(points, crop=(0.0, -25.6, 51.2, 25.6))
    assert kept.tolist() == [1, 2, 4]  # row 3 repeats row 1; row 4 differs from row 2 in reflectance
    assert counts == {"raw": 5, "cropped_out": 1, "duplicates": 1, "kept": 3}


def ids(a, b):
    return [f"{i:05d}" for i in range(a, b)]


def test_at_least_one_sequence_stays_in_train_whatever_the_val_fraction():
    sequences = [ids(0, 10), ids(10, 20), ids(20, 25)]
    for seed in range(20):
        train, val = split_sequences(sequences, 0.99, seed=seed)
        assert train and val and len(train) + len(val) == 25
