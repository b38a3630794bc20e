"""results/metrics.csv from the runs' JSONs (lerojd/report/aggregate.py): each experiment for the detectors
that train it, test AP from test_metrics.json, val AP the selected epoch's, and no non-finite AP."""

from __future__ import annotations

import json

import pytest

from lerojd.errors import DataError
from lerojd.report.aggregate import aggregate


def metrics(ap: float) -> dict:
    return {"entire": {"Car": {"3d": ap, "bev": ap + 1}, "mAP": {"3d": ap, "bev": ap + 1}}}


def write_runs(tmp_path, test_ap=None) -> dict:
    exps = [{"id": "sstm-R", "method": "sstm", "stage": "first", "modality": "R", "strategy": None, "fraction": None,
             "chain": ["R"], "families": ["sstm"]},
            {"id": "sstm-RL-f1", "method": "sstm", "stage": "first", "modality": "RL", "strategy": None,
             "fraction": 1, "chain": ["RL-f1"], "families": ["sstm"], "detectors": ["pointpillars"]}]
    manifest = {"runs_dir": str(tmp_path), "detectors": ["pointpillars", "dsvt_p"], "seeds": [0], "experiments": exps}
    for detector, exp in (("pointpillars", "sstm-R"), ("dsvt_p", "sstm-R"), ("pointpillars", "sstm-RL-f1")):
        run = tmp_path / detector / exp / "seed0"
        run.mkdir(parents=True)
        base = 10.0 * len(detector) + len(exp)
        (run / "test_metrics.json").write_text(json.dumps(metrics(base if test_ap is None else test_ap)))
        (run / "metrics.json").write_text(json.dumps({"val": metrics(base + 0.5), "test": metrics(-1.0),
                                                      "epochs_run": 3, "best_epoch": 2}))
    return manifest


def test_each_experiment_for_its_detectors_test_from_the_predictions_val_from_the_training(tmp_path):
    table, runs = aggregate(write_runs(tmp_path))
    assert sorted(zip(runs["detector"], runs["experiment"], strict=True)) == [
        ("dsvt_p", "sstm-R"), ("pointpillars", "sstm-R"), ("pointpillars", "sstm-RL-f1")]
    rows = table[(table["region"] == "entire") & (table["class"] == "mAP") & (table["kind"] == "3d")]
    got = {(r.detector, r.experiment, r.split): r.AP for r in rows.itertuples()}
    assert got == {("pointpillars", "sstm-R", "test"): 126.0, ("pointpillars", "sstm-R", "val"): 126.5,
                   ("dsvt_p", "sstm-R", "test"): 66.0, ("dsvt_p", "sstm-R", "val"): 66.5,
                   ("pointpillars", "sstm-RL-f1", "test"): 130.0, ("pointpillars", "sstm-RL-f1", "val"): 130.5}
    assert set(table["kind"]) == {"3d", "bev"}


def test_a_non_finite_ap_is_a_data_error(tmp_path):
    with pytest.raises(DataError, match="not a finite number"):
        aggregate(write_runs(tmp_path, test_ap=float("nan")))
