"""The typed train config: per-stage epoch limits, the config digest, strict number types."""

from __future__ import annotations

import pytest

from lerojd.config import digest
from lerojd.errors import ConfigError
from lerojd.training.config import TrainConfig


def test_each_stage_has_its_own_epoch_limit():
    cfg = TrainConfig(max_epochs_first=7, max_epochs_refine=3)
    assert cfg.max_epochs("first") == 7 and cfg.max_epochs("refine") == 3
    with pytest.raises(ConfigError, match="unknown stage 'last'"):
        cfg.max_epochs("last")


def test_the_digest_is_of_the_content_not_of_the_key_order():
    a = {"train": {"batch_size": 8, "patience": 25}, "modality": "R"}
    b = {"modality": "R", "train": {"patience": 25, "batch_size": 8}}
    assert digest(a) == digest(b)
    assert digest(a) != digest({**a, "modality": "RL"})
    assert digest({"x": (1, 2)}) == digest({"x": [1, 2]})  # tuples and lists are one JSON array
    assert len(digest(a)) == 64


@pytest.mark.parametrize(("data", "message"), [({"batch_size": 2.5}, "batch_size.*expected a int"),
                                               ({"patience": True}, "patience.*expected a int"),
                                               ({"batch_size": "eight"}, "batch_size.*expected a int")])
def test_numbers_are_not_truncated_or_guessed(data, message):
    with pytest.raises(ConfigError, match=message):
        TrainConfig.from_dict(data)


def test_integral_floats_are_integers():
    assert TrainConfig.from_dict({"batch_size": 4.0}).batch_size == 4
