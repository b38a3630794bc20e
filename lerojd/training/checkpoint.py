"""Checkpoints that describe themselves, loadable with `torch.load(weights_only=True)`.

A checkpoint is a plain dict of tensors, numbers, strings, lists and dicts (no pickled objects):

    format        "lerojd-checkpoint/1"
    code_version  {"package": lerojd.__version__, "git": commit or None}
    model         the detector's state_dict
    model_config  the model config's to_dict() (rebuild with lerojd.models.model_config_from_dict)
    train_config  TrainConfig.to_dict()
    run           modality, stage, seed, config digest, init weights digest, continue_schedule
    optimizer     the optimiser's state_dict
    schedule      {"step": optimiser steps taken, "total_steps": length of the one-cycle}
    epoch         epochs completed in this stage; global_epoch adds the inherited epochs (--continue-schedule)
    rng           torch (CPU and CUDA) and python `random` states (numpy draws use explicit Generators)
    trainer       best metric, best epoch, per-epoch history, wall time so far
    content_sha256  SHA-256 of everything above (tensor bytes included), checked by `load`: torch's zip
                  reader does not check its CRCs, so a flipped bit in a tensor would otherwise load silently
"""

from __future__ import annotations

import hashlib
import io
import random
import subprocess
from functools import lru_cache
from pathlib import Path
from typing import Any

import torch

import lerojd
from lerojd.errors import DataError
from lerojd.io import REBUILD_HINT, atomic_path

FORMAT = "lerojd-checkpoint/1"


@lru_cache(maxsize=1)
def code_version() -> dict[str, str | None]:
    """The package version and, when the package lives in a git work tree, its commit (read-only query)."""
    commit = None
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(lerojd.__file__).parent,
                             capture_output=True, text=True, timeout=5, check=False)
        commit = out.stdout.strip() or None if out.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        commit = None
    return {"package": lerojd.__version__, "git": commit}


def rng_state() -> dict[str, Any]:
    """Every global RNG state a training step may touch, as weights_only-loadable values."""
    state = {"torch": torch.get_rng_state(), "python": _tuples_to_lists(random.getstate())}
    if torch.cuda.is_available():
        state["cuda"] = torch.cuda.get_rng_state_all()
    return state


def set_rng_state(state: dict[str, Any]) -> None:
    torch.set_rng_state(state["torch"])
    version, internal, gauss = state["python"]
    random.setstate((version, tuple(internal), gauss))
    if "cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda"])


def seed_everything(seed: int) -> None:
    """Seed torch (CPU and CUDA) and python's `random`; lerojd's numpy draws use explicit Generators."""
    torch.manual_seed(seed)
    random.seed(seed)


def _tuples_to_lists(value):
    return [_tuples_to_lists(v) for v in value] if isinstance(value, tuple | list) else value


def content_digest(value: Any) -> str:
    """SHA-256 of a checkpoint's content: dict keys, tensors' dtype, shape and bytes, other values' repr."""
    h = hashlib.sha256()

    def feed(v: Any) -> None:
        if isinstance(v, torch.Tensor):
            t = v.detach().cpu().contiguous()
            h.update(f"T{t.dtype}{tuple(t.shape)}".encode())
            h.update(t.reshape(-1).view(torch.uint8).numpy().tobytes() if t.numel() else b"")
        elif isinstance(v, dict):
            h.update(b"{")
            for key in sorted(v, key=repr):
                h.update(repr(key).encode())
                feed(v[key])
            h.update(b"}")
        elif isinstance(v, list | tuple):
            h.update(b"[")
            for item in v:
                feed(item)
            h.update(b"]")
        else:
            h.update(repr(v).encode())

    feed(value)
    return h.hexdigest()


def save(path: str | Path, checkpoint: dict[str, Any]) -> None:
    """Write atomically (a killed process never leaves a truncated checkpoint), with its content digest."""
    content = {"format": FORMAT, "code_version": code_version(),
               **{k: v for k, v in checkpoint.items() if k != "content_sha256"}}
    # Serialised in memory, then written by Python: torch's own file writer reports a full disk as
    # "[enforce fail at inline_container.cc] unexpected pos", where Python's write raises the OSError
    # (ENOSPC) that atomic_path turns into `<path>: cannot write (No space left on device)`.
    buffer = io.BytesIO()
    torch.save({**content, "content_sha256": content_digest(content)}, buffer)
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fh.write(buffer.getbuffer())


def load(path: str | Path, map_location: str | torch.device = "cpu") -> dict[str, Any]:
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: checkpoint is missing")
    try:
        ckpt = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as err:  # torch raises several types for a corrupt or foreign file
        raise DataError(f"{path}: not a readable checkpoint ({type(err).__name__}: {err}); {REBUILD_HINT}") from None
    if not isinstance(ckpt, dict) or ckpt.get("format") != FORMAT:
        raise DataError(f"{path}: not a lerojd checkpoint (format {FORMAT!r} expected)")
    recorded = ckpt.pop("content_sha256", None)
    if recorded is not None and recorded != content_digest(ckpt):
        raise DataError(f"{path}: corrupt checkpoint (its content differs from its recorded SHA-256); {REBUILD_HINT}")
    return ckpt
