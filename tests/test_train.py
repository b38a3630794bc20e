"""The training engine on a tiny model and a hand-written 8-frame VoD: determinism, resume after a kill,
`--init` with a fresh or a continued schedule, config errors, and `lerojd predict`."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
import yaml

from lerojd import checkpoint
from lerojd.cli import main as cli_main
from lerojd.commands.predict import predict
from lerojd.data.vod import read_frame_ids, read_labels
from lerojd.errors import ConfigError, LerojdError
from lerojd.evaluate import evaluate
from lerojd.models.config import load_model_config
from lerojd.predictions import read_prediction_file
from lerojd.train import RunSpec, keep_training, train
from lerojd.train_config import TrainConfig, load_train_config
from tests.tiny_vod import write_tiny_vod

REPO = Path(__file__).resolve().parents[1]
TINY_MODEL = {  # over the `small` scale: 0.8 m pillars (64 x 64 grid), a narrow backbone
    "pillar_size": [0.8, 0.8, 5.0], "max_points_per_pillar": 8, "max_pillars_train": 2000,
    "max_pillars_eval": 2000, "layer_nums": [1, 1, 1], "num_filters": [8, 16, 16],
    "num_upsample_filters": [8, 8, 8],
}
TINY_TRAIN = {"batch_size": 2, "eval_batch_size": 4, "max_epochs_first": 3, "max_epochs_refine": 2,
              "patience": 3, "cache_frames": True, "schedule": {"lr": 0.003}}


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    root = tmp_path_factory.mktemp("train")
    vod = write_tiny_vod(root / "vod", n_frames=8, split=(4, 2, 2))
    model_yaml = root / "model.yaml"
    base = yaml.safe_load((REPO / "config/models/pointpillars.yaml").read_text())
    tiny = {**base["scales"]["small"], **TINY_MODEL}
    model_yaml.write_text(yaml.safe_dump({"base": base["base"], "scales": {"tiny": tiny}}))
    train_yaml = root / "train.yaml"
    train_yaml.write_text(yaml.safe_dump(TINY_TRAIN))
    return {"root": root, "vod": vod, "model_yaml": model_yaml, "train_yaml": train_yaml}


def cli_args(setup, out: Path, *extra: str) -> list[str]:
    vod = setup["vod"]
    return ["train", "--data-root", str(vod["root"]), "--split-dir", str(vod["split_dir"]),
            "--base", str(vod["base"]), "--modality", "RL", "--model-config", str(setup["model_yaml"]),
            "--scale", "tiny", "--train-config", str(setup["train_yaml"]), "--seed", "0",
            "--weights-out", str(out / "weights.pt"), "--metrics-out", str(out / "metrics.json"),
            "--log", str(out / "train.log"), "--checkpoint-dir", str(out / "ckpt"), "--no-progress", *extra]


def spec(setup, out: Path, **overrides) -> RunSpec:
    vod = setup["vod"]
    kw = {"data_root": vod["root"], "split_dir": vod["split_dir"], "base": vod["base"], "modality": "RL",
          "model_config": load_model_config(setup["model_yaml"], "tiny"),
          "train_config": load_train_config(setup["train_yaml"]), "weights_out": out / "weights.pt",
          "metrics_out": out / "metrics.json", "log": out / "train.log", "checkpoint_dir": out / "ckpt",
          "progress": False, "seed": 0}
    return RunSpec(**{**kw, **overrides})


def comparable(metrics: dict) -> dict:
    return {k: v for k, v in metrics.items() if k != "wall_time_s"}


def assert_same_weights(a: Path, b: Path) -> None:
    wa, wb = checkpoint.load(a)["model"], checkpoint.load(b)["model"]
    assert wa.keys() == wb.keys()
    for key in wa:
        assert torch.equal(wa[key], wb[key]), key


@pytest.fixture(scope="module")
def reference(setup):
    out = setup["root"] / "reference"
    metrics = train(spec(setup, out))
    return out, metrics


def test_outputs_describe_themselves(setup, reference):
    out, metrics = reference
    assert json.loads((out / "metrics.json").read_text()) == metrics
    assert metrics["seed"] == 0 and len(metrics["config_digest"]) == 64
    assert metrics["epochs_run"] == 3 and 1 <= metrics["best_epoch"] <= 3
    assert len(metrics["val_selection"]) == 3
    for split in ("val", "test"):
        assert set(metrics[split]) >= {"entire", "corridor", "sr", "mr"}
        assert "3d" in metrics[split]["sr"]["mAP"]
    assert metrics["wall_time_s"] > 0
    ckpt = torch.load(out / "weights.pt", weights_only=True)
    assert ckpt["epoch"] == metrics["best_epoch"]
    assert ckpt["model_config"]["pillar_size"] == [0.8, 0.8, 5.0]
    assert ckpt["train_config"]["batch_size"] == 2 and ckpt["run"]["modality"] == "RL"
    assert {"optimizer", "schedule", "rng", "code_version"} <= set(ckpt)
    assert not (out / "ckpt" / "last.pt").exists()  # epoch checkpoints are removed after success
    assert "done: best epoch" in (out / "train.log").read_text()


def test_same_seed_same_result_other_seed_other_result(setup, reference):
    out, metrics = reference
    again = train(spec(setup, setup["root"] / "again"))
    assert comparable(again) == comparable(metrics)
    assert_same_weights(out / "weights.pt", setup["root"] / "again" / "weights.pt")
    other = setup["root"] / "seed1"
    train(spec(setup, other, seed=1))
    w0, w1 = checkpoint.load(out / "weights.pt")["model"], checkpoint.load(other / "weights.pt")["model"]
    assert any(not torch.equal(w0[k], w1[k]) for k in w0 if w0[k].is_floating_point())


def test_resume_after_kill_gives_the_uninterrupted_result(setup, reference):
    ref_out, ref_metrics = reference
    out = setup["root"] / "killed"
    args = [sys.executable, "-m", "lerojd.cli", *cli_args(setup, out, "--keep-checkpoints")]
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen(args, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    last = out / "ckpt" / "last.pt"
    deadline = time.monotonic() + 120
    while not last.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read().decode()
    assert last.exists() and not (out / "metrics.json").exists()
    assert checkpoint.load(last)["epoch"] < 3

    rerun = subprocess.run(args, cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert "resumed from" in (out / "train.log").read_text()
    metrics = json.loads((out / "metrics.json").read_text())
    assert comparable(metrics) == comparable(ref_metrics)
    assert_same_weights(ref_out / "weights.pt", out / "weights.pt")


def test_init_starts_a_fresh_schedule_from_the_given_weights(setup, reference):
    ref_out, _ = reference
    still = dataclasses.replace(TrainConfig().schedule, lr=1e-12)
    frozen = dataclasses.replace(load_train_config(setup["train_yaml"]), weight_decay=0.0,
                                 max_epochs_refine=1, schedule=still)
    out = setup["root"] / "init"
    metrics = train(spec(setup, out, stage="refine", init=ref_out / "weights.pt", train_config=frozen,
                         modality="R"))
    assert metrics["init_digest"] == checkpoint.file_digest(ref_out / "weights.pt")
    init, result = checkpoint.load(ref_out / "weights.pt"), checkpoint.load(out / "weights.pt")
    for key, value in init["model"].items():  # LR ~ 0: the weights are the init's (BN statistics move)
        if value.is_floating_point() and "running" not in key:
            torch.testing.assert_close(result["model"][key], value, rtol=1e-6, atol=1e-9)
    steps_per_epoch = 2  # 4 train frames, batch 2
    assert result["schedule"] == {"step": steps_per_epoch, "total_steps": steps_per_epoch}
    assert result["global_epoch"] == 1


def test_continue_schedule_takes_over_optimiser_and_schedule(setup, reference):
    ref_out, _ = reference
    # an init taken after epoch 1 of its 3-epoch (6-step) schedule
    init = checkpoint.load(ref_out / "weights.pt")
    init.update(schedule={"step": 2, "total_steps": 6}, global_epoch=1)
    init_path = setup["root"] / "init_mid.pt"
    checkpoint.save(init_path, {k: v for k, v in init.items() if k not in ("format", "code_version")})
    out = setup["root"] / "continued"
    metrics = train(spec(setup, out, stage="refine", init=init_path, continue_schedule=True))
    assert metrics["max_epochs"] == 2  # min(max_epochs_refine 2, the 2 epochs left of the schedule)
    result = checkpoint.load(out / "weights.pt")
    assert result["schedule"] == {"step": 2 + 2 * result["epoch"], "total_steps": 6}
    assert result["global_epoch"] == 1 + result["epoch"]
    adam_before = min(float(s["step"]) for s in init["optimizer"]["state"].values())
    adam_after = min(float(s["step"]) for s in result["optimizer"]["state"].values())
    assert adam_after == adam_before + 2 * result["epoch"]  # Adam's moments and step count went on

    init.update(schedule={"step": 6, "total_steps": 6})
    checkpoint.save(init_path, {k: v for k, v in init.items() if k not in ("format", "code_version")})
    with pytest.raises(LerojdError, match="ended"):
        train(spec(setup, setup["root"] / "ended", stage="refine", init=init_path, continue_schedule=True))


def test_predict_writes_one_kitti_file_per_frame(setup, reference):
    ref_out, _ = reference
    vod = setup["vod"]
    out_dir = setup["root"] / "pred"
    assert cli_main(["predict", "--weights", str(ref_out / "weights.pt"), "--data-root", str(vod["root"]),
                     "--split-dir", str(vod["split_dir"]), "--split", "test", "--base", str(vod["base"]),
                     "--out-dir", str(out_dir)]) == 0
    frames = read_frame_ids(vod["split_dir"] / "test.txt")
    assert sorted(p.stem for p in out_dir.glob("*.txt")) == frames
    predicted = {f: read_prediction_file(out_dir / f"{f}.txt") for f in frames}
    for labels in predicted.values():
        assert set(labels.name) <= {"Car", "Pedestrian", "Cyclist"}
        assert ((labels.score >= 0.1) & (labels.score <= 1)).all()  # the model's score threshold
    # the same detections as the training engine's own test evaluation
    gt = {f: read_labels(vod["root"] / "lidar/training/label_2" / f"{f}.txt") for f in frames}
    assert evaluate(gt, predicted)["entire"]["mAP"] == pytest.approx(reference[1]["test"]["entire"]["mAP"],
                                                                      abs=0.01)
    # a radar-only prediction of the same model needs no base set
    predict(weights=ref_out / "weights.pt", data_root=vod["root"], split_dir=vod["split_dir"], split="val",
            out_dir=setup["root"] / "pred_r", modality="R")
    assert len(list((setup["root"] / "pred_r").glob("*.txt"))) == 2


def test_stopping_rule():
    cfg = TrainConfig(max_epochs_first=20, patience=3, min_epochs=6)
    assert keep_training(0, 0, 20, cfg)
    assert keep_training(5, 1, 20, cfg)  # 4 epochs without progress, but still within min_epochs
    assert not keep_training(6, 1, 20, cfg)
    assert keep_training(9, 7, 20, cfg) and not keep_training(10, 7, 20, cfg)
    assert not keep_training(20, 20, 20, cfg)


@pytest.mark.parametrize(
    ("text", "key"),
    [("batch_size: 2\nlearning_rate: 0.1\n", "learning_rate"), ("schedule: {lrr: 0.1}\n", "lrr"),
     ("patience: 0\n", "patience"), ("cache_frames: 3\n", "cache_frames")],
)
def test_bad_config_keys_are_errors(tmp_path, text, key):
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(ConfigError, match=key):
        load_train_config(bad)


def test_shipped_train_configs_load():
    for name in ("small", "paper"):
        assert isinstance(load_train_config(REPO / "config/train" / f"{name}.yaml"), TrainConfig)


def test_cli_reports_a_bad_key_without_a_traceback(setup, tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("batch_size: 2\nbogus: 1\n")
    args = cli_args(setup, tmp_path / "out")
    args[args.index("--train-config") + 1] = str(bad)
    assert cli_main(args) == 2
    assert "bogus" in capsys.readouterr().err
