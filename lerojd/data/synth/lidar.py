"""Simulated 64-beam spinning lidar: vectorised ray casting against the ground plane and upright boxes.

Rays form a (64 beams x n_azimuth) grid fixed in the lidar frame. Every box (a static structure, or an
actor's parts) is tested only against the block of rays its bounding angles cover, so the work grows
with the solid angle the scene fills and not with rays x boxes; there is no loop over rays. A depth
buffer keeps the nearest hit per ray, so nearer objects occlude what lies behind them, and density
falls with range because the rays diverge. Per actor, the rays that hit it (its footprint, as if it
were alone) and the rays it is the first hit of (visible) give the label's occlusion level.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lerojd.data.boxes import box_corners
from lerojd.data.synth.scene import CROWN, BoxSet
from lerojd.data.synth.sensors import LidarSpec

GROUND_REFL = 0.08  # asphalt
_MARGIN = np.deg2rad(0.6)  # slack on culling angles; covers the lidar's mounting tilt (< 0.3 deg)


@dataclass(frozen=True)
class LidarScan:
    """One sweep, N returns in firing order (azimuth step by azimuth step, beams top to bottom).

    points (N, 4) float32 x y z reflectance, lidar frame, each return once; world (N, 3) float64 the
    returns in the world frame; actor (N,) the actor hit or -1; static (N,) the static box hit or -1
    (both -1: the ground); footprint (A,) and visible (A,) ray counts per actor (module docstring).
    """

    points: np.ndarray
    world: np.ndarray
    actor: np.ndarray
    static: np.ndarray
    footprint: np.ndarray
    visible: np.ndarray


def ray_grid(spec: LidarSpec, phase: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ray directions in the lidar frame: (R, C, 3) unit vectors, elevations (R,) descending, azimuths (C,)
    ascending, spec.azimuth_step_deg apart across the sector, shifted by `phase` (rad, < one step)."""
    el = spec.elevations
    step = np.deg2rad(spec.azimuth_step_deg)
    az = -np.deg2rad(spec.azimuth_fov_deg) / 2 + step * (np.arange(spec.n_azimuth) + 0.5) + phase
    ce, se = np.cos(el)[:, None], np.sin(el)[:, None]
    dirs = np.stack([ce * np.cos(az), ce * np.sin(az), np.broadcast_to(se, (len(el), len(az)))], axis=-1)
    return dirs, el, az


def return_probability(t: np.ndarray, strength: np.ndarray, spec: LidarSpec) -> np.ndarray:
    """Probability that a return at range t (m) from a surface of effective reflectance `strength` (the
    reflectance times a Lambertian incidence factor) reaches the receiver's threshold.

    The lidar equation for an extended Lambertian target gives a received power proportional to
    reflectance * cos(incidence) / range^2 (docs/vod.md, section 8, "Sensor models"). A return is detected with
    probability 1 - 2^-(P / P_half), P_half being the power of a surface of reflectance `half_reflectance` at
    `half_range`; a base `dropout` loses any return (spray, timing). Dark, far and grazing surfaces thin out."""
    power = (strength / spec.half_reflectance) * (spec.half_range / np.maximum(t, 1e-3)) ** 2
    return (1.0 - np.exp2(-power)) * (1.0 - spec.dropout)


def slab(origin: np.ndarray, dirs: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ray / axis-aligned box intersection in the box frame (slab method).

    origin (3,) ray origin, dirs (..., 3) directions, half (3,) box half extents, all in the box frame.
    Returns the entry distance (...,) in units of |dir| (inf: no hit, or the origin inside the box) and
    the axis (...,) int 0 / 1 / 2 of the face entered.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / dirs
        t1 = (-half - origin) * inv
        t2 = (half - origin) * inv
    near = np.fmin(t1, t2)
    t_near = near.max(axis=-1)
    t_far = np.fmax(t1, t2).min(axis=-1)
    hit = (t_far >= t_near) & (t_near > 0)
    return np.where(hit, t_near, np.inf), near.argmax(axis=-1)


def world_to_box(yaw: float, centre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation (3, 3) and the centre: p_box = R @ (p_world - centre) for an upright box of heading yaw."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]), centre


def angular_bounds(boxes: np.ndarray, T_lidar_world: np.ndarray, origin: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Conservative angles (N, 4) = (az_lo, az_hi, el_lo, el_hi) in rad of world boxes (N, 7) seen from
    the lidar (lidar-frame azimuth and elevation), and the planar distance (N,) to each footprint, m.

    Azimuth: the corners' extent around the centre's azimuth (exact for a convex body seen from outside;
    the full circle when the lidar stands above the footprint). Elevation: the top and bottom heights
    over the nearest and farthest planar distance to the footprint.
    """
    corners = box_corners(boxes)  # (N, 8, 3) world
    local = corners @ T_lidar_world[:3, :3].T + T_lidar_world[:3, 3]
    centre = boxes[:, :3] @ T_lidar_world[:3, :3].T + T_lidar_world[:3, 3]
    az_c = np.arctan2(centre[:, 1], centre[:, 0])
    rel = np.angle(np.exp(1j * (np.arctan2(local[..., 1], local[..., 0]) - az_c[:, None])))
    d = origin[None, :2] - boxes[:, :2]
    c, s = np.cos(boxes[:, 6]), np.sin(boxes[:, 6])
    gap_x = np.maximum(np.abs(c * d[:, 0] + s * d[:, 1]) - boxes[:, 3] / 2, 0)
    gap_y = np.maximum(np.abs(-s * d[:, 0] + c * d[:, 1]) - boxes[:, 4] / 2, 0)
    rho_near = np.hypot(gap_x, gap_y)
    rho_far = np.linalg.norm(corners[..., :2] - origin[:2], axis=-1).max(axis=1)
    above = rho_near < 0.5  # close to or above the footprint: azimuth extent not bounded by the corners
    az_lo = np.where(above, -np.inf, az_c + rel.min(axis=1) - _MARGIN)
    az_hi = np.where(above, np.inf, az_c + rel.max(axis=1) + _MARGIN)
    z_lo = boxes[:, 2] - boxes[:, 5] / 2 - origin[2]
    z_hi = boxes[:, 2] + boxes[:, 5] / 2 - origin[2]
    el_hi = np.arctan2(z_hi, np.where(z_hi > 0, rho_near, rho_far)) + _MARGIN
    el_lo = np.arctan2(z_lo, np.where(z_lo < 0, rho_near, rho_far)) - _MARGIN
    return np.column_stack([az_lo, az_hi, el_lo, el_hi]), rho_near


def ray_blocks(bounds: np.ndarray, el: np.ndarray, az: np.ndarray, full_circle: bool) -> list[tuple[slice, slice]]:
    """(row, column) slices of the ray grid that cover the angles (az_lo, az_hi, el_lo, el_hi), <= 2 blocks
    (columns wrap around only when the grid is a full circle; a sector is clipped)."""
    az_lo, az_hi, el_lo, el_hi = bounds
    r0 = int(np.searchsorted(-el, -el_hi, side="left"))  # beams are sorted by descending elevation
    r1 = int(np.searchsorted(-el, -el_lo, side="right"))
    if r1 <= r0:
        return []
    rows, n = slice(r0, r1), len(az)
    step = (az[-1] - az[0]) / max(n - 1, 1)
    if not az_hi - az_lo < 2 * np.pi - step:
        return [(rows, slice(0, n))]
    if not full_circle:  # compare with the sector in its own angle range, then clip
        centre = (az[0] + az[-1]) / 2
        shift = 2 * np.pi * np.round(((az_lo + az_hi) / 2 - centre) / (2 * np.pi))
        j0 = max(int(np.floor((az_lo - shift - az[0]) / step)), 0)
        j1 = min(int(np.ceil((az_hi - shift - az[0]) / step)) + 1, n)
        return [(rows, slice(j0, j1))] if j1 > j0 else []
    j0 = int(np.floor((az_lo - az[0]) / step))
    width = int(np.ceil((az_hi - az[0]) / step)) + 1 - j0
    j0 %= n
    if j0 + width <= n:
        return [(rows, slice(j0, j0 + width))]
    return [(rows, slice(j0, n)), (rows, slice(0, j0 + width - n))]


def _boxes7(boxes: BoxSet) -> np.ndarray:
    return np.column_stack([boxes.centre, 2 * boxes.half, boxes.yaw])


def scan(T_world_lidar: np.ndarray, static: BoxSet, parts: BoxSet, part_owner: np.ndarray,
         actor_boxes: np.ndarray, rng: np.random.Generator, spec: LidarSpec | None = None) -> LidarScan:
    """Cast one sweep from the lidar pose T_world_lidar (4x4) into the scene.

    static: static boxes (world); parts: actor parts (world) owned by part_owner (P,); actor_boxes (A, 7)
    the actors' label boxes (world), used to cull each actor's parts as one group.
    """
    spec = spec or LidarSpec()
    dirs, el, az = ray_grid(spec, phase=rng.uniform(0, np.deg2rad(spec.azimuth_step_deg)))
    origin = T_world_lidar[:3, 3]
    T_lidar_world = np.linalg.inv(T_world_lidar)
    D = dirs @ T_world_lidar[:3, :3].T  # (R, C, 3) world directions
    shape = D.shape[:2]
    n_static = len(static)

    # 1. Ground plane z = 0 (code 0); boxes then overwrite nearer hits: code 1 + i static box i,
    # 1 + n_static + p actor part p; -1 no hit.
    with np.errstate(divide="ignore"):
        depth = np.where(D[..., 2] < 0, -origin[2] / D[..., 2], np.inf)
    code = np.where(np.isfinite(depth), 0, -1)
    axis = np.full(shape, 2)

    def update(rows: slice, cols: slice, t: np.ndarray, ax: np.ndarray, codes) -> None:
        sub = depth[rows, cols]
        better = t < sub
        if better.any():
            sub[better] = t[better]  # views of the buffers: the writes land in depth / code / axis
            code[rows, cols][better] = codes[better] if np.ndim(codes) else codes
            axis[rows, cols][better] = ax[better]

    # 2. Static boxes, one at a time, each against its block of rays.
    bounds, rho = angular_bounds(_boxes7(static), T_lidar_world, origin)
    for i in np.nonzero(rho < spec.max_range)[0]:
        R, centre = world_to_box(static.yaw[i], static.centre[i])
        o_local = R @ (origin - centre)
        for rows, cols in ray_blocks(bounds[i], el, az, spec.full_circle):
            t, ax = slab(o_local, D[rows, cols] @ R.T, static.half[i])
            if static.kind[i] == CROWN:  # foliage: some rays pass through to what lies behind
                t = np.where(rng.random(t.shape) < spec.crown_porosity, np.inf, t)
            update(rows, cols, t, ax, 1 + i)

    # 3. Actors: all parts of one actor in its label box's block; the nearest part per ray is the actor's hit.
    footprint = np.zeros(len(actor_boxes), dtype=np.int64)
    bounds, rho = angular_bounds(actor_boxes, T_lidar_world, origin) if len(actor_boxes) else (None, np.zeros(0))
    order = np.argsort(part_owner, kind="stable")
    starts = np.searchsorted(part_owner[order], np.arange(len(actor_boxes) + 1))
    for a in np.nonzero(rho < spec.max_range)[0]:
        members = order[starts[a]:starts[a + 1]]
        R, _ = world_to_box(parts.yaw[members[0]], parts.centre[members[0]])  # parts share the actor's yaw
        for rows, cols in ray_blocks(bounds[a], el, az, spec.full_circle):
            d_local = D[rows, cols] @ R.T
            best = np.full(d_local.shape[:2], np.inf)
            best_ax = np.zeros(best.shape, dtype=np.int64)
            best_code = np.zeros(best.shape, dtype=np.int64)
            for p in members:
                t, ax = slab(R @ (origin - parts.centre[p]), d_local, parts.half[p])
                closer = t < best
                best = np.where(closer, t, best)
                best_ax = np.where(closer, ax, best_ax)
                best_code = np.where(closer, 1 + n_static + p, best_code)
            footprint[a] += int(np.count_nonzero(best <= spec.max_range))
            update(rows, cols, best, best_ax, best_code)

    # 4. Returns: in range, then visibility counts, loss, range noise and reflectance.
    hit = (depth <= spec.max_range) & (depth >= spec.min_range)
    cols, rows = np.nonzero(hit.T)  # firing order: azimuth steps, beams top to bottom within each
    t, c, ax = depth[rows, cols], code[rows, cols], axis[rows, cols]
    d_world = D[rows, cols]
    is_static = (c >= 1) & (c <= n_static)
    is_part = c > n_static
    part = np.where(is_part, c - 1 - n_static, 0)
    static_idx = np.where(is_static, c - 1, -1)
    actor = np.where(is_part, part_owner[part] if len(part_owner) else -1, -1)
    visible = np.bincount(actor[actor >= 0], minlength=len(actor_boxes)).astype(np.int64)

    refl = np.full(len(t), GROUND_REFL)
    refl[is_static] = static.refl[static_idx[is_static]]
    refl[is_part] = parts.refl[part[is_part]]
    yaw = np.zeros(len(t))
    yaw[is_static] = static.yaw[static_idx[is_static]]
    yaw[is_part] = parts.yaw[part[is_part]]
    normal = np.zeros((len(t), 3))
    normal[ax == 2, 2] = 1.0
    normal[ax == 0, :2] = np.column_stack([np.cos(yaw), np.sin(yaw)])[ax == 0]
    normal[ax == 1, :2] = np.column_stack([-np.sin(yaw), np.cos(yaw)])[ax == 1]
    incidence = np.abs(np.sum(normal * d_world, axis=1))

    kept = return_probability(t, refl * (0.2 + 0.8 * incidence), spec)
    keep = rng.random(len(t)) < kept
    t_noisy = t + rng.normal(0.0, spec.range_sigma, len(t))
    intensity = np.clip(refl * (0.45 + 0.55 * incidence) * (1 + rng.normal(0, 0.08, len(t))), 0.0, 1.0)
    xyz = dirs[rows, cols] * t_noisy[:, None]
    points = np.column_stack([xyz, intensity]).astype(np.float32)[keep]
    world = (origin + d_world * t_noisy[:, None])[keep]
    return LidarScan(points, world, actor[keep], static_idx[keep], footprint, visible)
