"""Logit-KD regression on the teacher's confident anchors vs the student's positive anchors: students' test mAP.

Runs the workflow (`snakemake` in `--workdir`, as benchmarks/baselines.py) for the data and the teacher
(`--teacher`, default `sstm-RL-f1`) at every seed, then trains one radar student per anchor set
(`logit_reg_anchors`: teacher_confident, student_positive) and seed with the command line the workflow's
train rule gives a KD student (`--kd-variant`, default logit), predicts and evaluates its test split as the
workflow does, and prints the test 3D mAP of SR (0-30 m), MR (30-50 m) and the entire area as mean +- std
over the seeds, and the per-seed differences between the sets (docs/deviations.md, section 4.1).
`--with-init` adds each seed's Init-only student (variant init) as a reference row. Each student's KD
config is `--kd-config` with only `logit_reg_anchors` changed; students go to
`<workdir>/kd_anchor_sets/<set>/seed<N>/`, and a second call reuses those that have their
`test_metrics.json`. `--no-workflow` skips the snakemake call and takes the data and teachers in
`--workdir` as they are (e.g. teachers trained before a change to the package code, which would otherwise
retrain them: a teacher's training does not involve the KD code).

    .venv/bin/python benchmarks/kd_anchor_sets.py --workdir /tmp/kd_anchor_sets --seeds 0 1 2 3 4 --with-init
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
SETS = ("teacher_confident", "student_positive")
REGIONS = ("sr", "mr", "entire")
BIN = Path(sys.executable).parent


def run(cmd: list[str], log: Path | None = None) -> None:
    print("$", " ".join(cmd), flush=True)
    # one thread per training, as the workflow's; its shell commands call `lerojd` from this environment
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"}
    if log is None:
        subprocess.run(cmd, check=True, cwd=REPO, env=env)
        return
    with log.open("w") as out:
        subprocess.run(cmd, check=True, cwd=REPO, env=env, stdout=out, stderr=subprocess.STDOUT)


def build_teachers(args: argparse.Namespace) -> None:
    targets = [f"results/runs/pointpillars/{args.teacher}/seed{s}/weights.pt" for s in args.seeds]
    targets += ["results/data/evaluation_regions.json"]
    seeds = "[" + ",".join(str(s) for s in args.seeds) + "]"
    run([str(BIN / "snakemake"), "-s", str(REPO / "Snakefile"), "--directory", str(args.workdir), "--configfile",
         str(REPO / "config/config.yaml"), "--config", f"seeds={seeds}", "detectors=[pointpillars]",
         "--cores", str(args.cores), "--", *targets])


def kd_config(args: argparse.Namespace, name: str) -> Path:
    """The KD config of the students `name`: --kd-config, with `logit_reg_anchors` = name for an anchor set."""
    doc = yaml.safe_load(args.kd_config.read_text())
    path = args.workdir / f"kd_anchor_sets/{name}/kd.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump({**doc, "logit_reg_anchors": name} if name in SETS else doc, sort_keys=False))
    return path


def train_student(args: argparse.Namespace, name: str, seed: int) -> Path:
    """Train, predict and evaluate one student (an anchor set's, or "init"); returns its test_metrics.json."""
    data, out = args.workdir / "results/data", args.workdir / f"kd_anchor_sets/{name}/seed{seed}"
    metrics = out / "test_metrics.json"
    if metrics.is_file():
        return metrics
    out.mkdir(parents=True, exist_ok=True)
    teacher = args.workdir / f"results/runs/pointpillars/{args.teacher}/seed{seed}/weights.pt"
    common = ["--data-root", str(data / "vod"), "--split-dir", str(data / "split"),
              "--base", str(data / "base/indices.npz"), "--modality", "R"]
    variant = "init" if name == "init" else args.variant
    run([str(BIN / "lerojd"), "train", *common, "--stage", "first", "--kd-config", str(kd_config(args, name)),
         "--kd-variant", variant, "--teacher-weights", str(teacher), "--teacher-modality", args.teacher_modality,
         "--model-config", str(REPO / "config/models/pointpillars.yaml"), "--scale", "small",
         "--train-config", str(REPO / "config/train/small.yaml"), "--seed", str(seed), "--no-progress",
         "--regions-file", str(data / "evaluation_regions.json"), "--recall-points", "11",
         "--weights-out", str(out / "weights.pt"), "--metrics-out", str(out / "metrics.json"),
         "--log", str(out / "train.log"), "--checkpoint-dir", str(out / "checkpoints")], out / "train.progress.log")
    run([str(BIN / "lerojd"), "predict", "--weights", str(out / "weights.pt"), *common, "--split", "test",
         "--out-dir", str(out / "predictions/test")], out / "predict.log")
    run([str(BIN / "lerojd"), "evaluate", "--gt-dir", str(data / "vod/lidar/training/label_2"),
         "--pred-dir", str(out / "predictions/test"), "--frames", str(data / "split/test.txt"),
         "--regions-file", str(data / "evaluation_regions.json"), "--recall-points", "11", "--out", str(metrics)],
        out / "evaluate.log")
    return metrics


def stats(values: list[float]) -> tuple[float, float]:
    return statistics.fmean(values), statistics.stdev(values) if len(values) > 1 else 0.0


def summarize(metrics: dict[str, list[dict]]) -> dict:
    """{set: {region: [mean, std] of the test 3D mAP}, "per_seed": {region: [...]}}."""
    out = {}
    for name, runs in metrics.items():
        out[name] = {r: stats([m[r]["mAP"]["3d"] for m in runs]) for r in REGIONS}
        out[name]["per_seed"] = {r: [round(m[r]["mAP"]["3d"], 2) for m in runs] for r in REGIONS}
    return out


def paired_differences(metrics: dict[str, list[dict]]) -> dict[str, list[float]]:
    """Per region, teacher_confident's test 3D mAP minus student_positive's, seed by seed (the same teacher)."""
    return {r: [round(a[r]["mAP"]["3d"] - b[r]["mAP"]["3d"], 2)
                for a, b in zip(metrics[SETS[0]], metrics[SETS[1]], strict=True)] for r in REGIONS}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", type=Path, required=True, help="snakemake --directory (data and teachers)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--teacher", default="sstm-RL-f1", help="the teachers' experiment id")
    ap.add_argument("--teacher-modality", default="RL")
    ap.add_argument("--variant", default="logit", help="the students' KD variant")
    ap.add_argument("--kd-config", type=Path, default=REPO / "config/kd/small.yaml")
    ap.add_argument("--cores", type=int, default=1, help="snakemake --cores for the data and teachers")
    ap.add_argument("--json", type=Path, help="also write the summary here")
    ap.add_argument("--with-init", action="store_true",
                    help="also train each seed's Init-only student (the teacher's weights, no KD term) for reference")
    ap.add_argument("--no-workflow", action="store_true",
                    help="use the data and teachers already in --workdir as they are (no snakemake call)")
    args = ap.parse_args()
    args.workdir, args.kd_config = args.workdir.resolve(), args.kd_config.resolve()
    if not args.no_workflow:
        build_teachers(args)
    names = (*SETS, "init") if args.with_init else SETS
    metrics = {s: [json.loads(train_student(args, s, seed).read_text()) for seed in args.seeds] for s in names}
    summary = summarize(metrics)
    print(f"\nstudents ({args.variant}) of {args.teacher}, test 3D mAP (%), mean +- std over seeds {args.seeds}")
    for name, row in summary.items():
        cells = "  ".join(f"{r.upper()} {row[r][0]:.2f} +- {row[r][1]:.2f}" for r in REGIONS)
        print(f"  {name:<18} {cells}   per seed SR {row['per_seed']['sr']} MR {row['per_seed']['mr']}")
    diff = paired_differences(metrics)
    print("  teacher_confident - student_positive, per seed: " + "  ".join(
        f"{r.upper()} {diff[r]} (mean {statistics.fmean(diff[r]):+.2f})" for r in REGIONS))
    if args.json:
        args.json.write_text(json.dumps({"seeds": args.seeds, "summary": summary, "differences": diff}, indent=1))


if __name__ == "__main__":
    main()
