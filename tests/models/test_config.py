"""The model config: both scales load, paper values are the VoD / OpenPCDet ones, bad keys are errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lerojd.errors import ConfigError
from lerojd.models import ModelConfig, load_model_config

YAML = Path(__file__).resolve().parents[2] / "config/models/pointpillars.yaml"


def test_paper_scale_is_the_vod_configuration():
    cfg = load_model_config(YAML, "paper")
    assert cfg.point_cloud_range == (0.0, -25.6, -3.0, 51.2, 25.6, 2.0)
    assert cfg.pillar_size == (0.16, 0.16, 5.0)
    assert cfg.grid_size == (320, 320, 1)
    assert cfg.feature_map_size == (160, 160)
    assert (cfg.layer_nums, cfg.num_filters, cfg.upsample_strides) == ((3, 5, 5), (64, 128, 256), (1, 2, 4))
    assert sum(cfg.num_upsample_filters) == 384
    assert cfg.class_names == ("Car", "Pedestrian", "Cyclist")
    assert [a.size for a in cfg.anchors] == [(3.9, 1.6, 1.56), (0.8, 0.6, 1.73), (1.76, 0.6, 1.73)]
    assert (cfg.score_thresh, cfg.nms_thresh, cfg.nms_pre_max, cfg.nms_post_max) == (0.1, 0.01, 4096, 500)
    assert cfg.vfe_features == ("x", "y", "z", "rcs", "v_r_comp", "time", "intensity")
    assert cfg.vfe_columns == (0, 1, 2, 3, 5, 6, 7)  # is_radar (column 8) is not fed by default


def test_dataclass_defaults_are_the_paper_scale():
    assert ModelConfig() == load_model_config(YAML, "paper")


def test_small_scale_is_coarser_and_narrower():
    small, paper = load_model_config(YAML, "small"), load_model_config(YAML, "paper")
    assert small.pillar_size[0] > paper.pillar_size[0]
    assert sum(small.num_upsample_filters) < sum(paper.num_upsample_filters)
    assert small.anchors == paper.anchors and small.point_cloud_range == paper.point_cloud_range


def test_dict_round_trip_survives_json():
    cfg = load_model_config(YAML, "small")
    d = json.loads(json.dumps(cfg.to_dict()))
    assert d == cfg.to_dict()
    assert ModelConfig.from_dict(d) == cfg


@pytest.mark.parametrize(("change", "message"), [
    ({"pillar_sise": [0.4, 0.4, 5.0]}, "unknown key"),
    ({"pillar_size": [0.3, 0.3, 5.0]}, "does not divide"),
    ({"pillar_size": [0.4, 0.4, 2.5]}, "whole z range"),
    ({"vfe_features": ["x", "speed"]}, "unknown column"),
    ({"upsample_strides": [1, 2, 2]}, "same stride"),
    ({"radar_priority": "yes"}, "true or false"),
    ({"layer_nums": [1, 2.5, 2]}, "expected an integer"),
])
def test_bad_values_are_config_errors(change, message):
    d = {**load_model_config(YAML, "small").to_dict(), **change}
    with pytest.raises(ConfigError, match=message):
        ModelConfig.from_dict(d)


def test_unknown_scale_is_a_config_error():
    with pytest.raises(ConfigError, match="unknown scale"):
        load_model_config(YAML, "huge")


def test_grid_size_rounds_a_quotient_just_below_an_integer():
    # (25.6 + 40.0) / 0.16 is 409.99999999999994 in floating point: 410 cells, not 409
    from lerojd.models.parts.config_io import grid_size

    assert grid_size((0.0, -40.0, -3.0, 51.2, 25.6, 2.0), (0.16, 0.16, 5.0)) == (320, 410, 1)
    assert grid_size((0.0, -25.6, -3.0, 51.2, 25.6, 2.0), (0.036, 0.032, 0.125)) == (1422, 1600, 40)
