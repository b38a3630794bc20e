"""The workflow run for real on a tiny configuration: data stages, re-run triggers, one training."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from lerojd.data.indexsets import IndexSet
from tests.workflow_helpers import REPO, planned_jobs, snakemake, write_config

TINY_DATA = {
    "data": {"synth": {"frames": 24, "seed": 0}},
    "thinout": {"strategies": ["random", "voxel"], "denominators": [1, 2, 4]},
    "figures": {"thinout_denominators": [1, 4]},
}


@pytest.fixture(scope="module")
def data_run(tmp_path_factory):
    directory = tmp_path_factory.mktemp("workflow")
    write_config(directory, TINY_DATA)
    snakemake(directory, "thinned_datasets", "paper_figures")
    return directory


@pytest.mark.slow
def test_data_stage_outputs(data_run):
    base = IndexSet.load(data_run / "results/data/base/indices.npz")
    manifest = json.loads((data_run / "results/data/base/manifest.json").read_text())
    assert manifest["totals"]["duplicates"] > 0 and len(base.frames) == 24
    for strategy in ("random", "voxel"):
        quarter = IndexSet.load(data_run / f"results/data/thin/{strategy}/f4/indices.npz")
        half = IndexSet.load(data_run / f"results/data/thin/{strategy}/f2/indices.npz")
        for frame in base.frames:
            assert len(quarter[frame]) == len(base[frame]) // 4
            assert np.isin(quarter[frame], half[frame]).all()
    png = data_run / "results/paper/fig2_thinout_examples.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert planned_jobs(data_run, "thinned_datasets", "paper_figures") == {}  # everything up to date


@pytest.mark.slow
def test_changing_a_strategy_parameter_reruns_exactly_its_targets(data_run):
    config = yaml.safe_load((data_run / "config.yaml").read_text())
    config["thinout"]["voxel_size"] = 0.5
    write_config(data_run, config)
    try:
        jobs = planned_jobs(data_run, "thinned_datasets", "paper_figures")
        out = snakemake(data_run, "thinned_datasets", "--dry-run").stdout
    finally:
        write_config(data_run, TINY_DATA)
    # voxel 1/2 and 1/4, the figure that shows them, and the two stage targets asked for
    assert jobs == {"thin": 2, "fig_thinout": 1, "thinned_datasets": 1, "paper_figures": 1}
    assert "output: results/data/thin/voxel/f2" in out and "output: results/data/thin/random" not in out


@pytest.mark.slow
def test_one_training_end_to_end(tmp_path):
    # the default DAG's training branch on a tiny mini-VoD: train -> predict -> evaluate, 2 epochs
    train = yaml.safe_load((REPO / "config/train/small.yaml").read_text())
    train.update(max_epochs_first=2, min_epochs=1, patience=1)
    (tmp_path / "train.yaml").write_text(yaml.safe_dump(train))
    config = {
        "data": {"synth": {"frames": 24, "seed": 1}},
        "thinout": {"strategies": ["voxel"], "denominators": [1, 2]},
        "figures": {"thinout_denominators": [1, 2]},
        "sstm": ["R", "RL-voxel-f2"],
        "training": {"config": str(tmp_path / "train.yaml")},
    }
    write_config(tmp_path, config)
    snakemake(tmp_path)  # rule all
    for dataset in ("R", "RL-voxel-f2"):
        run = tmp_path / f"results/runs/sstm/{dataset}/seed0"
        metrics = json.loads((run / "metrics.json").read_text())
        evaluated = json.loads((run / "test_metrics.json").read_text())
        assert metrics["seed"] == 0 and metrics["epochs_run"] <= 2
        assert set(evaluated) == {"entire", "corridor", "sr", "mr"}
        # the evaluate rule on the written predictions agrees with the training's own test evaluation
        for region in evaluated:
            assert evaluated[region]["mAP"]["3d"] == pytest.approx(metrics["test"][region]["mAP"]["3d"], abs=1e-6)
        assert any((run / "predictions/test").iterdir())
    assert planned_jobs(tmp_path) == {}
