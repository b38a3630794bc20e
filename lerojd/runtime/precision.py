"""Mixed precision: which precision a run uses on its device, and the autocast context of the detector.

`precision` in the train config is `fp32`, `bf16` or `auto`. `auto` picks bf16 where the hardware has fast
bf16 matrix units and fp32 elsewhere:
- CUDA: `torch.cuda.is_bf16_supported()` (Ampere and newer);
- CPU: oneDNN available and the processor announces AMX-BF16 or AVX-512 BF16 (read from /proc/cpuinfo on
  Linux; elsewhere none is assumed). On such CPUs oneDNN runs bf16 convolutions and matmuls several times
  faster than fp32 (benchmarks/train.py measures both peaks in the same run); without them bf16 is emulated
  and slower, so `auto` never chooses it there.

bf16 covers the dense part of the detector's forward pass (scatter canvas, BEV backbone, head: autocast casts
the inputs of convolutions and matmuls), with float32 master weights. Pillarisation, the VFE, target
assignment, the losses and decoding run in float32 (the head's outputs are cast back before the losses). The
VFE stays float32 on purpose: its matmuls are only 13 features wide, and oneDNN ran them (forward and
backward) 1.5-3x slower in bf16 than in fp32 on the AMX machine this was measured on; its batch statistics
are sums over many points, better kept in float32 anyway. `bf16` asked for
explicitly runs bf16 whatever the hardware (slow but correct), so tests can exercise the path anywhere.
"""

from __future__ import annotations

import contextlib
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

from lerojd.errors import ConfigError

PRECISIONS = ("auto", "bf16", "fp32")
if TYPE_CHECKING:
    import torch

CPU_BF16_FLAGS = ("amx_bf16", "avx512_bf16")  # /proc/cpuinfo names of the units that make bf16 fast


@lru_cache(maxsize=1)
def cpu_flags() -> frozenset[str]:
    """The CPU feature flags the kernel reports (empty where /proc/cpuinfo does not exist)."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return frozenset()
    for line in text.splitlines():
        if line.startswith("flags"):
            return frozenset(line.split(":", 1)[1].split())
    return frozenset()


def fast_bf16(device: torch.device) -> bool:
    """Whether `device` has hardware bf16 matrix arithmetic that beats fp32."""
    import torch  # here: the precision names above are read by configs that must load without torch

    if device.type == "cuda":
        return torch.cuda.is_available() and torch.cuda.is_bf16_supported()
    if device.type == "cpu":
        return torch.backends.mkldnn.is_available() and any(f in cpu_flags() for f in CPU_BF16_FLAGS)
    return False


def resolve_precision(precision: str, device: torch.device) -> str:
    """'auto' | 'bf16' | 'fp32' -> the precision used on `device` ('bf16' or 'fp32')."""
    if precision not in PRECISIONS:
        raise ConfigError(f"precision {precision!r} is not one of {', '.join(PRECISIONS)}")
    if precision == "auto":
        return "bf16" if fast_bf16(device) else "fp32"
    return precision


def autocast(precision: str, device: torch.device) -> contextlib.AbstractContextManager:
    """The autocast context of the detector's forward pass for a resolved precision."""
    import torch

    if precision == "bf16":
        return torch.autocast(device.type, dtype=torch.bfloat16)
    return contextlib.nullcontext()
