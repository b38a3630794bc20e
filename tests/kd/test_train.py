"""Distilled students trained end to end by the engine on the hand-written tiny VoD: a radar + lidar teacher,
radar students of every variant, exact resumption, "init" = a plain fine-tuning, and the CLI's KD options."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest
import torch
import yaml

import lerojd.training.engine as engine
from lerojd.cli import main as cli_main
from lerojd.errors import ConfigError
from lerojd.io import file_digest
from lerojd.kd import KDConfig, KDSpec, student_train_config
from lerojd.models import load_model_config
from lerojd.runtime.threads import one_torch_thread
from lerojd.training import checkpoint
from lerojd.training.config import load_train_config
from lerojd.training.engine import RunSpec, train
from tests.support.run_checks import assert_same_weights, comparable
from tests.support.tiny_vod import write_tiny_vod

REPO = Path(__file__).resolve().parents[2]
TINY_MODEL = {  # over the `small` scale: 0.8 m pillars (64 x 64 grid), a narrow backbone
    "pillar_size": [0.8, 0.8, 5.0], "max_points_per_pillar": 8, "max_pillars_train": 2000,
    "max_pillars_eval": 2000, "layer_nums": [1, 1, 1], "num_filters": [8, 16, 16],
    "num_upsample_filters": [8, 8, 8],
}
TINY_TRAIN = {"batch_size": 2, "eval_batch_size": 4, "max_epochs_first": 2, "patience": 2, "min_epochs": 1,
              "cache_frames": True, "schedule": {"lr": 0.003}}
# lenient thresholds: a 2-epoch teacher is far from confident, and every term should act in the test
TINY_KD = {"epochs": 2, "lr": 0.002, "logit_score_thresh": 0.05, "tau": [0.1, 0.1, 0.1]}



@pytest.fixture(scope="module", autouse=True)
def one_thread_for_the_module():
    """One torch thread for every run of the module, the module-scoped ones included (thread counts change
    the order of float reductions, and the runs here are compared bit for bit)."""
    with one_torch_thread():
        yield


@pytest.fixture(scope="module")
def setup(tmp_path_factory, one_thread_for_the_module):
    root = tmp_path_factory.mktemp("kd_train")
    vod = write_tiny_vod(root / "vod", n_frames=8, split=(4, 2, 2))
    model_yaml = root / "model.yaml"
    base = yaml.safe_load((REPO / "config/models/pointpillars.yaml").read_text())
    model_yaml.write_text(yaml.safe_dump({"base": base["base"],
                                          "scales": {"tiny": {**base["scales"]["small"], **TINY_MODEL}}}))
    train_yaml, kd_yaml = root / "train.yaml", root / "kd.yaml"
    train_yaml.write_text(yaml.safe_dump(TINY_TRAIN))
    kd_yaml.write_text(yaml.safe_dump({**load_kd_doc("small"), **TINY_KD}))
    setup = {"root": root, "vod": vod, "model_yaml": model_yaml, "train_yaml": train_yaml, "kd_yaml": kd_yaml}
    teacher = root / "teacher"
    train(run_spec(setup, teacher, modality="RL"))
    setup["teacher"] = teacher / "weights.pt"
    return setup


def load_kd_doc(scale: str) -> dict:
    return yaml.safe_load((REPO / f"config/kd/{scale}.yaml").read_text())


def run_spec(setup, out: Path, **overrides) -> RunSpec:
    vod = setup["vod"]
    kw = {"data_root": vod["root"], "split_dir": vod["split_dir"], "base": vod["base"], "modality": "R",
          "model_config": load_model_config(setup["model_yaml"], "tiny"),
          "train_config": load_train_config(setup["train_yaml"]), "weights_out": out / "weights.pt",
          "metrics_out": out / "metrics.json", "log": out / "train.log", "checkpoint_dir": out / "ckpt",
          "progress": False, "seed": 0}
    return RunSpec(**{**kw, **overrides})


def student_spec(setup, out: Path, variant: str, **overrides) -> RunSpec:
    cfg = KDConfig.from_dict({**TINY_KD, "variant": variant})
    kd = KDSpec(config=cfg, teacher_weights=setup["teacher"], teacher_modality="RL")
    return run_spec(setup, out, init=setup["teacher"], kd=kd,
                    train_config=student_train_config(load_train_config(setup["train_yaml"]), cfg), **overrides)


@pytest.fixture(scope="module")
def joint(setup):
    out = setup["root"] / "joint"
    return out, train(student_spec(setup, out, "joint"))


def test_joint_student_trains_and_describes_itself(setup, joint):
    out, metrics = joint
    assert metrics["modality"] == "R" and metrics["epochs_run"] == 2
    assert metrics["config"]["kd"]["config"]["variant"] == "joint"
    assert metrics["config"]["kd"]["teacher_modality"] == "RL"
    assert metrics["init_digest"] == file_digest(setup["teacher"])
    assert all(torch.isfinite(torch.tensor(metrics["train_loss"])))
    weights = checkpoint.load(out / "weights.pt")
    assert {"adapter.0.weight", "adapter.1.running_mean"} <= set(weights["kd"])  # the adapter is saved
    # the teacher is untouched, and the student moved away from it
    teacher = checkpoint.load(setup["teacher"])["model"]
    assert any(not torch.equal(teacher[k], weights["model"][k]) for k in teacher if teacher[k].is_floating_point())


def test_resumed_student_ends_as_the_uninterrupted_one(setup, joint, monkeypatch):
    ref_out, ref_metrics = joint
    out = setup["root"] / "joint_resumed"
    calls = {"n": 0}
    evaluate_split = engine.evaluate_split

    def dies_in_epoch_2(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt  # the process is killed during epoch 2, after last.pt of epoch 1
        return evaluate_split(*args, **kwargs)

    monkeypatch.setattr(engine, "evaluate_split", dies_in_epoch_2)
    with pytest.raises(KeyboardInterrupt):
        train(student_spec(setup, out, "joint"))
    assert checkpoint.load(out / "ckpt" / "last.pt")["epoch"] == 1
    monkeypatch.setattr(engine, "evaluate_split", evaluate_split)
    metrics = train(student_spec(setup, out, "joint"))
    assert "resumed from" in (out / "train.log").read_text()
    assert comparable(metrics) == comparable(ref_metrics)
    assert_same_weights(ref_out / "weights.pt", out / "weights.pt")
    a, b = checkpoint.load(ref_out / "weights.pt")["kd"], checkpoint.load(out / "weights.pt")["kd"]
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_init_variant_is_a_plain_fine_tuning_and_kd_changes_it(setup, joint):
    init_out, plain_out = setup["root"] / "init", setup["root"] / "plain"
    init_metrics = train(student_spec(setup, init_out, "init"))
    plain_cfg = student_train_config(load_train_config(setup["train_yaml"]), KDConfig.from_dict(TINY_KD))
    plain_metrics = train(run_spec(setup, plain_out, init=setup["teacher"], train_config=plain_cfg))
    assert_same_weights(init_out / "weights.pt", plain_out / "weights.pt")
    assert init_metrics["config_digest"] != plain_metrics["config_digest"]  # the KD config is part of the run
    joint_weights = checkpoint.load(joint[0] / "weights.pt")["model"]
    init_weights = checkpoint.load(init_out / "weights.pt")["model"]
    assert any(not torch.equal(joint_weights[k], init_weights[k]) for k in joint_weights
               if joint_weights[k].is_floating_point())


def cli_args(setup, out: Path, *extra: str) -> list[str]:
    vod = setup["vod"]
    return ["train", "--data-root", str(vod["root"]), "--split-dir", str(vod["split_dir"]),
            "--base", str(vod["base"]), "--modality", "R", "--model-config", str(setup["model_yaml"]),
            "--scale", "tiny", "--train-config", str(setup["train_yaml"]), "--seed", "0",
            "--weights-out", str(out / "weights.pt"), "--metrics-out", str(out / "metrics.json"),
            "--log", str(out / "train.log"), "--checkpoint-dir", str(out / "ckpt"), "--no-progress", *extra]


def test_cli_trains_a_feature_student_from_its_teacher(setup, capsys):
    out = setup["root"] / "cli_feature"
    assert cli_main(cli_args(setup, out, "--kd-config", str(setup["kd_yaml"]), "--kd-variant", "feature",
                             "--teacher-weights", str(setup["teacher"]), "--teacher-modality", "RL")) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["config"]["kd"]["config"]["variant"] == "feature"
    assert metrics["init_digest"] == file_digest(setup["teacher"])  # --init defaults to the teacher
    assert metrics["max_epochs"] == TINY_KD["epochs"]  # the KD config's student schedule
    assert metrics["config"]["train"]["schedule"]["lr"] == TINY_KD["lr"]
    assert "train R" in capsys.readouterr().out


@pytest.mark.parametrize("extra, message", [
    (["--teacher-weights", "t.pt"], "--teacher-weights: only with --kd-config"),
    (["--kd-config", "KD"], "needs --teacher-weights and --teacher-modality"),
    (["--kd-config", "KD", "--teacher-weights", "TEACHER", "--teacher-modality", "L"], "trained on RL"),
])
def test_cli_kd_errors(setup, tmp_path, capsys, extra, message):
    extra = [str(setup["kd_yaml"]) if a == "KD" else str(setup["teacher"]) if a == "TEACHER" else a for a in extra]
    assert cli_main(cli_args(setup, tmp_path / "out", *extra)) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out" / "metrics.json").exists()


def test_shipped_kd_configs_are_complete():
    for scale in ("small", "paper"):
        doc = load_kd_doc(scale)
        assert set(doc) == {f.name for f in dataclasses.fields(KDConfig)}, scale
    with pytest.raises(ConfigError):
        KDConfig.from_dict({**load_kd_doc("paper"), "students": 1})
