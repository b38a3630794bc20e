"""Rotated BEV overlap: agreement with the VoD devkit's `rotate_iou_cpu`, hand cases, conventions."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import torch

import lerojd.ops.rotated_iou as rotated_iou_module
from lerojd.ops.rotated_iou import (
    bev_from_sensor_boxes,
    rotated_intersection_bev,
    rotated_intersection_bev_aligned,
    rotated_iou_bev,
)


@pytest.fixture(scope="module")
def rotate_iou_cpu():
    """The VoD devkit's rotated IoU (only the devkit comparisons need it; the other tests run without it)."""
    return pytest.importorskip("vod.evaluation.rotate_iou_cpu",
                               reason="the VoD devkit (vod-tudelft, in the test extra) is not installed")


def random_boxes(rng: np.random.Generator, n: int, spread: float = 3.0) -> np.ndarray:
    return np.column_stack([
        rng.uniform(-spread, spread, n), rng.uniform(-spread, spread, n), rng.uniform(0.2, 5.0, n),
        rng.uniform(0.2, 3.0, n), rng.uniform(-4.0, 4.0, n),
    ]).astype(np.float32)


def iou(a, b, **kw) -> np.ndarray:
    return rotated_iou_bev(torch.as_tensor(np.asarray(a, np.float32)), torch.as_tensor(np.asarray(b, np.float32)),
                           **kw).numpy()


def inter(a, b, **kw) -> np.ndarray:
    return rotated_intersection_bev(torch.as_tensor(np.asarray(a, np.float32)),
                                    torch.as_tensor(np.asarray(b, np.float32)), **kw).numpy()


# ------------------------------------------------------------------------------------- devkit agreement


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_matches_devkit_bit_for_bit_with_libm_trig(seed, rotate_iou_cpu):
    rng = np.random.default_rng(seed)
    a, b = random_boxes(rng, 120), random_boxes(rng, 150)
    # the devkit's rotate_iou_eval(boxes, query)[n, k] uses query[k] as its first box: ours is a[i]
    ref_iou = rotate_iou_cpu.rotate_iou_eval(b, a, -1).T
    ref_inter = rotate_iou_cpu.rotate_iou_eval(b, a, 2).T
    assert (ref_iou > 0).mean() > 0.2  # the scene really overlaps
    np.testing.assert_array_equal(iou(a, b, trig="libm"), ref_iou)
    np.testing.assert_array_equal(inter(a, b, trig="libm"), ref_inter)


def test_libm_trig_warns_and_falls_back_when_the_c_library_is_missing(monkeypatch):
    rng = np.random.default_rng(5)
    a, b = random_boxes(rng, 20), random_boxes(rng, 30)
    if rotated_iou_module._libm() is None:
        pytest.skip("the C library's cosf/sinf cannot be loaded here, so the exact path cannot be compared")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the exact path is quiet
        exact = iou(a, b, trig="libm")
    monkeypatch.setattr(rotated_iou_module, "_libm", lambda: None)
    with pytest.warns(RuntimeWarning, match="cosf/sinf are unavailable"):
        fallback = iou(a, b, trig="libm")
    np.testing.assert_array_equal(fallback, iou(a, b, trig="float64"))
    np.testing.assert_allclose(fallback, exact, rtol=0, atol=2e-6)


@pytest.mark.parametrize("seed", [3, 4])
def test_matches_devkit_to_float32_rounding_with_float64_trig(seed, rotate_iou_cpu):
    rng = np.random.default_rng(seed)
    a, b = random_boxes(rng, 100), random_boxes(rng, 90)
    ref = rotate_iou_cpu.rotate_iou_eval(b, a, -1).T
    ours = iou(a, b)
    np.testing.assert_allclose(ours, ref, rtol=0, atol=2e-6)
    assert (ours == ref).mean() > 0.95  # one-ulp cos/sin differences touch only a few boxes


def test_degenerate_touching_and_nested_boxes_match_devkit(rotate_iou_cpu):
    """Bit for bit, including KITTI's failure on coincident rotated boxes (overlap ~0, or IoU > 1)."""
    base = np.array([[0.0, 0.0, 4.0, 2.0, 0.3]], np.float32)
    cases = np.array([
        [0.0, 0.0, 4.0, 2.0, 0.3],          # identical
        [0.0, 0.0, 2.0, 1.0, 0.3],          # nested, same angle
        [0.0, 0.0, 1.0, 0.5, 1.1],          # nested, rotated
        [0.0, 0.0, 4.0, 2.0, 0.3 + math.pi],  # identical footprint, flipped heading
        [0.0, 0.0, 2.0, 4.0, 0.3 + math.pi / 2],
        [4.0 * math.cos(0.3), -4.0 * math.sin(0.3), 4.0, 2.0, 0.3],  # edge to edge
        [0.0, 0.0, 4.0, 2.0, 0.31],          # the devkit's +0.01 rad on a perfect detection
    ], np.float32)
    ref_iou = rotate_iou_cpu.rotate_iou_eval(cases, base, -1).T
    ours = iou(base, cases, trig="libm")
    assert ours[0, 0] == ref_iou[0, 0] == 0.0  # identical rotated boxes: the known degeneracy
    # flipped heading: more than 8 candidate vertices, where the devkit overruns its 16-float buffer
    np.testing.assert_allclose(ours[0, 3], ref_iou[0, 3], rtol=1e-6)
    keep = [0, 1, 2, 4, 5, 6]
    np.testing.assert_array_equal(ours[:, keep], ref_iou[:, keep])


def test_robust_mode_handles_coincident_boxes():
    base = np.array([[1.0, -2.0, 4.0, 2.0, 0.3]], np.float32)
    same = np.array([[1.0, -2.0, 4.0, 2.0, 0.3], [1.0, -2.0, 4.0, 2.0, 0.3 + math.pi],
                     [1.0, -2.0, 2.0, 4.0, 0.3 + math.pi / 2], [1.0, -2.0, 4.0, 2.0, 0.3 - math.pi]], np.float32)
    np.testing.assert_allclose(iou(base, same, robust=True), 1.0, atol=1e-5)
    np.testing.assert_allclose(inter(base, same, robust=True), 8.0, rtol=1e-5)
    rng = np.random.default_rng(9)
    a, b = random_boxes(rng, 80), random_boxes(rng, 90)
    robust = iou(a, b, robust=True)
    np.testing.assert_allclose(robust, iou(a, b), atol=1e-4)
    assert np.isfinite(robust).all() and robust.max() <= 1.0


# ------------------------------------------------------------------------------------- hand cases


def test_hand_cases():
    square = [0.0, 0.0, 1.0, 1.0, 0.0]
    assert iou([square], [square])[0, 0] == pytest.approx(1.0, abs=1e-6)  # axis-aligned: exact mode too
    rotated = [2.0, 1.0, 4.0, 2.0, 0.7]
    assert iou([rotated], [rotated], robust=True)[0, 0] == pytest.approx(1.0, abs=1e-6)
    assert iou([square], [[5.0, 0.0, 1.0, 1.0, 0.0]])[0, 0] == 0.0  # disjoint
    assert iou([square], [[0.0, 0.0, 1.0, 1.0, math.pi / 2]])[0, 0] == pytest.approx(1.0, abs=1e-6)
    # unit squares half overlapping: intersection 0.5, IoU 1/3
    assert inter([square], [[0.5, 0.0, 1.0, 1.0, 0.0]])[0, 0] == pytest.approx(0.5, abs=1e-6)
    assert iou([square], [[0.5, 0.0, 1.0, 1.0, 0.0]])[0, 0] == pytest.approx(1 / 3, abs=1e-6)
    # unit square and the same square at 45 degrees: a regular octagon of area 2 (sqrt 2 - 1)
    octagon = 2 * (math.sqrt(2) - 1)
    assert inter([square], [[0.0, 0.0, 1.0, 1.0, math.pi / 4]])[0, 0] == pytest.approx(octagon, abs=1e-6)
    assert iou([square], [[0.0, 0.0, 1.0, 1.0, math.pi / 4]])[0, 0] == pytest.approx(
        octagon / (2 - octagon), abs=1e-6)
    # 4 x 2 rectangle and the same rotated by 90 degrees: a 2 x 2 overlap, IoU 4 / 12
    assert iou([[1.0, 2.0, 4.0, 2.0, 0.0]], [[1.0, 2.0, 4.0, 2.0, math.pi / 2]])[0, 0] == pytest.approx(
        1 / 3, abs=1e-6)
    # corner to corner: no overlap
    assert iou([square], [[1.0, 1.0, 1.0, 1.0, 0.0]])[0, 0] == pytest.approx(0.0, abs=1e-6)


def _clip_area(p: np.ndarray, q: np.ndarray) -> float:
    """Area of convex polygon p clipped by convex CCW polygon q (Sutherland-Hodgman, float64)."""
    poly = list(p)
    for k in range(len(q)):
        e0, e1 = q[k], q[(k + 1) % len(q)]

        def side(v, e0=e0, e1=e1):
            return (e1[0] - e0[0]) * (v[1] - e0[1]) - (e1[1] - e0[1]) * (v[0] - e0[0])

        out = []
        for i in range(len(poly)):
            cur, prev = poly[i], poly[i - 1]
            if side(cur) >= 0:
                if side(prev) < 0:
                    t = side(prev) / (side(prev) - side(cur))
                    out.append(prev + t * (cur - prev))
                out.append(cur)
            elif side(prev) >= 0:
                t = side(prev) / (side(prev) - side(cur))
                out.append(prev + t * (cur - prev))
        poly = out
        if not poly:
            return 0.0
    x, y = np.array(poly).T
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _ccw_corners(box) -> np.ndarray:
    """True geometry of a box whose length axis points along (cos t, sin t), counter-clockwise."""
    x, y, l, w, t = (float(v) for v in box)
    local = np.array([[l, w], [-l, w], [-l, -w], [l, -w]]) / 2
    rot = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
    return local @ rot.T + [x, y]


def test_mirrored_inputs_give_the_same_iou_and_match_true_geometry():
    """A global mirror image leaves IoU unchanged; the kernel's angle turns corners clockwise."""
    rng = np.random.default_rng(7)
    a, b = random_boxes(rng, 40), random_boxes(rng, 50)
    mirror = np.array([1, -1, 1, 1, -1], np.float32)
    np.testing.assert_allclose(iou(a, b), iou(a * mirror, b * mirror), atol=1e-5)
    # independent reference: a float64 polygon clipper on the boxes' true (CCW yaw) geometry
    ours = inter(a, b)
    flip = np.array([1, 1, 1, 1, -1], np.float32)  # kernel angle t = counter-clockwise heading -t
    for i in range(0, 40, 3):
        for j in range(0, 50, 3):
            ref = _clip_area(_ccw_corners(a[i] * flip), _ccw_corners(b[j] * flip))
            assert ours[i, j] == pytest.approx(ref, abs=1e-4), (i, j)


def test_sensor_frame_boxes_keep_their_true_footprint():
    """Radar/lidar (x, y, z, l, w, h, yaw), yaw counter-clockwise, via bev_from_sensor_boxes."""
    # two 4 x 1 boxes heading along the diagonal y = x, the second 0.21 m off the first one's axis
    boxes = torch.tensor([[0.0, 0.0, 0.0, 4.0, 1.0, 1.5, math.pi / 4], [1.0, 1.3, 0.0, 4.0, 1.0, 1.5, math.pi / 4]])
    bev = bev_from_sensor_boxes(boxes)
    true = [_ccw_corners(b) for b in boxes[:, [0, 1, 3, 4, 6]].numpy()]
    ref = _clip_area(*true)
    assert ref > 1.5
    assert rotated_intersection_bev(bev[:1], bev[1:])[0, 0] == pytest.approx(ref, abs=1e-5)
    assert rotated_intersection_bev(bev[:1], bev[1:], robust=True)[0, 0] == pytest.approx(ref, abs=1e-4)
    # the yaw passed unchanged reflects each box about its own centre line: parallel, 1.6 m apart
    raw = boxes[:, [0, 1, 3, 4, 6]]
    assert rotated_intersection_bev(raw[:1], raw[1:])[0, 0] == 0.0


def test_collinear_edges_need_robust_mode():
    """Boxes sliding along one line share edge lines: exact KITTI undercounts, robust mode does not."""
    boxes = torch.tensor([[0.0, 0.0, 0.0, 4.0, 1.0, 1.5, math.pi / 4], [1.0, 1.0, 0.0, 4.0, 1.0, 1.5, math.pi / 4]])
    bev = bev_from_sensor_boxes(boxes)
    overlap = 4.0 - math.sqrt(2)  # 1 m wide, 4 - sqrt(2) m long
    assert rotated_intersection_bev(bev[:1], bev[1:], robust=True)[0, 0] == pytest.approx(overlap, abs=1e-4)
    assert rotated_intersection_bev(bev[:1], bev[1:])[0, 0] < overlap - 0.5  # KITTI's degeneracy


# ------------------------------------------------------------------------------------- plumbing


def test_chunking_and_prefilter_do_not_change_results():
    rng = np.random.default_rng(11)
    a, b = random_boxes(rng, 60, spread=30.0), random_boxes(rng, 70, spread=30.0)  # sparse scene
    full = iou(a, b)
    np.testing.assert_array_equal(iou(a, b, chunk_pairs=7), full)
    # aligned pairs over every (i, j) without the prefilter give the same numbers
    ia, jb = np.meshgrid(np.arange(60), np.arange(70), indexing="ij")
    aligned = rotated_intersection_bev_aligned(torch.from_numpy(a[ia.ravel()]), torch.from_numpy(b[jb.ravel()]))
    np.testing.assert_array_equal(aligned.to(torch.float32).numpy().reshape(60, 70), inter(a, b))


def test_empty_inputs_and_bad_shapes():
    assert iou(np.zeros((0, 5)), np.zeros((3, 5))).shape == (0, 3)
    assert iou(np.zeros((2, 5)), np.zeros((0, 5))).shape == (2, 0)
    with pytest.raises(ValueError, match=r"\(N, 5\)"):
        rotated_iou_bev(torch.zeros(3, 7), torch.zeros(3, 5))


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device")
def test_cuda_matches_cpu():
    rng = np.random.default_rng(5)
    a, b = torch.from_numpy(random_boxes(rng, 500)), torch.from_numpy(random_boxes(rng, 600))
    cpu = rotated_iou_bev(a, b)
    gpu = rotated_iou_bev(a.cuda(), b.cuda())
    assert gpu.device.type == "cuda"
    torch.testing.assert_close(gpu.cpu(), cpu, rtol=0, atol=2e-6)
