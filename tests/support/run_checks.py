"""Comparisons of two training runs, shared by the engine and KD tests."""

from __future__ import annotations

from pathlib import Path

import torch

from lerojd.training import checkpoint


def comparable(metrics: dict) -> dict:
    """A metrics JSON without what may differ between identical runs (the wall time)."""
    return {k: v for k, v in metrics.items() if k != "wall_time_s"}


def assert_same_weights(a: Path, b: Path) -> None:
    wa, wb = checkpoint.load(a)["model"], checkpoint.load(b)["model"]
    assert wa.keys() == wb.keys()
    for key in wa:
        assert torch.equal(wa[key], wb[key]), key
