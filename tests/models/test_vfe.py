"""PillarVFE: decoration offsets, and the kept-points PFN against the dense padded reference."""

from __future__ import annotations

import copy

import pytest
import torch

from lerojd.models.parts.pillars import pillarize
from lerojd.models.parts.scatter import PointPillarScatter
from lerojd.models.pointpillars.vfe import PillarVFE, decorate, dense_pfn

RANGE = (0.0, -5.0, -3.0, 10.0, 5.0, 2.0)
SIZE = (0.5, 0.5, 5.0)
COLUMNS = (0, 1, 2, 3, 7)


def random_pillars(n=2000, seed=0, max_points=8, dtype=torch.float64):
    g = torch.Generator().manual_seed(seed)
    pts = torch.zeros(n, 10, dtype=dtype)
    pts[:, 0] = torch.randint(0, 2, (n,), generator=g).to(dtype)
    pts[:, 1] = torch.rand(n, generator=g, dtype=dtype) ** 2 * 10  # dense near x = 0: some pillars full
    pts[:, 2] = torch.rand(n, generator=g, dtype=dtype) * 10 - 5
    pts[:, 3] = torch.randn(n, generator=g, dtype=dtype)
    pts[:, 4] = torch.randn(n, generator=g, dtype=dtype) * 10 - 10
    pts[:, 8] = torch.rand(n, generator=g, dtype=dtype)
    return pillarize(pts, RANGE, SIZE, max_points=max_points, max_pillars=10000)


def test_decoration_hand_case():
    pts = torch.tensor([[0, 1.1, -4.9, 0.5, 7, 0, 0, 0, 0, 0], [0, 1.3, -4.7, -0.5, 9, 0, 0, 0, 0, 0]])
    p = pillarize(pts, RANGE, SIZE, max_points=4, max_pillars=10)
    x = decorate(p, (0, 1, 2, 3), RANGE, SIZE)
    # cell ix = 2, iy = 0: centre (1.25, -4.75, -0.5); cluster mean (1.2, -4.8, 0.0)
    expected = torch.tensor([[1.1, -4.9, 0.5, 7, -0.1, -0.1, 0.5, -0.15, -0.15, 1.0],
                             [1.3, -4.7, -0.5, 9, 0.1, 0.1, -0.5, 0.05, 0.05, 0.0]])
    torch.testing.assert_close(x, expected)


@pytest.mark.parametrize("training", [True, False])
def test_kept_point_pfn_equals_the_dense_padded_pfn(training):
    p = random_pillars()
    assert bool((p.num_points == p.max_points).any()) and bool((p.num_points < p.max_points).any())
    vfe = PillarVFE(COLUMNS, 16, RANGE, SIZE, bn_eps=1e-3, bn_momentum=0.01).double()
    with torch.no_grad():
        vfe.norm.weight.uniform_(0.5, 1.5)
        vfe.norm.bias.uniform_(-1.0, 1.0)  # negative shifts: ReLU(BN(0)) is 0 for some channels, not others
        vfe.norm.running_mean.uniform_(-1, 1)
        vfe.norm.running_var.uniform_(0.5, 2)
    ref = copy.deepcopy(vfe)
    vfe.train(training)
    ref.train(training)
    dense = torch.zeros(p.num_points.numel(), p.max_points, len(COLUMNS) + 6, dtype=torch.float64)
    dense[p.pillar, p.slot] = decorate(p, COLUMNS, RANGE, SIZE)
    out, expected = vfe(p), dense_pfn(dense, p.num_points, ref.linear, ref.norm)
    torch.testing.assert_close(out, expected, rtol=1e-9, atol=1e-9)
    torch.testing.assert_close(vfe.norm.running_mean, ref.norm.running_mean, rtol=1e-9, atol=1e-12)
    torch.testing.assert_close(vfe.norm.running_var, ref.norm.running_var, rtol=1e-9, atol=1e-12)
    # gradients agree too
    out.square().sum().backward()
    expected.square().sum().backward()
    torch.testing.assert_close(vfe.linear.weight.grad, ref.linear.weight.grad, rtol=1e-7, atol=1e-9)
    for name in ("weight", "bias"):  # the padded slots' shared value ReLU(BN(0)) carries gradient to BN
        torch.testing.assert_close(getattr(vfe.norm, name).grad, getattr(ref.norm, name).grad, rtol=1e-7,
                                   atol=1e-9)


def test_scatter_places_pillars_at_row_y_column_x():
    feats = torch.tensor([[1.0, 2.0], [3.0, 4.0]])
    coords = torch.tensor([[0, 3, 5], [1, 0, 1]])
    canvas = PointPillarScatter((8, 4, 1))(feats, coords, batch_size=2)
    assert canvas.shape == (2, 2, 4, 8)
    assert canvas[0, :, 3, 5].tolist() == [1.0, 2.0] and canvas[1, :, 0, 1].tolist() == [3.0, 4.0]
    assert float(canvas.abs().sum()) == 10.0
