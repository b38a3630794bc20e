"""Where a study run's time went, from the benchmark files every rule writes (`results/benchmarks/`).

Prints the jobs, job seconds and CPU seconds per rule; the trainings per detector and experiment family
(each experiment counted once, under the first family of `results/experiments.json` that holds it, so a
shared stage such as `sstm-L-f1` counts as SSTM); and the span from the first job's start to the last job's
end, which is the run's wall time when one uninterrupted `snakemake` call built the tree.

    .venv/bin/python benchmarks/study_time.py --results results
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import pandas as pd

FAMILY_ORDER = ("sstm", "mstm", "mstm_to_radar", "teachers", "kd")


def read_benchmarks(bench: Path) -> pd.DataFrame:
    """One row per benchmark file: rule (its folder, or the file's stem for single-job rules), name, wall s,
    CPU s and the time the job ended (the file's mtime)."""
    rows = []
    for path in sorted(bench.rglob("*.tsv")):
        table = pd.read_csv(path, sep="\t")
        if table.empty:
            continue
        rule = path.parent.name if path.parent != bench else path.stem
        cpu = float(table["cpu_time"].iloc[-1]) if "cpu_time" in table else float("nan")
        rows.append({"rule": rule, "name": path.stem, "s": float(table["s"].iloc[-1]), "cpu_s": cpu,
                     "end": path.stat().st_mtime})
    if not rows:
        raise SystemExit(f"error: no benchmark files under {bench}")
    return pd.DataFrame(rows)


def primary_family(families: list[str]) -> str:
    ranked = [f for f in FAMILY_ORDER if f in families]
    return ranked[0] if ranked else "other"


def training_rows(bench: pd.DataFrame, manifest: dict) -> pd.DataFrame:
    """The train jobs with their detector, experiment and primary family."""
    family = {e["id"]: primary_family(e["families"]) for e in manifest["experiments"]}
    pattern = re.compile(rf"^({'|'.join(map(re.escape, manifest['detectors']))})_(.+)_seed(\d+)$")
    rows = []
    for row in bench[bench.rule == "train"].itertuples():
        match = pattern.match(row.name)
        if match is None:
            continue  # a detector no longer in the manifest
        detector, experiment, _ = match.groups()
        rows.append({"detector": detector, "experiment": experiment, "family": family.get(experiment, "other"),
                     "s": row.s, "cpu_s": row.cpu_s})
    return pd.DataFrame(rows, columns=["detector", "experiment", "family", "s", "cpu_s"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=Path("results"), help="a workflow's results folder")
    args = parser.parse_args(argv)
    bench = read_benchmarks(args.results / "benchmarks")
    manifest = json.loads((args.results / "experiments.json").read_text())

    per_rule = bench.groupby("rule").agg(jobs=("s", "size"), job_s=("s", "sum"), cpu_s=("cpu_s", "sum"))
    print("jobs and seconds per rule (job s: wall time of each job, summed)")
    print(per_rule.sort_values("job_s", ascending=False).round(0).to_string())

    trainings = training_rows(bench, manifest)
    if len(trainings):
        per_family = trainings.groupby(["detector", "family"]).agg(
            trainings=("s", "size"), job_s=("s", "sum"), mean_s=("s", "mean"))
        per_family["share"] = (per_family.job_s / bench.s.sum()).map("{:.0%}".format)
        print("\ntrainings per detector and family (each experiment once, under its first family)")
        print(per_family.round(0).to_string())

    span = bench.end.max() - (bench.end - bench.s).min()
    print(f"\n{len(bench)} jobs, {bench.s.sum() / 60:.1f} job-minutes; first start to last end {span / 60:.1f} min")
    return 0


if __name__ == "__main__":
    sys.exit(main())
