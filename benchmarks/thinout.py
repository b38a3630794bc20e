"""Throughput of the thin-out strategies (lerojd.data.thinout) on VoD-sized frames, beside loop references.

Run on demand (not part of `make test`):

    .venv/bin/python benchmarks/thinout.py                    # 3 frames of 150k lidar points
    .venv/bin/python benchmarks/thinout.py --points 100000 --frames 1 --json results/benchmarks/thinout.json

For each strategy it times the full chain 1 -> 1/256 (8 halvings) two ways:

- `thin(s, L, 1/256)`: one call (knn ranks once and takes prefixes; random/voxel compose 8 halvings);
- the workflow's way: `halve` for steps 1..8, each on the previous step's kept subset (one
  materialised target per fraction; knn queries the NN tree 8 times, on N + N/2 + ... points);

and a straightforward implementation of the same algorithm (the "reference"):

- random: the release's way, `np.random.choice(kept, size, replace=False)` once per halving (numpy, no
  Python loop over points: this is what a straightforward implementation does, so the ratio is near 1);
- knn: a Python loop over lidar points, each taking the numpy distance to every radar point, then
  `sorted` with (distance, index) keys; run on the whole frame, nothing extrapolated;
- voxel: Python dict of voxel -> point list (loop over points), p_min by a downward search over t with
  sums over voxels in Python (as the release searched), `random.shuffle` within each voxel, then
  `random.sample` from the pool; run on the whole frame, nothing extrapolated.

Points per second = lidar points in the frame / seconds for the whole chain (vectorised: median of
`--repeats` runs; reference: one run). The reference's output is checked: same counts, same knn sets,
per-voxel counts >= min(n_v, p_min) with the same p_min as lerojd.data.thinout.

The cloud is generated, not VoD: ground with density falling as 1/r^2, building facades, cars and
pedestrians as box surfaces, vegetation clusters, cropped to the radar field of view as the release's
de-duplication crops (0 < x < 52.2 m, |y| < 25.6 m); radar: ~700 points (5 scans) near the objects and
facades plus clutter, already in the lidar frame.
"""

from __future__ import annotations

import argparse
import platform
import random
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from lerojd.data import thinout
from lerojd.io import write_json

CHAIN_STEPS = 8  # 1 -> 1/256


# ------------------------------------------------------------------------------------- synthetic frame


def make_frame(n_points: int, n_radar: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A plausible lidar frame (n_points, 3) and radar cloud (n_radar, 3), both lidar frame, metres."""
    rng = np.random.default_rng(seed)
    parts = []

    def crop(xyz):
        return xyz[(xyz[:, 0] > 0) & (xyz[:, 0] < 52.2) & (np.abs(xyz[:, 1]) < 25.6)]

    # Ground: a spinning lidar's ring spacing grows with range, so points per m^2 ~ 1/r^2, i.e. per metre
    # of range ~ 1/r: r = r0 * (r1 / r0)^u.
    n_ground = int(0.5 * n_points)
    r = 3.0 * (60.0 / 3.0) ** rng.random(n_ground * 2)
    phi = rng.uniform(-np.pi / 3, np.pi / 3, r.size)
    ground = np.c_[r * np.cos(phi), r * np.sin(phi), -1.7 + rng.normal(0, 0.03, r.size)]
    parts.append(crop(ground)[:n_ground])
    # Facades on both sides of the street, density falling with range.
    n_wall = int(0.2 * n_points)
    x = 4.0 * (52.0 / 4.0) ** rng.random(n_wall)
    side = rng.choice([-1.0, 1.0], n_wall) * rng.choice([9.0, 12.0, 18.0], n_wall)
    wall = np.c_[x, side + rng.normal(0, 0.05, n_wall), rng.uniform(-1.7, 6.0, n_wall)]
    parts.append(wall)
    # Objects: box surfaces (cars 4.2 x 1.8 x 1.5, pedestrians 0.6 x 0.6 x 1.8), points ~ 1/r^2.
    n_obj = 25
    centers = np.c_[rng.uniform(4, 50, n_obj), rng.uniform(-8, 8, n_obj), np.zeros(n_obj)]
    sizes = np.where(rng.random((n_obj, 1)) < 0.6, [4.2, 1.8, 1.5], [0.6, 0.6, 1.8])
    weight = 1.0 / np.hypot(centers[:, 0], centers[:, 1]) ** 2
    per_obj = rng.multinomial(int(0.2 * n_points), weight / weight.sum())
    obj_of_point = np.repeat(np.arange(n_obj), per_obj)
    local = rng.uniform(-0.5, 0.5, (obj_of_point.size, 3))
    face = rng.integers(0, 3, obj_of_point.size)
    local[np.arange(local.shape[0]), face] = rng.choice([-0.5, 0.5], local.shape[0])  # on a face
    objects = centers[obj_of_point] + local * sizes[obj_of_point] + [0, 0, -1.7 + 0.75]
    parts.append(objects)
    # Vegetation / poles: small dense clusters anywhere.
    n_veg = n_points - sum(len(p) for p in parts)
    veg_centers = np.c_[rng.uniform(3, 50, 60), rng.uniform(-24, 24, 60), rng.uniform(-1, 3, 60)]
    parts.append(veg_centers[rng.integers(0, 60, n_veg)] + rng.normal(0, 0.4, (n_veg, 3)))
    lidar = np.concatenate(parts)[:n_points]
    # Radar: reflections near objects and facades (angular noise ~ 1 deg -> metres grow with range) + clutter.
    n_on_obj = int(0.5 * n_radar)
    n_on_wall = int(0.3 * n_radar)
    src = np.concatenate([
        objects[rng.integers(0, len(objects), n_on_obj)],
        wall[rng.integers(0, len(wall), n_on_wall)],
        np.c_[rng.uniform(1, 50, n_radar - n_on_obj - n_on_wall), rng.uniform(-25, 25, n_radar - n_on_obj - n_on_wall),
              rng.uniform(-2, 3, n_radar - n_on_obj - n_on_wall)],
    ])
    noise = rng.normal(0, 1, src.shape) * (0.1 + 0.017 * np.hypot(src[:, 0], src[:, 1]))[:, None]
    radar = src + noise
    perm = rng.permutation(len(lidar))  # no spatial order in the file
    return lidar[perm], radar


# ------------------------------------------------------------------------------------ loop references


def reference_random(n: int, seed: int) -> dict[int, np.ndarray]:
    """The release's random thin-out: np.random.choice without replacement on the previous index set."""
    rng = np.random.default_rng(seed)
    kept = np.arange(n)
    out = {}
    for k in range(1, CHAIN_STEPS + 1):
        kept = np.sort(rng.choice(kept, size=len(kept) // 2, replace=False))
        out[k] = kept
    return out


def reference_knn(lidar: np.ndarray, radar: np.ndarray) -> dict[int, np.ndarray]:
    """Algorithm 1 by brute force: a Python loop over lidar points, numpy over radar points, then sorted."""
    distance = [0.0] * len(lidar)
    for i in range(len(lidar)):
        distance[i] = float(np.sqrt(((radar - lidar[i]) ** 2).sum(axis=1)).min())
    order = sorted(range(len(lidar)), key=lambda i: (distance[i], i))
    return {k: np.sort(np.array(order[: len(lidar) >> k], dtype=np.int64)) for k in range(1, CHAIN_STEPS + 1)}


def reference_voxel_halve(points: list[tuple[float, float, float]], voxel_size: float, rnd: random.Random):
    """Algorithm 2 with Python loops over points and voxels: (kept positions into `points`, p_min, voxels)."""
    n = len(points)
    n_remove = n - n // 2
    voxels: dict[tuple[int, int, int], list[int]] = {}
    for i, (x, y, z) in enumerate(points):
        key = (int(np.floor(x / voxel_size)), int(np.floor(y / voxel_size)), int(np.floor(z / voxel_size)))
        voxels.setdefault(key, []).append(i)
    counts = [len(v) for v in voxels.values()]
    p_min = 0
    for t in range(max(counts) - 1, -1, -1):  # downward search, as the release did
        dense = sum(c for c in counts if c > t)
        excess = sum(c - t for c in counts if c > t)
        if 4 * dense >= 3 * n and excess >= n_remove:
            p_min = t
            break
    pool = []
    for members in voxels.values():
        members = list(members)
        rnd.shuffle(members)
        pool.extend(members[p_min:])
    removed = set(rnd.sample(pool, n_remove))
    return [i for i in range(n) if i not in removed], p_min, voxels


def reference_voxel(lidar: np.ndarray, voxel_size: float, seed: int):
    """The voxel chain 1 -> 1/256 with `reference_voxel_halve`; also the first step's p_min and voxels."""
    rnd = random.Random(seed)
    kept = list(range(len(lidar)))
    out, first = {}, None
    for k in range(1, CHAIN_STEPS + 1):
        local, p_min, voxels = reference_voxel_halve([tuple(lidar[i]) for i in kept], voxel_size, rnd)
        if first is None:
            first = (p_min, voxels, local)
        kept = [kept[j] for j in local]
        out[k] = np.array(kept, dtype=np.int64)
    return out, first


# ----------------------------------------------------------------------------------------------- timing


def time_call(fn, repeats: int) -> float:
    """Median wall seconds of `fn()` over `repeats` runs."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def halve_chain(strategy, lidar, radar, seed, voxel_size=1.0):
    """The workflow's materialisation: fraction 2^-k from 2^-(k-1), one `halve` per step."""
    kept = np.arange(len(lidar))
    for step in range(1, CHAIN_STEPS + 1):
        kept = kept[thinout.halve(strategy, lidar[kept], radar, seed=seed, step=step, voxel_size=voxel_size)]
    return kept


def knn_backends(lidar, radar, repeats):
    """Seconds of one nearest-radar-distance query for all lidar points, per backend."""
    from scipy.spatial import cKDTree

    out = {
        "scipy cKDTree, 1 thread": time_call(lambda: cKDTree(radar).query(lidar, k=1), repeats),
        "scipy cKDTree, all threads": time_call(lambda: cKDTree(radar).query(lidar, k=1, workers=-1), repeats),
    }
    start = time.perf_counter()
    try:
        import open3d as o3d
    except ImportError as err:  # open3d fails to import without libusb-1.0 (see Makefile)
        print(f"open3d not importable ({err}); skipped", file=sys.stderr)
        return out, None
    import_s = time.perf_counter() - start

    def o3d_query():
        nns = o3d.core.nns.NearestNeighborSearch(o3d.core.Tensor(radar))
        nns.knn_index()
        _, dist2 = nns.knn_search(o3d.core.Tensor(lidar), 1)
        return np.sqrt(dist2.numpy()[:, 0])

    out["open3d NearestNeighborSearch (its threads)"] = time_call(o3d_query, repeats)
    return out, import_s


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=150_000, help="lidar points per frame (VoD: >= 100k)")
    parser.add_argument("--radar", type=int, default=700, help="radar points per frame (5 scans)")
    parser.add_argument("--frames", type=int, default=3, help="generated frames")
    parser.add_argument("--repeats", type=int, default=5, help="runs per vectorised timing (median)")
    parser.add_argument("--no-reference", action="store_true", help="skip the slow loop references")
    parser.add_argument("--json", type=Path, help="also write the figures to this JSON file")
    args = parser.parse_args(argv)

    rows = {s: {"thin": [], "halve chain": [], "reference": []} for s in thinout.STRATEGIES}
    backend_rows: dict[str, list[float]] = {}
    o3d_import = None
    for frame in range(args.frames):
        lidar, radar = make_frame(args.points, args.radar, seed=frame)
        n = len(lidar)
        print(f"frame {frame}: {n} lidar points, {len(radar)} radar points", flush=True)
        for strategy in thinout.STRATEGIES:
            def one_call(s=strategy, lidar=lidar, radar=radar, seed=frame):
                return thinout.thin(s, lidar, 2.0**-CHAIN_STEPS, radar, seed=seed)

            def workflow_chain(s=strategy, lidar=lidar, radar=radar, seed=frame):
                return halve_chain(s, lidar, radar, seed)

            t_thin = time_call(one_call, args.repeats)
            t_chain = time_call(workflow_chain, args.repeats)
            assert np.array_equal(halve_chain(strategy, lidar, radar, frame),
                                  thinout.thin(strategy, lidar, 2.0**-CHAIN_STEPS, radar, seed=frame))
            rows[strategy]["thin"].append(n / t_thin)
            rows[strategy]["halve chain"].append(n / t_chain)
            if not args.no_reference:
                rows[strategy]["reference"].append(n / run_reference(strategy, lidar, radar, frame))
        backends, import_s = knn_backends(lidar, radar, args.repeats)
        o3d_import = import_s if o3d_import is None else o3d_import  # the first import is the real cost
        for name, seconds in backends.items():
            backend_rows.setdefault(name, []).append(seconds)

    print(f"\nthin-out chain 1 -> 1/{1 << CHAIN_STEPS}, {args.frames} frame(s) of {args.points} points; "
          f"points per second (mean over frames); {platform.processor() or platform.machine()}, "
          f"numpy {np.__version__}")
    header = f"{'strategy':<8} {'thin()':>12} {'halve chain':>12} {'reference':>12} {'thin/ref':>9} {'chain/ref':>9}"
    print(header)
    print("-" * len(header))
    summary = {}
    for strategy, r in rows.items():
        thin_pps = statistics.mean(r["thin"])
        chain_pps = statistics.mean(r["halve chain"])
        ref_pps = statistics.mean(r["reference"]) if r["reference"] else float("nan")
        print(f"{strategy:<8} {thin_pps:>12.3g} {chain_pps:>12.3g} {ref_pps:>12.3g} "
              f"{thin_pps / ref_pps:>9.1f} {chain_pps / ref_pps:>9.1f}")
        summary[strategy] = {"thin_pps": thin_pps, "halve_chain_pps": chain_pps, "reference_pps": ref_pps}
    print("\nknn nearest-radar query, all lidar points of one frame (median seconds):")
    for name, seconds in backend_rows.items():
        print(f"  {name:<45} {statistics.mean(seconds) * 1e3:8.1f} ms")
    if o3d_import is not None:
        print(f"  (open3d import: {o3d_import:.2f} s once per process)")
    if args.json:
        write_json(args.json, {"points": args.points, "radar": args.radar, "frames": args.frames,
                               "points_per_second": summary,
                               "knn_backend_seconds": {k: statistics.mean(v) for k, v in backend_rows.items()},
                               "open3d_import_seconds": o3d_import})
    return 0


def run_reference(strategy: str, lidar: np.ndarray, radar: np.ndarray, seed: int) -> float:
    """Seconds of the loop reference's chain; checks its output against lerojd.data.thinout on the way."""
    n = len(lidar)
    start = time.perf_counter()
    if strategy == "random":
        out = reference_random(n, seed)
    elif strategy == "knn":
        out = reference_knn(lidar, radar)
    else:
        out, (p_min, voxels, local) = reference_voxel(lidar, 1.0, seed)
    seconds = time.perf_counter() - start
    for k, kept in out.items():
        assert len(kept) == n >> k, (strategy, k, len(kept))
    if strategy == "knn":
        mine = thinout.thin("knn", lidar, 2.0**-CHAIN_STEPS, radar)
        differ = np.setxor1d(mine, out[CHAIN_STEPS]).size
        print(f"  knn reference vs thin at 1/256: {differ} indices differ", flush=True)
    if strategy == "voxel":
        voxel, counts = thinout.voxel_ids(lidar, 1.0)
        assert p_min == thinout.voxel_p_min(counts, n - n // 2), "p_min differs from the reference"
        kept = set(local)
        for members in voxels.values():
            assert sum(i in kept for i in members) >= min(len(members), p_min)
        print(f"  voxel step 1: p_min = {p_min}, {len(voxels)} voxels, same p_min as lerojd.data.thinout", flush=True)
    print(f"  {strategy} reference: {seconds * 1e3:.1f} ms", flush=True)
    return seconds


if __name__ == "__main__":
    sys.exit(main())
