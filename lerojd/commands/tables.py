"""`lerojd tables`: the paper's tables from results/metrics.csv, each as .md / .tex / .csv / .html (the
HTML page is what the report shows), and each with a `_vs_paper` companion in the same four forms beside
the paper's published numbers; Table 4 (KD students
per teacher x variant) has its own layout (lerojd.report.table_kd). The families' tables are `--detector`'s;
Table 5 (DSVT-P) and the supplementary Voxel R-CNN table are their detectors' (lerojd.report.tables)."""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from lerojd.io import atomic_path, write_text
from lerojd.report.aggregate import load_manifest, read_metrics
from lerojd.report.table_kd import NAME as KD_TABLE
from lerojd.report.table_kd import (
    build_kd,
    kd_table_spec,
    to_csv_frame_kd,
    to_html_kd,
    to_latex_kd,
    to_markdown_kd,
    vs_paper_frame_kd,
    vs_paper_html_kd,
    vs_paper_latex_kd,
    vs_paper_markdown_kd,
)
from lerojd.report.tables import (
    build,
    detector_view,
    runs_every_family,
    table_specs,
    to_csv_frame,
    to_html,
    to_latex,
    to_markdown,
    vs_paper_frame,
    vs_paper_html,
    vs_paper_latex,
    vs_paper_markdown,
)


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--experiments", "--manifest", type=Path, required=True, dest="experiments",
                        help="the experiment manifest, results/experiments.json")
    parser.add_argument("--metrics", type=Path, required=True, help="results/metrics.csv")
    parser.add_argument("--bootstrap", type=Path, help="results/bootstrap.csv, the CIs of differences (default: "
                        "tables without CIs)")
    parser.add_argument("--detector", default="pointpillars", help="whose runs fill the families' tables")
    parser.add_argument("--out-dir", type=Path, required=True, help="results/paper")


def _csv(path: Path, frame: pd.DataFrame) -> None:
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, index=False, float_format="%.4f")


def main(args: argparse.Namespace) -> None:
    manifest = load_manifest(args.experiments)
    metrics = read_metrics(args.metrics)
    bootstrap = pd.read_csv(args.bootstrap) if args.bootstrap else None
    for spec in table_specs(manifest, args.detector):
        built = build(spec, manifest, metrics, bootstrap)
        base = args.out_dir / spec.name
        write_text(base.with_suffix(".md"), to_markdown(built))
        write_text(base.with_suffix(".tex"), to_latex(built))
        write_text(base.with_suffix(".html"), to_html(built))
        _csv(base.with_suffix(".csv"), to_csv_frame(built))
        companion = args.out_dir / f"{spec.name}_vs_paper"
        write_text(companion.with_suffix(".md"), vs_paper_markdown(built))
        write_text(companion.with_suffix(".tex"), vs_paper_latex(built))
        write_text(companion.with_suffix(".html"), vs_paper_html(built))
        _csv(companion.with_suffix(".csv"), vs_paper_frame(built))
        print(f"tables: {spec.name} ({len(spec.rows)} rows)")
    kd = kd_table_spec(detector_view(manifest, args.detector)) if runs_every_family(manifest, args.detector) else None
    if kd is not None:
        built = build_kd(kd, manifest, metrics, detector=args.detector)
        base, companion = args.out_dir / KD_TABLE, args.out_dir / f"{KD_TABLE}_vs_paper"
        write_text(base.with_suffix(".md"), to_markdown_kd(built))
        write_text(base.with_suffix(".tex"), to_latex_kd(built))
        write_text(base.with_suffix(".html"), to_html_kd(built))
        _csv(base.with_suffix(".csv"), to_csv_frame_kd(built))
        write_text(companion.with_suffix(".md"), vs_paper_markdown_kd(built))
        write_text(companion.with_suffix(".tex"), vs_paper_latex_kd(built))
        write_text(companion.with_suffix(".html"), vs_paper_html_kd(built))
        _csv(companion.with_suffix(".csv"), vs_paper_frame_kd(built))
        print(f"tables: {KD_TABLE} ({len(kd.rows)} rows)")
