"""`lerojd claims`: the reproduction verdicts. Each claim of the paper (lerojd/study/claims.yaml, or
--claims) is judged on the paired-bootstrap CIs of the study (lerojd.study.claims states the rule) and
written as claims.csv / claims.md / claims.html (one row per claim) and claims_parts.csv (one row per part)
under --out-dir.

The manifest says which experiments each detector ran: a part whose two experiments both ran must have its
bootstrap row in one of the --bootstrap CSVs (else one error naming the pair: the workflow bootstraps every
such pair, rule claim_bootstrap); a part the study does not run is `not run`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from lerojd.errors import DataError
from lerojd.io import atomic_path, write_text
from lerojd.report.aggregate import load_manifest
from lerojd.report.claims import claims_frame, effects_from_bootstrap, parts_frame, tally, to_html, to_markdown
from lerojd.study.claims import CLAIMS_FILE, judge, load_claims, needed_pairs

OUTPUTS = ("claims.csv", "claims_parts.csv", "claims.md", "claims.html")


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--experiments", type=Path, required=True,
                        help="the experiment manifest, results/experiments.json (which detector ran what)")
    parser.add_argument("--bootstrap", type=Path, nargs="+", required=True,
                        help="bootstrap CSVs of `lerojd bootstrap` (results/bootstrap.csv and the claims' own pairs)")
    parser.add_argument("--claims", type=Path, default=CLAIMS_FILE,
                        help="the claims file (default: the package's, lerojd/study/claims.yaml)")
    parser.add_argument("--out-dir", type=Path, required=True, help="folder of claims.{csv,md,html}, claims_parts.csv")


def runs_by_detector(manifest: dict) -> dict[str, set[str]]:
    """detector -> the experiment ids it trains, from the manifest's experiment records."""
    out: dict[str, set[str]] = {d: set() for d in manifest["detectors"]}
    for exp in manifest["experiments"]:
        for detector in exp.get("detectors", []):
            out.setdefault(detector, set()).add(exp["id"])
    return out


def read_bootstrap(paths: list[Path]) -> pd.DataFrame:
    frames = []
    for path in paths:
        try:
            frames.append(pd.read_csv(path))
        except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
            raise DataError(f"{path}: not a readable bootstrap CSV ({err})") from err
        missing = {"detector", "experiment", "baseline", "region", "class", "kind", "diff", "ci_low", "ci_high",
                   "seeds"} - set(frames[-1].columns)
        if missing:
            raise DataError(f"{path}: bootstrap CSV lacks the column(s) {', '.join(sorted(missing))}")
    return pd.concat(frames, ignore_index=True)


def main(args: argparse.Namespace) -> None:
    margin, claims = load_claims(args.claims)
    manifest = load_manifest(args.experiments)
    effects = effects_from_bootstrap(read_bootstrap(args.bootstrap))
    ran = {(d, e, b) for d, e, b, _, _ in effects}
    lacking = [p for p in needed_pairs(claims, runs_by_detector(manifest)) if p not in ran]
    if lacking:
        d, e, b = lacking[0]
        raise DataError(f"{', '.join(map(str, args.bootstrap))}: no bootstrap rows for {e} - {b} ({d}), which the "
                        f"study ran ({len(lacking)} such pair(s)); bootstrap them with `lerojd bootstrap`")
    results = judge(claims, effects, margin)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    for name, frame in (("claims.csv", claims_frame(results, manifest)),
                        ("claims_parts.csv", parts_frame(results, manifest))):
        with atomic_path(args.out_dir / name) as tmp:
            frame.to_csv(tmp, index=False)
    write_text(args.out_dir / "claims.md", to_markdown(results, manifest, margin))
    write_text(args.out_dir / "claims.html", to_html(results, manifest, margin))
    print(f"claims: {tally(results)} of {len(results)} claims -> {args.out_dir}/claims.{{csv,md,html}}")
