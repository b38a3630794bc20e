"""The mini-VoD's sensor physics by its properties (lerojd/data/synth/radar.py, lidar.py; docs/vod.md, section 8):
radar detections fall with range and rise with RCS, far objects shrink to few, noisier points, occluded
actors return less, and the lidar thins out dark, far surfaces. No number of the model is pinned here."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from lerojd.data.synth import radar
from lerojd.data.synth.lidar import return_probability
from lerojd.data.synth.scene import Actors
from lerojd.data.synth.sensors import LidarSpec, RadarSpec

SPEC = RadarSpec()
SIZE = {"Car": (4.2, 1.8, 1.5), "Pedestrian": (0.6, 0.6, 1.75), "Cyclist": (1.8, 0.6, 1.75)}


def one_actor(name: str, distance: float, lateral: float = 0.0) -> SimpleNamespace:
    """A scene holding one standing actor straight ahead of a radar at the world origin, seen from behind."""
    actors = Actors(name=np.array([name], dtype=object), size=np.array([SIZE[name]]),
                    bottom=np.array([[distance, lateral, -0.8]]), velocity=np.zeros((1, 3)), yaw=np.zeros(1),
                    part_owner=np.zeros(0, np.int64), part_centre=np.zeros((0, 3)), part_half=np.zeros((0, 3)),
                    part_refl=np.zeros(0))
    return SimpleNamespace(actors=actors)


def detections(name: str, distance: float, scans: int = 300, visibility: float = 1.0, seed: int = 0):
    """Per scan: the actor's detections (world points) and their SNR, radar at the origin looking along +x."""
    rng = np.random.default_rng(seed)
    scene = one_actor(name, distance)
    out = [radar.actor_detections(scene, 0.0, np.eye(4), np.array([visibility]), rng, SPEC) for _ in range(scans)]
    return [(points, snr) for points, _, _, snr in out]


def mean_count(name: str, distance: float, **kw) -> float:
    return float(np.mean([len(p) for p, _ in detections(name, distance, **kw)]))


def test_detection_probability_falls_with_range_and_rises_with_rcs():
    r = np.linspace(5.0, 60.0, 50)
    for rcs in (-10.0, 0.0, 10.0):
        pd = radar.detection_probability(radar.snr_db(np.full_like(r, rcs), r, np.zeros_like(r), SPEC), SPEC)
        assert np.all(np.diff(pd) < 0) and np.all((pd > 0) & (pd < 1))
    rcs = np.linspace(-20.0, 20.0, 41)
    pd = radar.detection_probability(radar.snr_db(rcs, np.full_like(rcs, 30.0), np.zeros_like(rcs), SPEC), SPEC)
    assert np.all(np.diff(pd) > 0)
    # the radar equation's range^-4: doubling the range costs 12 dB, off boresight the gain falls
    assert radar.snr_db(np.zeros(1), np.array([10.0]), np.zeros(1), SPEC)[0] - radar.snr_db(
        np.zeros(1), np.array([20.0]), np.zeros(1), SPEC)[0] == pytest.approx(40 * np.log10(2))
    assert radar.snr_db(np.zeros(1), np.array([10.0]), np.array([0.5]), SPEC)[0] < SPEC.snr_1m2_at_10m_db


def test_an_actor_yields_fewer_detections_the_farther_it_is():
    for name in ("Car", "Pedestrian", "Cyclist"):
        counts = [mean_count(name, d, scans=200) for d in (8.0, 20.0, 35.0, 50.0)]
        assert counts[0] > 1.0 and all(a > b for a, b in zip(counts, counts[1:], strict=False)), (name, counts)


def test_stronger_reflectors_are_seen_farther():
    """At one range a car (many centres, high RCS) returns more than a cyclist, a cyclist more than a pedestrian."""
    car, cyc, ped = (mean_count(n, 30.0) for n in ("Car", "Cyclist", "Pedestrian"))
    assert car > cyc > ped


def test_far_objects_are_a_few_low_snr_points():
    near, far = detections("Car", 10.0), detections("Car", 45.0)
    snr_near = np.concatenate([s for _, s in near])
    snr_far = np.concatenate([s for _, s in far])
    assert np.median(snr_far) < np.median(snr_near)
    assert np.all(snr_far >= SPEC.cfar_threshold_db)  # only what reaches the CFAR threshold is reported
    # a lower SNR means a larger angle error, never below the calibration floor
    sigma_far = radar.angle_sigma(snr_far, SPEC.azimuth_resolution_deg, SPEC.azimuth_sigma_deg)
    sigma_near = radar.angle_sigma(snr_near, SPEC.azimuth_resolution_deg, SPEC.azimuth_sigma_deg)
    assert np.median(sigma_far) > np.median(sigma_near) >= np.deg2rad(SPEC.azimuth_sigma_deg)
    assert np.mean([len(p) for p, _ in far]) < np.mean([len(p) for p, _ in near]) / 3


def test_detections_of_one_actor_in_one_resolution_cell_merge_into_the_strongest():
    xyz = np.array([[20.0, 0.0, 0.0], [20.01, 0.01, 0.0], [20.0, 0.0, 0.0], [30.0, 0.0, 0.0]])
    owner = np.array([0, 0, 1, 0])
    snr = np.array([20.0, 25.0, 15.0, 30.0])
    kept = radar.merge_cells(owner, xyz, snr, SPEC)
    assert kept.tolist() == [1, 2, 3]  # 0 and 1 share a cell (1 is stronger); 2 is another actor's; 3 is far


def test_a_hidden_actor_returns_less_than_a_visible_one():
    assert mean_count("Car", 25.0, visibility=0.0) < mean_count("Car", 25.0, visibility=1.0) / 2


def test_lidar_returns_thin_out_with_range_and_darkness():
    spec = LidarSpec()
    r = np.linspace(5.0, 100.0, 40)
    for strength in (0.05, 0.2, 0.6):
        p = return_probability(r, np.full_like(r, strength), spec)
        assert np.all(np.diff(p) <= 0) and np.all(p <= 1 - spec.dropout + 1e-12)
    p = return_probability(np.full(3, 40.0), np.array([0.05, 0.2, 0.6]), spec)
    assert np.all(np.diff(p) > 0)
    half = return_probability(np.array([spec.half_range]), np.array([spec.half_reflectance]), spec)[0]
    assert half == pytest.approx(0.5 * (1 - spec.dropout))


def test_same_seed_same_detections():
    a, b = detections("Cyclist", 15.0, scans=20, seed=3), detections("Cyclist", 15.0, scans=20, seed=3)
    c = detections("Cyclist", 15.0, scans=20, seed=4)
    assert all(np.array_equal(p, q) for (p, _), (q, _) in zip(a, b, strict=True))
    assert not all(np.array_equal(p, q) for (p, _), (q, _) in zip(a, c, strict=True))
