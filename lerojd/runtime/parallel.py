"""Map a function over frames with a progress bar, in worker processes when more than one is asked for."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor

from tqdm import tqdm


def map_frames(fn: Callable, items: Iterable, workers: int = 1, desc: str = "frames") -> list:
    """[fn(item) for item in items], in order; `workers` > 1 runs that many processes (fn: top-level)."""
    items = list(items)
    workers = max(1, min(workers, os.cpu_count() or 1, len(items) or 1))
    bar = tqdm(total=len(items), desc=desc, unit="frame", mininterval=1.0, disable=None)
    try:
        if workers == 1:
            results = []
            for item in items:
                results.append(fn(item))
                bar.update()
            return results
        with ProcessPoolExecutor(max_workers=workers) as pool:
            results = []
            for result in pool.map(fn, items, chunksize=max(1, len(items) // (8 * workers))):
                results.append(result)
                bar.update()
            return results
    finally:
        bar.close()
