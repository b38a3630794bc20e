"""Lidar thin-out strategies of LEROjD (paper "Lidar Thin-Out Strategies", Algorithms 1 and 2).

Pure functions on arrays: they return *kept indices* into the lidar cloud they are given and do no I/O.

Contract (docs/conventions.md, section 4):

- `thin(strategy, lidar_xyz, fraction, ...)` with fraction 2^-k, k = 0..8, keeps exactly
  floor(N / 2^k) points; the set for f/2 lies inside the set for f; the same seed gives the same set.
- `halve(strategy, lidar_xyz, ..., step=s)` is one halving (keeps floor(N / 2)). The paper thins
  iteratively by a factor of 2, and the workflow materialises fraction f/2 from fraction f, so
  `thin(..., 2^-k)` is *defined* as composing `halve` for steps 1..k on the successively kept subsets
  (floor(floor(N / 2^j) / 2) = floor(N / 2^(j+1)), so the counts agree).

Randomness: halving step `s` with seed `seed` draws only from
``np.random.default_rng(np.random.SeedSequence([seed, s]))`` (see `step_rng`), so every step has its own
stream and a step can be recomputed from the previous step's subset alone. The caller (the materialiser)
derives a per-frame seed and passes it in; `seed` may be a tuple of non-negative ints for that, e.g.
``seed=(config_seed, int(frame_id))``, which enters the SeedSequence as ``[config_seed, frame_id, s]``
(no collisions between frames, no arithmetic on seeds). The release's random thin-out was unseeded
(docs/deviations.md, section 1.2).

Strategies are registered: `@register("name")` on a function that takes a `Halving` (the cloud kept so
far, this step's random generator, the options) and returns the floor(N / 2) kept indices; `thin` and
`halve` dispatch through the registry and check that contract on every result. A new strategy is one such
function, here or in a plugin file that `load_plugin` imports (the workflow's `thinout.plugins`); the
built-in ones (details in the functions below):

- random: floor(N / 2) points drawn uniformly without replacement per halving.
- knn (Algorithm 1): rank points by distance to the nearest radar point (ties by index) and keep a
  prefix; seed-free. A frame without radar points: `empty_radar="random"` (default) falls back to
  seeded random halving, `"error"` raises `DataError`.
- voxel (Algorithm 2): per halving, 1 m voxels by default, p_min from `voxel_p_min`; voxels with at most
  p_min points keep all, the others at least p_min; the removed points are drawn at random from the
  points above p_min (which points those are within a voxel is itself random).

Frame: `lidar_xyz` is (N, 3) x, y, z in metres in the lidar frame. `radar_xyz` (knn only) must already be
in the same frame, moved there by the calibrated radar -> lidar transform; that is the caller's job
(the release shifted single-scan radar by a hard-coded translation instead).
"""

from __future__ import annotations

import hashlib
import importlib.util
import math
import numbers
import re
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from lerojd.errors import ConfigError, DataError, LerojdError

MAX_EXPONENT = 8  # fractions 1, 1/2, ..., 1/256 (paper Sec. 4.2: below 1/256 lidar is sparser than radar)
EMPTY_RADAR_POLICIES = ("random", "error")
# Algorithm 2: p_min is chosen so that "at least 0.75 N points are in voxels with more than p_min points".
VOXEL_DENSE_SHARE = Fraction(3, 4)


# -------------------------------------------------------------------------------------------- registry


@dataclass(frozen=True)
class Halving:
    """What one halving step of a strategy is given (validated by `thin` / `halve`)."""

    lidar: np.ndarray  # (N, 3) float64 x, y, z [m], lidar frame: the cloud kept at the previous fraction
    radar: np.ndarray | None  # (M, 3) float64 [m], lidar frame; only for strategies registered needs_radar
    rng: np.random.Generator  # this step's own stream, step_rng(seed, step): a strategy's only randomness
    voxel_size: float  # m, the voxel strategy's cube edge
    empty_radar: str  # knn: what a frame without radar points does ("random" or "error")


@dataclass(frozen=True)
class Strategy:
    name: str
    halve: Callable[[Halving], np.ndarray]  # -> (floor(N / 2),) ascending int64 indices into Halving.lidar
    needs_radar: bool = False  # the materialiser reads the frame's radar (moved into the lidar frame)


REGISTRY: dict[str, Strategy] = {}
STRATEGY_NAME = re.compile(r"[a-z][a-z0-9_]*")  # safe in paths, wildcards and dataset ids (split at "-")


def register(name: str, *, needs_radar: bool = False):
    """Decorator: register `fn(Halving) -> kept indices` as thin-out strategy `name`."""
    if not STRATEGY_NAME.fullmatch(name):
        raise ConfigError(f"thin-out strategy name {name!r} must match {STRATEGY_NAME.pattern}")

    def decorator(fn):
        if name in REGISTRY and REGISTRY[name].halve is not fn:
            raise ConfigError(f"thin-out strategy {name!r} is already registered ({REGISTRY[name].halve.__module__})")
        REGISTRY[name] = Strategy(name, fn, needs_radar)
        return fn

    return decorator


class _RegisteredNames(Sequence):
    """The registered strategy names, in registration order, as a live read-only sequence."""

    def __getitem__(self, index):
        return tuple(REGISTRY)[index]

    def __len__(self) -> int:
        return len(REGISTRY)

    def __repr__(self) -> str:
        return repr(tuple(REGISTRY))


STRATEGIES: Sequence[str] = _RegisteredNames()  # "random", "knn", "voxel" and whatever else is registered


def load_plugin(path) -> None:
    """Import a Python file that registers strategies (once per file); ConfigError naming the file."""
    path = Path(path).resolve()
    module_name = f"lerojd_thinout_plugin_{hashlib.sha256(str(path).encode()).hexdigest()[:12]}"
    if module_name in sys.modules:
        return
    if not path.is_file():
        raise ConfigError(f"{path}: thin-out plugin file is missing")
    spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    try:
        spec.loader.exec_module(module)
    except Exception as err:
        del sys.modules[module_name]
        raise ConfigError(f"{path}: thin-out plugin failed to import ({type(err).__name__}: {err})") from None


# --------------------------------------------------------------------------------------------- fractions


def fraction_exponent(value) -> int:
    """k of a thin-out fraction 2^-k, k = 0..8, from its denominator or its value; ConfigError otherwise.

    Accepted spellings: the denominator as an int or integral float >= 1 (1, 2, 4, ..., 256), the value in
    (0, 1) as a float or `Fraction` that is exactly 2^-k (0.5, 0.25, ..., 0.00390625), and strings of any
    of those or of the path name (``"f16"``, ``"16"``, ``"1/16"``, ``"0.0625"``). 1 means the full cloud in
    both readings. Anything else (3/8, 0.3, 0, 512, True, "1/4.0") raises `ConfigError` naming the value.
    """
    number = _as_number(value)
    if number is not None and number > 0:
        denominator = number if number >= 1 else 1 / number
        if denominator.denominator == 1:
            d = denominator.numerator
            k = d.bit_length() - 1
            if d == 1 << k and k <= MAX_EXPONENT:
                return k
    allowed = ", ".join(f"1/{1 << k}" for k in range(1, MAX_EXPONENT + 1))
    raise ConfigError(
        f"thin-out fraction {value!r} is not 2^-k for k = 0..{MAX_EXPONENT}: use 1, {allowed} "
        f"(or the denominator 1, 2, ..., {1 << MAX_EXPONENT}, or its path name f1 ... f{1 << MAX_EXPONENT})"
    )


def parse_fraction(value) -> float:
    """The thin-out fraction 2^-k (a float, exact) from its denominator or value; see `fraction_exponent`."""
    return 2.0 ** -fraction_exponent(value)


def fraction_denominator(value) -> int:
    """The denominator 2^k of a thin-out fraction (4 for 1/4, "f4", 0.25 or 4); see `fraction_exponent`."""
    return 1 << fraction_exponent(value)


def fraction_name(value) -> str:
    """The fraction's name in paths and wildcards: ``f1``, ``f2``, ..., ``f256`` (docs/conventions.md, section 3)."""
    return f"f{fraction_denominator(value)}"


def _as_number(value) -> Fraction | None:
    """An exact `Fraction` for a number or a numeric string, None when it is neither (bool is neither)."""
    if isinstance(value, bool | np.bool_):
        return None
    if isinstance(value, str):
        text = value.strip()
        if text[:1] in ("f", "F"):
            text = text[1:]
            if not text.isdigit():
                return None
        try:
            # Fraction("1/4"), Fraction("0.25"), Fraction("4"); "1/4.0" and "nan" are rejected by it.
            return Fraction(text)
        except (ValueError, ZeroDivisionError):
            return None
    if isinstance(value, numbers.Rational):
        return Fraction(int(value.numerator), int(value.denominator))
    if isinstance(value, numbers.Real) and math.isfinite(float(value)):
        return Fraction(float(value))  # exact binary value: 0.3 stays 0.3000000000000000444..., not 2^-k
    return None


# ------------------------------------------------------------------------------------------- public API


def step_rng(seed: int | tuple[int, ...], step: int) -> np.random.Generator:
    """The generator of halving step `step` (1 for 1 -> 1/2, 2 for 1/2 -> 1/4, ...) under `seed`."""
    entropy = [int(v) for v in seed] if isinstance(seed, tuple) else [int(seed)]
    return np.random.default_rng(np.random.SeedSequence([*entropy, int(step)]))


def thin(
    strategy: str,
    lidar_xyz,
    fraction,
    radar_xyz=None,
    seed: int | tuple[int, ...] = 0,
    voxel_size: float = 1.0,
    **policy,
) -> np.ndarray:
    """Kept indices of the thinned-out lidar cloud at `fraction` = 2^-k.

    Args:
        strategy: "random", "knn" (paper Algorithm 1) or "voxel" (paper Algorithm 2).
        lidar_xyz: (N, 3) float lidar points x, y, z [m], lidar frame. Float32 input is promoted to float64.
        fraction: 2^-k, k = 0..8, or any spelling `parse_fraction` accepts ("f4", 4, 0.25, "1/4").
        radar_xyz: (M, 3) float radar points [m] in the *lidar* frame (knn only; ignored otherwise).
        seed: non-negative int, or a tuple of them (e.g. (config seed, frame id)); halving step s draws
            from `step_rng(seed, s)`.
        voxel_size: voxel edge [m] of the voxel strategy (paper: 1 m).
        **policy: `empty_radar="random"|"error"`, what knn does with a frame without radar points
            (see `halve`). Unknown keywords are a ConfigError.

    Returns:
        (floor(N / 2^k),) int64 indices into `lidar_xyz`, sorted ascending; nested across fractions.
    """
    k = fraction_exponent(fraction)
    lidar, radar = _check_inputs(strategy, lidar_xyz, radar_xyz, seed, 1, voxel_size, policy)
    kept = np.arange(len(lidar), dtype=np.int64)
    if strategy == "knn" and len(radar) > 0:
        # Algorithm 1 ranks every point once; each fraction is a prefix of that order, which is exactly
        # what composing `halve` gives (tests check the equality), at the cost of one NN query.
        return np.sort(_knn_order(lidar, radar)[: len(lidar) >> k])
    for step in range(1, k + 1):
        kept = kept[_halve_checked(strategy, lidar[kept], radar, seed, step, voxel_size, policy)]
    return kept


def halve(
    strategy: str,
    lidar_xyz,
    radar_xyz=None,
    seed: int | tuple[int, ...] = 0,
    step: int = 1,
    voxel_size: float = 1.0,
    **policy,
) -> np.ndarray:
    """One thin-out step: kept indices (floor(N / 2) of them, int64, ascending) into `lidar_xyz`.

    Applied to the cloud kept at fraction 2^-(step-1) with the same seed, it yields fraction 2^-step:
    ``kept_f = thin(s, L, f); kept_f2 = kept_f[halve(s, L[kept_f], step=k+1)] == thin(s, L, f / 2)``.

    knn policy for a frame with no radar points (`empty_radar`): "random" (default) falls back to random
    halving with the same seeded stream, because the frame must still be thinned to the requested count
    and no point is nearer to the radar than another; "error" raises `DataError`. The caller should count
    such frames in its manifest (`len(radar_xyz) == 0`). Arguments as in `thin`.
    """
    lidar, radar = _check_inputs(strategy, lidar_xyz, radar_xyz, seed, step, voxel_size, policy)
    return _halve_checked(strategy, lidar, radar, seed, step, voxel_size, policy)


def voxel_p_min(counts, n_remove: int) -> int:
    """Algorithm 2's p_min for per-voxel point counts `counts` (V,) when `n_remove` points must go.

    p_min is the largest per-voxel count t such that (a) the voxels holding more than t points contain at
    least 0.75 N points (N = sum of counts) and (b) their points above t, sum_v max(n_v - t, 0), are at
    least `n_remove`. Both sides fall as t grows, and t = 0 satisfies both whenever 1 <= n_remove <= N,
    so p_min >= 0 exists. The release required "> 75 %" and "> 0.5 N" (strict); the paper says
    "at least", which we follow (docs/deviations.md, section 2.3).
    """
    counts = np.asarray(counts, dtype=np.int64)
    n = int(counts.sum())
    if not 1 <= n_remove <= n:
        raise ValueError(f"n_remove={n_remove} must lie in 1..N={n}")
    per_count = np.bincount(counts)  # per_count[c] = number of voxels holding c points
    # Suffix sums over c >= t; index t + 1 then gives "voxels with more than t points", t = 0..max-1.
    voxels_ge = np.cumsum(per_count[::-1])[::-1]
    points_ge = np.cumsum((np.arange(per_count.size) * per_count)[::-1])[::-1]
    t = np.arange(per_count.size - 1)
    dense_points = points_ge[1:]
    excess = dense_points - t * voxels_ge[1:]
    share = VOXEL_DENSE_SHARE
    ok = (share.denominator * dense_points >= share.numerator * n) & (excess >= n_remove)
    return int(np.flatnonzero(ok)[-1])


def voxel_ids(lidar_xyz, voxel_size: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Voxel of every point and points per voxel: ((N,) int64 voxel id, (V,) int64 counts).

    Voxel ids are ranks of the integer voxel coordinates (i, j, k) in lexicographic order (see
    `_voxel_keys`). Used by tests, benchmarks and the figure; `halve` groups points by the keys directly.
    """
    _, inverse, counts = np.unique(_voxel_keys(_points(lidar_xyz, "lidar_xyz"), voxel_size),
                                   return_inverse=True, return_counts=True)
    return inverse.reshape(-1).astype(np.int64), counts.astype(np.int64)


def _voxel_keys(lidar: np.ndarray, voxel_size: float) -> np.ndarray:
    """(N,) int64 key per point, equal for points in one voxel and ordered like (i, j, k) lexicographically.

    Voxels are cubes of edge `voxel_size` on a grid anchored at the frame's origin (the release's grid
    started at y = -25.6 m, an offset of 0.4 m that changes nothing in kind).
    """
    scaled = np.floor(lidar / voxel_size)
    if len(scaled) == 0:
        return np.zeros(0, np.int64)
    if np.abs(scaled).max() >= 2.0**40:
        raise ConfigError(f"voxel_size={voxel_size} m is too small for coordinates up to {np.abs(lidar).max()} m")
    ijk = scaled.astype(np.int64)
    ijk -= ijk.min(axis=0)
    dims = ijk.max(axis=0) + 1
    if float(dims[0]) * float(dims[1]) * float(dims[2]) < 2.0**62:
        return (ijk[:, 0] * dims[1] + ijk[:, 1]) * dims[2] + ijk[:, 2]  # row-major: lexicographic order
    _, inverse = np.unique(ijk, axis=0, return_inverse=True)  # a huge grid: rank the occupied voxels
    return inverse.reshape(-1).astype(np.int64)


# ------------------------------------------------------------------------------------------- strategies


def _halve_checked(strategy, lidar, radar, seed, step, voxel_size, policy) -> np.ndarray:
    """One halving of validated inputs through the registry; the contract is checked on the result."""
    h = Halving(lidar=lidar, radar=radar, rng=step_rng(seed, step), voxel_size=voxel_size,
                empty_radar=policy.get("empty_radar", "random"))
    kept = np.asarray(REGISTRY[strategy].halve(h))
    n = len(lidar)
    if kept.ndim != 1 or len(kept) != n // 2 or (len(kept) and (
            not np.issubdtype(kept.dtype, np.integer) or kept[0] < 0 or kept[-1] >= n or (np.diff(kept) <= 0).any())):
        raise LerojdError(f"thin-out strategy {strategy!r} broke the contract: a halving of {n} points must return "
                          f"{n // 2} distinct ascending indices into them, got {kept.shape} {kept.dtype}")
    return kept.astype(np.int64, copy=False)


@register("random")
def halve_random(h: Halving) -> np.ndarray:
    """Random sampling: floor(N / 2) points drawn uniformly without replacement."""
    return _halve_random(len(h.lidar), h.rng)


@register("knn", needs_radar=True)
def halve_knn(h: Halving) -> np.ndarray:
    """Algorithm 1: keep the floor(N / 2) points nearest to the radar (`_knn_order`)."""
    if len(h.radar) > 0:
        return np.sort(_knn_order(h.lidar, h.radar)[: len(h.lidar) // 2])
    if h.empty_radar == "error":
        raise DataError(
            "knn thin-out: the frame has no radar points, so no lidar point is nearer to the radar "
            "than another (empty_radar='error'; empty_radar='random' falls back to random halving)"
        )
    return _halve_random(len(h.lidar), h.rng)  # empty_radar="random": the same seeded stream as random


@register("voxel")
def halve_voxel(h: Halving) -> np.ndarray:
    """Algorithm 2 (`_halve_voxel`)."""
    return _halve_voxel(h.lidar, h.voxel_size, h.rng)


def _halve_random(n: int, rng: np.random.Generator) -> np.ndarray:
    """Random sampling: floor(n / 2) points drawn uniformly without replacement."""
    return np.sort(rng.choice(n, size=n // 2, replace=False)).astype(np.int64)


def _knn_order(lidar: np.ndarray, radar: np.ndarray) -> np.ndarray:
    """Algorithm 1's ranking: lidar indices by distance to the nearest radar point, ties by index.

    A stable sort keeps the order of equal distances by index, so a subset (indices ascending) ranks its
    points in the same relative order as the full cloud: halving the kept prefix gives the next prefix.
    The distance of a point does not depend on the other query points, so recomputing it on a subset is
    exact. Backend, measured in benchmarks/thinout.py (150k lidar, 700 radar points, 2 cores): scipy's
    cKDTree took 55 ms on 1 thread and 37 ms on 2, open3d's tensor NearestNeighborSearch 36 ms on its 2
    threads: the same speed per core, so cKDTree, which needs no open3d import (0.5 s, and libusb). One
    thread (the default `workers=1`): the workflow parallelises over jobs, not inside one.
    The release used sklearn NearestNeighbors(kd_tree); the nearest distance is the same.
    """
    distance, _ = cKDTree(radar).query(lidar, k=1)
    return np.argsort(distance, kind="stable").astype(np.int64)


def _halve_voxel(lidar: np.ndarray, voxel_size: float, rng: np.random.Generator) -> np.ndarray:
    """Voxel-based sampling (Algorithm 2), one halving of the current cloud of N points.

    1. Voxelise; n_v points per voxel.
    2. p_min from `voxel_p_min` with N - floor(N / 2) points to remove.
    3. In every voxel, order its points at random; the points at rank >= p_min form the pool L_p
       (voxels with n_v <= p_min contribute nothing, so they keep all their points).
    4. Remove N - floor(N / 2) points drawn uniformly without replacement from L_p.
    So each voxel keeps at least min(n_v, p_min) points and exactly floor(N / 2) points remain.

    Degenerate cases: N = 0 -> nothing kept; N = 1 -> p_min = 0 and the point is removed (floor(1/2) = 0);
    all points in one voxel -> p_min = floor(N / 2) and a random floor(N / 2) of them stay; p_min = 0
    (no voxel dense enough) -> the pool is the whole cloud, i.e. plain random halving. The release kept the
    *first* points of a voxel in file order (the smallest x after its np.unique), not random ones, handled
    t = 0 by a coin flip per single-point voxel, and as released could not run at all (TypeError, lost
    ProcessPool exceptions; docs/deviations.md, section 1.1). Here the choice within a voxel
    is random and seeded, and the count removed is exact.
    """
    n = len(lidar)
    n_remove = n - n // 2
    if n_remove == 0:
        return np.zeros(0, np.int64)
    # Group the points by voxel in a random order within each voxel: shuffle, then a stable sort by key.
    key = _voxel_keys(lidar, voxel_size)
    shuffled = rng.permutation(n)
    grouped = shuffled[np.argsort(key[shuffled], kind="stable")]
    grouped_key = key[grouped]
    starts = np.flatnonzero(np.r_[True, grouped_key[1:] != grouped_key[:-1]])
    counts = np.diff(np.r_[starts, n])
    p_min = voxel_p_min(counts, n_remove)
    rank_in_voxel = np.arange(n) - np.repeat(starts, counts)
    pool = grouped[rank_in_voxel >= p_min]  # L_p: each voxel's points beyond its first p_min (random) ones
    removed = pool[rng.choice(pool.size, size=n_remove, replace=False)]
    keep = np.ones(n, dtype=bool)
    keep[removed] = False
    return np.flatnonzero(keep).astype(np.int64)


# ------------------------------------------------------------------------------------------- validation


def _check_inputs(strategy, lidar_xyz, radar_xyz, seed, step, voxel_size, policy):
    """Validate every argument; return (lidar (N, 3) float64, radar (M, 3) float64 or None)."""
    if strategy not in REGISTRY:
        raise ConfigError(f"unknown thin-out strategy {strategy!r} (known: {', '.join(REGISTRY)})")
    unknown = sorted(set(policy) - {"empty_radar"})
    if unknown:
        raise ConfigError(f"unknown thin-out option(s) {', '.join(map(repr, unknown))} (known: 'empty_radar')")
    empty_radar = policy.get("empty_radar", "random")
    if empty_radar not in EMPTY_RADAR_POLICIES:
        raise ConfigError(
            f"empty_radar={empty_radar!r} is not a knn policy (known: {', '.join(EMPTY_RADAR_POLICIES)})"
        )
    parts = seed if isinstance(seed, tuple) and seed else (seed,)
    if not all(isinstance(v, numbers.Integral) and not isinstance(v, bool | np.bool_) and v >= 0 for v in parts):
        raise ConfigError(f"thin-out seed must be a non-negative integer or a tuple of them, got {seed!r}")
    if isinstance(step, bool) or not isinstance(step, numbers.Integral) or step < 1:
        raise ConfigError(f"halving step must be an integer >= 1, got {step!r}")
    if not (isinstance(voxel_size, numbers.Real) and math.isfinite(voxel_size) and voxel_size > 0):
        raise ConfigError(f"voxel_size must be a positive number of metres, got {voxel_size!r}")
    lidar = _points(lidar_xyz, "lidar_xyz")
    radar = None
    if REGISTRY[strategy].needs_radar:
        if radar_xyz is None:
            raise ConfigError(f"thin-out strategy {strategy!r} needs radar_xyz (radar points in the lidar frame)")
        radar = _points(radar_xyz, "radar_xyz")
    return lidar, radar


def _points(xyz, name: str) -> np.ndarray:
    """`xyz` as a C-contiguous (n, 3) float64 array; DataError for another shape or non-finite values."""
    array = np.asarray(xyz)
    if array.ndim != 2 or array.shape[1] != 3 or not (
        np.issubdtype(array.dtype, np.floating) or np.issubdtype(array.dtype, np.integer)
    ):
        raise DataError(f"{name} must be an (n, 3) array of x, y, z, got shape {array.shape} {array.dtype}")
    array = np.ascontiguousarray(array, dtype=np.float64)
    if not np.isfinite(array).all():  # the cheap test first; the details only for the message
        bad = np.flatnonzero(~np.isfinite(array).all(axis=1))
        raise DataError(f"{name} has {bad.size} point(s) with NaN or infinite coordinates (first: index {bad[0]})")
    return array
