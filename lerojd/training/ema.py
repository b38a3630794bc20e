"""An exponential moving average (EMA) of a model's weights, the model that validation and test see.

Picking the best epoch of one noisy training on a few dozen val frames makes a run's test metrics depend
strongly on its seed. Evaluating an EMA of the weights instead (Polyak averaging; the "model EMA" of
detector codebases such as YOLOX and timm) smooths the last epochs' oscillation, so the selected model is
a steadier function of the data. `ema_decay: 0` (the paper scale, docs/protocol.md) turns it off: then the
evaluated weights are the trained ones, as in the paper.

The average covers every floating-point parameter and buffer (BatchNorm running statistics included);
integer buffers (num_batches_tracked) are copied. The decay warms up as min(decay, (1 + t) / (5 + t)) over
the optimiser steps t: the average spans about the last quarter of the steps taken (time constant
(5 + t) / 4) until the decay caps it, so it is never dominated by the random initialisation, and towards the
end of a one-cycle schedule it averages the low-learning-rate steps, as stochastic weight averaging does.
"""

from __future__ import annotations

import copy

import torch
from torch import nn


def warmup_decay(decay: float, updates: int) -> float:
    """The decay used at update number `updates` (0-based): min(decay, (1 + t) / (5 + t))."""
    return min(decay, (1.0 + updates) / (5.0 + updates))


class WeightAverage:
    """EMA of `model`'s state; `averaged` is a frozen copy of the model holding it. A checkpoint keeps
    `averaged`'s state as its "model" and `updates` as "ema_updates" (lerojd.training.engine restores both)."""

    def __init__(self, model: nn.Module, decay: float):
        if not 0.0 < decay < 1.0:
            raise ValueError(f"ema decay must be in (0, 1), got {decay}")
        self.decay = decay
        self.updates = 0
        self.averaged = copy.deepcopy(model).requires_grad_(False)
        self.averaged.eval()

    def _pairs(self, model: nn.Module) -> tuple[list[torch.Tensor], list[torch.Tensor], list[tuple]]:
        avg, cur, exact = [], [], []
        mine = self.averaged.state_dict(keep_vars=True)
        for name, value in model.state_dict(keep_vars=True).items():
            if value.dtype.is_floating_point:
                avg.append(mine[name].data)
                cur.append(value.data)
            else:
                exact.append((mine[name], value))
        return avg, cur, exact

    @torch.no_grad()
    def update(self, model: nn.Module) -> None:
        """One step towards `model`'s current weights (call after each optimiser step)."""
        d = warmup_decay(self.decay, self.updates)
        avg, cur, exact = self._pairs(model)
        torch._foreach_lerp_(avg, cur, 1.0 - d)
        for a, c in exact:
            a.copy_(c)
        self.updates += 1
