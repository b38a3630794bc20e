"""Pillarisation: radar-prioritised sampling, each point at most once, capacities, grid bounds."""

from __future__ import annotations

import torch

from lerojd.models.parts.pillars import pillarize

RANGE = (0.0, -4.0, -3.0, 8.0, 4.0, 2.0)
SIZE = (1.0, 1.0, 5.0)


def cloud(xy, radar, sample=None) -> torch.Tensor:
    """(N, 10) batch rows: sample index, x y (z = 0), an id in column `rcs`, is_radar flag."""
    n = len(xy)
    pts = torch.zeros(n, 10)
    pts[:, 0] = 0 if sample is None else torch.as_tensor(sample, dtype=torch.float32)
    pts[:, 1:3] = torch.as_tensor(xy, dtype=torch.float32)
    pts[:, 4] = torch.arange(n, dtype=torch.float32)  # rcs column carries the point id
    pts[:, 9] = torch.as_tensor(radar, dtype=torch.float32)
    return pts


def ids_per_pillar(p) -> dict[tuple[int, int, int], list[int]]:
    out: dict = {}
    for q in torch.argsort(p.pillar * 1000 + p.slot).tolist():
        key = tuple(p.coords[p.pillar[q]].tolist())
        out.setdefault(key, []).append(int(p.features[q, 3]))
    return out


def test_radar_points_fill_a_pillar_first_then_lidar_in_input_order():
    # one pillar: lidar 0, 1, radar 2, lidar 3, radar 4, lidar 5 -> capacity 4 keeps radar 2, 4, lidar 0, 1
    xy = [[0.5, 0.5]] * 6
    p = pillarize(cloud(xy, [0, 0, 1, 0, 1, 0]), RANGE, SIZE, max_points=4, max_pillars=100)
    assert ids_per_pillar(p) == {(0, 4, 0): [2, 4, 0, 1]}
    assert p.num_points.tolist() == [4]


def test_without_priority_the_input_order_is_kept():
    p = pillarize(cloud([[0.5, 0.5]] * 6, [0, 0, 1, 0, 1, 0]), RANGE, SIZE, max_points=4, max_pillars=100,
                  radar_priority=False)
    assert ids_per_pillar(p) == {(0, 4, 0): [0, 1, 2, 3]}


def test_every_point_is_placed_exactly_once():
    g = torch.Generator().manual_seed(0)
    n = 500
    xy = torch.rand(n, 2, generator=g) * torch.tensor([8.0, 8.0]) - torch.tensor([0.0, 4.0])
    radar = (torch.rand(n, generator=g) < 0.3).float()
    pts = cloud(xy, radar, sample=torch.randint(0, 3, (n,), generator=g))
    pts[:, 7] = 0.0  # time 0: current-scan radar, the points the release inserted twice
    p = pillarize(pts, RANGE, SIZE, max_points=1000, max_pillars=1000)
    assert sorted(p.features[:, 3].long().tolist()) == list(range(n))
    # each kept point sits in the pillar of its own sample and cell
    src = pts[p.features[:, 3].long()]
    cells = p.coords[p.pillar]
    assert torch.equal(cells[:, 0], src[:, 0].long())
    assert torch.equal(cells[:, 1], torch.floor(src[:, 2] + 4.0).long())
    assert torch.equal(cells[:, 2], torch.floor(src[:, 1]).long())
    # radar before lidar within every pillar
    for pid in range(p.num_points.numel()):
        flags = p.features[(p.pillar == pid)][torch.argsort(p.slot[p.pillar == pid]), 8]
        assert torch.all(flags[:-1] >= flags[1:])


def test_capacities_are_respected_and_radar_pillars_survive_the_pillar_limit():
    # sample 0: lidar in cells x = 0..5 first in the input, then one radar point in cell x = 7
    xy = [[x + 0.5, 0.5] for x in range(6)] * 3 + [[7.5, 0.5]]
    radar = [0] * 18 + [1]
    p = pillarize(cloud(xy, radar), RANGE, SIZE, max_points=2, max_pillars=3)
    assert p.num_points.numel() == 3 and int(p.num_points.max()) <= 2
    assert sorted(p.coords[:, 2].tolist()) == [0, 1, 7]  # the radar pillar first, then first-come lidar
    assert p.dense().shape == (3, 2, 9)


def test_pillar_limit_applies_per_sample():
    xy = [[x + 0.5, 0.5] for x in range(5)] * 2
    p = pillarize(cloud(xy, [0] * 10, sample=[0] * 5 + [1] * 5), RANGE, SIZE, max_points=4, max_pillars=2)
    assert torch.bincount(p.coords[:, 0]).tolist() == [2, 2]


def test_points_outside_the_grid_are_dropped():
    # x = 8.0 is the top edge (floor gives the grid size: outside), z = 2.0 likewise, x = -0.01 below
    pts = cloud([[8.0, 0.0], [-0.01, 0.0], [1.5, 3.99], [1.5, -4.0], [2.5, 0.0]], [0, 0, 0, 0, 0])
    pts[4, 3] = 2.0
    p = pillarize(pts, RANGE, SIZE, max_points=4, max_pillars=10)
    assert sorted(p.features[:, 3].long().tolist()) == [2, 3]


def test_dense_layout_matches_slots():
    p = pillarize(cloud([[0.5, 0.5], [0.6, 0.5], [3.5, 0.5]], [0, 1, 0]), RANGE, SIZE, max_points=3,
                  max_pillars=10)
    dense = p.dense()
    assert dense.shape == (2, 3, 9)
    assert torch.equal(dense[p.pillar, p.slot], p.features)
    assert float(dense.abs().sum()) == float(p.features.abs().sum())
