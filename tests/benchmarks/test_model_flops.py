"""benchmarks/model_flops.py counts each part of PointPillars' dense network once, with the FLOPs a
convolution's own formula gives."""

from __future__ import annotations

import runpy

import pytest
import torch
from torch.utils.flop_counter import FlopCounterMode

from lerojd.models import build_detector, load_model_config, model_config_from_dict
from tests.support.workflow_helpers import REPO

flops_script = runpy.run_path(str(REPO / "benchmarks/model_flops.py"))


@pytest.fixture(scope="module")
def small_cfg():
    return load_model_config(REPO / "config/models/pointpillars.yaml", "small")


def head_flops_by_formula(cfg) -> float:
    """The anchor head's three 1 x 1 convolutions on the backbone's map, per frame: 2 FLOPs per multiply-add in
    the forward pass, and as many again for the input's and for the weights' gradients."""
    nx, ny, _ = cfg.grid_size
    map_cells = (nx // cfg.layer_strides[0]) * (ny // cfg.layer_strides[0])
    out_channels = cfg.anchors_per_location * (cfg.num_classes + 7 + cfg.num_dir_bins)
    return 3 * 2 * sum(cfg.num_upsample_filters) * out_channels * map_cells


def test_the_head_costs_what_its_convolutions_compute(small_cfg):
    flops = flops_script["dense_step_flops"](small_cfg, batch=2)
    assert set(flops) == {"blocks", "deblocks", "head"}
    assert flops["head"] == pytest.approx(head_flops_by_formula(small_cfg), rel=1e-9)
    assert flops["blocks"] > 0 and flops["deblocks"] > 0


def test_flops_are_per_frame_and_follow_an_override(small_cfg):
    per_frame = flops_script["dense_step_flops"](small_cfg, batch=1)
    assert flops_script["dense_step_flops"](small_cfg, batch=3) == pytest.approx(per_frame)
    narrow = model_config_from_dict({**small_cfg.to_dict(), "num_upsample_filters": [16, 16, 16]})
    halved = flops_script["dense_step_flops"](narrow, batch=1)
    assert halved["head"] == pytest.approx(per_frame["head"] / 2)
    assert halved["blocks"] == pytest.approx(per_frame["blocks"])


def test_the_parts_add_up_to_the_whole_network(small_cfg):
    """Counted part by part, every convolution once: the sum is torch's count of one whole forward + backward
    of backbone and head (the canvas wants no gradient in either)."""
    model = build_detector(small_cfg).train()
    nx, ny, _ = small_cfg.grid_size
    canvas = torch.randn(2, model.vfe.out_channels, ny, nx)
    with FlopCounterMode(display=False) as counter:
        sum(v.float().sum() for v in model.head(model.backbone(canvas)).values()).backward()
    parts = flops_script["dense_step_flops"](small_cfg, batch=2)
    assert sum(parts.values()) == pytest.approx(counter.get_total_flops() / 2, rel=1e-9)
