"""Inference that `lerojd train` (its val and test evaluation) and `lerojd predict` share: the device, the frame
assembly of a run's modality, a model's detections on a dataset as KITTI labels, and their evaluation. One code
path, so that the detections `lerojd predict` writes are those the training's test evaluation scored."""

from __future__ import annotations

from pathlib import Path

import torch

from lerojd.data.dataset import DetectionDataset, FrameAssembler, load_index_set, modality_sensors
from lerojd.data.features import AssemblyConfig
from lerojd.data.predictions import detections_to_labels
from lerojd.data.vod import Labels, VodLayout
from lerojd.errors import ConfigError
from lerojd.evaluation.folder import DEFAULT_REGIONS, evaluate
from lerojd.models import batch_to, collate

MODEL_KEYS = ("frame", "points", "gt_boxes", "gt_labels")  # the sample keys the detector's collate takes


def choose_device(name: str | None) -> torch.device:
    """The torch device asked for, or CUDA when one is available, else the CPU."""
    return torch.device(name or ("cuda" if torch.cuda.is_available() else "cpu"))


def frame_assembler(data_root: Path, modality: str, base: Path | None, thin: Path | None,
                    config: AssemblyConfig) -> FrameAssembler:
    """The frames of a modality as a run reads them: radar scans and the lidar rows of the base and thinned
    index sets (a lidar modality needs the base set)."""
    use_lidar, _ = modality_sensors(modality)
    if use_lidar and base is None:
        raise ConfigError(f"modality {modality} needs the base lidar index set (--base)")
    layout = VodLayout(data_root, radar_scans=config.radar_scans)
    return FrameAssembler(layout, modality, base=load_index_set(base) if use_lidar else None,
                          thin=load_index_set(thin), config=config)


def collate_model_inputs(samples: list[dict]) -> dict:
    return collate([{k: s[k] for k in MODEL_KEYS} for s in samples])


@torch.no_grad()
def predict_labels(model, dataset: DetectionDataset, device, batch_size: int) -> dict[str, Labels]:
    """Detections of every frame of `dataset` as KITTI camera-frame labels (with scores and 2D boxes)."""
    model.eval()
    out = {}
    for start in range(0, len(dataset), batch_size):
        samples = [dataset[i] for i in range(start, min(start + batch_size, len(dataset)))]
        dets = model.decode(model(batch_to(collate_model_inputs(samples), device)))
        for sample, det in zip(samples, dets, strict=True):
            frame = sample["frame"]
            out[frame] = detections_to_labels(det["boxes"].cpu().numpy(), det["scores"].cpu().numpy(),
                                              det["labels"].cpu().numpy(),
                                              dataset.assembler.layout.calib(frame))
    return out


def ground_truth(dataset: DetectionDataset) -> dict[str, Labels]:
    """Camera-frame label rows of every frame of `dataset` (the evaluator's ground truth)."""
    return {f: dataset.assembler.labels(f) for f in dataset.frames}


def evaluate_split(model, dataset: DetectionDataset, gt: dict[str, Labels], device, batch_size: int,
                   regions=DEFAULT_REGIONS, recall_points: int = 11) -> dict:
    """Evaluator metrics {region: {class: {"3d", "bev"}, "mAP": ...}} (every region of `regions`) of a split."""
    return evaluate(gt, predict_labels(model, dataset, device, batch_size), regions=regions,
                    recall_points=recall_points)
