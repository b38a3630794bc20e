"""The paper's split (Sec. 4.1): official VoD training frames re-split 80 / 20 into train / val by whole
sequences; the official VoD val frames become our test split.

Sequences are runs of consecutive frame ids whose ego positions (from the lidar pose files) move by
less than `max_step` metres from frame to frame; a gap in the ids or a jump in the odometry starts a
new sequence. Whole sequences are then drawn, in a seeded order, into val until it holds the requested
share of frames. The paper's own split (the release's `ImageSets`) can be given as id ranges instead.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from lerojd.errors import ConfigError


def find_sequences(frames: Sequence[str], positions: np.ndarray, max_step: float = 5.0) -> list[list[str]]:
    """Group sorted frame ids into sequences.

    frames: ids sorted ascending; positions: (F, 3) ego positions in the odometry frame, metres.
    A new sequence starts where the id is not the previous id + 1 or the ego moved more than `max_step`.
    """
    if len(frames) != len(positions):
        raise ValueError("one position per frame")
    if not frames:
        return []
    ids = np.array([int(f) for f in frames])
    if np.any(np.diff(ids) <= 0):
        raise ValueError("frames must be sorted and unique")
    steps = np.linalg.norm(np.diff(np.asarray(positions, dtype=np.float64), axis=0), axis=1)
    breaks = np.nonzero((np.diff(ids) != 1) | (steps > max_step))[0] + 1
    return [list(chunk) for chunk in np.split(np.array(frames), breaks)]


def split_sequences(
    sequences: list[list[str]], val_fraction: float, seed: int
) -> tuple[list[str], list[str]]:
    """Draw whole sequences into val, in a seeded random order, until val holds >= val_fraction of frames.

    Returns (train, val) frame ids, each sorted. The last sequence drawn is kept only if it brings the
    val share closer to the target than stopping before it.
    """
    if not 0.0 < val_fraction < 1.0:
        raise ConfigError(f"split.val_fraction must lie in (0, 1), got {val_fraction}")
    if len(sequences) < 2:
        raise ConfigError(f"cannot split {len(sequences)} sequence(s) into train and val by whole sequences")
    total = sum(len(s) for s in sequences)
    target = val_fraction * total
    order = np.random.default_rng(seed).permutation(len(sequences))
    val_ids, count = [], 0
    for i in order[:-1]:  # at least one sequence stays in train
        size = len(sequences[i])
        if count >= target:
            break
        if count + size > target and (count + size - target) > (target - count) and val_ids:
            break
        val_ids.append(i)
        count += size
    val = sorted(f for i in val_ids for f in sequences[i])
    chosen = set(val_ids)
    train = sorted(f for i, s in enumerate(sequences) if i not in chosen for f in s)
    return train, val


def frames_in_ranges(frames: Sequence[str], ranges: Sequence[Sequence[int]], key: str) -> list[str]:
    """Frames whose id lies in one of the inclusive [first, last] ranges; `key` names the config entry."""
    bounds = []
    for i, r in enumerate(ranges):
        if len(r) != 2 or int(r[0]) > int(r[1]):
            raise ConfigError(f"{key}[{i}]: expected [first, last] with first <= last, got {list(r)}")
        bounds.append((int(r[0]), int(r[1])))
    return [f for f in frames if any(lo <= int(f) <= hi for lo, hi in bounds)]
