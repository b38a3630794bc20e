"""Simulated 3+1D imaging radar: sparse detections with RCS and radial velocity, accumulated over 5 scans.

Per scan k (time t - k * scan_period, k = 0 ... n_scans - 1) the radar, at the ego's pose of that time:
  * detects each actor in its field of view a Poisson number of times, the mean set by the class's
    reflectivity (cars strong, pedestrians weak), falling as reference_range / range and with the
    actor's lidar visibility (radar sees a little around occluders, by multipath), with a per-class
    chance of missing the actor entirely; detections lie on the actor's surface facing the radar;
  * detects strong static structures (facades, lamp posts, tree trunks) at points the lidar saw;
  * adds false alarms (clutter and ghosts), uniform over the field of view.
Each detection gets range / azimuth / elevation noise in that scan's radar frame, an RCS in dBsm, the
measured radial velocity v_r = (v_target - v_sensor) . u (u the unit line of sight, positive moving
away) and v_r_compensated = v_r + v_sensor . u, the target's own radial velocity over the ground, which
is what VoD's ego-motion compensation gives. Older scans are moved into the current scan's frame with
the ego motion (VoD's radar_5frames), keeping their time column -k.
"""

from __future__ import annotations

import numpy as np

from lerojd.data.calib import transform_points
from lerojd.data.synth.lidar import LidarScan, slab
from lerojd.data.synth.scene import BUILDING, POLE, TRUNK, Scene
from lerojd.data.synth.sensors import RadarSpec

# class -> (detections per scan at the reference range, miss probability per scan, RCS mean and spread in
# dBsm, spread of the velocity over the body in m/s: wheels, pedalling legs, swinging arms)
ACTOR_RADAR: dict[str, tuple[float, float, float, float, float]] = {
    "Car": (6.0, 0.03, 8.0, 6.0, 0.25),
    "truck": (8.0, 0.02, 14.0, 6.0, 0.25),
    "Pedestrian": (1.6, 0.20, -7.0, 4.0, 0.45),
    "Cyclist": (2.4, 0.12, -2.0, 5.0, 0.40),
    "bicycle": (0.8, 0.35, -5.0, 5.0, 0.05),
    "bicycle_rack": (2.5, 0.10, 2.0, 5.0, 0.05),
    "moped_scooter": (1.6, 0.12, 0.0, 5.0, 0.35),
    "rider": (0.6, 0.35, -7.0, 4.0, 0.35),
    "motor": (1.5, 0.15, 2.0, 5.0, 0.05),
    "human_depiction": (0.5, 0.40, -8.0, 4.0, 0.05),
}
# static kind -> (detections per scan per box at the reference range, RCS mean, spread in dBsm)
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


def _range_gain(r: np.ndarray, spec: RadarSpec) -> np.ndarray:
    return np.minimum(1.0, spec.reference_range / np.maximum(r, 1e-6))


def actor_detections(scene: Scene, t: float, T_radar_world: np.ndarray, visibility: np.ndarray,
                     rng: np.random.Generator, spec: RadarSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Detections on actors at time t: world points (M, 3), target velocities (M, 3) m/s, RCS (M,) dBsm."""
    actors = scene.actors
    boxes = actors.boxes_at(t)
    centre = transform_points(T_radar_world, boxes[:, :3])
    r, az, _ = _polar(centre)
    table = np.array([ACTOR_RADAR[n] for n in actors.name]).reshape(-1, 5)
    mean = table[:, 0] * _range_gain(r, spec) * np.cos(az) * (0.3 + 0.7 * visibility) * _in_view(centre, spec)
    count = rng.poisson(mean) * (rng.random(len(mean)) >= table[:, 1])
    owner = np.repeat(np.arange(len(mean)), count)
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
    velocity = actors.velocity[owner] + rng.normal(0, 1, (len(owner), 3)) * table[owner, 4:5] * [1, 1, 0.3]
    rcs = rng.normal(table[owner, 2], table[owner, 3])
    return points, velocity, rcs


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
                      rng: np.random.Generator, spec: RadarSpec) -> tuple[np.ndarray, np.ndarray]:
    """Detections on strong static structures at points the lidar saw (`strong_static_returns`):
    world points (M, 3) and RCS (M,) dBsm."""
    xyz = transform_points(T_radar_world, world)
    inside = _in_view(xyz, spec)
    world, box, table, xyz = world[inside], box[inside], table[inside], xyz[inside]
    # each box yields on average its per-scan mean, spread over the lidar returns it has in view
    _, inverse, per_box = np.unique(box, return_inverse=True, return_counts=True)
    p = np.minimum(1.0, table[:, 0] * _range_gain(np.linalg.norm(xyz, axis=1), spec) / per_box[inverse])
    chosen = rng.random(len(world)) < p
    return world[chosen], rng.normal(table[chosen, 1], table[chosen, 2])


def false_alarms(rng: np.random.Generator, spec: RadarSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Clutter and ghosts in the radar frame: xyz (M, 3), v_r_compensated (M,) m/s, RCS (M,) dBsm."""
    n = rng.poisson(spec.false_alarms_per_scan)
    r = spec.min_range + (spec.max_range - spec.min_range) * rng.random(n) ** 1.5  # more clutter near by
    az = rng.uniform(-1, 1, n) * np.deg2rad(spec.fov_azimuth_deg)
    el = np.clip(rng.normal(0, np.deg2rad(4.0), n), -np.deg2rad(spec.fov_elevation_deg),
                 np.deg2rad(spec.fov_elevation_deg))
    v_comp = np.where(rng.random(n) < GHOST_SHARE, rng.normal(0, 3.0, n), 0.0)
    return _cartesian(r, az, el), v_comp, rng.normal(*CLUTTER_RCS, n)


def simulate(scene: Scene, t: float, T_ego_radar: np.ndarray, lidar: LidarScan, rng: np.random.Generator,
             spec: RadarSpec | None = None) -> np.ndarray:
    """The accumulated radar cloud of the frame at time t: float32 (N, 7) x y z RCS v_r v_r_compensated time
    in the radar frame at time t, scans in order 0, -1, ... (see the module docstring)."""
    spec = spec or RadarSpec()
    visibility = lidar.visible / np.maximum(lidar.footprint, 1)
    T_world_radar0 = scene.ego.pose(t) @ T_ego_radar
    T_radar0_world = np.linalg.inv(T_world_radar0)
    strong = strong_static_returns(lidar, scene.static.kind)
    scans = []
    for k in range(spec.n_scans):
        t_k = t - k * spec.scan_period
        T_world_radar = scene.ego.pose(t_k) @ T_ego_radar
        T_radar_world = np.linalg.inv(T_world_radar)
        v_sensor = scene.ego.point_velocity(t_k, T_ego_radar[:3, 3])  # world, m/s
        p_act, v_act, rcs_act = actor_detections(scene, t_k, T_radar_world, visibility, rng, spec)
        p_static, rcs_static = static_detections(*strong, T_radar_world, rng, spec)
        world = np.concatenate([p_act, p_static])
        v_target = np.concatenate([v_act, np.zeros_like(p_static)])
        xyz = transform_points(T_radar_world, world)
        sight = world - T_world_radar[:3, 3]
        u = sight / np.maximum(np.linalg.norm(sight, axis=1), 1e-9)[:, None]  # unit line of sight, world
        v_comp = np.sum(v_target * u, axis=1)
        fa_xyz, fa_v, fa_rcs = false_alarms(rng, spec)
        u_fa = fa_xyz / np.linalg.norm(fa_xyz, axis=1, keepdims=True)
        xyz = np.concatenate([xyz, fa_xyz])
        v_comp = np.concatenate([v_comp, fa_v])
        rcs = np.concatenate([rcs_act, rcs_static, fa_rcs])
        u_world = np.concatenate([u, u_fa @ T_world_radar[:3, :3].T])
        ego_radial = u_world @ v_sensor
        v_r = v_comp - ego_radial + rng.normal(0, spec.velocity_sigma, len(v_comp))
        # the measured v_r is what the radar reports; compensation adds the ego's radial speed back
        v_comp = v_r + ego_radial
        # measurement noise in this scan's polar coordinates, then into the current scan's frame
        r, az, el = _polar(xyz)
        xyz = _cartesian(r + rng.normal(0, spec.range_sigma, len(r)),
                         az + rng.normal(0, np.deg2rad(spec.azimuth_sigma_deg), len(r)),
                         el + rng.normal(0, np.deg2rad(spec.elevation_sigma_deg), len(r)))
        if k:
            xyz = transform_points(T_radar0_world @ T_world_radar, xyz)
        scans.append(np.column_stack([xyz, rcs, v_r, v_comp, np.full(len(r), float(-k))]))  # 0, not -0.0
    return np.concatenate(scans).astype(np.float32)
