"""Checkpoints: the content digest sees every part of the content, a changed file is refused, seeds seed."""

from __future__ import annotations

import random

import pytest
import torch

from lerojd.errors import DataError
from lerojd.training import checkpoint


def test_the_digest_tells_apart_tensors_with_the_same_bytes():
    # a reshaped or reinterpreted tensor has the same bytes; loading it into a model would still go wrong
    w = torch.arange(6, dtype=torch.float32)
    digest = checkpoint.content_digest({"w": w})
    assert checkpoint.content_digest({"w": w.clone()}) == digest
    assert checkpoint.content_digest({"w": w.reshape(2, 3)}) != digest
    assert checkpoint.content_digest({"w": w.view(torch.int32)}) != digest
    assert checkpoint.content_digest({"w": w + 1}) != digest


def test_the_digest_covers_keys_and_nesting():
    assert checkpoint.content_digest({"a": 1}) != checkpoint.content_digest({"b": 1})
    assert checkpoint.content_digest({"a": {"b": 1}}) != checkpoint.content_digest({"a": {"c": 1}})
    assert checkpoint.content_digest({"a": [1, 2]}) != checkpoint.content_digest({"a": [2, 1]})
    assert checkpoint.content_digest({"a": 1, "b": 2}) == checkpoint.content_digest({"b": 2, "a": 1})


def test_a_checkpoint_whose_content_changed_is_refused(tmp_path):
    path = tmp_path / "last.pt"
    checkpoint.save(path, {"model": {"w": torch.zeros(3)}, "epoch": 2})
    assert checkpoint.load(path)["epoch"] == 2
    raw = torch.load(path, weights_only=True)
    raw["model"]["w"][1] = 1.0  # a well-formed file whose content is not what was saved
    torch.save(raw, path)
    with pytest.raises(DataError, match=f"{path}: corrupt checkpoint"):
        checkpoint.load(path)


def test_seed_everything_fixes_torch_and_python_draws():
    def draws(seed):
        checkpoint.seed_everything(seed)
        return torch.rand(4).tolist(), random.random()

    assert draws(3) == draws(3)
    a, b = draws(3), draws(4)
    assert a[0] != b[0] and a[1] != b[1]


def test_rng_state_round_trip_replays_the_draws():
    checkpoint.seed_everything(5)
    state = checkpoint.rng_state()
    first = torch.rand(3).tolist(), random.random()
    torch.rand(10)
    random.random()
    checkpoint.set_rng_state(state)
    assert (torch.rand(3).tolist(), random.random()) == first
