"""`lerojd anchor-heights`: per-class median bottom heights, rounded to 0.05 m, written into every anchors block
of the model config (the base and any scale that lists its own)."""

from __future__ import annotations

import argparse

import numpy as np
import pytest
import yaml

from lerojd.commands import anchor_heights
from lerojd.data.vod import VodLayout, write_labels
from lerojd.models import load_model_config
from tests.support.tiny_vod import to_labels, write_tiny_vod
from tests.support.workflow_helpers import REPO


def test_measured_heights_are_rounded_to_5_cm_in_every_anchors_block(tmp_path):
    vod = write_tiny_vod(tmp_path / "vod", n_frames=3, split=(3, 0, 0))
    layout = VodLayout(vod["root"])
    for i, frame in enumerate(vod["frames"]):  # bottoms (radar frame): cars at -0.53 m, pedestrians at -0.63 m
        boxes = np.array([[10.0 + i, 2.0, -0.53 + 0.78, 3.9, 1.6, 1.56, 0.1],
                          [8.0, -2.0, -0.63 + 0.865, 0.8, 0.6, 1.73, 0.0]])
        write_labels(layout.label(frame), to_labels(boxes, ["Car", "Pedestrian"]), with_score=False)
    doc = yaml.safe_load((REPO / "config/models/pointpillars.yaml").read_text())
    doc["scales"]["small"]["anchors"] = [{**a, "bottom_height": 0.0} for a in doc["base"]["anchors"]]
    (tmp_path / "model.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    out = tmp_path / "measured.yaml"
    anchor_heights.main(argparse.Namespace(data_root=vod["root"], frames=vod["split_dir"] / "train.txt",
                                           model_config=tmp_path / "model.yaml", out=out))
    for scale, cyclist in (("paper", -0.8), ("small", 0.0)):  # no cyclist: the configured height stays
        heights = {a.name: a.bottom_height for a in load_model_config(out, scale).anchors}
        assert heights == pytest.approx({"Car": -0.55, "Pedestrian": -0.65, "Cyclist": cyclist}), scale
