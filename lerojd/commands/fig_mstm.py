"""`lerojd fig-mstm`: paper Fig. 3 (MSTM vs SSTM over the lidar fractions) from results/metrics.csv, and
a table of the MSTM - SSTM differences with paired-bootstrap 95 % CIs (Markdown, and HTML for the report)."""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from lerojd.errors import DataError
from lerojd.io import write_text
from lerojd.report.aggregate import load_manifest, read_metrics
from lerojd.report.fig_mstm import curves, differences_html, differences_markdown, render


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--experiments", "--manifest", type=Path, required=True, dest="experiments",
                        help="the experiment manifest, results/experiments.json")
    parser.add_argument("--metrics", type=Path, required=True, help="results/metrics.csv")
    parser.add_argument("--bootstrap", type=Path, required=True, help="results/bootstrap.csv")
    parser.add_argument("--detector", default="pointpillars", help="whose runs the figure shows")
    parser.add_argument("--out-png", type=Path, required=True, help="the figure as PNG")
    parser.add_argument("--out-pdf", type=Path, required=True, help="the figure as PDF")
    parser.add_argument("--out-differences", type=Path, required=True, help="markdown table of MSTM - SSTM")
    parser.add_argument("--out-differences-html", type=Path, help="the same table as an HTML page (default: none)")


def main(args: argparse.Namespace) -> None:
    manifest = load_manifest(args.experiments)
    strategies = sorted({e["strategy"] for e in manifest["experiments"] if e["strategy"]})
    dens = sorted({e["fraction"] for e in manifest["experiments"] if e["fraction"]})
    data = curves(read_metrics(args.metrics), strategies, dens, detector=args.detector)
    if data.empty:
        raise DataError(f"{args.metrics}: no test mAP of the MSTM / SSTM experiments to plot")
    render(data, args.out_png, args.out_pdf)
    bootstrap = pd.read_csv(args.bootstrap)
    write_text(args.out_differences, differences_markdown(bootstrap, detector=args.detector))
    if args.out_differences_html:
        write_text(args.out_differences_html, differences_html(bootstrap, detector=args.detector))
    print(f"fig-mstm: {len(data)} points -> {args.out_png}")
