"""The assembled detector: collate, forward / loss / backward / decode at `small` scale on random points."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import torch

from lerojd.data.features import COLUMN
from lerojd.models import batch_to, build_detector, collate, load_model_config

YAML = Path(__file__).resolve().parents[2] / "config/models/pointpillars.yaml"



# one intra-op thread: on a small, shared CPU two threads are many times slower for these sizes
pytestmark = pytest.mark.usefixtures("one_torch_thread")


def random_sample(i: int, n: int, rng: np.random.Generator) -> dict:
    pts = np.zeros((n, 9), np.float32)
    pts[:, 0] = rng.uniform(0, 51.2, n)
    pts[:, 1] = rng.uniform(-25.6, 25.6, n)
    pts[:, 2] = rng.uniform(-1.0, 1.0, n)
    radar = rng.random(n) < 0.2
    pts[radar, COLUMN["rcs"]] = rng.normal(-13, 14, radar.sum())
    pts[radar, COLUMN["v_r_comp"]] = rng.normal(0, 6, radar.sum())
    pts[radar, COLUMN["is_radar"]] = 1.0
    pts[~radar, COLUMN["intensity"]] = rng.uniform(0, 1, (~radar).sum())
    boxes = np.array([[10, 2, -0.0, 3.9, 1.6, 1.5, 0.3], [20, -3, 0.2, 0.6, 0.6, 1.7, 2.0]], np.float32)[: i + 1]
    return {"points": pts, "gt_boxes": boxes, "gt_labels": np.array([0, 1])[: i + 1], "frame": f"{i:05d}"}


def test_collate_pads_boxes_and_prefixes_the_sample_index():
    rng = np.random.default_rng(0)
    samples = [random_sample(0, 5, rng), random_sample(1, 3, rng)]
    batch = collate(samples)
    assert batch["points"].shape == (8, 10) and batch["points"].dtype == torch.float32
    assert batch["points"][:, 0].tolist() == [0] * 5 + [1] * 3
    assert batch["gt_boxes"].shape == (2, 2, 8)
    assert batch["gt_boxes"][0, 1].abs().sum() == 0  # padding row
    assert batch["gt_boxes"][1, :, 7].tolist() == [1.0, 2.0]  # class id + 1
    assert batch["frames"] == ["00000", "00001"]
    moved = batch_to(batch, "cpu")
    assert moved["frames"] == batch["frames"] and torch.equal(moved["points"], batch["points"])
    empty = collate([{"points": np.zeros((0, 9), np.float32), "gt_boxes": np.zeros((0, 7), np.float32),
                      "gt_labels": np.zeros(0, np.int64), "frame": "00007"}])
    assert empty["gt_boxes"].shape == (1, 0, 8)


def test_forward_backward_decode_at_small_scale():
    torch.manual_seed(0)
    cfg = load_model_config(YAML, "small")
    model = build_detector(cfg).train()
    batch = collate([random_sample(i, 3000, np.random.default_rng(i)) for i in range(2)])
    preds = model(batch)
    h, w = cfg.feature_map_size
    a, k = cfg.anchors_per_location, cfg.num_classes
    assert preds["cls"].shape == (2, h, w, a * k) and preds["box"].shape == (2, h, w, a * 7)
    assert preds["dir"].shape == (2, h, w, a * 2)
    assert preds["bev_features"].shape == (2, sum(cfg.num_upsample_filters), h, w)
    loss, parts = model.loss(preds, batch)
    assert loss.ndim == 0 and torch.isfinite(loss) and set(parts) == {"cls", "loc", "dir"}
    assert all(isinstance(v, float) and v > 0 for v in parts.values())
    loss.backward()
    grads = [p.grad for p in model.parameters()]
    assert all(g is not None and torch.isfinite(g).all() for g in grads)
    assert model.vfe.linear.weight.grad.abs().sum() > 0  # gradients reach the pillar feature net
    model.eval()
    with torch.no_grad():
        dets = model.decode(model(batch))
    assert len(dets) == 2
    for d in dets:
        assert d["boxes"].shape[1] == 7 and d["boxes"].dtype == torch.float32
        assert d["labels"].dtype == torch.int64 and d["scores"].shape == d["labels"].shape
        assert bool((d["scores"] >= cfg.score_thresh).all())


def test_a_frame_without_points_or_boxes():
    cfg = load_model_config(YAML, "small")
    model = build_detector(cfg).train()
    rng = np.random.default_rng(0)
    samples = [random_sample(0, 500, rng), {"points": np.zeros((0, 9), np.float32),
                                             "gt_boxes": np.zeros((0, 7), np.float32),
                                             "gt_labels": np.zeros(0, np.int64), "frame": "00001"}]
    batch = collate(samples)
    preds = model(batch)
    assert preds["cls"].shape[0] == 2
    loss, _ = model.loss(preds, batch)
    loss.backward()
    assert torch.isfinite(loss)
    # a batch with no points at all (radar-only frames can be near empty): background loss, no detections
    empty = collate([samples[1], samples[1]])
    loss, parts = model.loss(model(empty), empty)
    assert torch.isfinite(loss) and parts["loc"] == 0
    model.eval()
    assert all(len(d["boxes"]) == 0 for d in model.decode(model(empty)))


def test_eval_mode_uses_the_eval_pillar_limit():
    cfg = load_model_config(YAML, "small")
    model = build_detector(cfg)
    assert model.train().pillarizer.max_pillars_train == cfg.max_pillars_train
    points = collate([random_sample(0, 20000, np.random.default_rng(0))])["points"]
    model.pillarizer.max_pillars_train, model.pillarizer.max_pillars_eval = 100, 200
    assert model.train().pillarizer(points).num_points.numel() == 100
    assert model.eval().pillarizer(points).num_points.numel() == 200



def test_every_block_has_a_strided_conv_then_layer_nums_convs():
    # docs/pointpillars.md, section 1.4: block = Conv3x3(stride s) + BN + ReLU, then layer_num x Conv3x3
    cfg = load_model_config(YAML, "paper")
    backbone = build_detector(cfg).backbone
    for block, deblock, n, s, up in zip(backbone.blocks, backbone.deblocks, cfg.layer_nums, cfg.layer_strides,
                                         cfg.upsample_strides, strict=True):
        convs = [m for m in block if isinstance(m, torch.nn.Conv2d)]
        assert [c.stride for c in convs] == [(s, s)] + [(1, 1)] * n
        assert sum(isinstance(m, torch.nn.BatchNorm2d) for m in block) == sum(isinstance(m, torch.nn.ReLU)
                                                                               for m in block) == 1 + n
        assert (deblock[0].kernel_size, deblock[0].stride) == ((up, up), (up, up))


def test_the_head_starts_at_the_class_prior_and_reads_one_location():
    cfg = load_model_config(YAML, "small")
    head = build_detector(cfg).head
    c = head.conv_cls.in_channels
    x = torch.zeros(1, c, 5, 8)
    with torch.no_grad():
        out = head(x)
        torch.testing.assert_close(torch.sigmoid(out["cls"]), torch.full_like(out["cls"], cfg.cls_prior))
        x[0, :, 3, 6] = torch.randn(c)  # an impulse at row 3, column 6 changes that location only
        moved = head(x)
    assert moved["cls"].shape == (1, 5, 8, cfg.anchors_per_location * cfg.num_classes)
    for key in ("cls", "box", "dir"):
        changed = (moved[key] != out[key]).any(dim=-1)[0]
        assert changed.nonzero().tolist() == [[3, 6]]


def test_the_map_size_follows_a_non_square_range():
    cfg = dataclasses.replace(load_model_config(YAML, "small"), point_cloud_range=(0.0, -12.8, -3.0, 51.2, 12.8, 2.0))
    assert cfg.grid_size == (128, 64, 1) and cfg.feature_map_size == (32, 64)
    model = build_detector(cfg).eval()
    with torch.no_grad():
        preds = model(collate([random_sample(0, 2000, np.random.default_rng(0))]))
    assert preds["cls"].shape[1:3] == cfg.feature_map_size
    assert model.anchors.view(32, 64, -1, 7)[0, 63, 0, 0] == pytest.approx(51.2)  # anchors span x along columns


def test_a_batch_decodes_as_its_frames_one_by_one():
    torch.manual_seed(0)
    cfg = dataclasses.replace(load_model_config(YAML, "small"), nms_pre_max=64)
    model = build_detector(cfg).eval()
    with torch.no_grad():
        model.head.conv_cls.bias.normal_(0.0, 2.0)  # scores above the threshold, different per anchor
        batch = collate([random_sample(i, 3000, np.random.default_rng(i)) for i in range(2)])
        preds = model(batch)
        together = model.decode(preds)
        alone = [model.decode({k: v[i:i + 1] for k, v in preds.items()})[0] for i in range(2)]
    assert all(len(d["boxes"]) > 0 for d in together)
    assert not torch.equal(together[0]["scores"], together[1]["scores"])
    for a, b in zip(together, alone, strict=True):
        for key in ("boxes", "scores", "labels"):
            assert torch.equal(a[key], b[key])

@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_cuda_matches_cpu():
    torch.manual_seed(0)
    cfg = load_model_config(YAML, "small")
    model = build_detector(cfg).eval()
    batch = collate([random_sample(i, 3000, np.random.default_rng(i)) for i in range(2)])
    with torch.no_grad():
        ref = model(batch)
        out = model.cuda()(batch_to(batch, "cuda"))
        dets = model.decode(out)
    for key in ("cls", "box", "dir"):
        torch.testing.assert_close(out[key].cpu(), ref[key], atol=1e-3, rtol=1e-3)
    assert dets[0]["boxes"].device.type == "cuda"
