"""One torch intra-op thread for a block of code.

For small tensors on a small or busy CPU (parallel Snakemake jobs, a test suite), OpenMP threads waiting
for each other make torch's CPU kernels many times slower than one thread; and the thread count changes
the order of float reductions, so runs compared bit for bit must share it.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import torch


@contextmanager
def one_torch_thread() -> Iterator[None]:
    """Set one torch thread for the block; restore the previous count afterwards."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)
