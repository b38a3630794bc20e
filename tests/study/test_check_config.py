"""`lerojd check-config`, as the workflow's planning runs it: each file read with the loader its kind of job
uses (model configs at the scale given), a bad file's message under the config key that names it, and the
KEY=PATH arguments split at their first '='."""

from __future__ import annotations

import argparse

import pytest
import yaml

from lerojd import cli
from lerojd.commands.check_config import keyed_path
from tests.support.workflow_helpers import REPO


def check_config(*args: str) -> int:
    return cli.main(["check-config", *args])


def write(path, doc: dict):
    path.write_text(yaml.safe_dump(doc))
    return path


def test_the_shipped_configs_pass(capsys):
    assert check_config("--scale", "small", "--train-config", f"training.config={REPO}/config/train/small.yaml",
                        "--kd-config", f"experiments.kd.config={REPO}/config/kd/small.yaml",
                        "--model-config", f"m={REPO}/config/models/pointpillars.yaml") == 0
    assert capsys.readouterr().err == ""


def test_a_path_is_everything_after_the_first_equals_sign():
    assert keyed_path("training.config=runs/lr=0.1/train.yaml") == ("training.config", "runs/lr=0.1/train.yaml")
    for text in ("training.config", "=config/train/small.yaml", "training.config="):
        with pytest.raises(argparse.ArgumentTypeError, match="expected KEY=PATH"):
            keyed_path(text)


def test_a_bad_file_is_named_by_its_key_with_the_loaders_message(tmp_path, capsys):
    train = yaml.safe_load((REPO / "config/train/small.yaml").read_text())
    bad = write(tmp_path / "train.yaml", {**train, "bogus_key": 1})
    assert check_config("--scale", "small", "--train-config", f"training.config={bad}") == 2
    err = capsys.readouterr().err
    assert err.startswith("lerojd check-config: error: config training.config: ") and "bogus_key" in err


def test_a_kd_config_is_read_as_a_kd_config(tmp_path, capsys):
    # a KD config is no training config (and the reverse): each kind goes to its own loader
    kd = REPO / "config/kd/small.yaml"
    assert check_config("--scale", "small", "--kd-config", f"experiments.kd.config={kd}") == 0
    assert check_config("--scale", "small", "--train-config", f"training.config={kd}") == 2
    assert "config training.config: " in capsys.readouterr().err


def test_model_configs_are_read_at_the_scale_given(tmp_path, capsys):
    doc = yaml.safe_load((REPO / "config/models/pointpillars.yaml").read_text())
    only_small = write(tmp_path / "pointpillars.yaml", {**doc, "scales": {"small": doc["scales"]["small"]}})
    assert check_config("--scale", "small", "--model-config", f"per_detector.pp.model_config={only_small}") == 0
    assert check_config("--scale", "paper", "--model-config", f"per_detector.pp.model_config={only_small}") == 2
    err = capsys.readouterr().err
    assert "config per_detector.pp.model_config: " in err and "unknown scale 'paper'" in err
