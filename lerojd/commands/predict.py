"""`lerojd predict`: a trained model's detections on one split, as KITTI label files with scores.

The model, its config and the data assembly (radar scans, FOV filter) come from the checkpoint; the
modality defaults to the one it was trained on. One `<frame>.txt` per frame of the split (empty when
nothing was detected) is written into `--out-dir`, which appears whole or not at all.

`--handoff DIR` (a training's `lerojd train --handoff DIR`) copies the files that training wrote for this
split when its key is this call's (lerojd.training.handoff): the same files, without loading torch, the model or the
frames. Otherwise, or when the stored files fail their checksums, it predicts as without the option.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lerojd.commands import DATA_ROOT_HELP
from lerojd.data.features import MODALITIES
from lerojd.runtime import runlock
from lerojd.training import handoff


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--weights", type=Path, required=True, help="weights written by lerojd train")
    parser.add_argument("--data-root", type=Path, required=True, help=DATA_ROOT_HELP)
    parser.add_argument("--split-dir", type=Path, required=True, help="folder with <split>.txt")
    parser.add_argument("--split", default="test", help="split file name without .txt (default: test)")
    parser.add_argument("--base", type=Path, help="base lidar index set (required for L and RL)")
    parser.add_argument("--thin", type=Path, help="thinned lidar index set (omit for fraction 1)")
    parser.add_argument("--modality", choices=MODALITIES, help="default: the model's own")
    parser.add_argument("--out-dir", type=Path, required=True, help="folder of KITTI prediction files")
    parser.add_argument("--batch-size", type=int, help="frames per forward pass (default: train config)")
    parser.add_argument("--device", help="torch device (default: cuda when available, else cpu)")
    parser.add_argument("--handoff", type=Path,
                        help="folder of a training's --handoff: take its files when they are this call's")


def predict(*, weights: Path, data_root: Path, split_dir: Path, split: str, out_dir: Path,
            base: Path | None = None, thin: Path | None = None, modality: str | None = None,
            batch_size: int | None = None, device: str | None = None) -> int:
    """Write the prediction files; returns the number of detections written."""
    # imported here: a hand-over needs none of them (torch and the detectors take about 1.5 s to import)
    from lerojd.data.dataset import DetectionDataset
    from lerojd.data.predictions import write_prediction_folder
    from lerojd.data.vod import read_frame_ids
    from lerojd.models import build_detector, model_config_from_dict
    from lerojd.runtime.precision import resolve_precision
    from lerojd.training import checkpoint
    from lerojd.training.config import TrainConfig
    from lerojd.training.inference import choose_device, frame_assembler, predict_labels

    dev = choose_device(device)
    ckpt = checkpoint.load(weights, map_location=dev)
    model_cfg = model_config_from_dict(ckpt["model_config"], where=str(weights))
    train_cfg = TrainConfig.from_dict(ckpt["train_config"], where=f"{weights}: train_config")
    assembler = frame_assembler(data_root, modality or ckpt["run"]["modality"], base, thin, train_cfg.data)
    frames = read_frame_ids(Path(split_dir) / f"{split}.txt")
    dataset = DetectionDataset(assembler, frames, point_range=model_cfg.point_cloud_range)
    model = build_detector(model_cfg).to(dev)
    model.load_state_dict(ckpt["model"])
    # the training's own precision, so that these detections are the ones its test evaluation scored
    model.precision = ckpt["run"].get("precision") or resolve_precision(train_cfg.precision, dev)
    labels = predict_labels(model, dataset, dev, batch_size or train_cfg.eval_batch_size)
    write_prediction_folder(out_dir, frames, labels)
    return sum(len(v) for v in labels.values())


def main(args: argparse.Namespace) -> None:
    with runlock.hold(runlock.run_folder(args.out_dir, args.weights), "lerojd predict"):  # one writer per run
        predict_or_take_over(args)


def predict_or_take_over(args: argparse.Namespace) -> None:
    if args.handoff is not None:
        key = handoff.predict_key(weights=args.weights, data_root=args.data_root,
                                  split_file=args.split_dir / f"{args.split}.txt", base=args.base, thin=args.thin,
                                  modality=args.modality, batch_size=args.batch_size, device=args.device)
        why_not = handoff.take(args.handoff, handoff.PREDICTIONS, key, args.out_dir)
        if why_not is None:
            print(f"predict {args.split}: the files of {args.handoff} (this model's training, same inputs and "
                  f"code) copied to {args.out_dir}")
            return
        print(f"lerojd predict: not taken over from {args.handoff}: {why_not}; predicting", file=sys.stderr)
    n = predict(weights=args.weights, data_root=args.data_root, split_dir=args.split_dir, split=args.split,
                out_dir=args.out_dir, base=args.base, thin=args.thin, modality=args.modality,
                batch_size=args.batch_size, device=args.device)
    print(f"predict {args.split}: {n} detections written to {args.out_dir}")
