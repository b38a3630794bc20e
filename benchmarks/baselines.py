"""The three baseline trainings (R^SSTM, L_1^SSTM, RL_1^SSTM) over N seeds, beside the paper's rows.

Runs the workflow itself (`snakemake` on the given config, in a work directory of its own) for the test
metrics of `sstm-R`, `sstm-L-f1` and `sstm-RL-f1` at every seed, then prints per model and class the test
3D AP in the short range (SR, 0-30 m) and the mid range (MR, 30-50 m) as mean +- std over the seeds, the
MR/SR ratio of the mean mAP, the per-seed SR mAP, and the paper's numbers for the same rows (VoD,
PointPillars; paper Tables 2 and 3, lerojd/report/paper_numbers.yaml). It also writes the figures as JSON
(`--json`). This is how issue-level claims about the mini-VoD's fidelity and seed noise are measured
(docs/protocol.md, "Baselines and seed noise").

    .venv/bin/python benchmarks/baselines.py --workdir /tmp/baselines --seeds 0 1 2 3 4

A second call with the same work directory reuses what the workflow already built (Snakemake reruns only
what changed: new code or config regenerates the data and retrains).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
MODELS = {"R": "sstm-R", "L_1": "sstm-L-f1", "RL_1": "sstm-RL-f1"}
CLASSES = ("Car", "Pedestrian", "Cyclist")
REGIONS = ("sr", "mr")


def run_workflow(args: argparse.Namespace) -> float:
    """Build the baselines' test metrics with snakemake; returns the wall time in s."""
    targets = [f"results/runs/pointpillars/{exp}/seed{s}/test_metrics.json" for exp in MODELS.values()
               for s in args.seeds]
    seeds = "[" + ",".join(str(s) for s in args.seeds) + "]"
    cmd = [str(Path(sys.executable).parent / "snakemake"), "-s", str(REPO / "Snakefile"), "--directory",
           str(args.workdir), "--configfile", str(args.config.resolve()), "--config", f"seeds={seeds}",
           "--cores", str(args.cores), *args.snakemake_args, "--", *targets]
    print("$", " ".join(cmd), flush=True)
    start = time.perf_counter()
    subprocess.run(cmd, check=True, cwd=REPO)
    return time.perf_counter() - start


def load_metrics(workdir: Path, seeds: list[int]) -> dict[str, list[dict]]:
    out = {}
    for name, exp in MODELS.items():
        out[name] = [json.loads((workdir / f"results/runs/pointpillars/{exp}/seed{s}/test_metrics.json").read_text())
                     for s in seeds]
    return out


def stats(values: list[float]) -> tuple[float, float]:
    return statistics.fmean(values), statistics.stdev(values) if len(values) > 1 else 0.0


def summarize(metrics: dict[str, list[dict]]) -> dict:
    """{model: {"sr"/"mr": {cls or "mAP": [mean, std]}, "mr_sr": ratio, "sr_per_seed": [...]}}."""
    summary = {}
    for name, runs in metrics.items():
        row: dict = {}
        for region in REGIONS:
            row[region] = {c: stats([r[region][c]["3d"] for r in runs]) for c in CLASSES}
            row[region]["mAP"] = stats([r[region]["mAP"]["3d"] for r in runs])
        row["mr_sr"] = row["mr"]["mAP"][0] / row["sr"]["mAP"][0] if row["sr"]["mAP"][0] else float("nan")
        row["sr_per_seed"] = [round(r["sr"]["mAP"]["3d"], 2) for r in runs]
        summary[name] = row
    return summary


def paper_rows() -> dict[str, dict]:
    doc = yaml.safe_load((REPO / "lerojd/report/paper_numbers.yaml").read_text())
    cols = [tuple(c) for c in doc["columns"]]
    rows = {**doc["tables"]["table2_mstm_to_radar"]["rows"], **doc["tables"]["table3_teachers"]["rows"]}
    out = {}
    for name, exp in MODELS.items():
        values = dict(zip(cols, rows[exp], strict=True))
        out[name] = {region: {c: values[(c, region)] for c in ("mAP", *CLASSES)} for region in REGIONS}
        out[name]["mr_sr"] = out[name]["mr"]["mAP"] / out[name]["sr"]["mAP"]
    return out


def print_table(summary: dict, paper: dict, seeds: list[int]) -> None:
    print(f"\nTest 3D AP (%), mean +- std over seeds {seeds}; paper: VoD, PointPillars (Tables 2, 3)")
    head = f"{'model':<6}{'':<7}" + "".join(f"{c:>16}" for c in ("mAP", *CLASSES)) + f"{'MR/SR':>8}"
    print(head)
    for name, row in summary.items():
        for region in REGIONS:
            cells = "".join(f"{row[region][c][0]:>9.1f} +-{row[region][c][1]:>4.1f}" for c in ("mAP", *CLASSES))
            ratio = f"{row['mr_sr']:>8.2f}" if region == "mr" else ""
            print(f"{name:<6}{region.upper() + ' ours':<7}{cells}{ratio}")
        for region in REGIONS:
            p = paper[name][region]
            cells = "".join(f"{p[c]:>16.1f}" for c in ("mAP", *CLASSES))
            ratio = f"{paper[name]['mr_sr']:>8.2f}" if region == "mr" else ""
            print(f"{'':<6}{region.upper() + ' VoD':<7}{cells}{ratio}")
    print("\nSR mAP per seed: " + "; ".join(f"{n} {r['sr_per_seed']}" for n, r in summary.items()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=REPO / "config/config.yaml", help="workflow config")
    parser.add_argument("--workdir", type=Path, required=True, help="snakemake --directory (results/ go there)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--cores", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--json", type=Path, help="also write the summary here")
    parser.add_argument("--no-run", action="store_true", help="only read the metrics an earlier call built")
    parser.add_argument("snakemake_args", nargs="*", help="after --: more snakemake arguments")
    args = parser.parse_args()
    args.workdir = args.workdir.resolve()
    wall = None if args.no_run else run_workflow(args)
    summary = summarize(load_metrics(args.workdir, args.seeds))
    print_table(summary, paper_rows(), args.seeds)
    if wall is not None:
        print(f"workflow wall time: {wall:.0f} s on {args.cores} cores")
    synth = args.workdir / "results/data/vod/synth.json"
    if synth.exists():
        s = json.loads(synth.read_text())["summary"]
        print(f"mini-VoD: {s['frames']} frames, {s.get('bytes', 0) / 1e6:.0f} MB, splits {s['splits']}")
    if args.json:
        args.json.write_text(json.dumps({"seeds": args.seeds, "summary": summary, "wall_s": wall}, indent=1))


if __name__ == "__main__":
    main()
