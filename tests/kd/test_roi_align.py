"""Rotated RoI align (feature-KD): hand cases, a slow loop reference with explicit bilinear interpolation."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from lerojd.kd.roi_align import box_sample_points, rotated_roi_align

RANGE = (0.0, -4.0, -3.0, 8.0, 4.0, 2.0)  # 8 x 8 m; on an 8 x 8 map every cell is 1 m, centre at +0.5


def slow_roi_align(features: np.ndarray, boxes: np.ndarray, batch_index: np.ndarray, pcr, grid: int) -> np.ndarray:
    """Loops: each bin centre placed by hand, then bilinear interpolation of the 4 cell centres around it,
    with cells outside the map counting as 0."""
    _, c, h, w = features.shape
    sx, sy = (pcr[3] - pcr[0]) / w, (pcr[4] - pcr[1]) / h
    out = np.zeros((len(boxes), c, grid, grid))
    for n, (x, y, _, length, width, _, yaw) in enumerate(boxes):
        for i in range(grid):
            for j in range(grid):
                a = ((j + 0.5) / grid - 0.5) * length  # along the heading
                b = ((i + 0.5) / grid - 0.5) * width  # across it, to the left
                px = (x + a * math.cos(yaw) - b * math.sin(yaw) - pcr[0]) / sx - 0.5
                py = (y + a * math.sin(yaw) + b * math.cos(yaw) - pcr[1]) / sy - 0.5
                x0, y0 = math.floor(px), math.floor(py)
                for cx in (x0, x0 + 1):
                    for cy in (y0, y0 + 1):
                        if 0 <= cx < w and 0 <= cy < h:
                            weight = (1 - abs(px - cx)) * (1 - abs(py - cy))
                            out[n, :, i, j] += weight * features[batch_index[n], :, cy, cx]
    return out


def align(features, boxes, batch_index, grid=2, pcr=RANGE):
    return rotated_roi_align(torch.as_tensor(features, dtype=torch.float64),
                             torch.as_tensor(boxes, dtype=torch.float64), torch.as_tensor(batch_index), pcr, grid)


def column_map(h=8, w=8):
    """(1, 1, H, W) map whose value is the column index: bilinear sampling returns the pixel x exactly."""
    return np.broadcast_to(np.arange(w, dtype=np.float64), (1, 1, h, w)).copy()


def test_sample_points_of_a_turned_box_by_hand():
    # 4 x 2 m box at (3, 0) heading +y (yaw pi/2), 2 x 2 bins: along-heading +-1 m (y), across +-0.5 m (-x)
    pts = box_sample_points(torch.tensor([[3.0, 0.0, 0.0, 4.0, 2.0, 1.0, math.pi / 2]], dtype=torch.float64), 2)
    expected = [[[3.5, -1.0], [3.5, 1.0]],  # i = 0: right of the heading (across -0.5 m) is +x here
                [[2.5, -1.0], [2.5, 1.0]]]
    np.testing.assert_allclose(pts[0].numpy(), expected, atol=1e-12)


def test_linear_map_is_sampled_exactly_inside():
    # bilinear interpolation reproduces a linear function: value = pixel x = x - 0.5 for this map
    boxes = np.array([[3.5, 0.0, 0.0, 2.0, 1.0, 1.0, 0.3], [5.0, 1.0, 0.0, 1.0, 3.0, 1.0, -2.0]])
    out = align(column_map(), boxes, [0, 0], grid=3)[:, 0].numpy()
    pts = box_sample_points(torch.as_tensor(boxes), 3).numpy()
    np.testing.assert_allclose(out, pts[..., 0] - 0.5, atol=1e-12)


def test_box_at_a_cell_centre_reads_that_cell():
    features = np.random.default_rng(0).normal(size=(1, 3, 8, 8))
    # one bin: its sample is the box centre; (4.5, 0.5) is the centre of column 4, row 4
    out = align(features, [[4.5, 0.5, 0.0, 1.0, 1.0, 1.0, 1.0]], [0], grid=1).numpy()
    np.testing.assert_allclose(out[0, :, 0, 0], features[0, :, 4, 4], atol=1e-12)


def test_outside_the_map_is_zero_and_the_edge_is_half():
    ones = np.ones((1, 1, 8, 8))
    # centre far outside: 0; centre on the map's left edge x = 0: half of it lies on cells, half outside
    out = align(ones, [[-5.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0], [0.0, 0.5, 0.0, 1.0, 1.0, 1.0, 0.0]], [0, 0], grid=1)
    np.testing.assert_allclose(out[:, 0, 0, 0].numpy(), [0.0, 0.5], atol=1e-12)


@pytest.mark.parametrize("grid", [1, 2, 7])
def test_against_slow_reference(grid):
    rng = np.random.default_rng(grid)
    features = rng.normal(size=(3, 4, 8, 10))  # non-square: x and y scales differ (0.8 m and 1 m cells)
    n = 12
    boxes = np.column_stack([rng.uniform(-1, 9, n), rng.uniform(-5, 5, n), rng.uniform(-1, 1, n),
                             rng.uniform(0.5, 5, n), rng.uniform(0.3, 3, n), rng.uniform(1, 2, n),
                             rng.uniform(-4, 4, n)])  # some partly or wholly outside the map
    batch_index = rng.integers(0, 3, n)
    batch_index[:3] = [2, 0, 1]  # every sample has boxes, unsorted
    out = align(features, boxes, batch_index, grid=grid).numpy()
    np.testing.assert_allclose(out, slow_roi_align(features, boxes, batch_index, RANGE, grid), atol=1e-10)


def test_float32_and_channels_last_match_float64():
    rng = np.random.default_rng(5)
    features = rng.normal(size=(2, 6, 8, 8))
    boxes = np.column_stack([rng.uniform(1, 7, 5), rng.uniform(-3, 3, 5), np.zeros(5), rng.uniform(1, 3, 5),
                             rng.uniform(1, 2, 5), np.ones(5), rng.uniform(-3, 3, 5)])
    f32 = torch.as_tensor(features, dtype=torch.float32).contiguous(memory_format=torch.channels_last)
    out = rotated_roi_align(f32, torch.as_tensor(boxes, dtype=torch.float32), torch.tensor([0, 1, 1, 0, 1]), RANGE)
    ref = slow_roi_align(features, boxes, np.array([0, 1, 1, 0, 1]), RANGE, 7)
    assert out.dtype == torch.float32 and out.shape == (5, 6, 7, 7)
    np.testing.assert_allclose(out.numpy(), ref, atol=1e-5)


def test_gradient_is_the_bilinear_weights():
    features = torch.zeros((1, 1, 8, 8), dtype=torch.float64, requires_grad=True)
    # one sample at pixel (3.25, 2.5): weights 0.75 / 0.25 along x, 0.5 / 0.5 along y
    out = rotated_roi_align(features, torch.tensor([[3.75, -1.0, 0, 1, 1, 1, 0.0]], dtype=torch.float64),
                            torch.tensor([0]), RANGE, grid=1)
    out.sum().backward()
    expected = np.zeros((8, 8))
    expected[2:4, 3] = 0.75 * 0.5
    expected[2:4, 4] = 0.25 * 0.5
    np.testing.assert_allclose(features.grad[0, 0].numpy(), expected, atol=1e-12)


def test_no_boxes():
    out = rotated_roi_align(torch.ones((2, 3, 8, 8)), torch.zeros((0, 7)), torch.zeros(0, dtype=torch.long), RANGE)
    assert out.shape == (0, 3, 7, 7)


def release_affine_grid(boxes: torch.Tensor, pcr, h: int, w: int, grid: int) -> torch.Tensor:
    """The sampling grid (N, G, G, 2) that the release's feature-KD pool (SparseKD's RotatedGridPool) hands to
    `grid_sample(align_corners=False)`, written from its formula: an affine grid normalised by (W - 1), (H - 1)
    (docs/deviations.md, section 1.10)."""
    sx, sy = (pcr[3] - pcr[0]) / w, (pcr[4] - pcr[1]) / h
    x1, x2 = (boxes[:, 0] - boxes[:, 3] / 2 - pcr[0]) / sx, (boxes[:, 0] + boxes[:, 3] / 2 - pcr[0]) / sx
    y1, y2 = (boxes[:, 1] - boxes[:, 4] / 2 - pcr[1]) / sy, (boxes[:, 1] + boxes[:, 4] / 2 - pcr[1]) / sy
    c, s = torch.cos(boxes[:, 6]), torch.sin(boxes[:, 6])
    theta = torch.stack([(x2 - x1) / (w - 1) * c, -(y2 - y1) / (w - 1) * s, (x1 + x2 - w + 1) / (w - 1),
                         (x2 - x1) / (h - 1) * s, (y2 - y1) / (h - 1) * c, (y1 + y2 - h + 1) / (h - 1)], 1)
    return F.affine_grid(theta.view(-1, 2, 3), [boxes.shape[0], 1, grid, grid], align_corners=False)


def test_the_releases_pool_is_ours_on_boxes_stretched_by_w_over_w_minus_1():
    # the release samples pixel x' W / (W - 1) - 0.5 for the cell coordinate x' = (x - xmin) / sx where ours
    # samples x' - 0.5: the same as ours on boxes stretched by W / (W - 1) about the range's corner (x and y),
    # i.e. up to one cell off towards the far edges. A square map, as the paper's 160 x 160 (with W != H the
    # stretch differs along x and y and is no longer a stretch of the boxes)
    rng = np.random.default_rng(3)
    h, w, n, grid = 8, 8, 9, 3
    pcr = RANGE
    features = torch.as_tensor(rng.normal(size=(1, 2, h, w)))
    boxes = torch.as_tensor(np.column_stack([rng.uniform(0, 8, n), rng.uniform(-4, 4, n), np.zeros(n),
                                             rng.uniform(0.5, 3, n), rng.uniform(0.5, 2, n), np.ones(n),
                                             rng.uniform(-3, 3, n)]))
    sampled = F.grid_sample(features, release_affine_grid(boxes, pcr, h, w, grid).view(1, n * grid, grid, 2),
                            align_corners=False)[0].reshape(2, n, grid, grid).permute(1, 0, 2, 3)
    stretched = boxes.clone()
    for axis, size in ((0, w), (1, h)):
        stretched[:, axis] = (boxes[:, axis] - pcr[axis]) * size / (size - 1) + pcr[axis]
        stretched[:, 3 + axis] = boxes[:, 3 + axis] * size / (size - 1)
    ours = rotated_roi_align(features, boxes, torch.zeros(n, dtype=torch.long), pcr, grid)
    np.testing.assert_allclose(sampled.numpy(), rotated_roi_align(features, stretched, torch.zeros(n, dtype=torch.long),
                                                                 pcr, grid).numpy(), atol=1e-12)
    assert float((sampled - ours).abs().max()) > 0.1  # without the stretch they differ
