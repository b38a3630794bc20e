"""Mini-VoD scenes: one straight Delft-like street per sequence, its static world, actors and ego motion.

Street frame (used while building a scene): x along the street (the ego drives towards +x in the
right-hand lane, as in the Netherlands), y to the left, z up, flat ground at z = 0. Cross-section of
each side, from the centre line outwards: traffic lane, a parking strip (on most streets), a bike lane,
a verge with lamp posts and trees, a raised sidewalk (0.12 m), then building facades with gaps for
alleys. A scene is stored in the world (odometry) frame: the street frame turned by the sequence's
heading and moved to its origin, far from every other sequence's, so odometry never joins two sequences.

Actors (parked and moving cars, pedestrians, cyclists, and some of VoD's other classes) move at
constant velocity. The ego follows a smooth speed profile (standing, cruising, or stopping and going
again) with a small lateral wobble in its lane.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lerojd.data.synth.actors import RIDER_SEAT_HEIGHT, parts, rack_size, sample_size

FRAME_DT = 0.1  # s between frames (VoD's lidar runs at 10 Hz)
SIDEWALK_HEIGHT = 0.12  # m
# near-infrared (905 nm) reflectance ranges of the actors' main surfaces: car paint, and clothing, which is
# darker on average (dark fabrics reflect 5-10 %); the lidar loses dark surfaces first (docs/vod.md, section 8.2)
PAINT_REFL = (0.15, 0.6)
CLOTHING_REFL = (0.06, 0.45)

# Surface kinds of static boxes (ground is the plane z = 0, not a box).
SIDEWALK, BUILDING, POLE, TRUNK, CROWN = range(1, 6)


@dataclass(frozen=True)
class BoxSet:
    """Upright boxes, rotated about world z only, world frame (float64, N rows).

    centre (N, 3) m; half (N, 3) half extents along the box's heading, across it and up, m; yaw (N,) rad;
    refl (N,) lidar reflectance in [0, 1]; kind (N,) int: a static surface kind, or 0 for actor parts.
    """

    centre: np.ndarray
    half: np.ndarray
    yaw: np.ndarray
    refl: np.ndarray
    kind: np.ndarray

    def __len__(self) -> int:
        return len(self.yaw)


@dataclass(frozen=True)
class Actors:
    """Objects with labels, world frame, constant velocity (A actors, P parts in all).

    name (A,) VoD class; size (A, 3) label l, w, h in m; bottom (A, 3) bottom centre at sequence time 0, m;
    velocity (A, 3) m/s; yaw (A,) heading about world z, rad. Parts: part_owner (P,) actor index,
    part_centre (P, 3) and part_half (P, 3) in the actor frame (x along the heading, z up from the
    bottom), part_refl (P,) lidar reflectance.
    """

    name: np.ndarray
    size: np.ndarray
    bottom: np.ndarray
    velocity: np.ndarray
    yaw: np.ndarray
    part_owner: np.ndarray
    part_centre: np.ndarray
    part_half: np.ndarray
    part_refl: np.ndarray

    def __len__(self) -> int:
        return len(self.name)

    def boxes_at(self, t: float) -> np.ndarray:
        """(A, 7) world boxes (x, y, z centre, l, w, h, yaw) at sequence time t (s)."""
        centre = self.bottom + self.velocity * t
        centre[:, 2] += self.size[:, 2] / 2
        return np.column_stack([centre, self.size, self.yaw])

    def parts_at(self, t: float) -> BoxSet:
        """The actors' parts as world boxes at time t (kind 0), row p belonging to actor part_owner[p]."""
        yaw = self.yaw[self.part_owner]
        c, s = np.cos(yaw), np.sin(yaw)
        x, y = self.part_centre[:, 0], self.part_centre[:, 1]
        offset = np.column_stack([c * x - s * y, s * x + c * y, self.part_centre[:, 2]])
        centre = (self.bottom + self.velocity * t)[self.part_owner] + offset
        return BoxSet(centre, self.part_half, yaw, self.part_refl, np.zeros(len(yaw), dtype=np.int64))


@dataclass(frozen=True)
class EgoTrack:
    """The ego's planar trajectory in the world frame, sampled every 0.01 s: t (K,), xy (K, 2), yaw (K,)."""

    t: np.ndarray
    xy: np.ndarray
    yaw: np.ndarray

    def pose(self, t: float) -> np.ndarray:
        """4x4 T_world_ego at time t (s), linear interpolation between samples."""
        x, y = np.interp(t, self.t, self.xy[:, 0]), np.interp(t, self.t, self.xy[:, 1])
        yaw = np.interp(t, self.t, self.yaw)
        T = np.eye(4)
        T[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
        T[:2, 3] = x, y
        return T

    def point_velocity(self, t: float, p_ego: np.ndarray) -> np.ndarray:
        """(3,) world velocity in m/s of a point fixed on the ego (ego-frame position p_ego), central difference."""
        h = 0.005
        p = np.append(np.asarray(p_ego, dtype=np.float64), 1.0)
        return ((self.pose(t + h) @ p) - (self.pose(t - h) @ p))[:3] / (2 * h)


@dataclass(frozen=True)
class SceneSpec:
    """Street layout, densities and speeds; gaps are mean distances along the street on one side, m."""

    standing_prob: float = 0.15  # sequences in which the ego waits (e.g. at a traffic light)
    stop_go_prob: float = 0.2  # sequences in which the ego brakes to a stop and drives on
    speed_range: tuple[float, float] = (3.0, 9.5)  # m/s, mean ego speed when driving (urban Delft)
    parking_prob: float = 0.55  # probability that a side of the street has a parking strip
    parked_occupancy: float = 0.6  # share of parking slots holding a vehicle or a bicycle rack
    ego_lane_cars: int = 2  # at most this many cars ahead in the ego's lane
    oncoming_gap: float = 30.0  # between cars in the oncoming lane
    cyclist_gap: float = 14.0  # between cyclists on one bike lane
    moped_share: float = 0.07  # share of bike-lane riders on a moped (labelled moped_scooter + rider)
    ped_gap: float = 12.0  # between pedestrians (or pairs) on one sidewalk
    crossing_peds: float = 5.0  # mean number of pedestrians crossing the street ahead, per sequence
    crossing_cyclists: float = 2.0  # mean number of cyclists crossing the street ahead (side streets), per sequence
    pair_prob: float = 0.3  # a pedestrian walks with a companion
    bicycle_gap: float = 10.0  # between single parked bicycles on one verge (Delft's verges are full of them)
    depiction_gap: float = 120.0  # between statues / life-size figures (human_depiction)
    pole_gap: float = 18.0  # between lamp posts on one verge
    tree_gap: float = 10.0  # between trees on a tree-lined verge
    tree_prob: float = 0.5  # probability that a side is lined with trees


@dataclass(frozen=True)
class Scene:
    """One sequence's world: static boxes, actors, ego trajectory; `n_frames` frames FRAME_DT apart from t = 0."""

    static: BoxSet
    actors: Actors
    ego: EgoTrack
    mode: str
    n_frames: int

    def frame_time(self, index: int) -> float:
        return index * FRAME_DT


def _positions(rng: np.random.Generator, lo: float, hi: float, mean_gap: float, min_gap: float) -> np.ndarray:
    """Sorted positions in [lo, hi): gaps of min_gap plus an exponential part, the mean gap being mean_gap."""
    n = int(np.ceil((hi - lo) / mean_gap * 2 + 8))
    gaps = min_gap + rng.exponential(max(mean_gap - min_gap, 1e-3), n)
    s = lo + rng.uniform(0, mean_gap) + np.concatenate([[0.0], np.cumsum(gaps[:-1])])
    return s[s < hi]


def _ego_track(rng: np.random.Generator, duration: float, y_lane: float, spec: SceneSpec):
    """Ego trajectory in the street frame: (t, s, y, yaw) sampled every 0.01 s, mode, top speed (m/s)."""
    t = np.arange(-1.0, duration + 1.0 + 1e-9, 0.01)
    mode = rng.choice(["standing", "stop_go", "cruise"],
                      p=[spec.standing_prob, spec.stop_go_prob, 1 - spec.standing_prob - spec.stop_go_prob])
    v_mean = rng.uniform(*spec.speed_range)
    v = v_mean * (1 + 0.12 * np.sin(2 * np.pi * t / rng.uniform(4, 9) + rng.uniform(0, 2 * np.pi)))
    if mode == "standing":
        v = np.zeros_like(t)
    elif mode == "stop_go":  # brake at about 2.5 m/s^2 to a stop, wait, pull away again
        t_stop, hold, ramp = rng.uniform(0.25, 0.75) * duration, rng.uniform(0.3, 1.5), v_mean / 2.5
        v = v * np.clip((np.abs(t - t_stop) - hold / 2) / ramp, 0.0, 1.0)
    s = np.concatenate([[0.0], np.cumsum((v[1:] + v[:-1]) / 2 * np.diff(t))])
    s -= np.interp(0.0, t, s)
    amplitude = 0.0 if mode == "standing" else rng.uniform(0.0, 0.25)  # m, wobble in the lane
    k, phase = 2 * np.pi / rng.uniform(40, 90), rng.uniform(0, 2 * np.pi)
    y = y_lane + amplitude * np.sin(k * s + phase)
    yaw = np.arctan(amplitude * k * np.cos(k * s + phase)) + rng.normal(0, 0.01)
    return t, s, y, yaw, str(mode), float(v.max())


class _Builder:
    """Collects static boxes and actors in the street frame while a scene is being laid out."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng
        self.static: list[tuple] = []
        self.actors: list[tuple] = []
        self.crossing: list[int] = []  # actors to check against traffic (drop_conflicts)

    def box(self, kind: int, x: float, y: float, z0: float, size, yaw: float, refl: float) -> None:
        l, w, h = size
        self.static.append(((x, y, z0 + h / 2), (l / 2, w / 2, h / 2), yaw, refl, kind))

    def actor(self, name: str, x: float, y: float, yaw: float, speed: float = 0.0, z0: float = 0.0,
              size=None, refl: float | None = None, crossing: bool = False) -> np.ndarray:
        size = sample_size(self.rng, name) if size is None else np.asarray(size, dtype=np.float64)
        if refl is None:  # near-infrared reflectance of the main surface: paint, or clothing (often dark)
            refl = self.rng.uniform(*(CLOTHING_REFL if name in ("Pedestrian", "Cyclist", "rider") else PAINT_REFL))
        velocity = (speed * np.cos(yaw), speed * np.sin(yaw), 0.0)
        self.actors.append((name, size, (x, y, z0), velocity, yaw, parts(name, size, refl)))
        if crossing:
            self.crossing.append(len(self.actors) - 1)
        return size

    def drop_conflicts(self, times: np.ndarray, ego: tuple) -> None:
        """Remove crossing actors that any car or truck, or the ego, would pass through at `times` (s).

        ego: (t, s, y, yaw) samples of the ego's street-frame trajectory."""
        vehicles = [a for a in self.actors if a[0] in ("Car", "truck")]
        t, ego_s, ego_y, ego_yaw = ego
        # the ego's body, 4.6 m x 1.9 m: from 1.0 m behind the lidar to 3.6 m ahead of it (bumper plus margin)
        ego_boxes = [(np.interp(times, t, ego_s) + 1.3 * np.cos(np.interp(times, t, ego_yaw)),
                      np.interp(times, t, ego_y), np.interp(times, t, ego_yaw), 4.6, 1.9)]
        boxes = ego_boxes + [(a[2][0] + a[3][0] * times, a[2][1] + a[3][1] * times, np.full_like(times, a[4]),
                              a[1][0], a[1][1]) for a in vehicles]
        drop = set()
        for i in self.crossing:
            _, _, (x, y, _), v, _, _ = self.actors[i]
            px, py = x + v[0] * times, y + v[1] * times
            for bx, by, yaw, l, w in boxes:
                dx, dy = px - bx, py - by
                along = np.abs(dx * np.cos(yaw) + dy * np.sin(yaw))
                across = np.abs(-dx * np.sin(yaw) + dy * np.cos(yaw))
                if np.any((along < l / 2 + 0.8) & (across < w / 2 + 0.8)):
                    drop.add(i)
                    break
        self.actors = [a for i, a in enumerate(self.actors) if i not in drop]
        self.crossing = []

    def build(self, origin, heading: float) -> tuple[BoxSet, Actors]:
        c, s = np.cos(heading), np.sin(heading)
        R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        shift = np.array([origin[0], origin[1], 0.0])
        centre, half, yaw, refl, kind = (np.array(v, dtype=np.float64) for v in zip(*self.static, strict=True))
        static = BoxSet(centre @ R.T + shift, half, yaw + heading, refl, kind.astype(np.int64))
        names, sizes, bottoms, velocities, yaws, part_lists = zip(*self.actors, strict=True)
        owner = np.concatenate([np.full(len(p), i) for i, p in enumerate(part_lists)]).astype(np.int64)
        flat = [part for p in part_lists for part in p]
        actors = Actors(
            name=np.array(names, dtype=object), size=np.array(sizes),
            bottom=np.array(bottoms) @ R.T + shift, velocity=np.array(velocities) @ R.T,
            yaw=np.array(yaws) + heading, part_owner=owner,
            part_centre=np.array([p[0] for p in flat]), part_half=np.array([p[1] for p in flat]),
            part_refl=np.array([p[2] for p in flat]),
        )
        return static, actors


def build_scene(rng: np.random.Generator, n_frames: int, origin=(0.0, 0.0), heading: float = 0.0,
                spec: SceneSpec | None = None) -> Scene:
    """Lay out one sequence's street (static world, actors, ego motion) and move it into the world frame.

    origin: (2,) world position of the street frame's origin (where the ego is at t = 0), m;
    heading: the street's direction in the world frame, rad. Deterministic given `rng`.
    """
    spec = spec or SceneSpec()
    duration = max(n_frames - 1, 0) * FRAME_DT
    lane = rng.uniform(2.75, 3.2)
    t, ego_s, ego_y, ego_yaw, mode, v_top = _ego_track(rng, duration, -lane / 2, spec)
    s_lo, s_hi = ego_s.min() - 70.0, ego_s.max() + 110.0  # the lidar sees 100 m; labels reach 50 m
    b = _Builder(rng)

    # 1. Static world and the pedestrians, parked vehicles and cyclists that belong to each side.
    for side in (-1.0, 1.0):  # -1: right-hand side (ego's direction of travel), +1: left
        _street_side(b, side, lane, s_lo, s_hi, duration, spec)

    # 2. Traffic: cars ahead in the ego's lane (never behind it, so nothing drives through the ego), and
    # an oncoming lane flowing at one speed so its cars keep their gaps.
    n_ahead = int(rng.integers(0, spec.ego_lane_cars + 1))
    x = rng.uniform(7, 9) if mode == "standing" else rng.uniform(12, 30)
    for _ in range(n_ahead):
        speed = 0.0 if mode == "standing" else v_top + rng.uniform(0.5, 3.0)
        size = b.actor("Car", x + 2.5, -lane / 2 + rng.normal(0, 0.15), rng.normal(0, 0.02), speed)
        x += size[0] + (rng.uniform(1.5, 3.0) if mode == "standing" else rng.uniform(10, 30))
    flow = rng.uniform(5, 11)
    for x in _positions(rng, s_lo, s_hi + flow * (duration + 1), spec.oncoming_gap, 10.0):
        b.actor("truck" if rng.random() < 0.03 else "Car", x, lane / 2 + rng.normal(0, 0.15),
                np.pi + rng.normal(0, 0.02), flow + rng.uniform(-0.1, 0.1))

    # 3. Pedestrians and cyclists crossing the street ahead of where the ego will be (zebra crossings, side
    # streets): in Delft they share the road with the cars, so the driving corridor holds them too. Each is
    # kept only where no vehicle and not the ego pass through it.
    road = lane + 2.0
    for name, mean, speed in (("Pedestrian", spec.crossing_peds, (1.0, 1.5)),
                              ("Cyclist", spec.crossing_cyclists, (3.0, 5.0))):
        for _ in range(rng.poisson(mean)):
            x = ego_s.max() + rng.uniform(8.0, 40.0)
            direction = rng.choice([-1.0, 1.0])
            size = sample_size(rng, name)
            y0 = rng.uniform(-road, road)
            b.actor(name, x, y0, direction * np.pi / 2 + rng.normal(0, 0.1), rng.uniform(*speed), size=size,
                    crossing=True)
    b.drop_conflicts(np.arange(-0.5, duration + 0.11, 0.1), (t, ego_s, ego_y, ego_yaw))

    static, actors = b.build(origin, heading)
    c, s = np.cos(heading), np.sin(heading)
    xy = np.column_stack([c * ego_s - s * ego_y + origin[0], s * ego_s + c * ego_y + origin[1]])
    return Scene(static, actors, EgoTrack(t, xy, ego_yaw + heading), mode, n_frames)


def _street_side(b: _Builder, side: float, lane: float, s_lo: float, s_hi: float, duration: float,
                 spec: SceneSpec) -> None:
    """One side of the street (side -1: right, +1: left): strips from the traffic lane outwards, the static
    structures on them and the actors that belong there. Where there is a parking strip it lies either
    between the road and the bike lane or beyond the bike lane (both common in Delft)."""
    rng = b.rng
    parking = rng.random() < spec.parking_prob
    bike_first = rng.random() < 0.5
    bike_w = rng.uniform(1.6, 2.2)
    edge = lane + 0.2  # kerb
    if parking and not bike_first:
        park_y, edge = edge + 1.05, edge + 2.1
    bike0, bike1 = edge, edge + bike_w
    edge = bike1
    if parking and bike_first:
        park_y, edge = edge + 0.2 + 1.05, edge + 2.3
    verge = edge + 0.4  # lamp posts, trees and parked bicycles
    walk0, walk1 = edge + 0.8, edge + 0.8 + rng.uniform(2.2, 3.6)
    b.box(SIDEWALK, (s_lo + s_hi) / 2, side * (edge + walk1 + 4) / 2, 0.0,
          (s_hi - s_lo + 60, walk1 + 4 - edge, SIDEWALK_HEIGHT), 0.0, rng.uniform(0.12, 0.2))
    x = s_lo - 20
    while x < s_hi + 20:  # facades, with gaps for alleys and side streets
        width = rng.uniform(6, 20)
        if rng.random() > 0.18:
            setback, depth = rng.uniform(0, 2.0), rng.uniform(8, 14)
            b.box(BUILDING, x + width / 2, side * (walk1 + setback + depth / 2), 0.0,
                  (width, depth, rng.uniform(5, 16)), 0.0, rng.uniform(0.15, 0.5))
        x += width
    for x in _positions(rng, s_lo, s_hi, spec.pole_gap, 6.0):
        b.box(POLE, x, side * verge, 0.0, (0.16, 0.16, rng.uniform(3.5, 7.0)), 0.0, rng.uniform(0.4, 0.7))
    if rng.random() < spec.tree_prob:
        for x in _positions(rng, s_lo, s_hi, spec.tree_gap, 6.0):
            trunk = rng.uniform(2.2, 3.0)
            b.box(TRUNK, x, side * verge, 0.0, (0.3, 0.3, trunk), 0.0, 0.2)
            crown = rng.uniform(2.5, 4.2)
            b.box(CROWN, x, side * verge, trunk - 0.3, (crown, crown, rng.uniform(2.5, 4.0)),
                  rng.uniform(0, np.pi / 2), rng.uniform(0.1, 0.18))
    for x in _positions(rng, s_lo, s_hi, spec.bicycle_gap, 4.0):
        b.actor("bicycle", x, side * verge + rng.uniform(-0.1, 0.1), rng.choice([0.0, np.pi]) + rng.normal(0, 0.1))
    for x in _positions(rng, s_lo, s_hi, spec.depiction_gap, 20.0):
        b.actor("human_depiction", x, side * (walk1 - 0.25), side * -np.pi / 2, z0=SIDEWALK_HEIGHT)
    if parking:
        _parking_strip(b, side, park_y, s_lo, s_hi, spec)
    _cyclists(b, side, (bike0 + bike1) / 2, s_lo, s_hi, duration, spec)
    _pedestrians(b, side, walk0 + 0.3, walk1 - 0.8, s_lo, s_hi, duration, spec)


def _parking_strip(b: _Builder, side: float, y: float, s_lo: float, s_hi: float, spec: SceneSpec) -> None:
    """Parked cars (some trucks and motorbikes) and bicycle racks nose to tail along one parking strip."""
    rng = b.rng
    x = s_lo + rng.uniform(0, 3)
    while x < s_hi:
        if rng.random() > spec.parked_occupancy:
            x += rng.uniform(3, 7)
            continue
        r = rng.random()
        yaw = rng.choice([0.0, np.pi]) + rng.normal(0, 0.03)
        if r < 0.04:  # a Dutch bicycle rack in a parking bay, bicycles across the strip
            size = rack_size(int(rng.integers(4, 10)))
            b.actor("bicycle_rack", x + size[0] / 2, side * y, 0.0, size=size)
        else:
            name = "truck" if r < 0.06 else "motor" if r < 0.10 else "Car"
            size = sample_size(rng, name)
            b.actor(name, x + size[0] / 2, side * y + rng.normal(0, 0.1), yaw, size=size)
        x += size[0] + rng.uniform(0.6, 2.0)


def _cyclists(b: _Builder, side: float, y: float, s_lo: float, s_hi: float, duration: float,
              spec: SceneSpec) -> None:
    """Riders on one bike lane, all riding with the traffic on that side; a few wait, a few ride mopeds."""
    rng = b.rng
    yaw = 0.0 if side < 0 else np.pi
    margin = 9.0 * (duration + 1)  # riders enter the view from beyond the street's ends
    for x in _positions(rng, s_lo - margin, s_hi + margin, spec.cyclist_gap, 2.5):
        offset = y * side + rng.uniform(-0.45, 0.45)
        heading = yaw + rng.normal(0, 0.04)
        if rng.random() < spec.moped_share:
            speed = rng.uniform(6, 9)
            size = b.actor("moped_scooter", x, offset, heading, speed)
            back = -0.1 * size[0]
            b.actor("rider", x + back * np.cos(heading), offset + back * np.sin(heading), heading, speed,
                    z0=RIDER_SEAT_HEIGHT)
        else:
            b.actor("Cyclist", x, offset, heading, 0.0 if rng.random() < 0.08 else rng.uniform(3.5, 6.5))


def _pedestrians(b: _Builder, side: float, y0: float, y1: float, s_lo: float, s_hi: float, duration: float,
                 spec: SceneSpec) -> None:
    """Pedestrians on one sidewalk between y0 and y1 (distance from the centre line): walking either way,
    some standing, some in pairs."""
    rng = b.rng
    margin = 1.7 * (duration + 1)
    for x in _positions(rng, s_lo - margin, s_hi + margin, spec.ped_gap, 1.2):
        standing = rng.random() < 0.25
        yaw = rng.uniform(-np.pi, np.pi) if standing else rng.choice([0.0, np.pi]) + rng.normal(0, 0.08)
        speed = 0.0 if standing else rng.uniform(0.9, 1.7)
        y = rng.uniform(y0, max(y0, y1))
        b.actor("Pedestrian", x, side * y, yaw, speed, z0=SIDEWALK_HEIGHT)
        if rng.random() < spec.pair_prob:
            y_pair = y + 0.75 if y + 0.75 <= y1 else y - 0.75
            b.actor("Pedestrian", x + rng.normal(0, 0.15), side * y_pair, yaw + rng.normal(0, 0.1), speed,
                    z0=SIDEWALK_HEIGHT)
