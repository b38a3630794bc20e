"""The KD terms of real student training steps on the mini-VoD, beside what the release computes differently.

A distilled student's first steps (epoch 0's first `--batches` batches; the student at its teacher's weights,
as `lerojd train` starts it, or at `--student-weights`; train mode, the run's augmentation and precision) on
the data and teacher that a workflow run built in `--workdir`
(`results/runs/pointpillars/<teacher>/seed<N>/weights.pt`; `benchmarks/kd_anchor_sets.py` builds them).
Per batch, and as the mean over the batches, it prints:

- the logit-KD classification term lambda_l-cls L_l-cls with lerojd's normaliser (the channel sum per BEV
  location, averaged over the locations, as the release) and with the earlier mean over every element, and
  the total loss of the step (`Distiller.loss`) with each (docs/distillation.md, section 2);
- the anchors logit-KD regression uses per frame: the teacher's confident ones (max class probability >=
  `logit_score_thresh`) and the student's positives on its detection loss's GT set (label-KD's merged set for
  `joint`), and lambda_l-reg L_l-reg on each (docs/deviations.md, section 4.1);
- label-KD's merged set (docs/deviations.md, section 4.2): the teacher boxes above tau, how many of them the
  duplicate filter drops, and how many anchors get another label or box target than in the release's merge
  (teacher boxes first, then GT, no filter).

    .venv/bin/python benchmarks/kd_step.py --workdir /tmp/kd_anchor_sets --seed 1 --batches 8 --variant logit

The assignment of the student's anchors that `student_positive` adds to a step is timed too (median, ms).
"""

from __future__ import annotations

import argparse
import copy
import json
import statistics
import time
from pathlib import Path

import torch
import torch.nn.functional as F

from lerojd.data.dataset import epoch_batches
from lerojd.kd import KDSpec, build_distiller, collate_with_teacher, load_kd_config, student_train_config
from lerojd.kd.losses import confident_anchors, logit_cls_loss, logit_reg_loss, merge_teacher_boxes
from lerojd.models import build_detector, load_model_config
from lerojd.models.parts.losses import anchor_targets
from lerojd.runtime.precision import resolve_precision
from lerojd.training import checkpoint
from lerojd.training.config import load_train_config
from lerojd.training.engine import RunSpec, build_datasets

REPO = Path(__file__).resolve().parents[1]


def student_spec(args: argparse.Namespace, kd_path: Path) -> RunSpec:
    """The RunSpec `lerojd train` builds for the workflow's student of `args.teacher` (outputs unused)."""
    results = args.workdir / "results"
    kd = load_kd_config(kd_path).with_variant(args.variant)
    teacher = results / f"runs/pointpillars/{args.teacher}/seed{args.seed}/weights.pt"
    unused = Path("/nonexistent")
    return RunSpec(data_root=results / "data/vod", split_dir=results / "data/split", modality="R",
                   model_config=load_model_config(REPO / "config/models/pointpillars.yaml", args.scale),
                   train_config=student_train_config(load_train_config(args.train_config), kd),
                   weights_out=unused, metrics_out=unused, log=unused, checkpoint_dir=unused,
                   base=results / "data/base/indices.npz", init=teacher, seed=args.seed,
                   kd=KDSpec(config=kd, teacher_weights=teacher, teacher_modality=args.teacher_modality))


def release_merge(gt_boxes: torch.Tensor, detections: list[dict], tau: torch.Tensor) -> torch.Tensor:
    """The release's label-KD set (its LABEL_ASSIGN_KD with USE_GT and GT_FIRST false): per frame the teacher
    boxes above tau, then the GT rows, no duplicate filter; (B, G', 8) zero-padded as `merge_teacher_boxes`."""
    frames = []
    for sample, det in zip(gt_boxes, detections, strict=True):
        keep = det["scores"] > tau[det["labels"].long()]
        teacher = torch.cat([det["boxes"][keep], (det["labels"][keep] + 1).to(gt_boxes.dtype)[:, None]], dim=1)
        frames.append(torch.cat([teacher, sample[sample[:, 7] > 0]], dim=0))
    out = gt_boxes.new_zeros((len(frames), max(len(f) for f in frames), 8))
    for i, f in enumerate(frames):
        out[i, : len(f)] = f
    return out


def label_kd_effect(model, gt: torch.Tensor, detections: list[dict], cfg) -> dict[str, int]:
    """Teacher boxes above tau, those the duplicate filter drops, and anchors whose assignment differs from
    the release's merge (label, or box target of a positive)."""
    tau = torch.tensor(cfg.tau)
    ours = merge_teacher_boxes(gt, detections, tau, cfg.label_duplicate_iou)
    release = release_merge(gt, detections, tau)
    above = sum(int((d["scores"] > tau[d["labels"].long()]).sum()) for d in detections)
    n_gt = int((gt[..., 7] > 0).sum())
    kept = int((ours[..., 7] > 0).sum()) - n_gt
    labels_o, targets_o = anchor_targets(model, ours)
    labels_r, targets_r = anchor_targets(model, release)
    both_pos = (labels_o > 0) & (labels_r > 0)
    moved = both_pos & ~torch.isclose(targets_o, targets_r, atol=1e-6).all(dim=-1)
    return {"gt": n_gt, "teacher_above_tau": above, "teacher_kept": kept,
            "positives_ours": int((labels_o > 0).sum()), "positives_release": int((labels_r > 0).sum()),
            "anchors_other_label": int((labels_o != labels_r).sum()), "positives_other_target": int(moved.sum())}


def step_figures(model, distiller, batch: dict) -> dict:
    """The figures of one batch (module docstring); the student's weights are not changed."""
    cfg, w = distiller.cfg, distiller.cfg.weights
    torch.manual_seed(0)
    total, parts = distiller.loss(model, batch)
    with torch.no_grad():
        torch.manual_seed(0)  # the same forward pass as inside the loss
        preds, t_preds = model(batch), distiller.teacher(batch)
        detections = distiller.teacher.detections(t_preds)
        gt = batch["gt_boxes"]
        if "label" in cfg.terms:
            gt = merge_teacher_boxes(gt, detections, torch.tensor(cfg.tau), cfg.label_duplicate_iou)
        new = w.l_cls * logit_cls_loss(preds["cls"], t_preds["cls"])
        old = w.l_cls * F.mse_loss(torch.sigmoid(preds["cls"]), torch.sigmoid(t_preds["cls"]))  # the earlier mean
        t0 = time.perf_counter()
        labels, _ = anchor_targets(model, gt)
        assign_ms = (time.perf_counter() - t0) * 1000
        sets = {"teacher_confident": confident_anchors(t_preds["cls"], model.cfg.num_classes,
                                                       cfg.logit_score_thresh),
                "student_positive": labels > 0}
        code_weights = preds["box"].new_tensor(model.cfg.code_weights)
        l_reg = {k: w.l_reg * float(logit_reg_loss(preds["box"], t_preds["box"], m, beta=model.cfg.smooth_l1_beta,
                                                   code_weights=code_weights)) for k, m in sets.items()}
        label = label_kd_effect(model, batch["gt_boxes"], detections, cfg)
    total = float(total.detach())
    return {"total": total, "total_old_l_cls": total - float(new) + float(old), "l_cls": float(new),
            "l_cls_old": float(old), "parts": parts, "assign_ms": assign_ms,
            "anchors_per_frame": {k: m.sum(dim=1).tolist() for k, m in sets.items()}, "l_reg": l_reg,
            "label_kd": label}


def mean_of(rows: list[dict], key: str) -> float:
    return statistics.fmean(r[key] for r in rows)


def print_summary(rows: list[dict]) -> None:
    for i, r in enumerate(rows):
        print(f"batch {i}: lambda*L_l-cls {r['l_cls']:.3e} (old {r['l_cls_old']:.3e}), total {r['total']:.4f} "
              f"(old {r['total_old_l_cls']:.4f}); anchors/frame {r['anchors_per_frame']}; "
              f"lambda*L_l-reg {r['l_reg']}; label-KD {r['label_kd']}")
    ratio = mean_of(rows, "l_cls") / mean_of(rows, "l_cls_old")
    print(f"\nmean over {len(rows)} batches: lambda_l-cls L_l-cls {mean_of(rows, 'l_cls'):.3e} (old normaliser "
          f"{mean_of(rows, 'l_cls_old'):.3e}, ratio {ratio:.1f}); total loss {mean_of(rows, 'total'):.6f} "
          f"(old {mean_of(rows, 'total_old_l_cls'):.6f})")
    for name in ("teacher_confident", "student_positive"):
        per_frame = [n for r in rows for n in r["anchors_per_frame"][name]]
        reg = statistics.fmean(r["l_reg"][name] for r in rows)
        print(f"  {name}: {statistics.fmean(per_frame):.1f} anchors per frame (min {min(per_frame)}, max "
              f"{max(per_frame)}, {sum(n == 0 for n in per_frame)} of {len(per_frame)} frames none); "
              f"lambda_l-reg L_l-reg {reg:.4f}")
    label = {k: sum(r["label_kd"][k] for r in rows) for k in rows[0]["label_kd"]}
    print(f"  label-KD over the batches: {label}")
    print(f"  student anchor assignment: median {statistics.median(r['assign_ms'] for r in rows):.1f} ms per batch")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", type=Path, required=True, help="a workflow directory with data and the teacher")
    ap.add_argument("--teacher", default="sstm-RL-f1", help="the teacher's experiment id")
    ap.add_argument("--teacher-modality", default="RL")
    ap.add_argument("--seed", type=int, default=0, help="the student's (and its teacher's) seed")
    ap.add_argument("--variant", default="joint", help="KD variant of the student")
    ap.add_argument("--kd-config", type=Path, default=REPO / "config/kd/small.yaml")
    ap.add_argument("--train-config", type=Path, default=REPO / "config/train/small.yaml")
    ap.add_argument("--scale", default="small")
    ap.add_argument("--batches", type=int, default=8, help="the first N batches of epoch 0")
    ap.add_argument("--student-weights", type=Path,
                    help="a trained student's weights.pt (default: the teacher's, as a student's first step)")
    ap.add_argument("--json", type=Path, help="also write the figures here")
    args = ap.parse_args()
    args.workdir = args.workdir.resolve()
    torch.set_num_threads(1)
    spec = student_spec(args, args.kd_config)
    precision = resolve_precision(spec.train_config.precision, torch.device("cpu"))
    checkpoint.seed_everything(spec.seed)
    train = build_datasets(spec)["train"]
    model = build_detector(spec.model_config)
    model.load_state_dict(checkpoint.load(args.student_weights or spec.init)["model"])  # default: the teacher's
    model.precision = precision
    model.train()
    distiller = build_distiller(spec.kd, spec.model_config, "cpu", precision)
    batches = epoch_batches(len(train), spec.train_config.batch_size, spec.seed, 0)[: args.batches]
    start = copy.deepcopy(model.state_dict())
    rows = []
    for keys in batches:  # each batch meets the student as its first step does (BatchNorm statistics too)
        model.load_state_dict(start)
        rows.append(step_figures(model, distiller, collate_with_teacher([train[k] for k in keys])))
    print(f"student of {args.teacher} seed {args.seed} ({args.student_weights or 'at the teacher weights'}), "
          f"variant {args.variant}, precision {precision}, batch {spec.train_config.batch_size}")
    print_summary(rows)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
