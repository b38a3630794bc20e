"""Report inputs refused by hand (lerojd/report): dataset ids whose fraction is not f<D>, and a kept index one
past the cloud."""

from __future__ import annotations

import numpy as np
import pytest

from lerojd.errors import DataError
from lerojd.report.fig_thinout import render_thinout_examples
from lerojd.study.notation import parse_dataset


@pytest.mark.parametrize("bad", ["RL-voxel-x16", "L-knn-16", "RL-voxel-F16", "L-random-f"])
def test_a_thinned_dataset_id_needs_its_fraction_as_f_and_a_denominator(bad):
    with pytest.raises(ValueError, match="not a dataset id"):
        parse_dataset(bad)
    assert parse_dataset("RL-voxel-f16").den == 16


def test_a_kept_index_equal_to_the_cloud_size_is_outside(tmp_path):
    lidar = np.random.default_rng(0).normal(size=(50, 3))
    with pytest.raises(DataError, match="outside 0..49"):
        render_thinout_examples(lidar, np.zeros((0, 3)), {("random", 2): [0, 50]}, tmp_path / "f.png",
                                tmp_path / "f.pdf")
    assert list(tmp_path.iterdir()) == []


def test_dataset_id_inverts_parse_dataset():
    from lerojd.study.notation import dataset_id

    for dataset in ("R", "L-f1", "RL-f1", "L-knn-f2", "RL-voxel-f256", "RL-mine-f8"):
        assert dataset_id(*parse_dataset(dataset)) == dataset
    modality, strategy, den = parse_dataset("RL-voxel-f4")  # a tuple: the workflow unpacks it
    assert (modality, strategy, den) == ("RL", "voxel", 4)
