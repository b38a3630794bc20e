"""`lerojd train`: train one model (an SSTM, one stage of an MSTM chain, a teacher); see lerojd.training.engine.

Outputs: `--weights-out` (the selected epoch's self-describing checkpoint), `--metrics-out` (JSON) and
`--log`. Epoch checkpoints go to `--checkpoint-dir`, beside the declared outputs: a killed run restarted
with the same command continues from there (Snakemake deletes declared outputs before a rerun).
The val (epoch selection) and test evaluations use `--regions-file` and `--recall-points`, the settings
`lerojd evaluate` takes (the workflow passes both the same `evaluation.*`).

`--init W` starts from another run's weights with a fresh optimiser and one-cycle schedule (the paper's
stages); `--continue-schedule` instead takes over W's Adam state and schedule position, as the release's
MSTM driver did (`--ckpt`), and the stage then ends when the inherited schedule does, at the latest.

`--kd-config F --teacher-weights T --teacher-modality M [--teacher-thin S] [--kd-variant V]` trains a
distilled student (lerojd.kd): it starts from T's weights (unless `--init` names others), with the epoch
limit and peak LR of F, and adds the KD terms of F's variant (or V) computed against the frozen teacher T
on its own cloud (modality M, lidar thinned by S) of the same augmented frames.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lerojd.data.features import MODALITIES
from lerojd.errors import ConfigError
from lerojd.evaluation.folder import DEFAULT_REGIONS, load_regions_file
from lerojd.kd import VARIANTS, KDSpec, load_kd_config, student_train_config
from lerojd.models import load_model_config
from lerojd.training.config import STAGES, load_train_config
from lerojd.training.engine import RunSpec, train


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data-root", type=Path, required=True, help="VoD root (real or mini-VoD)")
    parser.add_argument("--split-dir", type=Path, required=True, help="holds train/val/test.txt")
    parser.add_argument("--base", type=Path, help="base lidar index set (required for L and RL)")
    parser.add_argument("--thin", type=Path, help="thinned lidar index set (omit for fraction 1)")
    parser.add_argument("--modality", choices=MODALITIES, required=True, help="L, RL or R")
    parser.add_argument("--model-config", type=Path, required=True, help="config/models/pointpillars.yaml")
    parser.add_argument("--scale", required=True, help="model scale in the model config: small or paper")
    parser.add_argument("--train-config", type=Path, required=True, help="e.g. config/train/small.yaml")
    parser.add_argument("--stage", choices=STAGES, default="first",
                        help="first (a first stage or an SSTM) or refine (an MSTM refinement stage)")
    parser.add_argument("--init", type=Path, help="weights of another run to start from")
    parser.add_argument("--continue-schedule", action="store_true",
                        help="with --init: continue its optimiser and one-cycle schedule (the release)")
    parser.add_argument("--seed", type=int, default=0, help="seeds init, loader order, augmentation")
    parser.add_argument("--weights-out", type=Path, required=True, help="final weights (.pt)")
    parser.add_argument("--metrics-out", type=Path, required=True, help="metrics JSON")
    parser.add_argument("--log", type=Path, required=True, help="training log (appended to on resume)")
    parser.add_argument("--checkpoint-dir", type=Path, required=True, help="epoch checkpoints of this run")
    parser.add_argument("--keep-checkpoints", action="store_true", help="keep checkpoints after success")
    parser.add_argument("--device", help="torch device (default: cuda when available, else cpu)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--regions-file", type=Path,
                        help="regions of the val / test evaluation, as for lerojd evaluate (default entire, "
                             "corridor, sr, mr)")
    parser.add_argument("--recall-points", type=int, choices=(11, 40), default=11,
                        help="AP over 11 (VoD, default) or 40 recall points, val and test")
    parser.add_argument("--handoff", type=Path,
                        help="also write the test prediction files and their evaluation here, for lerojd predict / "
                             "evaluate --handoff to take over (lerojd.training.handoff)")
    kd = parser.add_argument_group("knowledge distillation (a student of a frozen teacher)")
    kd.add_argument("--kd-config", type=Path, help="e.g. config/kd/small.yaml: variant, weights, schedule")
    kd.add_argument("--kd-variant", choices=VARIANTS, help="override the KD config's variant")
    kd.add_argument("--teacher-weights", type=Path, help="the teacher's weights (.pt); also the default --init")
    kd.add_argument("--teacher-modality", choices=MODALITIES, help="the teacher's modality: L or RL (or R)")
    kd.add_argument("--teacher-thin", type=Path, help="the teacher's thinned lidar index set (omit for 1)")


def main(args: argparse.Namespace) -> None:
    if args.continue_schedule and args.init is None:
        raise ConfigError("--continue-schedule needs --init (the run whose schedule to continue)")
    train_config, kd, init = load_train_config(args.train_config), kd_spec(args), args.init
    if kd is not None:
        train_config = student_train_config(train_config, kd.config, args.stage)
        init = init if init is not None else kd.teacher_weights  # a student starts from its teacher
    spec = RunSpec(
        data_root=args.data_root, split_dir=args.split_dir, modality=args.modality,
        model_config=load_model_config(args.model_config, args.scale),
        train_config=train_config, weights_out=args.weights_out,
        metrics_out=args.metrics_out, log=args.log, checkpoint_dir=args.checkpoint_dir, stage=args.stage,
        base=args.base, thin=args.thin, init=init, continue_schedule=args.continue_schedule,
        seed=args.seed,
        progress=not args.no_progress, keep_checkpoints=args.keep_checkpoints, device=args.device, kd=kd,
        regions=load_regions_file(args.regions_file) if args.regions_file is not None else dict(DEFAULT_REGIONS),
        recall_points=args.recall_points, regions_file=args.regions_file, handoff=args.handoff,
    )
    metrics = train(spec)
    select = metrics["selection"]
    print(f"train {args.modality} ({args.stage}, seed {args.seed}): best epoch {metrics['best_epoch']} of "
          f"{metrics['epochs_run']}, test {select['region']} {select['kind']} mAP "
          f"{metrics['test'][select['region']]['mAP'][select['kind']]:.2f}, {metrics['wall_time_s']:.0f} s")


def kd_spec(args: argparse.Namespace) -> KDSpec | None:
    """The KD part of the command line, or None; ConfigError for an incomplete or inconsistent one."""
    kd_args = ("kd_variant", "teacher_weights", "teacher_modality", "teacher_thin")
    if args.kd_config is None:
        given = [f"--{a.replace('_', '-')}" for a in kd_args if getattr(args, a) is not None]
        if given:
            raise ConfigError(f"{', '.join(given)}: only with --kd-config")
        return None
    if args.teacher_weights is None or args.teacher_modality is None:
        raise ConfigError("--kd-config needs --teacher-weights and --teacher-modality")
    if args.continue_schedule:
        raise ConfigError("a distilled student starts a fresh schedule; --continue-schedule does not apply")
    config = load_kd_config(args.kd_config)
    if args.kd_variant is not None:
        config = config.with_variant(args.kd_variant)
    return KDSpec(config=config, teacher_weights=args.teacher_weights, teacher_modality=args.teacher_modality,
                  teacher_thin=args.teacher_thin)
