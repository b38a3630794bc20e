"""Extending the study and one evaluation config, through the workflow: a thin-out strategy registered by
a plugin file (`thinout.plugins`) is planned, materialised and trained on like a built-in one; the
trainings' own val / test evaluation uses `evaluation.*`, so changing it re-runs them."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
import yaml

from lerojd.data.indexsets import IndexSet
from tests.support.workflow_helpers import REPO, planned_jobs, snakemake, write_config

PLUGIN = '''"""Keep every other point of the cloud kept so far (a worked example of a new thin-out strategy)."""
import numpy as np

from lerojd.data.thinout import register


@register("alternate")
def halve_alternate(h):
    return np.arange(1, len(h.lidar), 2)  # floor(N / 2) ascending indices, nested by construction
'''
RUN = "results/runs/pointpillars/sstm-L-alternate-f2/seed0"


def config(directory, **evaluation):
    train = yaml.safe_load((REPO / "config/train/small.yaml").read_text())
    train.update(max_epochs_first=1, max_epochs_refine=1, min_epochs=1, patience=1)
    (directory / "train.yaml").write_text(yaml.safe_dump(train))
    (directory / "alternate.py").write_text(PLUGIN)
    return {
        "data": {"synth": {"frames": 20, "seed": 1}},
        "thinout": {"strategies": ["alternate"], "plugins": [str(directory / "alternate.py")],
                    "denominators": [1, 2]},
        "figures": {"thinout_denominators": [1, 2]},
        "experiments": {"families": ["sstm"], "sstm": {"modalities": ["L"]}},
        "training": {"config": str(directory / "train.yaml")},
        "evaluation": evaluation,
    }


def test_a_plugin_strategy_is_planned_like_a_built_in_one(tmp_path):
    write_config(tmp_path, config(tmp_path))
    jobs = planned_jobs(tmp_path)
    assert jobs["thin"] == 1 and jobs["train"] == 3  # R, L-f1, L-alternate-f2
    out = snakemake(tmp_path, "--dry-run").stdout
    assert f"--strategy alternate --denominator 2 --seed 0 --plugin {tmp_path / 'alternate.py'}" in out


def test_an_unregistered_strategy_or_a_missing_plugin_names_the_key(tmp_path):
    bad = config(tmp_path)
    bad["thinout"]["plugins"] = []
    write_config(tmp_path, bad)
    result = snakemake(tmp_path, "--dry-run", check=False)
    assert result.returncode != 0
    assert "thinout.strategies: 'alternate' is not a registered thin-out strategy" in result.stdout + result.stderr
    bad["thinout"]["plugins"] = ["nowhere.py"]
    write_config(tmp_path, bad)
    result = snakemake(tmp_path, "--dry-run", check=False)
    assert result.returncode != 0 and "thinout.plugins: 'nowhere.py' is not a file" in result.stdout + result.stderr


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """One real training on the plugin strategy's data, with non-default evaluation regions."""
    directory = tmp_path_factory.mktemp("extend")
    regions = {"entire": {}, "near": {"z": [0.0, 20.0]}}
    write_config(directory, config(directory, regions=regions))
    snakemake(directory, f"{RUN}/metrics.json")
    return directory


@pytest.mark.slow
def test_the_plugin_strategy_flows_through_thin_and_train(trained):
    base = IndexSet.load(trained / "results/data/base/indices.npz")
    half = IndexSet.load(trained / "results/data/thin/alternate/f2/indices.npz")
    for frame in base.frames:  # every other base row of each frame
        np.testing.assert_array_equal(half[frame], np.arange(1, len(base[frame]), 2))
    manifest = json.loads((trained / "results/data/thin/alternate/f2/manifest.json").read_text())
    assert manifest["strategy"] == "alternate"
    metrics = json.loads((trained / RUN / "metrics.json").read_text())
    assert metrics["epochs_run"] == 1


@pytest.mark.slow
def test_the_training_evaluates_with_the_configured_regions(trained):
    metrics = json.loads((trained / RUN / "metrics.json").read_text())
    assert set(metrics["val"]) == set(metrics["test"]) == {"entire", "near"}
    assert metrics["evaluation"]["recall_points"] == 11
    assert metrics["evaluation"]["regions"]["near"]["z"] == [0.0, 20.0]


@pytest.mark.slow
def test_changing_the_evaluation_reruns_the_trainings(trained):
    assert planned_jobs(trained, f"{RUN}/metrics.json") == {}
    regions = {"entire": {}, "near": {"z": [0.0, 20.0]}}
    for change in ({"regions": regions, "recall_points": 40}, {"regions": {"entire": {}}}):
        write_config(trained, config(trained, **change))
        try:
            out = snakemake(trained, f"{RUN}/metrics.json", "--dry-run").stdout
        finally:
            write_config(trained, config(trained, regions=regions))
        assert re.search(rf"rule train:.*?output: {RUN}/weights.pt", out, flags=re.DOTALL), change
        assert "rule thin:" not in out and "rule dedup:" not in out  # the data stays
