"""The sparse convolution (lerojd.ops.sparse_conv) against torch's dense conv3d on small grids.

At the active sites a submanifold convolution equals conv3d with "same" padding of the volume that is zero
at inactive sites, and a strided one equals conv3d with the same geometry; a strided output site is active
exactly where conv3d of the occupancy reaches. Gradients (features and weights) agree too. Every case runs
in float64 on a random volume of two samples, with the dense-table and the binary-search site index.
"""

from __future__ import annotations

import pytest
import torch
import torch.nn.functional as F

from lerojd.ops import sparse_conv as sc
from lerojd.ops.sparse_conv import SparseConv3d, SparseVolume, linear_keys, strided_rules, submanifold_rules

SHAPE = (5, 7, 6)  # (Z, Y, X)


@pytest.fixture(params=["table", "search"])
def index_mode(request, monkeypatch):
    """Both ways of finding a site: the dense table, and binary search in the sorted keys."""
    if request.param == "search":
        monkeypatch.setattr(sc, "DENSE_INDEX_MAX", 0)
    return request.param


def random_volume(seed: int, channels: int = 3, density: float = 0.3) -> SparseVolume:
    g = torch.Generator().manual_seed(seed)
    coords = (torch.rand((2, *SHAPE), generator=g) < density).nonzero()
    coords = coords[torch.argsort(linear_keys(coords, SHAPE))]
    feats = torch.randn((coords.shape[0], channels), generator=g, dtype=torch.float64)
    return SparseVolume(feats, coords, SHAPE, batch_size=2)


def at_sites(dense: torch.Tensor, coords: torch.Tensor) -> torch.Tensor:
    """(B, C, Z, Y, X) -> (N, C) rows at coords (N, 4)."""
    return dense[coords[:, 0], :, coords[:, 1], coords[:, 2], coords[:, 3]]


def dense_reference(x: SparseVolume, conv: SparseConv3d, out_coords, stride, padding):
    """conv3d of the dense volume at the output sites, its gradients through the same upstream signal."""
    feats = x.features.detach().clone().requires_grad_()
    weight = conv.weight_as_conv3d().detach().clone().requires_grad_()
    dense = SparseVolume(feats, x.coords, x.shape, x.batch_size).dense()
    out = at_sites(F.conv3d(dense, weight, stride=stride, padding=padding), out_coords)
    return feats, weight, out


def assert_same_values_and_gradients(out, ref, feats, ref_feats, conv, ref_weight):
    """The sparse output equals the dense reference at the active sites, and so do the gradients of the input
    features and of the weight under the same upstream gradient."""
    torch.testing.assert_close(out, ref)
    upstream = torch.randn_like(out)
    (out * upstream).sum().backward()
    (ref * upstream).sum().backward()
    torch.testing.assert_close(feats.grad, ref_feats.grad)
    torch.testing.assert_close(conv.weight_as_conv3d_grad(), ref_weight.grad)


@pytest.mark.parametrize("kernel", [3, (3, 1, 1), (1, 3, 5)])
def test_submanifold_equals_dense_conv3d_at_the_active_sites(kernel, index_mode):
    x = random_volume(0)
    conv = SparseConv3d(3, 4, kernel).double()
    rules = submanifold_rules(x.coords, x.shape, kernel)
    assert torch.equal(rules.out_coords, x.coords)
    feats = x.features.clone().requires_grad_()
    out = conv(x.with_features(feats), rules).features
    k = sc.as_triple(kernel)
    ref_feats, ref_weight, ref = dense_reference(x, conv, x.coords, 1, tuple(n // 2 for n in k))
    assert_same_values_and_gradients(out, ref, feats, ref_feats, conv, ref_weight)


@pytest.mark.parametrize("kernel, stride, padding", [(3, 2, 1), (3, 2, (0, 1, 1)), ((3, 1, 1), (2, 1, 1), 0),
                                                      (2, 2, 0), (3, 1, 0)])
def test_strided_equals_dense_conv3d_and_activates_what_conv3d_reaches(kernel, stride, padding, index_mode):
    x = random_volume(1)
    conv = SparseConv3d(3, 2, kernel).double()
    rules = strided_rules(x.coords, x.shape, kernel, stride, padding)
    occupancy = SparseVolume(torch.ones_like(x.features[:, :1]), x.coords, x.shape, 2).dense()
    reach = F.conv3d(occupancy, torch.ones((1, 1, *sc.as_triple(kernel)), dtype=torch.float64), stride=stride,
                     padding=padding)[:, 0] > 0
    assert rules.out_shape == tuple(reach.shape[1:])
    assert torch.equal(rules.out_coords, reach.nonzero())  # the active outputs, in key order
    feats = x.features.clone().requires_grad_()
    out = conv(x.with_features(feats), rules).features
    ref_feats, ref_weight, ref = dense_reference(x, conv, rules.out_coords, stride, padding)
    assert_same_values_and_gradients(out, ref, feats, ref_feats, conv, ref_weight)


def test_samples_do_not_mix():
    """A site of sample 1 next to a site of sample 0 at the same place is no neighbour."""
    coords = torch.tensor([[0, 2, 3, 3], [1, 2, 3, 4]])
    rules = submanifold_rules(coords, SHAPE, 3)
    assert rules.in_rows.numel() == 0 and rules.centre == 13  # only the centre links, applied densely
    x = SparseVolume(torch.tensor([[1.0], [2.0]]), coords, SHAPE, 2)
    conv = SparseConv3d(1, 1, 3)
    with torch.no_grad():
        conv.weight.fill_(1.0)
    torch.testing.assert_close(conv(x, rules).features, torch.tensor([[1.0], [2.0]]))


def test_empty_volume_gives_empty_outputs():
    coords = torch.zeros((0, 4), dtype=torch.long)
    x = SparseVolume(torch.zeros((0, 3)), coords, SHAPE, 1)
    conv = SparseConv3d(3, 5, 3)
    assert conv(x, submanifold_rules(coords, SHAPE, 3)).features.shape == (0, 5)
    assert conv(x, strided_rules(coords, SHAPE, 3, 2, 1)).features.shape == (0, 5)


def test_bad_geometry_is_refused():
    coords = torch.zeros((1, 4), dtype=torch.long)
    with pytest.raises(ValueError, match="odd kernel"):
        submanifold_rules(coords, SHAPE, 2)
    with pytest.raises(ValueError, match="too small"):
        strided_rules(coords, (1, 7, 6), 3, 2, 0)


def test_autocast_runs_the_products_in_bfloat16():
    x = random_volume(2, channels=8)
    x = x.with_features(x.features.float())
    conv = SparseConv3d(8, 8, 3)
    rules = submanifold_rules(x.coords, x.shape, 3)
    ref = conv(x, rules).features
    with torch.autocast("cpu", dtype=torch.bfloat16):
        out = conv(x, rules).features
    assert out.dtype == torch.bfloat16
    torch.testing.assert_close(out.float(), ref, atol=0.05, rtol=0.05)
