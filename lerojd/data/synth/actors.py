"""What each mini-VoD object class looks like: label sizes and the boxes ("parts") its body is made of.

Sizes are VoD-like means and spreads of the label box (l, w, h) in m (e.g. Car 3.9 x 1.65 x 1.5,
Pedestrian 0.55 x 0.6 x 1.72, Cyclist 1.8 x 0.6 x 1.72). A class's parts are upright boxes in the
actor frame (x along the heading, y left, z up from the label box's bottom) that lie inside the label
box, so the lidar sees a silhouette (car body and cabin, legs / torso / head, bicycle frame and rider)
rather than a solid block, and rays pass below a car's body or through a bicycle's frame.
"""

from __future__ import annotations

import numpy as np

# class -> ((mean l, w, h), (std l, w, h), (min l, w, h), (max l, w, h)) in m
SIZES: dict[str, tuple[tuple[float, float, float], ...]] = {
    "Car": ((3.9, 1.65, 1.50), (0.30, 0.08, 0.08), (3.2, 1.45, 1.30), (4.9, 1.90, 1.80)),
    "Pedestrian": ((0.55, 0.60, 1.72), (0.08, 0.07, 0.09), (0.35, 0.40, 1.20), (0.80, 0.85, 2.00)),
    "Cyclist": ((1.80, 0.60, 1.72), (0.10, 0.06, 0.07), (1.55, 0.45, 1.45), (2.05, 0.80, 1.95)),
    "bicycle": ((1.75, 0.55, 1.05), (0.08, 0.05, 0.05), (1.50, 0.45, 0.90), (1.95, 0.70, 1.20)),
    "moped_scooter": ((1.75, 0.65, 1.15), (0.10, 0.05, 0.06), (1.50, 0.55, 1.00), (2.00, 0.80, 1.30)),
    "rider": ((0.80, 0.60, 1.25), (0.06, 0.05, 0.06), (0.65, 0.50, 1.10), (0.95, 0.75, 1.40)),
    "motor": ((2.10, 0.80, 1.25), (0.12, 0.05, 0.06), (1.85, 0.65, 1.10), (2.40, 0.95, 1.40)),
    "truck": ((7.50, 2.45, 3.20), (0.90, 0.08, 0.25), (6.00, 2.30, 2.70), (9.50, 2.55, 3.70)),
    "human_depiction": ((0.35, 0.60, 1.80), (0.05, 0.06, 0.10), (0.25, 0.45, 1.50), (0.50, 0.80, 2.10)),
}
RIDER_SEAT_HEIGHT = 0.55  # m: a moped rider's label box starts at the seat
RACK_SLOT = 0.55  # m along a bicycle rack per parked bicycle
RACK_WIDTH, RACK_HEIGHT = 1.8, 1.1  # m, label box of a rack across / up


def sample_size(rng: np.random.Generator, name: str) -> np.ndarray:
    """(3,) label size l, w, h in m from the class's clipped normal distribution."""
    mean, std, low, high = (np.asarray(v) for v in SIZES[name])
    if name == "Pedestrian" and rng.random() < 0.06:  # a few children
        mean = mean * np.array([0.8, 0.8, 0.72])
    return np.clip(rng.normal(mean, std), low, high)


def rack_size(n_bikes: int) -> np.ndarray:
    """(3,) label size of a bicycle rack holding `n_bikes` bicycles side by side."""
    return np.array([RACK_SLOT * n_bikes, RACK_WIDTH, RACK_HEIGHT])


def _box(x: float, y: float, z0: float, z1: float, l: float, w: float) -> tuple[list[float], list[float]]:
    """A part from its centre (x, y) in the actor frame, its bottom and top heights and its size."""
    return [x, y, (z0 + z1) / 2], [l / 2, w / 2, (z1 - z0) / 2]


def parts(name: str, size: np.ndarray, refl: float) -> list[tuple[list[float], list[float], float]]:
    """The parts of one actor: [(centre (3,), half size (3,), reflectance)], actor frame, m.

    `refl` is the actor's main surface reflectance (paint, clothing); glass and tyres are darker.
    """
    l, w, h = (float(v) for v in size)
    if name == "Car":
        body_top = 0.62 * h
        return [(*_box(0.0, 0.0, 0.12, body_top, l, w), refl),
                (*_box(-0.08 * l, 0.0, body_top, h, 0.55 * l, 0.92 * w), 0.6 * refl)]  # cabin (glass)
    if name == "truck":
        return [(*_box(l / 2 - 1.0, 0.0, 0.30, 0.82 * h, 2.0, w), refl),  # cab
                (*_box(-1.1, 0.0, 0.35, h, l - 2.2, w), 0.8 * refl)]  # cargo box
    if name == "Pedestrian":
        return [(*_box(0.0, 0.0, 0.0, 0.47 * h, 0.55 * l, 0.55 * w), 0.8 * refl),  # legs
                (*_box(0.0, 0.0, 0.47 * h, 0.86 * h, 0.7 * l, 0.9 * w), refl),  # torso and arms
                (*_box(0.0, 0.0, 0.86 * h, h, min(0.24, l), min(0.22, w)), 0.7 * refl)]  # head
    if name == "Cyclist":
        return [(*_box(0.0, 0.0, 0.05, 1.0, 0.97 * l, 0.14), 0.7 * refl),  # bicycle frame and wheels
                (*_box(0.31 * l, 0.0, 0.92, 1.08, 0.08, 0.95 * w), 0.7 * refl),  # handlebar
                (*_box(-0.08 * l, 0.0, 0.75, 0.86 * h, 0.45, 0.85 * w), refl),  # rider's body
                (*_box(0.0, 0.0, 0.86 * h, h, 0.24, 0.22), 0.7 * refl)]  # head
    if name == "bicycle":
        return [(*_box(0.0, 0.0, 0.05, 0.86 * h, 0.97 * l, 0.14), refl),
                (*_box(0.33 * l, 0.0, 0.86 * h, h, 0.08, 0.95 * w), refl)]
    if name == "moped_scooter":
        return [(*_box(0.0, 0.0, 0.08, 0.75 * h, 0.95 * l, 0.6 * w), refl),
                (*_box(0.32 * l, 0.0, 0.75 * h, h, 0.15, 0.95 * w), 0.6 * refl)]  # windscreen, handlebar
    if name == "rider":  # the label box starts at the seat (RIDER_SEAT_HEIGHT above the ground)
        return [(*_box(0.0, 0.0, 0.0, 0.8 * h, 0.6 * l, 0.85 * w), refl),
                (*_box(0.0, 0.0, 0.8 * h, h, 0.24, 0.22), 0.7 * refl)]
    if name == "motor":
        return [(*_box(0.0, 0.0, 0.10, 0.75 * h, l, 0.45 * w), refl),
                (*_box(0.30 * l, 0.0, 0.75 * h, h, 0.10, 0.95 * w), 0.6 * refl)]
    if name == "human_depiction":  # a statue or a life-size figure on a board
        return [(*_box(0.0, 0.0, 0.0, h, l, w), refl)]
    if name == "bicycle_rack":  # bicycles side by side across the rack's long axis, on a rail
        n = max(1, int(round(l / RACK_SLOT)))
        bikes = [(*_box(-l / 2 + RACK_SLOT * (i + 0.5), 0.0, 0.05, 0.95, 0.14, 0.95 * w), refl) for i in range(n)]
        return bikes + [(*_box(0.0, 0.0, 0.55, 0.65, l, 0.06), 0.5)]
    raise ValueError(f"no shape for class {name!r}")
