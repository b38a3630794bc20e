"""`lerojd aggregate`: every run's metrics JSONs -> results/metrics.csv (tidy AP) and results/runs.csv."""

from __future__ import annotations

import argparse
from pathlib import Path

from lerojd.io import atomic_path
from lerojd.report.aggregate import aggregate, load_manifest


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--experiments", "--manifest", type=Path, required=True, dest="experiments",
                        help="the experiment manifest, results/experiments.json")
    parser.add_argument("--metrics-out", type=Path, required=True, help="tidy AP table (CSV)")
    parser.add_argument("--runs-out", type=Path, required=True, help="wall time and epochs per run (CSV)")


def main(args: argparse.Namespace) -> None:
    metrics, runs = aggregate(load_manifest(args.experiments))
    with atomic_path(args.metrics_out) as tmp_metrics, atomic_path(args.runs_out) as tmp_runs:
        metrics.to_csv(tmp_metrics, index=False)
        runs.to_csv(tmp_runs, index=False)
    print(f"aggregate: {len(runs)} runs, {len(metrics)} AP rows -> {args.metrics_out}")
