"""`lerojd predict`: the split asked for, scored as the training scored it (its precision), on the modality
asked for (docs/conventions.md, section 7)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import torch

from lerojd.commands.predict import predict
from lerojd.data.dataset import DetectionDataset, FrameAssembler
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import VodLayout, format_labels, read_frame_ids
from lerojd.models import build_detector, load_model_config
from lerojd.training import checkpoint
from lerojd.training.config import TrainConfig
from lerojd.training.inference import predict_labels
from tests.support.tiny_vod import write_tiny_vod

YAML = Path(__file__).resolve().parents[2] / "config/models/pointpillars.yaml"
pytestmark = pytest.mark.usefixtures("one_torch_thread")


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A checkpoint of an untrained small model whose class biases are spread out, so that it detects
    something everywhere (score threshold 0), recorded as a bf16 radar training."""
    root = tmp_path_factory.mktemp("predict")
    vod = write_tiny_vod(root / "vod", n_frames=4, split=(1, 2, 1))
    cfg = dataclasses.replace(load_model_config(YAML, "small"), score_thresh=0.0, nms_pre_max=64, nms_post_max=5)
    torch.manual_seed(0)
    model = build_detector(cfg)
    with torch.no_grad():
        model.head.conv_cls.bias.normal_(0.0, 1.0)
    train_cfg = TrainConfig(precision="auto")
    weights = root / "weights.pt"
    checkpoint.save(weights, {"model": model.state_dict(), "model_config": cfg.to_dict(),
                              "train_config": train_cfg.to_dict(), "run": {"modality": "R", "precision": "bf16"}})
    return vod, weights, model.eval(), cfg, train_cfg


def expected_files(vod, model, cfg, train_cfg, modality: str, precision: str, split: str) -> dict[str, str]:
    """What the model detects on the split's frames of `modality`, at `precision`, as prediction files."""
    base = IndexSet.load(vod["base"]) if "L" in modality else None
    assembler = FrameAssembler(VodLayout(vod["root"], radar_scans=train_cfg.data.radar_scans), modality, base=base,
                               config=train_cfg.data)
    frames = read_frame_ids(vod["split_dir"] / f"{split}.txt")
    model.precision = precision
    labels = predict_labels(model, DetectionDataset(assembler, frames, point_range=cfg.point_cloud_range), "cpu", 8)
    return {f"{frame}.txt": format_labels(labels[frame], with_score=True) for frame in frames}


def written(folder: Path) -> dict[str, str]:
    return {p.name: p.read_text() for p in sorted(folder.glob("*.txt"))}


def test_predict_writes_the_split_asked_for_at_the_trainings_precision(trained, tmp_path):
    vod, weights, model, cfg, train_cfg = trained
    n = predict(weights=weights, data_root=vod["root"], split_dir=vod["split_dir"], split="val", out_dir=tmp_path / "p",
                device="cpu")
    expected = expected_files(vod, model, cfg, train_cfg, "R", "bf16", "val")
    assert sorted(expected) == ["00001.txt", "00002.txt"] and n == 10
    assert written(tmp_path / "p") == expected
    assert expected != expected_files(vod, model, cfg, train_cfg, "R", "fp32", "val")  # the precision shows


def test_predict_takes_the_modality_asked_for(trained, tmp_path):
    vod, weights, model, cfg, train_cfg = trained
    predict(weights=weights, data_root=vod["root"], split_dir=vod["split_dir"], split="test", out_dir=tmp_path / "p",
            base=vod["base"], modality="RL", device="cpu")
    expected = expected_files(vod, model, cfg, train_cfg, "RL", "bf16", "test")
    assert written(tmp_path / "p") == expected
    assert expected != expected_files(vod, model, cfg, train_cfg, "R", "bf16", "test")
