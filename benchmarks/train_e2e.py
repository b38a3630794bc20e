"""A whole training end to end (`lerojd train`, as the workflow runs it), this revision against a baseline.

Runs the same `lerojd train` command (one torch thread, the workflow's setting) on the same prepared data
from this revision and from a temporary git worktree of `--baseline REV`, alternating the two `--repeats`
times so that both see the same machine load, and prints each run's wall time, CPU time, epochs and test
SR 3D mAP, then the ratio of the medians. The data are a workflow's outputs (`results/data/{vod,split,base}`
of a `snakemake` run of the default config: `snakemake results/data/base/indices.npz
results/data/split/train.txt` makes them).

    .venv/bin/python benchmarks/train_e2e.py --results results --dataset R --baseline 302b1d6 --repeats 2
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def train_command(tree: Path, results: Path, modality: str, out: Path, seed: int) -> list[str]:
    data = results / "data"
    cmd = [sys.executable, "-m", "lerojd.cli", "train", "--data-root", str(data / "vod"),
           "--split-dir", str(data / "split"), "--base", str(data / "base/indices.npz"), "--modality", modality,
           "--model-config", str(tree / "config/models/pointpillars.yaml"), "--scale", "small",
           "--train-config", str(tree / "config/train/small.yaml"), "--stage", "first", "--seed", str(seed),
           "--weights-out", str(out / "weights.pt"), "--metrics-out", str(out / "metrics.json"),
           "--log", str(out / "train.log"), "--checkpoint-dir", str(out / "ckpt"), "--no-progress"]
    return cmd


def timed_run(tree: Path, args, out: Path) -> dict:
    """One training from `tree`'s package and configs; wall and CPU seconds, epochs, test SR mAP."""
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS="1")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    # cwd outside both trees: `python -m` puts the working directory ahead of PYTHONPATH
    subprocess.run(train_command(tree, args.results, args.dataset, out, args.seed), check=True, env=env,
                   capture_output=True, cwd=out.parent)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    metrics = json.loads((out / "metrics.json").read_text())
    return {"wall_s": wall, "cpu_s": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime),
            "epochs": metrics["epochs_run"], "precision": metrics.get("precision", "fp32"),
            "sr_map": metrics["test"]["sr"]["mAP"]["3d"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=Path("results"), help="a workflow's results folder")
    parser.add_argument("--dataset", default="R", choices=("R", "L", "RL"), help="modality at fraction 1")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--baseline", required=True, metavar="REV", help="git revision to compare with")
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    args.results = args.results.resolve()
    runs: dict[str, list[dict]] = {"this": [], "baseline": []}
    with tempfile.TemporaryDirectory(prefix="lerojd_e2e_") as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(tree), args.baseline],
                       check=True, capture_output=True)
        try:
            for i in range(args.repeats):
                for name, root in (("baseline", tree), ("this", REPO)):
                    r = timed_run(root, args, Path(tmp) / f"{name}{i}")
                    runs[name].append(r)
                    print(f"{name:>8} #{i}: {r['wall_s']:.1f} s wall, {r['cpu_s']:.1f} s CPU, {r['epochs']} epochs, "
                          f"{r['precision']}, test SR 3D mAP {r['sr_map']:.2f}", flush=True)
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(tree)], check=False)
    med = {k: {m: statistics.median(r[m] for r in v) for m in ("wall_s", "cpu_s")} for k, v in runs.items()}
    per_epoch = {k: statistics.median(r["cpu_s"] / r["epochs"] for r in v) for k, v in runs.items()}
    b, t = med["baseline"], med["this"]
    print(f"{args.dataset} seed {args.seed}: median wall {b['wall_s']:.1f} -> {t['wall_s']:.1f} s "
          f"({b['wall_s'] / t['wall_s']:.2f}x), CPU {b['cpu_s']:.1f} -> {t['cpu_s']:.1f} s "
          f"({b['cpu_s'] / t['cpu_s']:.2f}x); CPU per epoch {per_epoch['baseline']:.2f} -> "
          f"{per_epoch['this']:.2f} s ({per_epoch['baseline'] / per_epoch['this']:.2f}x)")


if __name__ == "__main__":
    main()
