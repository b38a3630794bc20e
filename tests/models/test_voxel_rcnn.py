"""Voxel R-CNN (lerojd.models.voxel_rcnn): the voxel RoI pooling against slow loops, RoI grid points,
3D IoU, the proposal-target rules, the config, and the detector's interface (shapes, determinism, bf16).
Overfitting and the engine run: tests/models/test_voxel_rcnn_overfit.py, test_voxel_rcnn_train.py."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import torch

from lerojd.errors import ConfigError
from lerojd.kd.config import KDConfig
from lerojd.kd.distill import Distiller
from lerojd.kd.teacher import Teacher
from lerojd.models import build_detector, collate, load_model_config, model_config_from_dict
from lerojd.models.parts.box_coder import encode_boxes
from lerojd.models.parts.postprocess import rotated_nms
from lerojd.models.voxel_rcnn import VoxelRCNNConfig
from lerojd.models.voxel_rcnn.proposals import (
    bounded_rotated_nms,
    boxes_iou3d,
    canonical_targets,
    roi_targets,
    subsample,
)
from lerojd.models.voxel_rcnn.roi_head import decode_refined, local_anchors
from lerojd.ops.sparse_conv import linear_keys
from lerojd.ops.voxel_roi_pool import (
    NeighborVoxelPool,
    query_offsets,
    query_voxel_coords,
    roi_grid_points,
    voxel_centres,
    voxel_query,
)
from lerojd.runtime.threads import one_torch_thread
from tests.support.learnable import REPO

YAML = REPO / "config/models/voxel_rcnn.yaml"
RANGE = (0.0, -4.0, -2.0, 8.0, 4.0, 2.0)
VOXEL = (0.25, 0.25, 0.25)


@pytest.fixture(scope="module", autouse=True)
def one_thread():
    with one_torch_thread():
        yield


# --- voxel RoI pooling ---------------------------------------------------------------------------------------

def level_voxels(seed: int, stride: int):
    """Random active voxels of a level of `stride` over RANGE (2 samples), with their centres."""
    g = torch.Generator().manual_seed(seed)
    shape = tuple(int(round((RANGE[i + 3] - RANGE[i]) / VOXEL[i])) // stride for i in (2, 1, 0))
    coords = (torch.rand((2, *shape), generator=g) < 0.25).nonzero()
    coords = coords[torch.argsort(linear_keys(coords, shape))]
    return coords, shape, voxel_centres(coords, stride, VOXEL, RANGE)


def slow_voxel_query(query_xyz, query_coords, voxel_coords, voxel_xyz, shape, query_range, radius, nsample):
    """OpenPCDet's voxel_query kernel, one query at a time: walk the whole neighbourhood cube z, y, x."""
    where = {tuple(c): i for i, c in enumerate(voxel_coords.tolist())}
    idx = torch.zeros((len(query_xyz), nsample), dtype=torch.long)
    empty = torch.zeros(len(query_xyz), dtype=torch.bool)
    rz, ry, rx = query_range
    for q, (b, z, y, x) in enumerate(query_coords.tolist()):
        found = []
        for dz, dy, dx in itertools.product(range(-rz, rz + 1), range(-ry, ry + 1), range(-rx, rx + 1)):
            c = (b, z + dz, y + dy, x + dx)
            if not all(0 <= c[1 + a] < shape[a] for a in range(3)) or c not in where:
                continue
            i = where[c]
            if float(((voxel_xyz[i] - query_xyz[q]) ** 2).sum()) <= radius * radius and len(found) < nsample:
                found.append(i)
        if not found:
            empty[q] = True
        else:
            idx[q] = torch.tensor(found + [found[0]] * (nsample - len(found)))
    return idx, empty


@pytest.mark.parametrize("stride, query_range, radius, nsample", [(1, (1, 1, 1), 0.3, 4), (2, (2, 2, 2), 0.8, 16),
                                                                   (2, (2, 1, 3), 1.2, 5)])
def test_voxel_query_equals_the_kernel_loop(stride, query_range, radius, nsample):
    coords, shape, centres = level_voxels(stride, stride)
    g = torch.Generator().manual_seed(10 + stride)
    lo, hi = torch.tensor(RANGE[:3]) - 0.5, torch.tensor(RANGE[3:]) + 0.5  # some queries outside the grid
    qxyz = lo + torch.rand((300, 3), generator=g) * (hi - lo)
    qsample = torch.randint(0, 2, (300,), generator=g)
    qcoords = query_voxel_coords(qxyz, qsample, stride, VOXEL, RANGE)
    size = tuple(s * stride for s in VOXEL)
    offsets = query_offsets(query_range, radius, size)
    idx, empty = voxel_query(qxyz, qcoords, coords, centres, shape, query_range, offsets, radius, nsample)
    ref_idx, ref_empty = slow_voxel_query(qxyz, qcoords, coords, centres, shape, query_range, radius, nsample)
    assert torch.equal(empty, ref_empty) and 0 < int(empty.sum()) < 300
    assert torch.equal(idx, ref_idx)


def test_query_offsets_prune_only_unreachable_voxels():
    # radius 0.3 with 0.25 m voxels: offset 1 is reachable (gap 0.125 m), offset 2 is not (gap 0.375 m)
    kept = query_offsets((0, 0, 2), 0.3, (0.25, 0.25, 0.25))
    assert kept == [1, 2, 3]


def slow_pool(pool: NeighborVoxelPool, features, voxel_xyz, query_xyz, idx, empty):
    """The aggregation of one group, grid point by grid point (eval-mode BN = an affine map per channel)."""
    def bn(norm, v):
        return (v - norm.running_mean) / torch.sqrt(norm.running_var + norm.eps) * norm.weight + norm.bias

    out = []
    for q in range(len(query_xyz)):
        rows = idx[q].tolist()
        f = torch.stack([bn(pool.norm_in, pool.lin_in(features[r])) for r in rows])
        rel = torch.stack([voxel_xyz[r] - query_xyz[q] for r in rows])
        if empty[q]:
            f, rel = torch.zeros_like(f), torch.zeros_like(rel)
        h = torch.relu(f + torch.stack([bn(pool.norm_pos, pool.lin_pos(r)) for r in rel])).max(dim=0).values
        out.append(torch.relu(bn(pool.norm_out, pool.lin_out(h))))
    return torch.stack(out)


def test_pooling_equals_the_slow_reference():
    coords, shape, centres = level_voxels(3, 2)
    g = torch.Generator().manual_seed(4)
    features = torch.randn((coords.shape[0], 5), generator=g)
    pool = NeighborVoxelPool(5, (6, 7), (2, 2, 2), 0.9, 6)
    for norm in (pool.norm_in, pool.norm_pos, pool.norm_out):  # non-trivial running statistics
        norm.running_mean.uniform_(-0.5, 0.5, generator=g)
        norm.running_var.uniform_(0.5, 2.0, generator=g)
        norm.weight.data.uniform_(0.5, 1.5, generator=g)
        norm.bias.data.uniform_(-0.2, 0.2, generator=g)
    pool.eval()
    qxyz = torch.tensor(RANGE[:3]) + torch.rand((40, 3), generator=g) * torch.tensor([8.0, 8.0, 4.0])
    qxyz[-4:, 0] += 20.0  # far outside the grid: no neighbour
    qcoords = query_voxel_coords(qxyz, torch.randint(0, 2, (40,), generator=g), 2, VOXEL, RANGE)
    size = tuple(s * 2 for s in VOXEL)
    with torch.no_grad():
        out = pool(features, coords, centres, shape, size, qxyz, qcoords)
        idx, empty = voxel_query(qxyz, qcoords, coords, centres, shape, (2, 2, 2),
                                 query_offsets((2, 2, 2), 0.9, size), 0.9, 6)
        ref = slow_pool(pool, features, centres, qxyz, idx, empty)
    assert bool(empty.any()) and not bool(empty.all())
    torch.testing.assert_close(out, ref, atol=1e-5, rtol=1e-5)


def test_roi_grid_points_are_sub_voxel_centres_turned_with_the_box():
    roi = torch.tensor([[10.0, 2.0, -1.0, 4.0, 2.0, 1.0, math.pi / 2]])
    pts = roi_grid_points(roi, 2)[0]
    # local (i, j, k) -> ((i + 0.5) / 2 - 0.5) * (l, w, h); turned by +90 deg: (x, y) -> (-y, x)
    local = torch.tensor([[(i - 0.5) * 2.0, (j - 0.5) * 1.0, (k - 0.5) * 0.5]
                          for i in range(2) for j in range(2) for k in range(2)])
    expect = torch.stack([-local[:, 1], local[:, 0], local[:, 2]], dim=1) + roi[0, :3]
    torch.testing.assert_close(pts, expect, atol=1e-6, rtol=0)


# --- IoU, RoI sampling and targets ---------------------------------------------------------------------------

def test_iou3d_hand_cases():
    a = torch.tensor([[0.0, 0.0, 0.0, 4.0, 2.0, 2.0, 0.3]])
    b = torch.tensor([[0.0, 0.0, 0.0, 4.0, 2.0, 2.0, 0.3], [0.0, 0.0, 1.0, 4.0, 2.0, 2.0, 0.3],
                      [20.0, 0.0, 0.0, 4.0, 2.0, 2.0, 0.3], [0.0, 0.0, 0.0, 2.0, 4.0, 2.0, 0.3 + math.pi / 2]])
    np.testing.assert_allclose(boxes_iou3d(a, b)[0].numpy(), [1.0, 1.0 / 3.0, 0.0, 1.0], atol=1e-4)


def test_subsample_respects_the_bands_and_the_foreground_share():
    for n_hard, hard_taken in ((60, int(64 * 0.8)), (30, 30)):  # hard_bg_ratio of the background, if there
        iou = torch.cat([torch.full((100,), 0.8), torch.full((n_hard,), 0.3), torch.full((300,), 0.05)])
        rows = subsample(iou, 128, 0.5, 0.55, 0.75, 0.1, 0.8, torch.Generator().manual_seed(0))
        assert rows.numel() == 128
        fg, hard, easy = (iou[rows] >= 0.55), (iou[rows] == 0.3), (iou[rows] < 0.1)
        assert int(fg.sum()) == 64 and rows[:64].unique().numel() == 64  # foreground without replacement
        assert int(hard.sum()) == hard_taken and int(easy.sum()) == 64 - hard_taken
    only_fg = subsample(torch.full((5,), 0.9), 16, 0.5, 0.55, 0.75, 0.1, 0.8, torch.Generator().manual_seed(0))
    assert only_fg.numel() == 16 and set(only_fg.tolist()) <= set(range(5))


def test_roi_targets_and_the_canonical_frame():
    gt = torch.tensor([[[10.0, 1.0, -0.2, 3.9, 1.6, 1.5, 0.4, 1.0], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]]])
    rois = torch.tensor([[10.2, 1.1, -0.1, 4.0, 1.7, 1.4, 0.4 + math.pi - 0.1],  # flipped heading, near
                         [10.0, 1.0, -0.2, 3.9, 1.6, 1.5, 0.4], [30.0, 0.0, 0.0, 3.9, 1.6, 1.5, 0.0]])
    t = roi_targets(rois, torch.tensor([0, 0, 0]), torch.zeros(3, dtype=torch.long), gt, reg_fg_thresh=0.55,
                    cls_fg_thresh=0.75, cls_bg_thresh=0.25)
    assert t["reg_mask"].tolist() == [True, True, False] and t["cls"][1] == 1.0 and t["cls"][2] == 0.0
    assert 0.0 < t["iou"][0] < 1.0
    canon = canonical_targets(rois[:2], t["gt"][:2])
    assert abs(float(canon[0, 6]) - 0.1) < 1e-5 and abs(float(canon[1, 6])) < 1e-6  # folded, not turned by pi
    # decoding the encoded canonical target gives back the GT box (the heading up to a half-turn)
    back = decode_refined(encode_boxes(canon, local_anchors(rois[:2])), rois[:2])
    torch.testing.assert_close(back[:, :6], t["gt"][:2, :6], atol=1e-5, rtol=0)
    turn = torch.remainder(back[:, 6] - t["gt"][:2, 6], math.pi)
    assert bool(((turn < 1e-5) | (turn > math.pi - 1e-5)).all())


# --- config --------------------------------------------------------------------------------------------------

def test_paper_scale_is_the_supplementary_and_openpcdet_setup():
    cfg = load_model_config(YAML, "paper")
    assert isinstance(cfg, VoxelRCNNConfig) and cfg.voxel_size == (0.036, 0.032, 0.125)
    assert cfg.max_points_per_voxel == 32 and cfg.point_cloud_range == (0.0, -25.6, -3.0, 51.2, 25.6, 2.0)
    assert cfg.grid_size == (1422, 1600, 40) and cfg.sparse_shape == (41, 1600, 1422)
    assert cfg.level_shapes[4] == (5, 200, 178) and cfg.feature_map_size == (200, 178) and cfg.bev_channels == 256
    assert [g.level for g in cfg.roi_pool] == [3, 3, 4, 4] and cfg.roi_grid_size == 6
    assert model_config_from_dict(cfg.to_dict()) == cfg and cfg.to_dict()["detector"] == "voxel_rcnn"


@pytest.mark.parametrize("override, key", [({"voxel_sze": [1, 1, 1]}, "voxel_sze"),
                                           ({"voxel_size": [0.2, 0.2, 1.0]}, "voxel_size"),
                                           ({"roi_pool": [{"level": 5, "query_range": [1, 1, 1], "radius": 1.0,
                                                           "nsample": 4, "channels": [4, 4]}]}, "roi_pool[0]"),
                                           ({"layer_strides": [2, 2]}, "upsample_strides")])
def test_bad_config_values_name_the_key(override, key):
    d = {**load_model_config(YAML, "small").to_dict(), **override}
    with pytest.raises(ConfigError, match=key.replace("[", r"\[").replace("]", r"\]")):
        model_config_from_dict(d)


# --- the detector --------------------------------------------------------------------------------------------

def tiny_batch(n_frames: int = 2, seed: int = 0) -> dict:
    """Frames of random points around a few boxes, the common point layout (radar flag on a tenth)."""
    rng = np.random.default_rng(seed)
    samples = []
    for f in range(n_frames):
        boxes = np.array([[12.0 + f, 3.0, -0.05, 3.9, 1.6, 1.5, 0.2], [20.0, -4.0, 0.0, 0.8, 0.6, 1.7, 1.0],
                          [8.0, -9.0, 0.0, 1.8, 0.6, 1.7, -2.0]], np.float32)
        pts = []
        for b in boxes:
            local = rng.uniform(-0.5, 0.5, (300, 3)) * b[3:6]
            c, s = np.cos(b[6]), np.sin(b[6])
            pts.append(local @ np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]]) + b[:3])
        xyz = np.concatenate(pts + [rng.uniform([0, -25, -0.9], [50, 25, -0.7], (2000, 3))])
        p = np.zeros((len(xyz), 9), np.float32)
        p[:, :3], p[:, 7], p[::10, 8] = xyz, 0.5, 1.0
        samples.append({"points": p, "gt_boxes": boxes, "gt_labels": np.array([0, 1, 2]), "frame": str(f)})
    return collate(samples)


def small_model(seed: int = 0, precision: str = "fp32"):
    torch.manual_seed(seed)
    model = build_detector(load_model_config(YAML, "small"))
    model.precision = precision
    return model


def test_forward_loss_decode_interface():
    model, batch = small_model(), tiny_batch()
    cfg = model.cfg
    preds = model.train()(batch)
    h, w = cfg.feature_map_size
    assert preds["bev_features"].shape == (2, sum(cfg.num_upsample_filters), h, w)
    assert preds["cls"].shape == (2, h, w, cfg.anchors_per_location * cfg.num_classes)
    assert preds["rois"].shape == (2 * cfg.roi_per_image, 7) and preds["rcnn_reg"].shape == (2 * cfg.roi_per_image, 7)
    loss, parts = model.loss(preds, batch)
    assert torch.isfinite(loss) and set(parts) == {"cls", "loc", "dir", "rcnn_cls", "rcnn_reg", "rcnn_corner"}
    loss.backward()
    assert all(p.grad is not None for p in model.parameters() if p.requires_grad)  # both stages learn
    model.eval()
    with torch.no_grad():
        dets = model.decode(model(batch))
    assert len(dets) == 2 and all(d["boxes"].shape[1] == 7 and d["labels"].dtype == torch.long for d in dets)
    with pytest.raises(ValueError, match="gt_boxes"):
        model.train()({"points": batch["points"], "frames": batch["frames"]})


def two_steps(precision: str = "fp32"):
    model, batch = small_model(seed=3, precision=precision), tiny_batch(seed=1)
    opt = torch.optim.AdamW(model.parameters(), lr=1e-3)
    model.train()
    losses = []
    for _ in range(2):
        torch.manual_seed(7)  # the RoI sampling and dropout draw from torch's generator
        loss, _ = model.loss(model(batch), batch)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    return losses, model.state_dict()


def test_same_seed_same_losses_and_weights():
    (la, wa), (lb, wb) = two_steps(), two_steps()
    assert la == lb
    assert all(torch.equal(wa[k], wb[k]) for k in wa)


def test_bf16_runs_and_keeps_float32_outputs():
    losses, _ = two_steps("bf16")
    assert all(math.isfinite(v) for v in losses)
    model = small_model(precision="bf16").train()
    preds = model(tiny_batch())
    assert preds["bev_features"].dtype == torch.bfloat16
    assert all(preds[k].dtype == torch.float32 for k in ("cls", "box", "dir", "rcnn_cls", "rcnn_reg"))


@pytest.mark.parametrize("n, thresh", [(300, 0.8), (300, 0.1), (400, 0.01)])
def test_bounded_nms_keeps_what_rotated_nms_keeps(n, thresh):
    g = torch.Generator().manual_seed(n)
    centres = torch.rand(6, 2, generator=g) * 20  # clusters of overlapping boxes, as around objects
    xy = centres[torch.randint(0, 6, (n,), generator=g)] + torch.randn(n, 2, generator=g) * 0.3
    size = torch.tensor([3.9, 1.6, 1.5]) * (1 + 0.05 * torch.randn(n, 3, generator=g))
    boxes = torch.cat([xy, torch.zeros(n, 1), size, torch.randn(n, 1, generator=g)], dim=1)
    scores = torch.rand(n, generator=g)
    scores[:20] = scores[20:40]  # ties
    assert torch.equal(bounded_rotated_nms(boxes, scores, thresh, 100), rotated_nms(boxes, scores, thresh, 100))


@pytest.mark.parametrize("variant", ["init", "feature"])
def test_kd_variants_of_the_study_train_both_stages(variant):
    """lerojd.kd's "init" and "feature" students: the detection loss includes the RoI head's terms, and
    feature-KD distils the BEV features through the adapter."""
    cfg = load_model_config(YAML, "small")
    torch.manual_seed(0)
    teacher = Teacher(build_detector(cfg))
    student = build_detector(cfg).train()
    batch = tiny_batch()
    batch["teacher_points"] = batch["points"]
    distiller = Distiller(KDConfig(variant=variant), cfg, teacher)
    loss, parts = distiller.loss(student, batch)
    assert {"rcnn_cls", "rcnn_reg", "rcnn_corner"} <= set(parts) and math.isfinite(float(loss.detach()))
    loss.backward()
    assert student.roi_head.cls_out.weight.grad is not None
    if variant == "feature":
        assert parts["feat"] > 0 and distiller.adapter[0].weight.grad is not None


# --- voxels and height compression by hand -------------------------------------------------------------------

def test_voxels_are_sample_z_y_x_with_the_mean_of_their_points():
    from lerojd.models.voxel_rcnn.backbone3d import voxelize

    # RANGE and VOXEL: 32 x 32 x 16 voxels of 0.25 m; column 0 of a point is its sample
    pts = torch.zeros((4, 10))
    pts[:, 1:4] = torch.tensor([[1.1, -3.9, -1.9], [1.2, -3.8, -1.8], [6.3, 2.6, 0.6], [0.1, 0.1, 1.9]])
    pts[:, 4] = torch.tensor([1.0, 3.0, 5.0, 7.0])  # rcs
    pts[3, 0] = 1  # the last point in sample 1
    feats, coords = voxelize(pts, RANGE, VOXEL, max_points=4, max_voxels=100, radar_priority=True, columns=(0, 3))
    # x index floor((x - 0) / 0.25), y floor((y + 4) / 0.25), z floor((z + 2) / 0.25)
    assert coords.tolist() == [[0, 0, 0, 4], [0, 10, 26, 25], [1, 15, 16, 0]]
    torch.testing.assert_close(feats, torch.tensor([[1.15, 2.0], [6.3, 5.0], [0.1, 7.0]]))


def test_height_compression_stacks_z_into_channel_c_times_depth_plus_z():
    from lerojd.models.voxel_rcnn.backbone3d import height_compression
    from lerojd.ops.sparse_conv import SparseVolume

    coords = torch.tensor([[0, 0, 1, 2], [0, 1, 1, 2], [1, 1, 0, 0]])
    feats = torch.tensor([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])  # C = 2 channels, D = 2 layers
    bev = height_compression(SparseVolume(feats, coords, (2, 3, 4), 2))
    assert bev.shape == (2, 4, 3, 4)
    assert bev[0, :, 1, 2].tolist() == [1.0, 3.0, 2.0, 4.0]  # channel c * D + z
    assert bev[1, :, 0, 0].tolist() == [0.0, 5.0, 0.0, 6.0]
    assert float(bev.abs().sum()) == 21.0


# --- the second stage's rules by hand ------------------------------------------------------------------------

def test_foreground_rois_start_at_the_regression_threshold():
    # OpenPCDet's ProposalTargetLayer: foreground is IoU >= min(reg_fg 0.55, cls_fg 0.75), so 0.6 is foreground
    iou = torch.cat([torch.full((10,), 0.6), torch.full((100,), 0.05)])
    rows = subsample(iou, 16, 0.5, 0.55, 0.75, 0.1, 0.8, torch.Generator().manual_seed(0))
    assert int((iou[rows] == 0.6).sum()) == 8 and rows[:8].unique().numel() == 8


def test_the_corner_loss_takes_the_nearer_of_a_box_and_its_half_turn():
    from lerojd.models.voxel_rcnn.proposals import corner_loss

    gt = torch.tensor([[10.0, 2.0, -0.5, 4.0, 2.0, 1.5, 0.3], [10.0, 2.0, -0.5, 4.0, 2.0, 1.5, 0.3]])
    pred = gt.clone()
    pred[0, 6] += math.pi  # the same box heading the other way: no corner error
    pred[1, 0] += 0.5  # moved 0.5 m along x: every corner 0.5 m off, smooth-L1 0.5 * 0.5^2
    torch.testing.assert_close(corner_loss(pred, gt), torch.tensor([0.0, 0.125]), atol=1e-5, rtol=0)


def test_a_roi_on_its_ground_truth_has_zero_residuals_and_losses():
    from lerojd.models.voxel_rcnn.roi_head import rcnn_loss

    cfg = load_model_config(YAML, "small")
    rois = torch.tensor([[10.0, 2.0, -0.5, 4.0, 2.0, 1.5, 0.7], [20.0, -3.0, -0.4, 0.8, 0.6, 1.7, -2.0],
                         [30.0, 5.0, -0.5, 1.8, 0.6, 1.7, 1.0], [40.0, 0.0, -0.5, 4.0, 2.0, 1.5, 0.0]])
    gt = torch.zeros((1, 4, 8))
    gt[0, :3, :7], gt[0, :3, 7] = rois[:3], torch.tensor([1.0, 2.0, 3.0])
    gt[0, 1, 0] += 0.1  # the pedestrian's RoI is 0.1 m off: IoU 0.75 / 0.85 (> 0.55, regressed)
    targets = roi_targets(rois, torch.tensor([0, 1, 2, 0]), torch.zeros(4, dtype=torch.long), gt,
                          reg_fg_thresh=0.55, cls_fg_thresh=0.75, cls_bg_thresh=0.25)
    assert targets["reg_mask"].tolist() == [True, True, True, False]
    residual = encode_boxes(targets["gt_canonical"], local_anchors(rois))
    torch.testing.assert_close(residual[[0, 2]], torch.zeros(2, 7), atol=1e-5, rtol=0)
    # its offset (0.1, 0) turned by -yaw = +2.0 rad into the RoI's frame, over the RoI's BEV diagonal 1.0
    torch.testing.assert_close(residual[1], torch.tensor([0.1 / math.hypot(0.8, 0.6) * math.cos(2.0),
                                                          0.1 / math.hypot(0.8, 0.6) * math.sin(2.0), 0, 0, 0, 0, 0]),
                               atol=1e-5, rtol=0)
    weights = torch.ones(7)
    loss = rcnn_loss(torch.zeros(4), residual, rois, targets, cfg, weights)
    assert float(loss["rcnn_reg"]) == pytest.approx(0.0, abs=1e-9) and float(loss["rcnn_corner"]) < 1e-9
    off = residual.clone()
    off[:, 0] += 1.0  # every residual 1 off in x: smooth-L1 1 - 0.5 / 9 on each of the 3 regressed RoIs
    expected = 3 * (1.0 - 0.5 * cfg.smooth_l1_beta) / 3 * cfg.rcnn_reg_weight
    assert float(rcnn_loss(torch.zeros(4), off, rois, targets, cfg, weights)["rcnn_reg"]) == pytest.approx(expected)


def test_bounded_nms_suppresses_cars_end_to_end():
    # two cars 2.5 m apart along their length: IoU 1.4 * 1.6 / (2 * 6.24 - 2.24) = 0.22 > 0.1
    boxes = torch.tensor([[0.0, 0.0, 0.0, 3.9, 1.6, 1.5, 0.0], [2.5, 0.0, 0.0, 3.9, 1.6, 1.5, 0.0],
                          [0.0, 2.5, 0.0, 3.9, 1.6, 1.5, math.pi / 2], [0.0, 5.0, 0.0, 3.9, 1.6, 1.5, math.pi / 2]])
    scores = torch.tensor([0.9, 0.8, 0.7, 0.6])
    assert rotated_nms(boxes, scores, 0.1).tolist() == [0, 2]
    assert bounded_rotated_nms(boxes, scores, 0.1, 10).tolist() == [0, 2]


def test_decoding_keeps_each_frames_refined_boxes_in_that_frame():
    model = small_model().eval()
    rois = torch.tensor([[10.0, 2.0, -0.5, 3.9, 1.6, 1.5, 0.3], [20.0, -5.0, -0.5, 0.8, 0.6, 1.7, 1.0],
                         [30.0, 4.0, -0.5, 1.8, 0.6, 1.7, -1.0]])
    preds = {"cls": torch.zeros(2, 1, 1, 1), "rois": rois, "roi_batch": torch.tensor([0, 1, 1]),
             "roi_labels": torch.tensor([0, 1, 2]), "rcnn_cls": torch.tensor([2.0, 1.0, 0.5]),
             "rcnn_reg": torch.zeros(3, 7)}
    dets = model.decode(preds)  # zero residuals: the refined boxes are the RoIs
    torch.testing.assert_close(dets[0]["boxes"], rois[:1])
    torch.testing.assert_close(dets[1]["boxes"], rois[1:])
    assert dets[1]["labels"].tolist() == [1, 2]
    torch.testing.assert_close(dets[1]["scores"], torch.sigmoid(torch.tensor([1.0, 0.5])))


def test_evaluation_keeps_the_eval_proposal_and_voxel_limits():
    import dataclasses

    torch.manual_seed(0)
    cfg = dataclasses.replace(load_model_config(YAML, "small"), proposal_post_eval=3, proposal_pre_eval=64)
    model = build_detector(cfg)
    batch = tiny_batch()
    with torch.no_grad():
        preds = model.eval()(batch)
    assert torch.bincount(preds["roi_batch"]).tolist() == [3, 3]
    model.vfe.max_voxels_train, model.vfe.max_voxels_eval = 50, 70
    assert model.train().vfe(batch["points"])[0].shape[0] == 100  # 50 per frame
    assert model.eval().vfe(batch["points"])[0].shape[0] == 140


def test_the_roi_heads_losses_follow_the_kd_lambdas():
    model, batch = small_model(), tiny_batch()
    torch.manual_seed(0)
    preds = model.train()(batch)
    # RoIs on the ground truth, 0.2 m off, with residuals 0.1 off: every RoI term is non-zero
    gt = batch["gt_boxes"][batch["gt_boxes"][..., 7] > 0]
    preds["rois"] = gt[:, :7] + torch.tensor([0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    preds["roi_batch"] = torch.arange(2).repeat_interleave(3)
    preds["roi_labels"] = gt[:, 7].long() - 1
    preds["rcnn_cls"], preds["rcnn_reg"] = torch.zeros(6), torch.full((6, 7), 0.1)
    _, ones = model.weighted_loss(preds, batch["gt_boxes"], 1.0, 1.0)
    assert all(float(ones[k].detach()) > 0 for k in ("rcnn_cls", "rcnn_reg", "rcnn_corner"))
    _, scaled = model.weighted_loss(preds, batch["gt_boxes"], 0.5, 3.0)
    for key, factor in (("cls", 0.5), ("rcnn_cls", 0.5), ("loc", 3.0), ("dir", 3.0), ("rcnn_reg", 3.0),
                        ("rcnn_corner", 3.0)):
        assert float(scaled[key].detach()) == pytest.approx(factor * float(ones[key].detach()), rel=1e-5), key


def test_a_score_target_band_must_rise():
    d = {**load_model_config(YAML, "small").to_dict(), "cls_bg_thresh": 0.8}
    with pytest.raises(ConfigError, match="cls_bg_thresh < cls_fg_thresh"):
        model_config_from_dict(d)
