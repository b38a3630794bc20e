"""Simulated 3+1D imaging radar: sparse detections with RCS and radial velocity, accumulated over 5 scans.

The model follows the radar equation and a CFAR detector (docs/vod.md, section 8, "Sensor models"):

  * every actor carries a class-specific number of scattering centres on its surface facing the radar,
    each with its own mean RCS (log-normal over the centres) that fluctuates from scan to scan (Swerling
    case 1: exponential power). A centre's signal-to-noise ratio falls with range^4 and with the antenna
    gain off boresight: SNR = SNR_ref + RCS - 40 log10(r / 10 m) + G(azimuth) (dB);
  * a centre is detected when its SNR reaches the CFAR threshold, so Pd = exp(-threshold / mean SNR):
    cars (about 11 dBsm in all) fade slowly out to 50 m, pedestrians (about -4 dBsm) past ~20 m;
  * centres falling into one range x azimuth x elevation resolution cell merge into one detection (the
    strongest), so a far object shrinks to a smear of one or two points; the angle error grows as the SNR
    falls (a Cramer-Rao-like sigma ~ beam width / sqrt(2 SNR), on top of a calibration floor);
  * centres hidden from the lidar (the actor's occluded share) lose `occlusion_loss_db`: the radar sees a
    little around occluders by multipath and diffraction;
  * strong static structures (facades, lamp posts, tree trunks) reflect at points the lidar saw, with the
    same range law; false alarms (clutter and ghosts) fall uniformly over the field of view and, more
    densely, along the facades (multipath).
Each detection gets the measured radial velocity v_r = (v_target - v_sensor) . u (u the unit line of sight,
positive moving away) and v_r_compensated = v_r + v_sensor . u, the target's own radial velocity over the
ground, which is what VoD's ego-motion compensation gives; its RCS column is the measured power's RCS.
Older scans are moved into the current scan's frame with the ego motion (VoD's radar_5frames), keeping
their time column -k.
"""

from __future__ import annotations

import numpy as np

from lerojd.data.calib import transform_points
from lerojd.data.synth.lidar import LidarScan, slab
from lerojd.data.synth.scene import BUILDING, POLE, TRUNK, Scene
from lerojd.data.synth.sensors import RadarSpec

# class -> (scattering centres on the body, mean RCS of one centre in dBsm, its spread over the centres in dB,
# spread of the velocity over the body in m/s: wheels, pedalling legs, swinging arms). The whole-body RCS,
# centres x mean, matches the usual 77 GHz figures: car 10-20 dBsm, pedestrian -10-0, cyclist 0-5 dBsm
# (docs/vod.md, section 8).
ACTOR_RADAR: dict[str, tuple[int, float, float, float]] = {
    "Car": (10, 1.0, 5.0, 0.25),
    "truck": (20, 6.0, 6.0, 0.25),
    "Pedestrian": (3, -9.0, 4.0, 0.45),
    "Cyclist": (5, -4.0, 5.0, 0.40),
    "bicycle": (3, -8.0, 5.0, 0.05),
    "bicycle_rack": (8, -4.0, 5.0, 0.05),
    "moped_scooter": (4, -3.0, 5.0, 0.35),
    "rider": (2, -9.0, 4.0, 0.35),
    "motor": (4, -2.0, 5.0, 0.05),
    "human_depiction": (2, -11.0, 4.0, 0.05),
}
# static kind -> (detections per scan per box at short range, RCS mean, spread in dBsm)
STATIC_RADAR: dict[int, tuple[float, float, float]] = {
    BUILDING: (2.5, 6.0, 6.0),
    POLE: (1.2, 4.0, 5.0),
    TRUNK: (0.4, -3.0, 5.0),
}
CLUTTER_RCS = (-14.0, 5.0)  # dBsm, false alarms
GHOST_SHARE = 0.2  # share of false alarms with a random velocity (multipath ghosts) rather than static clutter


def _polar(xyz: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r = np.linalg.norm(xyz, axis=1)
    return r, np.arctan2(xyz[:, 1], xyz[:, 0]), np.arcsin(np.clip(xyz[:, 2] / np.maximum(r, 1e-9), -1, 1))


def _cartesian(r: np.ndarray, az: np.ndarray, el: np.ndarray) -> np.ndarray:
    return np.column_stack([r * np.cos(el) * np.cos(az), r * np.cos(el) * np.sin(az), r * np.sin(el)])


def _in_view(xyz: np.ndarray, spec: RadarSpec) -> np.ndarray:
    r, az, el = _polar(xyz)
    return ((r >= spec.min_range) & (r <= spec.max_range) & (np.abs(az) <= np.deg2rad(spec.fov_azimuth_deg))
            & (np.abs(el) <= np.deg2rad(spec.fov_elevation_deg)))


def snr_db(rcs_db: np.ndarray, r: np.ndarray, az: np.ndarray, spec: RadarSpec) -> np.ndarray:
    """Mean SNR in dB of a point target of RCS `rcs_db` (dBsm) at range r (m) and azimuth az (rad): the radar
    equation's range^-4 law referenced to a 1 m^2 target at 10 m on boresight, plus the two-way antenna gain,
    which falls by 3 dB at `gain_3db_azimuth_deg` (a Gaussian beam)."""
    gain = -3.0 * (np.rad2deg(az) / spec.gain_3db_azimuth_deg) ** 2
    return spec.snr_1m2_at_10m_db + rcs_db - 40.0 * np.log10(np.maximum(r, spec.min_range) / 10.0) + gain


def detection_probability(mean_snr_db: np.ndarray, spec: RadarSpec) -> np.ndarray:
    """Pd of a Swerling-1 target against a fixed CFAR threshold: exp(-threshold / mean SNR), linear powers."""
    return np.exp(-(10.0 ** ((spec.cfar_threshold_db - mean_snr_db) / 10.0)))


def angle_sigma(snr: np.ndarray, resolution_deg: float, floor_deg: float) -> np.ndarray:
    """1-sigma angle error in rad at a detection's SNR (dB): beam width / (1.6 sqrt(2 SNR)) (the monopulse /
    Cramer-Rao rule of thumb) on top of a calibration floor, added in quadrature."""
    crlb = resolution_deg / (1.6 * np.sqrt(2.0 * 10.0 ** (snr / 10.0)))
    return np.deg2rad(np.hypot(crlb, floor_deg))


def merge_cells(owner: np.ndarray, xyz: np.ndarray, snr: np.ndarray, spec: RadarSpec) -> np.ndarray:
    """Indices of the detections left when those of one actor in one resolution cell (range x azimuth x
    elevation bins of the radar's resolution) merge into their strongest; radar-frame xyz (M, 3)."""
    r, az, el = _polar(xyz)
    cell = np.column_stack([owner, np.floor(r / spec.range_resolution),
                            np.floor(np.rad2deg(az) / spec.azimuth_resolution_deg),
                            np.floor(np.rad2deg(el) / spec.elevation_resolution_deg)]).astype(np.int64)
    order = np.lexsort((-snr, *cell.T[::-1]))  # by cell, strongest first within a cell
    cell = cell[order]
    first = np.ones(len(order), dtype=bool)
    first[1:] = np.any(cell[1:] != cell[:-1], axis=1)
    return np.sort(order[first])


def actor_detections(scene: Scene, t: float, T_radar_world: np.ndarray, visibility: np.ndarray,
                     rng: np.random.Generator, spec: RadarSpec) -> tuple[np.ndarray, ...]:
    """Detections on actors at time t: world points (M, 3), target velocities (M, 3) m/s, measured RCS (M,)
    dBsm and SNR (M,) dB (the module docstring's model)."""
    actors = scene.actors
    boxes = actors.boxes_at(t)
    centre = transform_points(T_radar_world, boxes[:, :3])
    table = np.array([ACTOR_RADAR[n] for n in actors.name], dtype=np.float64).reshape(-1, 4)
    count = table[:, 0].astype(np.int64) * _in_view(centre, spec)
    owner = np.repeat(np.arange(len(boxes)), count)
    # A random point of the box, at heights where bodies reflect, pulled back along the line of sight onto
    # the surface that faces the radar (slab entry of the ray radar -> point).
    box = boxes[owner]
    local = (rng.random((len(owner), 3)) - 0.5) * box[:, 3:6]
    local[:, 2] = (rng.uniform(0.1, 0.9, len(owner)) - 0.5) * box[:, 5]
    c, s = np.cos(box[:, 6]), np.sin(box[:, 6])
    target = box[:, :3] + np.column_stack([c * local[:, 0] - s * local[:, 1], s * local[:, 0] + c * local[:, 1],
                                           local[:, 2]])
    origin = np.linalg.inv(T_radar_world)[:3, 3]

    def to_box(v: np.ndarray) -> np.ndarray:  # world vectors (M, 3) -> each detection's box frame
        return np.column_stack([c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1], v[:, 2]])

    ray = target - origin
    t_entry, _ = slab(to_box(origin - box[:, :3]), to_box(ray), box[:, 3:6] / 2)
    points = origin + ray * np.minimum(t_entry, 1.0)[:, None]
    rcs_mean = rng.normal(table[owner, 1], table[owner, 2])
    hidden = rng.random(len(owner)) >= visibility[owner]
    rcs = rcs_mean + 10.0 * np.log10(rng.exponential(1.0, len(owner)) + 1e-12) - spec.occlusion_loss_db * hidden
    r, az, _ = _polar(transform_points(T_radar_world, points))
    snr = snr_db(rcs, r, az, spec)
    found = np.nonzero(snr >= spec.cfar_threshold_db)[0]
    found = found[merge_cells(owner[found], transform_points(T_radar_world, points[found]), snr[found], spec)]
    owner = owner[found]
    velocity = actors.velocity[owner] + rng.normal(0, 1, (len(owner), 3)) * table[owner, 3:4] * [1, 1, 0.3]
    return points[found], velocity, rcs[found], snr[found]


def strong_static_returns(lidar: LidarScan, static_kind: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The lidar returns on structures the radar sees well: world points (S, 3), their box (S,) and that box's
    (detections per scan, RCS mean, RCS spread) (S, 3). Computed once per frame, shared by its scans."""
    table = np.full((max(int(static_kind.max(initial=0)), max(STATIC_RADAR)) + 1, 3), np.nan)
    for kind, row in STATIC_RADAR.items():
        table[kind] = row
    idx = np.nonzero(lidar.static >= 0)[0]
    rows = table[static_kind[lidar.static[idx]]]
    keep = np.isfinite(rows[:, 0])
    return lidar.world[idx[keep]], lidar.static[idx[keep]], rows[keep]


def static_detections(world: np.ndarray, box: np.ndarray, table: np.ndarray, T_radar_world: np.ndarray,
                      rng: np.random.Generator, spec: RadarSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Detections on strong static structures at points the lidar saw (`strong_static_returns`):
    world points (M, 3), measured RCS (M,) dBsm and SNR (M,) dB."""
    xyz = transform_points(T_radar_world, world)
    inside = _in_view(xyz, spec)
    world, box, table, xyz = world[inside], box[inside], table[inside], xyz[inside]
    # each box offers on average its per-scan count of reflecting spots, spread over the lidar returns it has
    # in view; a spot is detected by the radar equation like an actor's centre
    _, inverse, per_box = np.unique(box, return_inverse=True, return_counts=True)
    offered = rng.random(len(world)) < np.minimum(1.0, table[:, 0] / per_box[inverse])
    world, table, xyz = world[offered], table[offered], xyz[offered]
    rcs = rng.normal(table[:, 1], table[:, 2]) + 10.0 * np.log10(rng.exponential(1.0, len(world)) + 1e-12)
    r, az, _ = _polar(xyz)
    snr = snr_db(rcs, r, az, spec)
    found = snr >= spec.cfar_threshold_db
    return world[found], rcs[found], snr[found]


def false_alarms(facades: np.ndarray, rng: np.random.Generator,
                 spec: RadarSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Clutter and ghosts in the radar frame: xyz (M, 3), v_r_compensated (M,) m/s, RCS (M,) dBsm. Uniform
    ones over the field of view, and multipath ghosts near the facades (`facades`: radar-frame lidar points on
    buildings in view, (F, 3)), a little behind the wall, where a reflection off it would place them."""
    n = rng.poisson(spec.false_alarms_per_scan)
    r = spec.min_range + (spec.max_range - spec.min_range) * rng.random(n) ** 1.5  # more clutter near by
    az = rng.uniform(-1, 1, n) * np.deg2rad(spec.fov_azimuth_deg)
    el = np.clip(rng.normal(0, np.deg2rad(4.0), n), -np.deg2rad(spec.fov_elevation_deg),
                 np.deg2rad(spec.fov_elevation_deg))
    xyz = _cartesian(r, az, el)
    n_facade = rng.poisson(spec.facade_ghosts_per_scan) if len(facades) else 0
    anchor = facades[rng.integers(0, max(len(facades), 1), n_facade)]
    behind = anchor * (1.0 + rng.uniform(0.0, 0.15, (n_facade, 1)))  # along the line of sight, past the wall
    xyz = np.concatenate([xyz, behind + rng.normal(0, 0.3, (n_facade, 3))])
    m = n + n_facade
    v_comp = np.where(rng.random(m) < GHOST_SHARE, rng.normal(0, 3.0, m), 0.0)
    return xyz, v_comp, rng.normal(*CLUTTER_RCS, m)


def simulate(scene: Scene, t: float, T_ego_radar: np.ndarray, lidar: LidarScan, rng: np.random.Generator,
             spec: RadarSpec | None = None) -> np.ndarray:
    """The accumulated radar cloud of the frame at time t: float32 (N, 7) x y z RCS v_r v_r_compensated time
    in the radar frame at time t, scans in order 0, -1, ... (see the module docstring)."""
    spec = spec or RadarSpec()
    visibility = lidar.visible / np.maximum(lidar.footprint, 1)
    T_world_radar0 = scene.ego.pose(t) @ T_ego_radar
    T_radar0_world = np.linalg.inv(T_world_radar0)
    strong = strong_static_returns(lidar, scene.static.kind)
    facade_world = lidar.world[(lidar.static >= 0) & (scene.static.kind[np.maximum(lidar.static, 0)] == BUILDING)]
    scans = []
    for k in range(spec.n_scans):
        t_k = t - k * spec.scan_period
        T_world_radar = scene.ego.pose(t_k) @ T_ego_radar
        T_radar_world = np.linalg.inv(T_world_radar)
        v_sensor = scene.ego.point_velocity(t_k, T_ego_radar[:3, 3])  # world, m/s
        p_act, v_act, rcs_act, snr_act = actor_detections(scene, t_k, T_radar_world, visibility, rng, spec)
        p_static, rcs_static, snr_static = static_detections(*strong, T_radar_world, rng, spec)
        world = np.concatenate([p_act, p_static])
        v_target = np.concatenate([v_act, np.zeros_like(p_static)])
        xyz = transform_points(T_radar_world, world)
        sight = world - T_world_radar[:3, 3]
        u = sight / np.maximum(np.linalg.norm(sight, axis=1), 1e-9)[:, None]  # unit line of sight, world
        v_comp = np.sum(v_target * u, axis=1)
        facades = transform_points(T_radar_world, facade_world)
        fa_xyz, fa_v, fa_rcs = false_alarms(facades[_in_view(facades, spec)], rng, spec)
        u_fa = fa_xyz / np.maximum(np.linalg.norm(fa_xyz, axis=1, keepdims=True), 1e-9)
        xyz = np.concatenate([xyz, fa_xyz])
        v_comp = np.concatenate([v_comp, fa_v])
        rcs = np.concatenate([rcs_act, rcs_static, fa_rcs])
        snr = np.concatenate([snr_act, snr_static, np.full(len(fa_xyz), spec.cfar_threshold_db)])
        u_world = np.concatenate([u, u_fa @ T_world_radar[:3, :3].T])
        ego_radial = u_world @ v_sensor
        v_r = v_comp - ego_radial + rng.normal(0, spec.velocity_sigma, len(v_comp))
        # the measured v_r is what the radar reports; compensation adds the ego's radial speed back
        v_comp = v_r + ego_radial
        # measurement noise in this scan's polar coordinates (angles: worse at low SNR), then into the
        # current scan's frame
        r, az, el = _polar(xyz)
        xyz = _cartesian(r + rng.normal(0, spec.range_sigma, len(r)),
                         az + rng.normal(0, 1, len(r)) * angle_sigma(snr, spec.azimuth_resolution_deg,
                                                                      spec.azimuth_sigma_deg),
                         el + rng.normal(0, 1, len(r)) * angle_sigma(snr, spec.elevation_resolution_deg,
                                                                      spec.elevation_sigma_deg))
        rcs = rcs + rng.normal(0, spec.rcs_sigma_db, len(rcs))
        if k:
            xyz = transform_points(T_radar0_world @ T_world_radar, xyz)
        scans.append(np.column_stack([xyz, rcs, v_r, v_comp, np.full(len(r), float(-k))]))  # 0, not -0.0
    return np.concatenate(scans).astype(np.float32)
