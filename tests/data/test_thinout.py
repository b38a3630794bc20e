"""lerojd.data.thinout: counts, nesting, determinism, halve-composition, Algorithms 1 and 2 against loop
references, degenerate clouds and bad input."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from lerojd.data import thinout
from lerojd.errors import ConfigError, DataError, LerojdError

FRACTIONS = [2.0**-k for k in range(thinout.MAX_EXPONENT + 1)]


def make_cloud(n: int, seed: int = 0) -> np.ndarray:
    """(n, 3) lidar-like cloud: ground whose density falls with range plus a few dense clusters."""
    rng = np.random.default_rng(seed)
    n_ground = n // 2
    r = 2.0 * 20.0 ** rng.random(n_ground)
    phi = rng.uniform(-1.0, 1.0, n_ground)
    ground = np.c_[r * np.cos(phi), r * np.sin(phi), rng.normal(-1.7, 0.05, n_ground)]
    centers = np.c_[rng.uniform(3, 35, 8), rng.uniform(-10, 10, 8), rng.uniform(-1, 1, 8)]
    clusters = centers[rng.integers(0, 8, n - n_ground)] + rng.normal(0, 0.7, (n - n_ground, 3))
    return rng.permutation(np.concatenate([ground, clusters]))


def make_radar(lidar: np.ndarray, m: int = 40, seed: int = 1) -> np.ndarray:
    """(m, 3) radar-like points: noisy copies of random lidar points (already in the lidar frame)."""
    rng = np.random.default_rng(seed)
    return lidar[rng.integers(0, len(lidar), m)] + rng.normal(0, 0.5, (m, 3))


@pytest.fixture(scope="module", params=[3001, 2048], ids=["N3001", "N2048"])
def clouds(request):
    lidar = make_cloud(request.param)
    return lidar, make_radar(lidar)


# ------------------------------------------------------------------------------------ contract properties


@pytest.mark.parametrize("strategy", thinout.STRATEGIES)
def test_exact_count_sorted_and_nested_for_every_fraction(strategy, clouds):
    lidar, radar = clouds
    n = len(lidar)
    previous = np.arange(n)
    for k, fraction in enumerate(FRACTIONS):
        kept = thinout.thin(strategy, lidar, fraction, radar, seed=7)
        assert kept.dtype == np.int64
        assert len(kept) == n // 2**k
        assert np.all(np.diff(kept) > 0), "indices must be unique and ascending"
        assert np.isin(kept, previous).all(), f"1/{2**k} is not inside 1/{2 ** (k - 1)}"
        previous = kept


@pytest.mark.parametrize("strategy", thinout.STRATEGIES)
def test_thin_equals_halve_composed_on_kept_subsets(strategy, clouds):
    lidar, radar = clouds
    kept = np.arange(len(lidar))
    for step in range(1, thinout.MAX_EXPONENT + 1):
        local = thinout.halve(strategy, lidar[kept], radar, seed=11, step=step)
        assert len(local) == len(kept) // 2
        kept = kept[local]
        np.testing.assert_array_equal(kept, thinout.thin(strategy, lidar, 2.0**-step, radar, seed=11))


@pytest.mark.parametrize("strategy", thinout.STRATEGIES)
def test_same_seed_same_set(strategy, clouds):
    lidar, radar = clouds
    for fraction in (0.5, 1 / 16, 1 / 256):
        np.testing.assert_array_equal(
            thinout.thin(strategy, lidar, fraction, radar, seed=3),
            thinout.thin(strategy, lidar.copy(), fraction, radar.copy(), seed=3),
        )


@pytest.mark.parametrize("strategy", ["random", "voxel"])
def test_different_seed_different_set(strategy, clouds):
    lidar, radar = clouds
    for fraction in (0.5, 1 / 8):
        a = thinout.thin(strategy, lidar, fraction, radar, seed=0)
        b = thinout.thin(strategy, lidar, fraction, radar, seed=1)
        assert not np.array_equal(a, b)


def test_tuple_seed_per_frame(clouds):
    lidar, radar = clouds
    a = thinout.thin("voxel", lidar, 1 / 4, radar, seed=(0, 42))
    np.testing.assert_array_equal(a, thinout.thin("voxel", lidar, 1 / 4, radar, seed=(0, 42)))
    assert not np.array_equal(a, thinout.thin("voxel", lidar, 1 / 4, radar, seed=(0, 43)))
    assert not np.array_equal(a, thinout.thin("voxel", lidar, 1 / 4, radar, seed=(1, 42)))
    kept = thinout.thin("random", lidar, 1 / 2, seed=(3, 7))
    np.testing.assert_array_equal(kept[thinout.halve("random", lidar[kept], seed=(3, 7), step=2)],
                                  thinout.thin("random", lidar, 1 / 4, seed=(3, 7)))


def test_steps_draw_from_different_streams(clouds):
    """`step` enters the stream: halving the same cloud at step 1 and step 2 gives different sets."""
    lidar, _ = clouds
    assert not np.array_equal(thinout.halve("random", lidar, step=1), thinout.halve("random", lidar, step=2))


def test_knn_ignores_seed(clouds):
    lidar, radar = clouds
    np.testing.assert_array_equal(thinout.thin("knn", lidar, 1 / 4, radar, seed=0),
                                  thinout.thin("knn", lidar, 1 / 4, radar, seed=99))


def test_float32_input_gives_the_same_set_as_its_float64_value(clouds):
    lidar, radar = clouds
    lidar32, radar32 = lidar.astype(np.float32), radar.astype(np.float32)
    for strategy in thinout.STRATEGIES:
        np.testing.assert_array_equal(
            thinout.thin(strategy, lidar32, 1 / 8, radar32, seed=2),
            thinout.thin(strategy, lidar32.astype(np.float64), 1 / 8, radar32.astype(np.float64), seed=2),
        )


# ----------------------------------------------------------------------------------- knn (Algorithm 1)


def brute_force_distance(lidar: np.ndarray, radar: np.ndarray) -> np.ndarray:
    return np.sqrt(((lidar[:, None, :] - radar[None, :, :]) ** 2).sum(axis=2)).min(axis=1)


def test_knn_keeps_the_points_nearest_the_radar(clouds):
    lidar, radar = clouds
    distance = brute_force_distance(lidar, radar)
    for k in range(1, thinout.MAX_EXPONENT + 1):
        kept = thinout.thin("knn", lidar, 2.0**-k, radar)
        dropped = np.setdiff1d(np.arange(len(lidar)), kept)
        assert distance[kept].max() <= distance[dropped].min() + 1e-12
        np.testing.assert_array_equal(kept, np.sort(np.argsort(distance, kind="stable")[: len(lidar) >> k]))


def test_knn_breaks_ties_by_index_and_nests_through_halve():
    """Integer coordinates make many exactly equal distances (exact in float64): lower index wins."""
    rng = np.random.default_rng(5)
    lidar = rng.integers(-6, 7, (999, 3)).astype(float)  # many duplicates and equal distances
    radar = np.array([[0.0, 0.0, 0.0], [3.0, 3.0, 0.0]])
    distance = brute_force_distance(lidar, radar)
    expected_order = np.lexsort((np.arange(len(lidar)), distance))
    kept = np.arange(len(lidar))
    for k in range(1, thinout.MAX_EXPONENT + 1):
        expected = np.sort(expected_order[: len(lidar) >> k])
        np.testing.assert_array_equal(thinout.thin("knn", lidar, 2.0**-k, radar), expected)
        kept = kept[thinout.halve("knn", lidar[kept], radar, step=k)]
        np.testing.assert_array_equal(kept, expected)


def test_knn_empty_radar_default_falls_back_to_seeded_random_halving(clouds):
    lidar, _ = clouds
    no_radar = np.zeros((0, 3))
    for fraction in (0.5, 1 / 32):
        kept = thinout.thin("knn", lidar, fraction, no_radar, seed=4)
        np.testing.assert_array_equal(kept, thinout.thin("random", lidar, fraction, seed=4))
        np.testing.assert_array_equal(
            kept, thinout.thin("knn", lidar, fraction, no_radar, seed=4, empty_radar="random"))
    np.testing.assert_array_equal(thinout.halve("knn", lidar, no_radar, seed=4, step=3),
                                  thinout.halve("random", lidar, seed=4, step=3))


def test_knn_empty_radar_error_policy(clouds):
    lidar, _ = clouds
    no_radar = np.zeros((0, 3))
    with pytest.raises(DataError, match="no radar points"):
        thinout.thin("knn", lidar, 0.5, no_radar, empty_radar="error")
    with pytest.raises(DataError, match="no radar points"):
        thinout.halve("knn", lidar, no_radar, step=2, empty_radar="error")
    # Fraction 1 thins nothing, so it needs no radar.
    np.testing.assert_array_equal(thinout.thin("knn", lidar, 1, no_radar, empty_radar="error"),
                                  np.arange(len(lidar)))
    with pytest.raises(ConfigError, match="empty_radar"):
        thinout.thin("knn", lidar, 0.5, no_radar, empty_radar="skip")


def test_knn_needs_radar(clouds):
    lidar, _ = clouds
    with pytest.raises(ConfigError, match="knn.*radar_xyz"):
        thinout.thin("knn", lidar, 0.5)


# --------------------------------------------------------------------------------- voxel (Algorithm 2)


def paper_p_min(counts: list[int], n_remove: int) -> int:
    """The paper's rule by brute force: the largest t with both conditions, trying every t."""
    n = sum(counts)
    best = None
    for t in range(0, max(counts) + 1):
        dense = sum(c for c in counts if c > t)
        excess = sum(max(c - t, 0) for c in counts)
        if dense >= 0.75 * n and excess >= n_remove:
            best = t
    return best


def loop_halve_voxel(lidar: np.ndarray, seed: int, step: int, voxel_size: float = 1.0):
    """Algorithm 2 with Python loops over points and voxels, drawing the same random numbers in the same
    order as lerojd.data.thinout (shuffle the cloud, then pick the removed points from the pool).
    Returns (kept indices, p_min, {voxel: [point indices]})."""
    n = len(lidar)
    n_remove = n - n // 2
    rng = thinout.step_rng(seed, step)
    shuffled = rng.permutation(n)
    voxels: dict[tuple[int, int, int], list[int]] = {}
    for i in shuffled:  # each voxel's list is in shuffled order: a random order within the voxel
        key = tuple(math.floor(c / voxel_size) for c in lidar[i])
        voxels.setdefault(key, []).append(int(i))
    p_min = paper_p_min([len(v) for v in voxels.values()], n_remove)
    pool = []
    for key in sorted(voxels):
        pool.extend(voxels[key][p_min:])
    removed = {pool[j] for j in rng.choice(len(pool), size=n_remove, replace=False)}
    return np.array([i for i in range(n) if i not in removed], dtype=np.int64), p_min, voxels


@pytest.mark.parametrize("n", [1, 2, 3, 17, 400, 1201])
@pytest.mark.parametrize("voxel_size", [1.0, 0.5, 3.0])
def test_voxel_halve_matches_loop_reference(n, voxel_size):
    lidar = make_cloud(n, seed=n) * 0.3  # dense enough that voxels hold many points
    for step in (1, 2):
        expected, p_min, voxels = loop_halve_voxel(lidar, seed=5, step=step, voxel_size=voxel_size)
        kept = thinout.halve("voxel", lidar, seed=5, step=step, voxel_size=voxel_size)
        np.testing.assert_array_equal(kept, expected)
        kept_set = set(kept.tolist())
        for members in voxels.values():
            after = sum(i in kept_set for i in members)
            assert after >= min(len(members), p_min)
            if len(members) <= p_min:
                assert after == len(members), "a voxel with at most p_min points lost points"


def test_voxel_chain_keeps_per_voxel_minimum_at_every_step(clouds):
    lidar, _ = clouds
    kept = np.arange(len(lidar))
    for step in range(1, thinout.MAX_EXPONENT + 1):
        voxel, counts = thinout.voxel_ids(lidar[kept])
        n_remove = len(kept) - len(kept) // 2
        p_min = thinout.voxel_p_min(counts, n_remove)
        assert p_min == paper_p_min(counts.tolist(), n_remove)
        local = thinout.halve("voxel", lidar[kept], seed=9, step=step)
        after = np.bincount(voxel[local], minlength=len(counts))
        assert (after >= np.minimum(counts, p_min)).all()
        assert (after[counts <= p_min] == counts[counts <= p_min]).all()
        assert counts.sum() - after.sum() == n_remove
        kept = kept[local]


@pytest.mark.parametrize(
    ("counts", "n_remove", "expected"),
    [
        ([8, 8, 2, 2], 10, 3),  # t=4 leaves only 8 points above t: not enough to remove 10
        ([4] * 5, 10, 2),  # excess 5 * (4 - t) >= 10
        ([1] * 7, 4, 0),  # no dense voxel: plain random halving
        ([9], 5, 4),  # one voxel: keep floor(9 / 2)
        ([1], 1, 0),
        ([100, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1], 55, 45),  # 0.75 N holds up to t = 99; excess 100 - t >= 55
        ([30, 10, 10, 10, 10, 10, 10, 10], 20, 9),  # 0.75 N = 75 binds: voxels > 10 hold only 30
        ([30, 10, 10, 10, 10, 10, 10, 10], 50, 6),  # the excess binds: 100 - 8 t >= 50
    ],
)
def test_voxel_p_min_hand_cases(counts, n_remove, expected):
    assert paper_p_min(counts, n_remove) == expected
    assert thinout.voxel_p_min(counts, n_remove) == expected


def test_voxel_p_min_matches_brute_force_on_random_counts():
    rng = np.random.default_rng(0)
    for _ in range(200):
        counts = rng.geometric(rng.uniform(0.02, 0.9), rng.integers(1, 40))
        n = int(counts.sum())
        n_remove = n - n // 2
        assert thinout.voxel_p_min(counts, n_remove) == paper_p_min(counts.tolist(), n_remove)


def test_voxel_all_points_in_one_voxel_keeps_a_random_half():
    lidar = np.random.default_rng(0).uniform(0.01, 0.99, (101, 3))
    a = thinout.halve("voxel", lidar, seed=0)
    assert len(a) == 50
    assert not np.array_equal(a, thinout.halve("voxel", lidar, seed=1))


# ----------------------------------------------------------------------------------- degenerate clouds


@pytest.mark.parametrize("strategy", thinout.STRATEGIES)
@pytest.mark.parametrize("n", [0, 1, 2, 3, 255, 257])
def test_small_and_identical_clouds(strategy, n):
    radar = np.array([[1.0, 0.0, 0.0]])
    for lidar in (make_cloud(n, seed=1), np.full((n, 3), 2.5)):
        previous = np.arange(n)
        for k, fraction in enumerate(FRACTIONS):
            kept = thinout.thin(strategy, lidar, fraction, radar, seed=1)
            assert kept.dtype == np.int64 and len(kept) == n >> k
            assert np.isin(kept, previous).all()
            previous = kept


# -------------------------------------------------------------------------------------------- fractions


@pytest.mark.parametrize(
    ("spelling", "value", "denominator"),
    [
        (1, 1.0, 1), (1.0, 1.0, 1), ("f1", 1.0, 1), (2, 0.5, 2), (0.5, 0.5, 2), ("f4", 0.25, 4),
        ("1/8", 0.125, 8), ("8", 0.125, 8), ("0.0625", 0.0625, 16), (Fraction(1, 32), 1 / 32, 32),
        (np.float64(1 / 64), 1 / 64, 64), (np.int64(128), 1 / 128, 128), (256.0, 1 / 256, 256),
        (2.0**-8, 1 / 256, 256), (" f16 ", 1 / 16, 16),
    ],
)
def test_fraction_spellings(spelling, value, denominator):
    assert thinout.parse_fraction(spelling) == value
    assert thinout.fraction_denominator(spelling) == denominator
    assert thinout.fraction_name(spelling) == f"f{denominator}"


@pytest.mark.parametrize(
    "bad", [0.3, 3 / 8, "3/8", Fraction(3, 8), 0, 0.0, -0.5, -4, 3, 6, 512, 1 / 512, "f3", "f", "f0.5",
            "1/4.0", "abc", "", None, True, float("nan"), float("inf"), 0.25 + 1e-12, [0.5]],
)
def test_fraction_not_a_power_of_two_is_a_config_error(bad):
    with pytest.raises(ConfigError, match=r"not 2\^-k"):
        thinout.parse_fraction(bad)
    with pytest.raises(ConfigError, match=r"not 2\^-k"):
        thinout.thin("random", make_cloud(10), bad)


# ------------------------------------------------------------------------------------------- bad input


def test_unknown_strategy_is_named():
    with pytest.raises(ConfigError, match="'grid'.*random, knn, voxel"):
        thinout.thin("grid", make_cloud(10), 0.5)
    with pytest.raises(ConfigError, match="'grid'"):
        thinout.halve("grid", make_cloud(10))


@pytest.mark.parametrize("strategy", thinout.STRATEGIES)
def test_nan_or_inf_coordinates_are_a_data_error(strategy):
    lidar = make_cloud(50)
    radar = make_radar(lidar, 5)
    bad_lidar = lidar.copy()
    bad_lidar[17, 1] = np.nan
    with pytest.raises(DataError, match=r"lidar_xyz has 1 point.*index 17"):
        thinout.thin(strategy, bad_lidar, 0.5, radar)
    with pytest.raises(DataError, match="lidar_xyz"):
        thinout.halve(strategy, bad_lidar, radar)
    if strategy == "knn":
        bad_radar = radar.copy()
        bad_radar[2, 0] = np.inf
        with pytest.raises(DataError, match="radar_xyz"):
            thinout.thin(strategy, lidar, 0.5, bad_radar)


@pytest.mark.parametrize("lidar", [np.zeros((5, 4)), np.zeros(15), np.array([["a", "b", "c"]])])
def test_wrong_shape_is_a_data_error(lidar):
    with pytest.raises(DataError, match=r"\(n, 3\)"):
        thinout.thin("random", lidar, 0.5)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"seed": -1}, "seed"), ({"seed": 1.5}, "seed"), ({"seed": True}, "seed"), ({"seed": (1, -2)}, "seed"),
        ({"seed": ()}, "seed"), ({"seed": "0"}, "seed"), ({"seed": [0, 1]}, "seed"),
        ({"voxel_size": 0.0}, "voxel_size"), ({"voxel_size": float("nan")}, "voxel_size"),
        ({"step": 0}, "step"), ({"empty_radr": "random"}, "empty_radr"),
    ],
)
def test_bad_options_are_config_errors(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        thinout.halve("voxel", make_cloud(10), **kwargs)


def test_errors_are_lerojd_errors():
    """The CLI turns LerojdError into one message without a traceback."""
    assert issubclass(ConfigError, LerojdError) and issubclass(DataError, LerojdError)


# ------------------------------------------------------------------------ the registry: a new strategy


@pytest.fixture
def registry(monkeypatch):
    """A private copy of the registry: strategies a test registers vanish after it."""
    monkeypatch.setattr(thinout, "REGISTRY", dict(thinout.REGISTRY))
    return thinout.REGISTRY


def register_fps():
    """Farthest-point sampling as a worked example: a seeded first point, then repeatedly the point
    farthest from those chosen, until floor(N / 2) are chosen."""

    @thinout.register("fps")
    def halve_fps(h: thinout.Halving) -> np.ndarray:
        n = len(h.lidar)
        if n < 2:
            return np.zeros(0, np.int64)
        chosen = [int(h.rng.integers(n))]
        distance = np.linalg.norm(h.lidar - h.lidar[chosen[0]], axis=1)
        for _ in range(n // 2 - 1):
            chosen.append(int(np.argmax(distance)))
            distance = np.minimum(distance, np.linalg.norm(h.lidar - h.lidar[chosen[-1]], axis=1))
        return np.sort(chosen)

    return halve_fps


def test_a_registered_strategy_is_dispatched_and_keeps_the_contract(registry):
    assert "fps" not in thinout.STRATEGIES
    register_fps()
    assert tuple(thinout.STRATEGIES) == ("random", "knn", "voxel", "fps")
    lidar = make_cloud(600)
    previous = np.arange(len(lidar))
    for k in range(thinout.MAX_EXPONENT + 1):
        kept = thinout.thin("fps", lidar, 2.0**-k, seed=3)
        assert len(kept) == len(lidar) >> k and set(kept) <= set(previous)  # floor(N / 2^k), nested
        np.testing.assert_array_equal(kept, thinout.thin("fps", lidar, 2.0**-k, seed=3))
        previous = kept
    # thin() is the composition of the registered halving, seeded per step
    half = thinout.thin("fps", lidar, 0.5, seed=3)
    np.testing.assert_array_equal(half[thinout.halve("fps", lidar[half], seed=3, step=2)],
                                  thinout.thin("fps", lidar, 0.25, seed=3))
    assert not np.array_equal(thinout.thin("fps", lidar, 0.5, seed=4), half)  # the seed picks the first point
    # it is farthest-point sampling: the kept points are spread wider than a random half of the cloud
    def min_gap(idx):
        d = np.linalg.norm(lidar[idx][:, None] - lidar[idx][None], axis=2)
        return d[np.triu_indices(len(idx), 1)].min()
    assert min_gap(half) > min_gap(thinout.thin("random", lidar, 0.5, seed=3))


def test_the_registry_rejects_bad_strategies(registry):
    with pytest.raises(ConfigError, match="must match"):
        thinout.register("my-fps")  # "-" separates the parts of a dataset id
    register_fps()
    with pytest.raises(ConfigError, match="'fps' is already registered"):
        thinout.register("fps")(lambda h: np.arange(len(h.lidar) // 2))

    @thinout.register("greedy")
    def keep_too_many(h):
        return np.arange(len(h.lidar))

    with pytest.raises(LerojdError, match="'greedy' broke the contract: a halving of 10 points must return 5"):
        thinout.thin("greedy", make_cloud(10), 0.5)
    with pytest.raises(ConfigError, match="unknown thin-out strategy 'layer' \\(known: random, knn, voxel, fps"):
        thinout.thin("layer", make_cloud(10), 0.5)


def test_a_plugin_file_registers_its_strategies_once(registry, tmp_path):
    plugin = tmp_path / "alternate.py"
    plugin.write_text("import numpy as np\nfrom lerojd.data.thinout import register\n\n\n"
                      "@register('alternate')\ndef halve(h):\n    return np.arange(1, len(h.lidar), 2)\n")
    thinout.load_plugin(plugin)
    thinout.load_plugin(plugin)  # a second load (a worker, the figure) is a no-op, not a duplicate
    np.testing.assert_array_equal(thinout.thin("alternate", make_cloud(9), 0.25), [3, 7])
    with pytest.raises(ConfigError, match="missing.py: thin-out plugin file is missing"):
        thinout.load_plugin(tmp_path / "missing.py")
    (tmp_path / "broken.py").write_text("raise RuntimeError('no')\n")
    with pytest.raises(ConfigError, match="broken.py: thin-out plugin failed to import \\(RuntimeError: no\\)"):
        thinout.load_plugin(tmp_path / "broken.py")
