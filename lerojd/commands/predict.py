"""`lerojd predict`: a trained model's detections on one split, as KITTI label files with scores.

The model, its config and the data assembly (radar scans, FOV filter) come from the checkpoint; the
modality defaults to the one it was trained on. One `<frame>.txt` per frame of the split (empty when
nothing was detected) is written into `--out-dir`, which appears whole or not at all.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
from pathlib import Path

import torch

from lerojd import checkpoint
from lerojd.data.vod import VodLayout, read_frame_ids
from lerojd.datasets import MODALITIES, DetectionDataset, FrameAssembler, load_index_set, modality_sensors
from lerojd.errors import ConfigError
from lerojd.io import write_folder_manifest
from lerojd.models import build_detector, model_config_from_dict
from lerojd.precision import resolve_precision
from lerojd.predictions import write_prediction_file
from lerojd.train import predict_labels
from lerojd.train_config import TrainConfig


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--weights", type=Path, required=True, help="weights written by lerojd train")
    parser.add_argument("--data-root", type=Path, required=True, help="VoD root")
    parser.add_argument("--split-dir", type=Path, required=True, help="folder with <split>.txt")
    parser.add_argument("--split", default="test", help="split file name without .txt (default: test)")
    parser.add_argument("--base", type=Path, help="base lidar index set (required for L and RL)")
    parser.add_argument("--thin", type=Path, help="thinned lidar index set (omit for fraction 1)")
    parser.add_argument("--modality", choices=MODALITIES, help="default: the model's own")
    parser.add_argument("--out-dir", type=Path, required=True, help="folder of KITTI prediction files")
    parser.add_argument("--batch-size", type=int, help="frames per forward pass (default: train config)")
    parser.add_argument("--device", help="torch device (default: cuda when available, else cpu)")


def predict(*, weights: Path, data_root: Path, split_dir: Path, split: str, out_dir: Path,
            base: Path | None = None, thin: Path | None = None, modality: str | None = None,
            batch_size: int | None = None, device: str | None = None) -> int:
    """Write the prediction files; returns the number of detections written."""
    dev = torch.device(device or ("cuda" if torch.cuda.is_available() else "cpu"))
    ckpt = checkpoint.load(weights, map_location=dev)
    model_cfg = model_config_from_dict(ckpt["model_config"], where=str(weights))
    train_cfg = TrainConfig.from_dict(ckpt["train_config"], where=f"{weights}: train_config")
    modality = modality or ckpt["run"]["modality"]
    use_lidar, _ = modality_sensors(modality)
    if use_lidar and base is None:
        raise ConfigError(f"modality {modality} needs the base lidar index set (--base)")
    assembler = FrameAssembler(VodLayout(data_root, radar_scans=train_cfg.data.radar_scans), modality,
                               base=load_index_set(base) if use_lidar else None, thin=load_index_set(thin),
                               config=train_cfg.data)
    frames = read_frame_ids(Path(split_dir) / f"{split}.txt")
    dataset = DetectionDataset(assembler, frames, point_range=model_cfg.point_cloud_range)
    model = build_detector(model_cfg).to(dev)
    model.load_state_dict(ckpt["model"])
    # the training's own precision, so that these detections are the ones its test evaluation scored
    model.precision = ckpt["run"].get("precision") or resolve_precision(train_cfg.precision, dev)
    labels = predict_labels(model, dataset, dev, batch_size or train_cfg.eval_batch_size)

    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        for frame in frames:
            write_prediction_file(tmp / f"{frame}.txt", labels[frame])
        write_folder_manifest(tmp)  # `lerojd evaluate` checks the files against it
        if out_dir.exists():
            shutil.rmtree(out_dir)
        os.replace(tmp, out_dir)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    return sum(len(v) for v in labels.values())


def main(args: argparse.Namespace) -> None:
    n = predict(weights=args.weights, data_root=args.data_root, split_dir=args.split_dir, split=args.split,
                out_dir=args.out_dir, base=args.base, thin=args.thin, modality=args.modality,
                batch_size=args.batch_size, device=args.device)
    print(f"predict {args.split}: {n} detections written to {args.out_dir}")
