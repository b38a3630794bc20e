"""Every run's metrics JSONs -> one tidy table of AP values, and one of wall time and epochs.

The manifest (`results/experiments.json`, written by the workflow) lists the experiments (each with the
detectors that train it), detectors and seeds and where runs live
(`<runs_dir>/<detector>/<experiment>/seed<N>/`). Test AP comes from `test_metrics.json` (`lerojd predict`
-> `lerojd evaluate` on the prediction files, with the configured evaluation regions and recall points):
that is the test AP of every table and figure. Val AP is the
selected epoch's, from the training's `metrics.json`; the training's own test numbers are not used (they
score unrounded boxes and differ from the prediction files' by up to ~0.2 points).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd

from lerojd.errors import DataError
from lerojd.study.notation import notation

METRIC_COLUMNS = ["experiment", "detector", "method", "stage", "modality", "strategy", "fraction", "seed", "split",
                  "region", "class", "kind", "AP"]
RUN_COLUMNS = ["experiment", "detector", "method", "stage", "modality", "strategy", "fraction", "seed",
               "wall_time_s", "epochs_run", "best_epoch", "max_epochs", "stopped_early", "device", "notation"]


def load_manifest(path: str | Path) -> dict:
    path = Path(path)
    try:
        manifest = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise DataError(f"{path}: not a readable experiment manifest ({err})") from err
    for key in ("runs_dir", "detectors", "seeds", "experiments"):
        if key not in manifest:
            raise DataError(f"{path}: manifest has no {key!r}")
    return manifest


def run_dir(manifest: dict, detector: str, experiment: str, seed: int) -> Path:
    return Path(manifest["runs_dir"]) / detector / experiment / f"seed{seed}"


def runs(manifest: dict):
    """(experiment record, detector, seed) of every run the manifest lists: each experiment for the detectors
    that train it (its record's `detectors`; every detector of the manifest where a record names none)."""
    for exp in manifest["experiments"]:
        for detector in exp.get("detectors", manifest["detectors"]):
            for seed in manifest["seeds"]:
                yield exp, detector, seed


def _read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise DataError(f"{path}: cannot read metrics ({err})") from err


def metric_rows(metrics: dict, where: Path):
    """(region, class, kind, AP) of an evaluator JSON {region: {class: {"3d", "bev"}, "mAP": ...}}."""
    for region, per_class in metrics.items():
        for cls, kinds in per_class.items():
            for kind, ap in kinds.items():
                if not isinstance(ap, int | float) or not math.isfinite(ap):
                    raise DataError(f"{where}: AP of {region}/{cls}/{kind} is not a finite number: {ap!r}")
                yield region, cls, kind, float(ap)


def aggregate(manifest: dict) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(metrics, runs) tables of every run in the manifest; a missing or malformed JSON is a DataError."""
    metric_records, run_records = [], []
    for exp, detector, seed in runs(manifest):
        folder = run_dir(manifest, detector, exp["id"], seed)
        key = {"experiment": exp["id"], "detector": detector, "method": exp["method"], "stage": exp["stage"],
               "modality": exp["modality"], "strategy": exp["strategy"], "fraction": exp["fraction"], "seed": seed}
        test_path, train_path = folder / "test_metrics.json", folder / "metrics.json"
        test, train = _read_json(test_path), _read_json(train_path)
        for split, metrics, where in (("test", test, test_path), ("val", train.get("val") or {}, train_path)):
            for region, cls, kind, ap in metric_rows(metrics, where):
                metric_records.append({**key, "split": split, "region": region, "class": cls, "kind": kind,
                                       "AP": ap})
        run_records.append({**key, **{k: train.get(k) for k in ("wall_time_s", "epochs_run", "best_epoch",
                                                                 "max_epochs", "stopped_early", "device")},
                            "notation": notation(exp["chain"], exp["method"])})
    metrics = pd.DataFrame(metric_records, columns=METRIC_COLUMNS)
    run_table = pd.DataFrame(run_records, columns=RUN_COLUMNS)
    for frame in (metrics, run_table):
        frame["fraction"] = frame["fraction"].astype("Int64")
    return metrics, run_table


def read_metrics(path: str | Path) -> pd.DataFrame:
    """results/metrics.csv as written by `aggregate` (strategy/fraction empty where they do not apply)."""
    frame = pd.read_csv(path, dtype={"strategy": "string", "experiment": "string"}, keep_default_na=False,
                        na_values={"fraction": [""]})
    frame["fraction"] = frame["fraction"].astype("Int64")
    return frame
