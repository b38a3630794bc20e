"""The weight EMA (lerojd.training.ema) by its definition (the engine's use: tests/training/test_engine.py)."""

from __future__ import annotations

import pytest
import torch
from torch import nn

from lerojd.training.ema import WeightAverage, warmup_decay


def tiny() -> nn.Module:
    torch.manual_seed(0)
    return nn.Sequential(nn.Linear(3, 4), nn.BatchNorm1d(4))


def test_warmup_decay_rises_to_the_configured_decay():
    assert warmup_decay(0.99, 0) == pytest.approx(0.2)
    assert warmup_decay(0.99, 10) == pytest.approx(11 / 15)
    assert warmup_decay(0.99, 10_000) == 0.99
    assert all(warmup_decay(0.99, t) <= warmup_decay(0.99, t + 1) for t in range(2000))


def test_update_is_the_exponential_average_of_every_float_tensor_and_copies_integers():
    model = tiny()
    ema = WeightAverage(model, 0.9)
    start = {k: v.clone() for k, v in ema.averaged.state_dict().items()}
    expected = {k: v.clone() for k, v in start.items() if v.is_floating_point()}
    for t in range(5):
        with torch.no_grad():
            for p in model.parameters():
                p.add_(torch.randn_like(p))
        model.train()(torch.randn(8, 3))  # moves the BatchNorm running statistics and its counter
        d = warmup_decay(0.9, t)
        for k, v in model.state_dict().items():
            if v.is_floating_point():
                expected[k] = d * expected[k] + (1 - d) * v
        ema.update(model)
    got = ema.averaged.state_dict()
    for k, v in expected.items():
        torch.testing.assert_close(got[k], v)
        assert not torch.equal(got[k], model.state_dict()[k])  # an average, not a copy
    assert int(got["1.num_batches_tracked"]) == 5 == int(model.state_dict()["1.num_batches_tracked"])
    assert ema.updates == 5 and not any(p.requires_grad for p in ema.averaged.parameters())


def test_bad_decays_are_refused():
    model = tiny()
    for bad in (0.0, 1.0, -0.1):
        with pytest.raises(ValueError, match="ema decay"):
            WeightAverage(model, bad)
