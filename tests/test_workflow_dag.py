"""The workflow's DAG (dry runs) and its configuration checks."""

from __future__ import annotations

import re

import pytest
import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from tests.workflow_helpers import REPO, planned_jobs, snakemake, write_config

SCHEMA = REPO / "workflow/schemas/config.schema.yaml"


def test_default_config_equals_schema_defaults():
    # config/config.yaml spells every default out for readers; it must not drift from the schema.
    shipped = yaml.safe_load((REPO / "config/config.yaml").read_text())
    defaults: dict = {}
    validate(defaults, str(SCHEMA), set_default=True)
    validate(shipped, str(SCHEMA), set_default=True)
    assert shipped == defaults


def test_paper_config_is_valid():
    paper = yaml.safe_load((REPO / "config/paper.yaml").read_text())
    validate(paper, str(SCHEMA), set_default=True)
    assert paper["model"]["scale"] == "paper" and paper["seeds"] == [0, 1, 2]


def test_default_dag_shape(tmp_path):
    write_config(tmp_path, {})
    jobs = planned_jobs(tmp_path)
    assert jobs["synth"] == 1 and jobs["split"] == 1 and jobs["dedup"] == 1
    assert jobs["thin"] == 3 * 8  # three strategies, fractions 1/2 ... 1/256
    assert jobs["fig_thinout"] == 1
    assert jobs["train_sstm"] == jobs["predict_sstm"] == jobs["evaluate_sstm"] == 3


def test_thinned_fractions_form_a_chain(tmp_path):
    # asking for 1/8 alone builds 1/2 and 1/4 of the same strategy first, and nothing else
    write_config(tmp_path, {})
    jobs = planned_jobs(tmp_path, "results/data/thin/voxel/f8/indices.npz")
    assert jobs["thin"] == 3
    out = snakemake(tmp_path, "results/data/thin/voxel/f8/indices.npz", "--dry-run").stdout
    assert "--parent results/data/thin/voxel/f4/indices.npz" in out
    assert "--parent results/data/thin/voxel/f2/indices.npz" in out


def test_only_configured_fractions_are_targets(tmp_path):
    config = {"thinout": {"strategies": ["knn"], "denominators": [1, 4]}, "sstm": ["R"],
              "figures": {"thinout_denominators": [1, 4]}}
    write_config(tmp_path, config)
    jobs = planned_jobs(tmp_path)
    assert jobs["thin"] == 2  # 1/4 needs 1/2


@pytest.mark.parametrize(
    ("config", "message"),
    [
        ({"thinout": {"strategies": ["voxel", "layer"]}}, r"'layer' is not one of \['random', 'knn', 'voxel'\]"),
        ({"thinout": {"denominators": [1, 3]}}, r"3 is not one of \[1, 2, 4"),
        ({"thinout": {"fractions": [0.5]}}, r"Additional properties are not allowed \('fractions'"),
        ({"sstm": ["RL-voxel-f3"]}, r"'RL-voxel-f3' does not match"),
        ({"data": {"source": "vod"}}, r"data\.vod_root: required when data\.source is 'vod'"),
    ],
)
def test_bad_config_names_the_key(tmp_path, config, message):
    write_config(tmp_path, config)
    result = snakemake(tmp_path, "--dry-run", check=False)
    assert result.returncode != 0
    assert re.search(message, result.stdout + result.stderr), result.stderr[-2000:]


def test_schema_rejects_unknown_top_level_key():
    with pytest.raises(WorkflowError, match="Error validating config"):
        validate({"bogus": 1}, str(SCHEMA), set_default=True)
