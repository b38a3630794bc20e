"""The adapted one-cycle learning-rate and momentum schedule of the LEROjD release, a pure function of step.

OpenPCDet's `adam_onecycle` (fastai one-cycle; docs/protocol.md, section 4):
- phase 1, steps [0, floor(pct_start * total)): LR anneals from lr_max / div_factor up to lr_max, while
  Adam's beta1 ("momentum") anneals from moms[0] (0.95) down to moms[1] (0.85);
- phase 2, the remaining steps: LR anneals from lr_max down to (lr_max / div_factor) / final_div
  (final_div 1e4), beta1 back from moms[1] to moms[0].
Each phase uses `anneal(start, end, pct) = end + (start - end) * (1 + cos(pi * g(pct))) / 2`. The release
changed g from the identity to the cube root (its one-line change in `annealing_cos`), so the LR reaches
its peak sooner within the warm-up and drops faster after it (paper Sec. 4.1, "Training"). `cube_root:
False` gives the original one-cycle of Smith (2019).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class ScheduleConfig:
    """Adapted one-cycle settings; the defaults are the release's (tools/cfgs, OPTIMIZATION)."""

    lr: float = 0.003  # peak learning rate; paper scale 0.003
    div_factor: float = 10.0  # the LR starts at lr / div_factor; release 10
    pct_start: float = 0.25  # share of the steps spent warming up; release 0.25 (OpenPCDet default 0.4)
    final_div: float = 1e4  # the LR ends at (lr / div_factor) / final_div; release 1e4
    moms: tuple[float, float] = (0.95, 0.85)  # Adam beta1 at the start / at the peak of the LR; release
    cube_root: bool = True  # anneal with cos(pi * cbrt(pct)) (the release's adaptation) or cos(pi * pct)

    def __post_init__(self):
        object.__setattr__(self, "moms", tuple(float(m) for m in self.moms))
        if not 0.0 < self.pct_start < 1.0:
            raise ValueError(f"pct_start must lie in (0, 1), got {self.pct_start}")
        if self.lr <= 0 or self.div_factor <= 0 or self.final_div <= 0:
            raise ValueError("lr, div_factor and final_div must be positive")
        if len(self.moms) != 2:
            raise ValueError(f"moms must be two numbers, got {self.moms}")


def anneal(start: float, end: float, pct: float, cube_root: bool = True) -> float:
    """Cosine interpolation from `start` (pct 0) to `end` (pct 1); pct is clamped to [0, 1]."""
    pct = min(max(pct, 0.0), 1.0)
    g = pct ** (1.0 / 3.0) if cube_root else pct
    return end + (start - end) * (1.0 + math.cos(math.pi * g)) / 2.0


def one_cycle(step: int, total_steps: int, config: ScheduleConfig) -> tuple[float, float]:
    """(learning rate, Adam beta1) before optimiser step `step` of `total_steps` (0-based).

    Phase boundaries are integers as in OpenPCDet's LRSchedulerStep: warm-up covers steps
    [0, int(pct_start * total_steps)). Steps at or past `total_steps` keep the final values.
    """
    if total_steps < 1:
        raise ValueError(f"total_steps must be >= 1, got {total_steps}")
    low = config.lr / config.div_factor
    warm = int(config.pct_start * total_steps)
    mom_hi, mom_lo = config.moms
    if step < warm:
        pct = step / warm
        return anneal(low, config.lr, pct, config.cube_root), anneal(mom_hi, mom_lo, pct, config.cube_root)
    pct = (step - warm) / max(total_steps - warm, 1)
    return (anneal(config.lr, low / config.final_div, pct, config.cube_root),
            anneal(mom_lo, mom_hi, pct, config.cube_root))
