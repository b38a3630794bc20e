"""`lerojd bootstrap`: the paired-bootstrap 95 % CI of the AP differences between an experiment and its
baseline (lerojd.report.bootstrap), from both experiments' test prediction files (every seed).

One comparison per call (the workflow runs them as soon as both experiments are predicted); `--gather`
instead concatenates such CSVs into one. Rows: (comparison, detector, experiment, baseline, region, class,
kind): diff, ci_low, ci_high in AP points, resamples, seeds.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from lerojd.data.predictions import read_prediction_dir
from lerojd.data.vod import read_frame_ids, read_labels
from lerojd.errors import ConfigError
from lerojd.evaluation.folder import load_regions_file
from lerojd.io import atomic_path
from lerojd.report.bootstrap import paired_bootstrap

COLUMNS = ["comparison", "detector", "experiment", "baseline", "region", "class", "kind", "diff", "ci_low",
           "ci_high", "resamples", "seeds"]


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--gather", nargs="*", type=Path,
                        help="concatenate these comparison CSVs into --out (instead of computing one); none: a CSV "
                        "with the header only (a study without comparisons)")
    parser.add_argument("--comparison", help="name of the comparison (table2, fig3, ...); a column of the CSV")
    parser.add_argument("--detector", default="pointpillars", help="detector of both experiments; a column of the CSV")
    parser.add_argument("--experiment", help="experiment id (A of A - B)")
    parser.add_argument("--baseline", help="baseline experiment id (B)")
    parser.add_argument("--runs", nargs="+", type=Path, help="A's test prediction folders, one per seed")
    parser.add_argument("--baseline-runs", nargs="+", type=Path, help="B's test prediction folders, one per seed")
    parser.add_argument("--gt-dir", type=Path, help="ground-truth KITTI label folder")
    parser.add_argument("--frames", type=Path, help="test image set")
    parser.add_argument("--regions-file", type=Path, help="evaluation regions (default: the evaluator's)")
    parser.add_argument("--recall-points", type=int, choices=(11, 40), default=11,
                        help="AP over 11 (VoD) or 40 recall points")
    parser.add_argument("--report-regions", nargs="+", default=["entire", "sr", "mr"],
                        help="regions of --regions-file whose differences the CSV reports")
    parser.add_argument("--resamples", type=int, default=100, help="bootstrap resamples of the test frames")
    parser.add_argument("--seed", type=int, default=0, help="seed of the resampling")
    parser.add_argument("--out", type=Path, required=True, help="CSV to write")


def _write(path: Path, frame: pd.DataFrame) -> None:
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, index=False)


def main(args: argparse.Namespace) -> None:
    if args.gather is not None:
        frames = [pd.read_csv(p) for p in args.gather]
        _write(args.out, pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=COLUMNS))
        print(f"bootstrap: {len(args.gather)} comparisons gathered -> {args.out}")
        return
    for name in ("comparison", "experiment", "baseline", "runs", "baseline_runs", "gt_dir", "frames"):
        if getattr(args, name) is None:
            raise ConfigError(f"--{name.replace('_', '-')} is required (or --gather)")
    frames = read_frame_ids(args.frames)
    gt = {f: read_labels(args.gt_dir / f"{f}.txt") for f in frames}
    evaluate_kw = {"recall_points": args.recall_points}
    if args.regions_file is not None:
        evaluate_kw["regions"] = load_regions_file(args.regions_file)
    runs_a = [read_prediction_dir(p, frames) for p in args.runs]
    runs_b = [read_prediction_dir(p, frames) for p in args.baseline_runs]
    result = paired_bootstrap(gt, runs_a, runs_b, frames, resamples=args.resamples, seed=args.seed,
                              regions=args.report_regions, evaluate_kw=evaluate_kw)
    rows = [{"comparison": args.comparison, "detector": args.detector, "experiment": args.experiment,
             "baseline": args.baseline, "region": r, "class": c, "kind": k, **v, "resamples": args.resamples,
             "seeds": len(runs_a)} for (r, c, k), v in result.items()]
    _write(args.out, pd.DataFrame(rows, columns=COLUMNS))
    print(f"bootstrap {args.experiment} - {args.baseline}: {args.resamples} resamples -> {args.out}")
