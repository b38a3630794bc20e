"""Index sets: each frame's indices, in memory and on disk; files that do not match their manifest."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lerojd.data.indexsets import IndexSet
from lerojd.errors import DataError


def test_a_new_index_set_answers_each_frame_with_its_own_indices():
    per_frame = [np.array([4, 1, 9]), np.array([], dtype=int), np.arange(5), np.array([7])]
    sets = IndexSet(["00003", "00004", "00010", "00011"], per_frame)
    for frame, expected in zip(sets.frames, per_frame, strict=True):
        np.testing.assert_array_equal(sets[frame], expected)
    np.testing.assert_array_equal(sets.sizes(), [3, 0, 5, 1])
    assert "00010" in sets and "00005" not in sets


def test_an_index_set_changed_after_its_stage_wrote_it_is_refused(tmp_path):
    path = tmp_path / "indices.npz"
    digest = IndexSet(["00000", "00001"], [np.arange(3), np.arange(2)]).save(path)
    (tmp_path / "manifest.json").write_text(json.dumps({"sha256": digest}))
    assert IndexSet.load(path).frames == ["00000", "00001"]
    IndexSet(["00000", "00001"], [np.arange(3), np.arange(1)]).save(path)  # rewritten behind the manifest's back
    with pytest.raises(DataError, match=f"{path}: corrupt or changed"):
        IndexSet.load(path)


@pytest.mark.parametrize("indices", [np.arange(3), np.arange(5)])
def test_offsets_that_do_not_cover_the_indices_are_refused(tmp_path, indices):
    path = tmp_path / "bad.npz"
    np.savez(path, frames=np.array(["00000"]), offsets=np.array([0, 4]), indices=indices.astype(np.int32))
    with pytest.raises(DataError, match="offsets do not match indices"):
        IndexSet.load(path)
