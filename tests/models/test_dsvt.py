"""DSVT-P's algorithms against slow references and their defining properties (docs/dsvt.md).

The set partition is checked against a loop over windows that applies DSVT's Eq. 3 directly, and for the
properties it must have: every pillar is in exactly one set of each partition as a *non-padding* member
(padding slots repeat the previous slot's pillar and are masked), sets have equal size, a set never
crosses a window, and the shifted hybrid partition differs from the plain one. The VFE, the gaussian
targets, the IoU terms and the decoding are compared with loops or hand-computed values; the detector is
checked for the engine's interface, determinism, bf16 and its downsampling stage.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import torch

from lerojd.errors import ConfigError
from lerojd.models import build_detector, collate, load_model_config, model_config_from_dict
from lerojd.models.dsvt import DSVTConfig
from lerojd.models.dsvt.center_head import (
    axis_aligned_diou,
    boxes_at_cells,
    decode_center,
    focal_heatmap_loss,
    paired_iou_3d,
)
from lerojd.models.dsvt.center_targets import center_targets, gaussian_radius
from lerojd.models.dsvt.sets import X_MAJOR, Y_MAJOR, pooling_index, set_partition, window_partition
from lerojd.models.dsvt.vfe import DynamicPillarVFE, dynamic_pillars
from lerojd.runtime.threads import one_torch_thread

REPO = Path(__file__).resolve().parents[2]
YAML = REPO / "config/models/dsvt_p.yaml"


@pytest.fixture(autouse=True)
def one_thread():
    with one_torch_thread():
        yield


def random_pillars(seed: int, grid=(50, 40), samples=2) -> torch.Tensor:
    """(N, 3) distinct (sample, iy, ix): a dense block (full windows) plus scattered pillars (sparse ones)."""
    rng = np.random.default_rng(seed)
    rows = set()
    for b in range(samples):
        for y in range(3, 19):
            for x in range(5, 25):
                rows.add((b, y, x))
        for _ in range(150):
            rows.add((b, int(rng.integers(grid[1])), int(rng.integers(grid[0]))))
    rows = sorted(rows)
    return torch.tensor([rows[i] for i in rng.permutation(len(rows))], dtype=torch.long)


def reference_sets(coords: torch.Tensor, window, shift, set_size) -> dict[int, list[list[int]]]:
    """DSVT's Eq. 3 with loops: per window (sample, x-window, y-window in that order), pillars sorted by the
    order's key, slot j of k = ceil(n / T) T slots takes rank floor(j n / k)."""
    (wx, wy), (sx, sy) = window, shift
    windows: dict[tuple, list[int]] = {}
    for i, (b, y, x) in enumerate(coords.tolist()):
        windows.setdefault((b, (x + sx) // wx, (y + sy) // wy), []).append(i)
    out = {Y_MAJOR: [], X_MAJOR: []}
    for key in sorted(windows):
        members = windows[key]
        for order in (Y_MAJOR, X_MAJOR):
            def local(i, order=order):
                _, y, x = coords[i].tolist()
                lx, ly = (x + sx) % wx, (y + sy) % wy
                return (ly, lx) if order == Y_MAJOR else (lx, ly)
            ranked = sorted(members, key=local)
            n = len(ranked)
            k = math.ceil(n / set_size) * set_size
            slots = [ranked[j * n // k] for j in range(k)]
            out[order] += [slots[s:s + set_size] for s in range(0, k, set_size)]
    return out


@pytest.mark.parametrize("window,shift,set_size", [((12, 12), (0, 0), 36), ((24, 24), (6, 6), 36),
                                                    ((6, 4), (3, 1), 5), ((12, 12), (0, 0), 1)])
def test_set_partition_is_dsvts_equation_3(window, shift, set_size):
    coords = random_pillars(0)
    sets = set_partition(window_partition(coords, (50, 40), window, shift), window, set_size)
    ref = reference_sets(coords, window, shift, set_size)
    for order in (Y_MAJOR, X_MAJOR):
        assert sets.indices[order].tolist() == ref[order]


@pytest.mark.parametrize("window,shift,set_size", [((12, 12), (0, 0), 36), ((24, 24), (6, 6), 36),
                                                    ((5, 7), (2, 3), 8)])
def test_every_pillar_is_in_exactly_one_set_of_its_window(window, shift, set_size):
    coords = random_pillars(1)
    n = len(coords)
    win = window_partition(coords, (50, 40), window, shift)
    sets = set_partition(win, window, set_size)
    s, t = sets.indices.shape[1:]
    assert t == set_size  # equal-size sets
    for order in (Y_MAJOR, X_MAJOR):
        idx, pad = sets.indices[order], sets.padding[order]
        # exactly one non-padding slot per pillar, and slot_of_pillar points at it
        assert torch.bincount(idx[~pad], minlength=n).tolist() == [1] * n
        assert (idx.reshape(-1)[sets.slot_of_pillar[order]] == torch.arange(n)).all()
        assert not pad.reshape(-1)[sets.slot_of_pillar[order]].any()
        # a padding slot repeats its predecessor; a set's first slot is real
        assert not pad[:, 0].any()
        assert (idx[:, 1:][pad[:, 1:]] == idx[:, :-1][pad[:, 1:]]).all()
        # windows respected: one window per set
        wid = win.window[idx]
        assert (wid == wid[:, :1]).all()
    # both orders have the same sets per window: ceil(n_w / T)
    counts = torch.unique(win.window, return_counts=True)[1]
    assert s == int(((counts + set_size - 1) // set_size).sum())


def test_window_partition_matches_a_loop_and_local_positions_are_inside():
    coords = random_pillars(2)
    win = window_partition(coords, (50, 40), (12, 8), (6, 3))
    key = [(b, (x + 6) // 12, (y + 3) // 8) for b, y, x in coords.tolist()]
    same = torch.tensor([[a == b for b in key] for a in key])
    assert ((win.window[:, None] == win.window[None, :]) == same).all()
    assert win.local[:, 0].tolist() == [(x + 6) % 12 for _, _, x in coords.tolist()]
    assert win.local[:, 1].tolist() == [(y + 3) % 8 for _, y, _ in coords.tolist()]


def test_the_shifted_hybrid_partition_differs_from_the_plain_one():
    cfg = load_model_config(YAML, "paper")
    coords = random_pillars(3, grid=(252, 252))
    (wx, wy, _), (hx, hy, _) = cfg.window_shape[0], cfg.hybrid_factor
    w0, w1 = (wx, wy), (wx * hx, wy * hy)  # the plain and the hybrid windows
    assert (w0, w1) == ((12, 12), (24, 24))
    plain = window_partition(coords, (252, 252), w0, tuple(cfg.shifts[0][0][:2]))
    shifted = window_partition(coords, (252, 252), w1, tuple(cfg.shifts[0][1][:2]))
    together_plain = plain.window[:, None] == plain.window[None, :]
    together_shifted = shifted.window[:, None] == shifted.window[None, :]
    # some pillars share a window in one partition and not in the other, both ways round
    assert (together_plain & ~together_shifted).any() and (together_shifted & ~together_plain).any()
    a = set_partition(plain, w0, 36)
    b = set_partition(shifted, w1, 36)
    assert a.indices.shape != b.indices.shape or not torch.equal(a.indices, b.indices)


def test_pooling_index_groups_pillars_by_coarse_cell():
    coords = random_pillars(4)
    pool = pooling_index(coords, (50, 40), (2, 2))
    coarse = torch.stack([coords[:, 0], coords[:, 1] // 2, coords[:, 2] // 2], dim=1)
    assert torch.equal(pool.coords[pool.target], coarse)
    assert torch.equal(pool.coords, torch.unique(coarse, dim=0))  # (sample, iy, ix) order
    assert pool.position.tolist() == [(x % 2) * 2 + y % 2 for _, y, x in coords.tolist()]
    pairs = pool.target * 4 + pool.position
    assert len(torch.unique(pairs)) == len(coords)  # one fine pillar per coarse cell position


def test_dynamic_vfe_matches_a_per_pillar_loop():
    rng = np.random.default_rng(0)
    n = 400
    pts = np.zeros((n, 10), np.float32)
    pts[:, 0] = rng.integers(0, 2, n)
    pts[:, 1:3] = rng.uniform([0, -2], [4, 2], (n, 2))  # 0.8 m pillars: a 5 x 5 grid
    pts[:, 3] = rng.uniform(-3.5, 2.5, n)  # some outside z
    pts[:, 4], pts[:, 8], pts[:, 9] = rng.normal(size=n), rng.uniform(size=n), rng.integers(0, 2, n)
    rng_, size = (0.0, -2.0, -3.0, 4.0, 2.0, 2.0), (0.8, 0.8, 5.0)
    torch.manual_seed(0)
    vfe = DynamicPillarVFE((0, 1, 2, 3, 7), (8, 6), rng_, size, 1e-3, 0.01).train()
    points = torch.from_numpy(pts)
    out, coords = vfe(points)
    pillars = dynamic_pillars(points, rng_, size)
    inside = (pts[:, 3] >= -3.0) & (pts[:, 3] < 2.0)
    assert int(pillars.counts.sum()) == int(inside.sum())
    # loop reference: group, decorate, PFN with batch statistics over all points
    groups: dict[tuple, list[int]] = {}
    cell = np.floor((pts[:, 1:3] - np.float32([0.0, -2.0])) / np.float32(0.8)).astype(int)  # float32, as the VFE
    for i in np.nonzero(inside)[0]:
        groups.setdefault((int(pts[i, 0]), cell[i, 1], cell[i, 0]), []).append(i)
    keys = sorted(groups)
    assert coords.tolist() == [list(k) for k in keys]
    rows, owner = [], []
    for p, (b, iy, ix) in enumerate(keys):
        for i in groups[(b, iy, ix)]:
            xyz = pts[i, 1:4].astype(np.float64)
            mean = pts[groups[(b, iy, ix)], 1:4].astype(np.float64).mean(0)
            centre = np.array([ix * 0.8 + 0.4, iy * 0.8 + 0.4 - 2.0, -0.5])
            rows.append(np.r_[pts[i, [1, 2, 3, 4, 8]], xyz - mean, xyz - centre])
            owner.append(p)
    x, owner = torch.tensor(np.array(rows), dtype=torch.float32), np.array(owner)

    def layer(x, mod, last):
        y = x @ mod.linear.weight.T
        y = (y - y.mean(0)) / torch.sqrt(y.var(0, unbiased=False) + 1e-3) * mod.norm.weight + mod.norm.bias
        y = torch.relu(y)
        mx = torch.stack([y[owner == p].max(0).values for p in range(len(keys))])
        return mx if last else torch.cat([y, mx[owner]], dim=1)

    with torch.no_grad():
        ref = layer(layer(x, vfe.layers[0], False), vfe.layers[1], True)
    torch.testing.assert_close(out.detach(), ref, atol=1e-4, rtol=1e-4)


def test_the_point_cap_keeps_radar_points_first():
    pts = torch.zeros((6, 10))
    pts[:, 1], pts[:, 3] = 0.1, 0.0  # one pillar
    pts[:, 9] = torch.tensor([0, 0, 1, 0, 1, 0], dtype=torch.float32)  # is_radar
    pts[:, 8] = torch.arange(6, dtype=torch.float32)  # intensity = input position
    p = dynamic_pillars(pts, (0.0, -1.0, -1.0, 1.0, 1.0, 1.0), (1.0, 1.0, 2.0), max_points=3)
    assert p.counts.tolist() == [3] and p.features[:, 7].tolist() == [2.0, 4.0, 0.0]


def draw_reference(h, w, cx, cy, radius):
    """OpenPCDet's draw_gaussian_to_heatmap on one object, in numpy: a (2r+1)^2 gaussian, sigma (2r+1)/6,
    centred on the integer cell and clipped at the borders."""
    heat = np.zeros((h, w))
    d = 2 * radius + 1
    m = (d - 1) / 2
    yy, xx = np.ogrid[-m:m + 1, -m:m + 1]
    g = np.exp(-(xx * xx + yy * yy) / (2 * (d / 6) ** 2))
    g[g < np.finfo(g.dtype).eps * g.max()] = 0
    x, y = int(cx), int(cy)
    left, right, top, bottom = min(x, radius), min(w - x, radius + 1), min(y, radius), min(h - y, radius + 1)
    heat[y - top:y + bottom, x - left:x + right] = g[radius - top:radius + bottom, radius - left:radius + right]
    return heat.astype(np.float32)


def test_gaussian_targets_match_centerpoints_drawing_and_codes_decode_back():
    rng = np.random.default_rng(0)
    h, w, pc, cell = 20, 30, (0.0, -4.0, -3.0, 12.0, 4.0, 2.0), (0.4, 0.4, 5.0)
    boxes = np.zeros((2, 5, 8), np.float32)
    for b in range(2):
        for k in range(4 if b == 0 else 2):
            boxes[b, k] = [rng.uniform(0, 12), rng.uniform(-4, 4), rng.uniform(-1, 0), rng.uniform(0.5, 4),
                           rng.uniform(0.5, 2), 1.6, rng.uniform(-3, 3), 1 + k % 3]
    boxes[0, 0, :2] = [0.05, -3.99]  # at a corner: clipped gaussian
    t = center_targets(torch.from_numpy(boxes), 3, (h, w), pc, cell, 1, 500, 0.1, 2)
    assert t.mask.sum(1).tolist() == [4, 2]
    for b in range(2):
        ref = np.zeros((3, h, w), np.float32)
        for k in range(int(t.mask[b].sum())):
            x, y, l, wd = boxes[b, k, 0] / 0.4, (boxes[b, k, 1] + 4) / 0.4, boxes[b, k, 3] / 0.4, boxes[b, k, 4] / 0.4
            r = max(2, int(gaussian_radius(torch.tensor(l), torch.tensor(wd), 0.1)))
            c = int(boxes[b, k, 7]) - 1
            ref[c] = np.maximum(ref[c], draw_reference(h, w, min(x, w - 0.5), min(y, h - 0.5), r))
            assert t.heatmap[b, c].reshape(-1)[t.index[b, k]] == 1.0  # the object's own cell is a peak
        np.testing.assert_allclose(t.heatmap[b].numpy(), ref, atol=1e-6)
    decoded = boxes_at_cells(t.codes[t.mask], t.index[t.mask], w, pc, (0.4, 0.4))
    torch.testing.assert_close(decoded, t.boxes[t.mask], atol=1e-4, rtol=1e-5)


def test_gaussian_radius_is_the_smallest_cornernet_root():
    # a 10 x 4 cell box at min_overlap 0.1: the three roots of OpenPCDet's formula, by hand
    h, w, o = 10.0, 4.0, 0.1
    r1 = (h + w + math.sqrt((h + w) ** 2 - 4 * w * h * (1 - o) / (1 + o))) / 2
    r2 = (2 * (h + w) + math.sqrt(4 * (h + w) ** 2 - 16 * (1 - o) * w * h)) / 2
    r3 = (-2 * o * (h + w) + math.sqrt(4 * o * o * (h + w) ** 2 - 16 * o * (o - 1) * w * h)) / 2
    assert float(gaussian_radius(torch.tensor(h), torch.tensor(w), o)) == pytest.approx(min(r1, r2, r3), rel=1e-6)


def test_focal_heatmap_loss_matches_the_formula():
    logits = torch.tensor([[[[2.0, -1.0], [0.5, -3.0]]]])
    target = torch.tensor([[[[1.0, 0.5], [0.0, 1.0]]]])
    p = torch.sigmoid(logits).clamp(1e-4, 1 - 1e-4)
    pos = -(torch.log(p) * (1 - p) ** 2)[target == 1].sum()
    neg = -(torch.log(1 - p) * p ** 2 * (1 - target) ** 4)[target < 1].sum()
    assert float(focal_heatmap_loss(logits, target)) == pytest.approx(float((pos + neg) / 2), rel=1e-6)


def test_iou_terms_on_hand_cases():
    a = torch.tensor([[1.0, 2.0, 0.0, 4.0, 2.0, 2.0, 0.3]])
    assert float(paired_iou_3d(a, a)) == pytest.approx(1.0, abs=1e-5)
    b = a.clone()
    b[0, 2] = 1.0  # half the height overlaps: 1/3
    assert float(paired_iou_3d(a, b)) == pytest.approx(1 / 3, abs=1e-5)
    c = torch.tensor([[0.0, 0.0, 0.0, 2.0, 2.0, 2.0, 0.0]])
    d = torch.tensor([[1.0, 0.0, 0.0, 2.0, 2.0, 2.0, 0.0]])
    assert float(paired_iou_3d(c, d)) == pytest.approx(1 / 3, abs=1e-5)
    # DIoU: IoU 1/3 minus centre distance^2 (1) over the enclosing diagonal^2 (3^2 + 2^2 + 2^2)
    assert float(axis_aligned_diou(c, d)) == pytest.approx(1 / 3 - 1 / 17, abs=1e-6)
    assert float(axis_aligned_diou(a, a)) == pytest.approx(1.0, abs=1e-6)


def test_decoding_recovers_peaks_rectifies_scores_and_suppresses_overlaps():
    h, w = 16, 20
    pc, cell = (0.0, -3.2, -3.0, 8.0, 3.2, 2.0), (0.4, 0.4)
    preds = {"hm": torch.full((1, 3, h, w), -9.0), "center": torch.zeros(1, 2, h, w),
             "center_z": torch.full((1, 1, h, w), -0.5), "dim": torch.zeros(1, 3, h, w),
             "rot": torch.zeros(1, 2, h, w), "iou": torch.full((1, 1, h, w), 1.0)}
    preds["rot"][:, 0] = 1.0
    preds["hm"][0, 1, 5, 7] = 2.0  # a pedestrian at cell (x 7, y 5)
    preds["center"][0, :, 5, 7] = torch.tensor([0.25, 0.5])
    preds["dim"][0, :, 5, 7] = torch.log(torch.tensor([0.8, 0.6, 1.7]))
    preds["iou"][0, 0, 5, 7] = 0.0  # predicted IoU 0.5
    preds["hm"][0, 0, 10, 3] = 1.0  # a car ...
    preds["hm"][0, 0, 10, 4] = 0.5  # ... and a weaker duplicate next to it, suppressed by NMS
    preds["dim"][0, :, 10, 3:5] = torch.log(torch.tensor([3.9, 1.6, 1.5]))[:, None]
    out = decode_center(preds, point_cloud_range=pc, cell=cell, max_objects=10, score_thresh=0.1,
                        post_center_limit_range=(-80, -80, -10, 80, 80, 10), iou_rectifier=torch.tensor([0.5] * 3),
                        nms_thresh=0.01, nms_pre_max=100, nms_post_max=10)[0]
    assert out["labels"].tolist() == [0, 1]
    torch.testing.assert_close(out["boxes"][1], torch.tensor([7.25 * 0.4, 5.5 * 0.4 - 3.2, -0.5, 0.8, 0.6, 1.7, 0.0]))
    s = torch.sigmoid(torch.tensor(2.0))
    assert float(out["scores"][1]) == pytest.approx(float(s ** 0.5 * 0.5 ** 0.5), rel=1e-5)
    assert float(out["scores"][0]) == pytest.approx(float(torch.sigmoid(torch.tensor(1.0)) ** 0.5), rel=1e-5)


def test_paper_scale_is_the_papers_table():
    cfg = load_model_config(YAML, "paper")
    assert cfg.grid_size == (252, 252, 1) and cfg.pillar_size[0] == pytest.approx(0.2031, abs=1e-4)
    assert cfg.window_shape == ((12, 12, 1),) and cfg.hybrid_factor == (2, 2, 1)
    assert cfg.shifts == (((0, 0, 0), (6, 6, 0)),) and cfg.num_blocks == (4,) and cfg.nms_thresh == 0.01
    assert cfg.point_cloud_range == (0.0, -25.6, -3.0, 51.2, 25.6, 2.0)
    assert cfg.feature_map_size == (252, 252) and sum(cfg.num_upsample_filters) == 384


def test_config_round_trips_and_bad_keys_name_themselves(tmp_path):
    cfg = load_model_config(YAML, "small")
    assert model_config_from_dict(cfg.to_dict()) == cfg
    with pytest.raises(ConfigError, match="window_shape"):
        DSVTConfig.from_dict({**cfg.to_dict(), "window_shape": [[12, 12, 2]]})
    with pytest.raises(ConfigError, match="num_heads"):
        DSVTConfig.from_dict({**cfg.to_dict(), "num_heads": [5]})
    with pytest.raises(ConfigError, match="bogus"):
        DSVTConfig.from_dict({**cfg.to_dict(), "bogus": 1})
    with pytest.raises(ConfigError, match="downsample_stride"):
        DSVTConfig.from_dict({**cfg.to_dict(), "set_size": [36, 36], "num_blocks": [1, 1], "num_heads": [2, 2],
                              "dim_feedforward": [8, 8], "window_shape": [[4, 4, 1]] * 2,
                              "shifts": [[[0, 0, 0], [2, 2, 0]]] * 2, "downsample_stride": [[3, 3, 1]]})


def tiny_config(**overrides) -> DSVTConfig:
    cfg = load_model_config(YAML, "small")
    return DSVTConfig.from_dict({**cfg.to_dict(), "point_cloud_range": [0.0, -6.4, -3.0, 12.8, 6.4, 2.0],
                                 **overrides})


def tiny_batch(seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    samples = []
    for i in range(2):
        pts = np.zeros((1500, 9), np.float32)
        pts[:, :3] = rng.uniform([0, -6.4, -1], [12.8, 6.4, 1], (1500, 3))
        pts[:, 7], pts[:, 8] = rng.uniform(size=1500), rng.uniform(size=1500) < 0.1
        boxes = np.array([[4.0 + i, 1.0, -0.2, 3.9, 1.6, 1.5, 0.3], [8.0, -2.0, -0.1, 0.8, 0.6, 1.7, 1.0]], np.float32)
        samples.append({"points": pts, "gt_boxes": boxes, "gt_labels": np.array([0, 1]), "frame": f"{i:05d}"})
    return collate(samples)


def test_the_detector_offers_the_engines_interface():
    cfg = tiny_config()
    model = build_detector(cfg)
    batch = tiny_batch()
    preds = model(batch)
    h, w = cfg.feature_map_size
    assert preds["hm"].shape == (2, 3, h, w) and preds["hm"].dtype == torch.float32
    assert preds["bev_features"].shape == (2, sum(cfg.num_upsample_filters), h, w)
    loss, parts = model.loss(preds, batch)
    assert set(parts) == {"hm", "loc", "iou", "iou_reg"} and torch.isfinite(loss)
    loss.backward()
    assert all(p.grad is not None for n, p in model.named_parameters() if "dsvt" in n)
    model.eval()
    dets = model.decode(model(batch))
    assert len(dets) == 2 and all(d["boxes"].shape[1] == 7 and d["labels"].max() < 3 for d in dets)
    assert model.vfe is not None and cfg.class_names == ("Car", "Pedestrian", "Cyclist")


def test_the_downsampling_stage_pools_to_the_coarse_grid():
    cfg = tiny_config(set_size=[36, 16], num_blocks=[2, 1], num_heads=[2, 2], dim_feedforward=[64, 32],
                      window_shape=[[12, 12, 1], [6, 6, 1]], shifts=[[[0, 0, 0], [6, 6, 0]], [[0, 0, 0], [3, 3, 0]]],
                      downsample_stride=[[2, 2, 1]], layer_strides=[1, 2, 2])
    assert cfg.stage_shapes == ((32, 32), (16, 16)) and cfg.feature_map_size == (16, 16)
    model = build_detector(cfg)
    assert model.dsvt.windows(0) == ((12, 12), (24, 24)) and model.dsvt.windows(1) == ((6, 6), (12, 12))
    batch = tiny_batch()
    features, coords = model.vfe(batch["points"])
    x, coarse = model.dsvt(features, coords)
    expected = torch.unique(torch.stack([coords[:, 0], coords[:, 1] // 2, coords[:, 2] // 2], dim=1), dim=0)
    assert torch.equal(coarse, expected) and x.shape == (len(expected), cfg.d_model)
    preds = model(batch)
    assert preds["bev_features"].shape[-2:] == (16, 16)
    loss, _ = model.loss(preds, batch)
    loss.backward()
    assert model.dsvt.pools[0].cell_embedding.grad is not None


def two_steps(seed: int) -> tuple[list[float], torch.Tensor]:
    torch.manual_seed(seed)
    model = build_detector(tiny_config())
    opt = torch.optim.AdamW(model.parameters(), lr=1e-3)
    batch, losses = tiny_batch(), []
    for _ in range(2):
        loss, _ = model.loss(model(batch), batch)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    return losses, torch.cat([p.detach().reshape(-1) for p in model.parameters()])


def test_same_seed_same_loss_and_weights():
    (a, wa), (b, wb), (c, wc) = two_steps(0), two_steps(0), two_steps(1)
    assert a == b and torch.equal(wa, wb)
    assert a != c and not torch.equal(wa, wc)


def test_bf16_runs_and_learns():
    torch.manual_seed(0)
    model = build_detector(tiny_config())
    model.precision = "bf16"
    opt = torch.optim.AdamW(model.parameters(), lr=3e-3)
    batch, losses = tiny_batch(), []
    for _ in range(6):
        preds = model(batch)
        loss, _ = model.loss(preds, batch)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    assert preds["bev_features"].dtype == torch.bfloat16 and preds["hm"].dtype == torch.float32
    assert all(math.isfinite(v) for v in losses) and losses[-1] < losses[0]


def test_the_fused_head_stacks_equal_separate_heads():
    """Each separate head's hidden convs are its slice of the fused stack: running them alone (first conv's rows,
    the grouped conv's group, BatchNorm's channels) gives the same maps."""
    from lerojd.models.dsvt.center_head import CenterHead

    torch.manual_seed(0)
    head = CenterHead(8, 3, 4, num_hm_conv=2, head_num_conv=3, hm_init_bias=-2.19, iou_head=True, bn_eps=1e-3,
                      bn_momentum=0.1).eval()
    for m in head.modules():  # non-trivial BatchNorm statistics
        if isinstance(m, torch.nn.BatchNorm2d):
            m.running_mean.uniform_(-0.5, 0.5)
            m.running_var.uniform_(0.5, 2.0)
    x = torch.randn(2, 8, 6, 7)
    out = head(x)
    shared = head.shared(x)
    for names, hidden in zip(head.groups, head.hidden, strict=True):
        convs = [m for m in hidden if isinstance(m, torch.nn.Conv2d)]
        norms = [m for m in hidden if isinstance(m, torch.nn.BatchNorm2d)]
        for i, name in enumerate(names):
            rows = slice(4 * i, 4 * (i + 1))
            y = shared
            for conv, bn in zip(convs, norms, strict=True):
                y = torch.nn.functional.conv2d(y, conv.weight[rows], padding=1)
                y = torch.relu(torch.nn.functional.batch_norm(y, bn.running_mean[rows], bn.running_var[rows],
                                                              bn.weight[rows], bn.bias[rows], eps=bn.eps))
            torch.testing.assert_close(out[name], head.final[name](y), atol=1e-5, rtol=1e-5)
    assert [len(g) for g in head.groups] == [1, 5] and out["hm"].shape == (2, 3, 6, 7)
    assert float(head.final["hm"].bias[0].detach()) == pytest.approx(-2.19)


def test_targets_keep_the_first_real_objects_in_label_order():
    boxes = torch.zeros((1, 4, 8))
    boxes[0, 1] = torch.tensor([2.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 2.0])  # row 0 pads
    boxes[0, 2] = torch.tensor([5.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0])
    boxes[0, 3] = torch.tensor([7.0, -1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 3.0])  # zero length: not an object
    pc, cell = (0.0, -4.0, -3.0, 8.0, 4.0, 2.0), (0.5, 0.5, 5.0)
    t = center_targets(boxes, 3, (16, 16), pc, cell, 1, 500, 0.1, 2)
    assert t.mask.tolist() == [[True, True]] and t.boxes[0, :, 0].tolist() == [2.0, 5.0]
    assert t.index[0].tolist() == [8 * 16 + 4, 10 * 16 + 10]
    one = center_targets(boxes, 3, (16, 16), pc, cell, 1, 1, 0.1, 2)
    assert one.boxes[0, :, 0].tolist() == [2.0] and one.heatmap[0, 0].max() == 0  # the Car was not kept


def test_set_attention_is_attention_among_each_sets_real_members():
    """Per set, multi-head attention over its distinct pillars only (q, k from features + position, v from
    features), written as a loop: padding slots change nothing."""
    from lerojd.models.dsvt.attention import SetAttention

    torch.manual_seed(0)
    coords = random_pillars(5)
    sets = set_partition(window_partition(coords, (50, 40), (12, 12), (6, 6)), (12, 12), 36)
    n, c, h = len(coords), 8, 2
    attn = SetAttention(c, h, 0.0).eval()
    x, pos = torch.randn(n, c), torch.randn(n, c)
    out = attn(x, pos, sets.indices[X_MAJOR], sets.padding[X_MAJOR], sets.slot_of_pillar[X_MAJOR])
    q, k = attn.qk(x + pos).chunk(2, dim=-1)
    v = attn.v(x)
    ref = torch.empty(n, c)
    with torch.no_grad():
        for members, pad in zip(sets.indices[X_MAJOR], sets.padding[X_MAJOR], strict=True):
            real = members[~pad]
            heads = []
            for j in range(h):
                cols = slice(j * c // h, (j + 1) * c // h)
                w = torch.softmax(q[real, cols] @ k[real, cols].T / math.sqrt(c // h), dim=-1)
                heads.append(w @ v[real, cols])
            ref[real] = attn.out(torch.cat(heads, dim=1))
    torch.testing.assert_close(out.detach(), ref, atol=1e-5, rtol=1e-5)


def test_window_positions_are_relative_to_the_window_centre():
    from lerojd.models.dsvt.attention import window_position

    local = torch.tensor([[0, 0], [11, 5], [6, 3]])
    relative = torch.tensor([[-6.0, -4.0], [5.0, 1.0], [0.0, -1.0]])  # (x - 12 / 2, y - 8 / 2)
    torch.testing.assert_close(window_position(local, (12, 8), False), relative)
    torch.testing.assert_close(window_position(local, (12, 8), True), relative / torch.tensor([6.0, 4.0]) * math.pi)


def test_encoder_layers_and_blocks_compose_as_dsvts():
    """An encoder layer is norm_out(x + norm2(y + ff(y))) with y = norm1(x + attention); a block runs its
    Y_MAJOR then its X_MAJOR layer (each with its own position embedding) and adds its input back."""
    from lerojd.models.dsvt.transformer import DSVTBlock

    torch.manual_seed(0)
    coords = random_pillars(3)
    win = window_partition(coords, (50, 40), (12, 12), (0, 0))
    sets = set_partition(win, (12, 12), 36)
    n, c = len(coords), 8
    block = DSVTBlock(c, 2, 16, 0.0, "gelu").eval()
    x, positions = torch.randn(n, c), win.local.float() - 6
    with torch.no_grad():
        y = x
        for order, layer in zip((Y_MAJOR, X_MAJOR), block.encoders, strict=True):
            pos = block.pos_embeddings[order](positions)
            att = layer.attn(y, pos, sets.indices[order], sets.padding[order], sets.slot_of_pillar[order])
            z = layer.norm1(y + att)
            y = layer.norm_out(layer.norm2(z + layer.ff(z)) + y)
        torch.testing.assert_close(block(x, positions, sets), block.norm(y + x), atol=1e-5, rtol=1e-5)


def test_the_blocks_of_a_stage_alternate_the_plain_and_the_hybrid_partition():
    torch.manual_seed(0)
    cfg = tiny_config(num_blocks=[3])
    dsvt = build_detector(cfg).dsvt.eval()
    features, coords = torch.randn(300, cfg.d_model), random_pillars(1, grid=cfg.stage_shapes[0], samples=1)[:300]
    with torch.no_grad():
        parts = dsvt.partitions(coords, 0)
        x = features
        for b, block in enumerate(dsvt.stages[0]):
            x = block(x, *parts[b % 2])
        out, _ = dsvt(features, coords)
    torch.testing.assert_close(out, x)


def test_decoding_labels_every_candidate_of_a_class_and_rectifies_per_class():
    h, w = 16, 20
    preds = {"hm": torch.full((1, 3, h, w), -9.0), "center": torch.zeros(1, 2, h, w),
             "center_z": torch.zeros(1, 1, h, w), "dim": torch.log(torch.full((1, 3, h, w), 0.6)),
             "rot": torch.zeros(1, 2, h, w), "iou": torch.zeros(1, 1, h, w)}  # predicted IoU 0.5 everywhere
    preds["rot"][:, 0] = 1.0
    for y, x, logit in ((2, 3, 2.0), (12, 15, 1.0), (7, 9, 0.5)):  # three cyclists far apart
        preds["hm"][0, 2, y, x] = logit
    preds["hm"][0, 0, 9, 1] = 1.5  # and a car
    r = torch.tensor([0.68, 0.71, 0.65])
    out = decode_center(preds, point_cloud_range=(0.0, -3.2, -3.0, 8.0, 3.2, 2.0), cell=(0.4, 0.4), max_objects=10,
                        score_thresh=0.1, post_center_limit_range=(-80, -80, -10, 80, 80, 10), iou_rectifier=r,
                        nms_thresh=0.01, nms_pre_max=100, nms_post_max=10)[0]
    def rectified(logit: float, label: int) -> float:  # score^(1 - r) iou^r with the class's own r
        return float(torch.sigmoid(torch.tensor(logit)) ** (1 - r[label]) * 0.5 ** r[label])

    assert sorted(out["labels"].tolist()) == [0, 2, 2, 2]
    assert float(out["scores"][out["labels"] == 0][0]) == pytest.approx(rectified(1.5, 0), rel=1e-5)
    cyclists = sorted(out["scores"][out["labels"] == 2].tolist(), reverse=True)
    assert cyclists == pytest.approx([rectified(v, 2) for v in (2.0, 1.0, 0.5)], rel=1e-5)


def test_the_detector_decodes_with_the_configured_rectifier_and_scales_its_loss_parts():
    torch.manual_seed(0)
    cfg = tiny_config()
    model = build_detector(cfg).eval()
    batch = tiny_batch()
    with torch.no_grad():
        preds = model(batch)
        kw = {"point_cloud_range": cfg.point_cloud_range, "cell": model.cell, "max_objects": cfg.max_obj_per_sample,
              "score_thresh": cfg.score_thresh, "post_center_limit_range": cfg.post_center_limit_range,
              "nms_thresh": cfg.nms_thresh, "nms_pre_max": cfg.nms_pre_max, "nms_post_max": cfg.nms_post_max}
        preds["hm"] = preds["hm"] + 3.0  # scores well above the threshold
        got = model.decode(preds)
        want = decode_center(preds, iou_rectifier=torch.tensor(cfg.iou_rectifier), **kw)
        plain = decode_center(preds, iou_rectifier=None, **kw)
    assert cfg.use_iou_to_rectify_score and len(got[0]["scores"]) > 0
    for a, b in zip(got, want, strict=True):
        assert torch.equal(a["scores"], b["scores"]) and torch.equal(a["boxes"], b["boxes"])
    assert not torch.equal(got[0]["scores"], plain[0]["scores"])
    model.train()
    preds = model(batch)
    _, ones = model.weighted_loss(preds, batch["gt_boxes"], 1.0, 1.0)
    _, scaled = model.weighted_loss(preds, batch["gt_boxes"], 0.5, 3.0)
    for key, factor in (("hm", 0.5), ("loc", 3.0), ("iou", 3.0), ("iou_reg", 3.0)):
        assert float(scaled[key].detach()) == pytest.approx(factor * float(ones[key].detach()), rel=1e-5), key


def test_the_paper_bev_backbone_levels_are_residual_blocks_as_dsvts():
    """docs/dsvt.md, section 1.6: a level is a BasicBlock with the level's stride and a projecting 1x1 shortcut,
    then layer_num plain BasicBlocks; a BasicBlock is ReLU(body(x) + shortcut(x))."""
    from lerojd.models.dsvt.bev_backbone import BasicBlock

    torch.manual_seed(0)
    cfg = load_model_config(YAML, "paper")
    backbone = build_detector(cfg).backbone.eval()
    for level, n, stride in zip(backbone.blocks, cfg.layer_nums, cfg.layer_strides, strict=True):
        blocks = list(level)
        assert len(blocks) == 1 + n and all(isinstance(b, BasicBlock) for b in blocks)
        assert blocks[0].body[0].stride == (stride, stride)
        assert isinstance(blocks[0].shortcut, torch.nn.Sequential)  # projected, also where the width stays
        assert all(isinstance(b.shortcut, torch.nn.Identity) for b in blocks[1:])
    x = torch.randn(1, cfg.d_model, 16, 16)
    with torch.no_grad():
        out = backbone(x)
        block = backbone.blocks[1][0]
        y = torch.randn(1, cfg.num_filters[0], 8, 8)
        torch.testing.assert_close(block(y), torch.relu(block.body(y) + block.shortcut(y)))
    assert out.shape == (1, sum(cfg.num_upsample_filters), 16, 16) and bool((out >= 0).all())
    assert bool((block(y) == 0).any())  # the ReLU clips: without it the sum would be negative somewhere


def test_the_feature_map_size_follows_a_non_square_range():
    cfg = tiny_config(point_cloud_range=[0.0, -3.2, -3.0, 12.8, 3.2, 2.0])
    assert cfg.grid_size == (32, 16, 1) and cfg.feature_map_size == (8, 16)
    model = build_detector(cfg).eval()
    with torch.no_grad():
        preds = model(tiny_batch())
    assert preds["hm"].shape[-2:] == cfg.feature_map_size
