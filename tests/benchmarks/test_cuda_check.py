"""`benchmarks/cuda_check.py`: it says it skipped where CUDA is missing, and its path runs on the CPU."""

from __future__ import annotations

import subprocess
import sys

import pytest
import torch

from tests.support.workflow_helpers import REPO

SCRIPT = str(REPO / "benchmarks" / "cuda_check.py")


@pytest.mark.skipif(torch.cuda.is_available(), reason="CUDA is present: the check would run, not skip")
def test_skips_without_cuda():
    done = subprocess.run([sys.executable, SCRIPT], capture_output=True, text=True, check=True)
    assert done.stdout.startswith("cuda_check: skipped: no CUDA device")


@pytest.mark.slow
def test_the_whole_path_runs_on_the_cpu():
    """Train one epoch, predict, evaluate, compare and time: on the CPU at small scale (compared with itself)."""
    done = subprocess.run([sys.executable, SCRIPT, "--device", "cpu", "--scale", "small", "--frames", "16",
                           "--detectors", "pointpillars", "--steps", "1"], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "pointpillars: train 1 epoch" in done.stdout and "max rel. diff 0.00e+00" in done.stdout
    assert done.stdout.rstrip().endswith("cuda_check: passed")
