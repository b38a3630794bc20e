"""One GPU per process on a multi-GPU machine: `snakemake --resources gpu=N` caps trainings at N at a time
but never says which device each should use, so every job would land on cuda:0.

A process that is about to use CUDA claims the first free slot 0..N-1 by an exclusive, non-blocking
`flock` on `<lock_dir>/gpu<i>.lock`, and sees only that device (`CUDA_VISIBLE_DEVICES=i`). The kernel drops
the lock when the process ends, however it ends (a SIGKILL included), so a slot is never left taken.
Nothing happens where the devices are already chosen (SLURM sets CUDA_VISIBLE_DEVICES for its jobs) or
where there is at most one GPU.
"""

from __future__ import annotations

import fcntl
import os
import tempfile
import time
from pathlib import Path

_held: list[int] = []  # file descriptors of the slots this process holds (kept open for its lifetime)


def gpu_count() -> int:
    """NVIDIA GPUs of this machine, from the driver's /proc entries (no CUDA initialisation)."""
    gpus = Path("/proc/driver/nvidia/gpus")
    return len(list(gpus.iterdir())) if gpus.is_dir() else 0


def default_lock_dir() -> Path:
    """Per machine and user: GPUs are the machine's, so every workflow directory on it shares the slots."""
    return Path(tempfile.gettempdir()) / f"lerojd-gpu-slots-{os.getuid()}"


def try_claim(lock_dir: Path, slots: int) -> int | None:
    """Lock the first free slot of 0..slots-1 and keep it for this process; None if all are taken."""
    lock_dir.mkdir(mode=0o700, parents=True, exist_ok=True)
    for slot in range(slots):
        fd = os.open(lock_dir / f"gpu{slot}.lock", os.O_RDWR | os.O_CREAT, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        _held.append(fd)
        return slot
    return None


def claim(lock_dir: Path, slots: int, poll_s: float = 1.0, timeout_s: float | None = None) -> int:
    """A free slot, waiting while all are taken (more jobs than `--resources gpu=N` allows, or another
    workflow on the same machine)."""
    deadline = None if timeout_s is None else time.monotonic() + timeout_s
    while True:
        slot = try_claim(lock_dir, slots)
        if slot is not None:
            return slot
        if deadline is not None and time.monotonic() > deadline:
            raise TimeoutError(f"{lock_dir}: all {slots} GPU slots stayed taken for {timeout_s} s")
        time.sleep(poll_s)


def release_all() -> None:
    """Give back this process' slots (the process' end does the same)."""
    while _held:
        os.close(_held.pop())


def pin_gpu(environ: dict | None = None, count: int | None = None, lock_dir: Path | None = None) -> int | None:
    """Claim a GPU slot and set CUDA_VISIBLE_DEVICES to it, before CUDA is initialised; returns the slot,
    or None when the devices are already chosen or there is at most one GPU."""
    environ = os.environ if environ is None else environ
    if environ.get("CUDA_VISIBLE_DEVICES") is not None:
        return None
    count = gpu_count() if count is None else count
    if count <= 1:
        return None
    slot = claim(lock_dir or default_lock_dir(), count)
    environ["CUDA_VISIBLE_DEVICES"] = str(slot)
    return slot


# The variables that say which GPUs a process was given: CUDA's own (pin_gpu's slot, or SLURM's choice) and
# SLURM's record of its job's and step's allocation (gres/gpu; environment.md, "Running on SLURM").
ALLOCATION_VARIABLES = ("CUDA_VISIBLE_DEVICES", "SLURM_JOB_GPUS", "SLURM_STEP_GPUS")


def allocation(environ: dict | None = None) -> str:
    """The GPUs this process was given, for its log: 'CUDA_VISIBLE_DEVICES=0, SLURM_JOB_GPUS=0', or that none
    were chosen for it."""
    environ = os.environ if environ is None else environ
    given = [f"{name}={environ[name]}" for name in ALLOCATION_VARIABLES if name in environ]
    return ", ".join(given) or "none chosen (CUDA_VISIBLE_DEVICES unset: every GPU of the machine is visible)"
