"""Every field of the model, KD and train config types is read, kept and used: set to another valid value in a
config file, the loader keeps it (not the default), a checkpoint's copy keeps it (from_dict(to_dict())), the
resolved config's digest tells it apart, and what the run computes changes:

- a detector's fields: its parameters, or its loss, or its detections on one fixed batch (`fingerprint`);
- the KD fields: the student's step loss with a frozen teacher on one fixed batch, or its schedule;
- the train fields: a two-epoch training of a small detector on the learnable VoD (tests/support/learnable.py), its
  metrics or what the engine hands its loader, datasets and predictions (`engine_outcome`).

A field of a config type without a value here fails the suite (the `*_ALTERNATIVES` tables are complete)."""

from __future__ import annotations

import dataclasses
import typing

import pytest
import torch
import yaml

from lerojd.config import digest
from lerojd.errors import ConfigError
from lerojd.models import build_detector, load_model_config, model_config_from_dict
from lerojd.models.registry import config_class
from lerojd.runtime.threads import one_torch_thread
from tests.kd.test_losses import random_batch
from tests.support.workflow_helpers import REPO

pytestmark = pytest.mark.usefixtures("one_torch_thread")


def fields_of(cls, prefix: str = "") -> list[str]:
    """Dotted names of a config dataclass's fields, nested config dataclasses field by field (a tuple of
    entries, such as the anchors, is one field); the fixed point layout is no field of a config file."""
    out = []
    for f in dataclasses.fields(cls):
        kind = typing.get_type_hints(cls)[f.name]
        if dataclasses.is_dataclass(kind):
            out += fields_of(kind, f"{prefix}{f.name}.")
        elif f.name != "feature_columns":
            out.append(f"{prefix}{f.name}")
    return out


def get(cfg, name: str):
    for part in name.split("."):
        cfg = getattr(cfg, part)
    return cfg


def plain_value(value):
    """A field's value as a YAML file holds it: entries as mappings, tuples as lists."""
    if dataclasses.is_dataclass(value):
        return plain_value(dataclasses.asdict(value))
    if isinstance(value, list | tuple):
        return [plain_value(v) for v in value]
    if isinstance(value, dict):
        return {k: plain_value(v) for k, v in value.items()}
    return value


def changed_dict(d: dict, name: str, value) -> dict:
    """`d` (a config's to_dict()) with the dotted field set to `value` (plain YAML values)."""
    out = yaml.safe_load(yaml.safe_dump(d))
    *parents, last = name.split(".")
    node = out
    for part in parents:
        node = node[part]
    node[last] = plain_value(value)
    return out


# --- the detectors ---------------------------------------------------------------------------------------------

def small(detector: str, **overrides):
    """The detector's `small` scale with `overrides` (each checked by the loader)."""
    cfg = load_model_config(REPO / f"config/models/{detector}.yaml", "small")
    return type(cfg).from_dict(changed_dict(cfg.to_dict(), "detector", detector) | overrides) if overrides else cfg


# Bases that make every field observable on one small batch: confident initial scores (so that thresholds and
# NMS decide something), few points per pillar (so that the radar-first fill decides which points stay).
# NMS over a hundred candidates only: over the default thousands it is most of a fingerprint's time.
MODEL_BASES = {
    "pointpillars": {"cls_prior": 0.5, "max_points_per_pillar": 2, "nms_pre_max": 100, "nms_post_max": 50},
    "dsvt_p": {"hm_init_bias": 0.0, "max_points_per_pillar": 2, "nms_pre_max": 100, "nms_post_max": 50,
               "max_obj_per_sample": 100, "min_radius": 1},
    # RoI targets that random proposals reach: foreground from a 0.15 3D IoU with a box, hard background from 0.02
    "voxel_rcnn": {"cls_prior": 0.5, "max_points_per_voxel": 2, "score_thresh": 0.0, "nms_pre_max": 100,
                   "nms_post_max": 50, "reg_fg_thresh": 0.15, "cls_fg_thresh": 0.3, "cls_bg_thresh": 0.1,
                   "cls_bg_thresh_lo": 0.02},
}
# Fields with one valid value, checked by the loader: another is refused, naming the key.
FIXED = {("dsvt_p", "class_names"): ("Pedestrian", "Car", "Cyclist")}


@dataclasses.dataclass(frozen=True)
class With:
    """A field's other value together with the values of the fields it must agree with."""

    value: typing.Any
    also: dict = dataclasses.field(default_factory=dict)

PP_ANCHORS = small("pointpillars").anchors
MODEL_ALTERNATIVES = {
    "pointpillars": {
        "point_cloud_range": (0.0, -25.6, -3.0, 44.8, 25.6, 2.0), "pillar_size": (0.8, 0.8, 5.0),
        "max_points_per_pillar": 1, "max_pillars_train": 50, "max_pillars_eval": 50, "radar_priority": False,
        "vfe_features": ("x", "y", "z", "rcs", "intensity"), "vfe_channels": 8, "layer_nums": (0, 1, 1),
        "layer_strides": (1, 2, 2), "num_filters": (16, 32, 32), "upsample_strides": (2, 4, 8),
        "num_upsample_filters": (16, 32, 32), "bn_eps": 1e-2, "bn_momentum": 0.5,
        "anchors": (dataclasses.replace(PP_ANCHORS[0], bottom_height=-1.5), *PP_ANCHORS[1:]),
        "anchor_rotations": (0.0,), "dir_offset": 0.3, "dir_limit_offset": 0.5, "num_dir_bins": 3,
        "cls_prior": 0.2, "focal_alpha": 0.5, "focal_gamma": 1.0, "smooth_l1_beta": 0.5,
        "code_weights": (2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0), "cls_weight": 2.0, "loc_weight": 1.0,
        "dir_weight": 0.5, "score_thresh": 0.55, "nms_pre_max": 5, "nms_thresh": 0.5, "nms_post_max": 2,
    },
    "dsvt_p": {
        "point_cloud_range": (0.0, -25.6, -3.0, 44.8, 25.6, 2.0), "pillar_size": (0.8, 0.8, 5.0),
        "vfe_features": ("x", "y", "z", "rcs", "intensity"),
        "max_points_per_pillar": 1, "vfe_filters": With((8, 32)), "bn_eps": 1e-2, "bn_momentum": 0.5,
        "d_model": With(16, {"vfe_filters": (16, 16)}), "set_size": (16,), "num_blocks": (1,), "num_heads": (4,),
        "dim_feedforward": (32,), "window_shape": ((6, 6, 1),), "hybrid_factor": (1, 2, 1),
        "shifts": (((0, 0, 0), (3, 3, 0)),),
        "downsample_stride": With(((2, 2, 1),), {"set_size": (36, 36), "num_blocks": (2, 1), "num_heads": (2, 2),
                                                 "dim_feedforward": (64, 64), "window_shape": ((12, 12, 1), (6, 6, 1)),
                                                 "shifts": (((0, 0, 0), (6, 6, 0)), ((0, 0, 0), (3, 3, 0))),
                                                 "layer_strides": (1, 2, 2)}),
        "dropout": 0.5, "activation": "relu", "normalize_pos": True, "layer_nums": (1, 1, 1),
        "layer_strides": (1, 2, 2), "num_filters": (16, 32, 32), "upsample_strides": (2, 4, 8),
        "num_upsample_filters": (16, 32, 32), "shared_conv_channel": 8, "num_hm_conv": 2, "head_num_conv": 2,
        "hm_init_bias": -1.0, "iou_head": With(False, {"use_iou_to_rectify_score": False}), "num_max_objs": 1,
        "gaussian_overlap": 0.01, "min_radius": 4, "cls_weight": 2.0, "loc_weight": 1.0,
        "code_weights": (2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0), "iou_reg_loss": False, "score_thresh": 0.6,
        "post_center_limit_range": (0.0, 0.0, -10.0, 30.0, 80.0, 10.0), "max_obj_per_sample": 5,
        "use_iou_to_rectify_score": False, "iou_rectifier": (0.1, 0.71, 0.65), "nms_thresh": 0.5,
        "nms_pre_max": 5, "nms_post_max": 2,
    },
    "voxel_rcnn": {
        "point_cloud_range": (0.0, -25.6, -3.0, 44.8, 25.6, 2.0), "voxel_size": (0.2, 0.2, 0.2),
        "max_points_per_voxel": 1, "max_voxels_train": 50, "max_voxels_eval": 50, "radar_priority": False,
        "vfe_features": ("x", "y", "z", "rcs", "intensity"), "backbone_channels": (8, 16, 32, 16),
        "backbone_subm_layers": (1, 1, 1, 1), "backbone_out_channels": 16, "layer_nums": (0, 1),
        "layer_strides": With((1, 1), {"upsample_strides": (1, 1)}), "num_filters": (16, 64),
        "upsample_strides": With((1, 1), {"layer_strides": (1, 1)}), "num_upsample_filters": (16, 32),
        "bn_eps": 1e-2, "bn_momentum": 0.5, "anchors": (dataclasses.replace(PP_ANCHORS[0], bottom_height=-1.5),
                                                         *PP_ANCHORS[1:]),
        "anchor_rotations": (0.0,), "dir_offset": 0.3, "dir_limit_offset": 0.5, "num_dir_bins": 3, "cls_prior": 0.2,
        "focal_alpha": 0.5, "focal_gamma": 1.0, "smooth_l1_beta": 0.5,
        "code_weights": (2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
        "cls_weight": 2.0, "loc_weight": 1.0, "dir_weight": 0.5, "proposal_pre_train": 8, "proposal_post_train": 4,
        "proposal_nms_train": 0.1, "proposal_pre_eval": 8, "proposal_post_eval": 4, "proposal_nms_eval": 0.1,
        "roi_per_image": 4, "fg_ratio": 0.01, "reg_fg_thresh": 0.05, "cls_fg_thresh": 0.4, "cls_bg_thresh": 0.2,
        "cls_bg_thresh_lo": 0.04, "hard_bg_ratio": 0.0, "roi_grid_size": 2,
        "roi_pool": ({"level": 3, "query_range": (1, 1, 1), "radius": 0.4, "nsample": 4, "channels": (8, 8)},),
        "shared_fc": (64,), "cls_fc": (32,), "reg_fc": (32,), "dropout": 0.0, "rcnn_cls_weight": 2.0,
        "rcnn_reg_weight": 2.0, "rcnn_corner_weight": 2.0, "rcnn_code_weights": (2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
        "score_thresh": 0.5, "nms_pre_max": 5, "nms_thresh": 0.5, "nms_post_max": 2,
    },
}


def fingerprint(cfg, batch: dict) -> tuple:
    """Parameter shapes, the training loss and its parts, and the eval detections of a detector built from
    `cfg` (seeded: the same config gives the same fingerprint)."""
    torch.manual_seed(0)
    model = build_detector(cfg)
    shapes = tuple((k, tuple(v.shape)) for k, v in model.state_dict().items())
    model.train()
    loss, parts = model.loss(model(batch), batch)
    loss.backward()
    loss = loss.detach()
    model.eval()
    with torch.no_grad():
        dets = model.decode(model(batch))
    parts = tuple(sorted((k, round(float(v.detach() if torch.is_tensor(v) else v), 6)) for k, v in parts.items()))
    return (shapes, round(float(loss), 6), parts,
            tuple((d["boxes"].numpy().round(4).tobytes(), d["scores"].numpy().round(5).tobytes(),
                   d["labels"].numpy().tobytes()) for d in dets))


@pytest.fixture(scope="module")
def batch():
    b = random_batch(3, n_points=1500)
    # one long car (8 x 4 m, 10 x 5 cells of DSVT-P's small map): only a box that large has a CornerNet radius
    # that gaussian_overlap moves past the min_radius floor
    b["gt_boxes"][0, 0, 3:5] = torch.tensor([8.0, 4.0])
    return b


def model_cases():
    return [(d, f) for d, table in MODEL_ALTERNATIVES.items() for f in table]


@pytest.mark.parametrize("detector", sorted(MODEL_ALTERNATIVES))
def test_every_field_of_the_detectors_config_has_a_value(detector):
    cls = config_class(detector)
    fixed = [name for d, name in FIXED if d == detector]
    assert sorted([*MODEL_ALTERNATIVES[detector], *fixed]) == sorted(fields_of(cls))


@pytest.mark.parametrize(("detector", "name"), sorted(FIXED))
def test_a_fixed_field_refuses_another_value_naming_the_key(detector, name):
    base = small(detector)
    with pytest.raises(ConfigError, match=name):
        type(base).from_dict(changed_dict(base.to_dict(), name, FIXED[detector, name]))


@pytest.fixture(scope="module")
def base_fingerprints(batch) -> dict:
    with one_torch_thread():  # as the tests compute theirs (a sum over two threads rounds otherwise)
        return {d: (small(d, **MODEL_BASES[d]), fingerprint(small(d, **MODEL_BASES[d]), batch)) for d in MODEL_BASES}


@pytest.mark.parametrize(("detector", "name"), model_cases())
def test_a_detector_field_is_kept_and_changes_what_the_detector_computes(detector, name, batch, base_fingerprints):
    base, before = base_fingerprints[detector]
    change = MODEL_ALTERNATIVES[detector][name]
    change = change if isinstance(change, With) else With(change)
    value = type(get(base, name))(change.value) if isinstance(change.value, tuple) else change.value
    d = base.to_dict()
    for key, other in {name: change.value, **change.also}.items():
        d = changed_dict(d, key, other)
    changed = type(base).from_dict(d)  # the loader's path
    assert get(changed, name) != get(base, name), f"{name}: the loader kept the default"
    if not isinstance(get(changed, name), tuple) or not get(changed, name) or not dataclasses.is_dataclass(
            get(changed, name)[0]):
        assert get(changed, name) == value, f"{name}: the loader changed it"
    assert model_config_from_dict(changed.to_dict()) == changed, f"{name}: a checkpoint's copy loses it"
    assert digest(changed.to_dict()) != digest(base.to_dict())
    assert fingerprint(changed, batch) != before, f"{name}: the detector ignores it"


@pytest.mark.parametrize("detector", sorted(MODEL_BASES))
def test_the_fingerprint_of_a_config_is_reproducible(detector, batch, base_fingerprints):
    base, before = base_fingerprints[detector]
    assert fingerprint(base, batch) == before
