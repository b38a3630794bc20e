"""The training engine on the learnable VoD (tests/support/learnable.py), a few frames a small detector fits in
seconds: the numbers it reports are real (val and test mAP well above 0), the selected epoch is the best
one on val, the weights it writes are that epoch's, `lerojd predict` -> evaluate reproduces its val and
test metrics, a run killed after its best epoch resumes to the identical result; plus determinism,
`--init` with a fresh or a continued schedule, the stopping rule and config errors.
"""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from lerojd.cli import main as cli_main
from lerojd.commands.predict import predict
from lerojd.data.predictions import read_prediction_dir
from lerojd.data.vod import read_frame_ids, read_labels
from lerojd.errors import ConfigError, LerojdError
from lerojd.evaluation.folder import DEFAULT_REGIONS, evaluate, load_regions_file
from lerojd.io import file_digest
from lerojd.models import load_model_config
from lerojd.runtime.threads import one_torch_thread
from lerojd.training import checkpoint
from lerojd.training.config import TrainConfig, load_train_config
from lerojd.training.engine import RunSpec, keep_training, train
from tests.support.learnable import write_configs, write_learnable_vod
from tests.support.run_checks import assert_same_weights, comparable

REPO = Path(__file__).resolve().parents[2]
STEPS_PER_EPOCH = 4  # 4 train frames, batch 1


@pytest.fixture(scope="module", autouse=True)
def one_thread():
    """One torch thread for the in-process trainings (as the subprocess gets through OMP_NUM_THREADS):
    on a small, shared CPU two threads are many times slower for this model."""
    with one_torch_thread():
        yield


@pytest.fixture(scope="module")
def setup(tmp_path_factory, one_thread):
    root = tmp_path_factory.mktemp("train")
    vod = write_learnable_vod(root / "vod")
    model_yaml, train_yaml = write_configs(root)
    return {"root": root, "vod": vod, "model_yaml": model_yaml, "train_yaml": train_yaml}


def cli_args(setup, out: Path, *extra: str) -> list[str]:
    vod = setup["vod"]
    return ["train", "--data-root", str(vod["root"]), "--split-dir", str(vod["split_dir"]),
            "--base", str(vod["base"]), "--modality", "RL", "--model-config", str(setup["model_yaml"]),
            "--scale", "learnable", "--train-config", str(setup["train_yaml"]), "--seed", "0",
            "--weights-out", str(out / "weights.pt"), "--metrics-out", str(out / "metrics.json"),
            "--log", str(out / "train.log"), "--checkpoint-dir", str(out / "ckpt"), "--no-progress", *extra]


def spec(setup, out: Path, **overrides) -> RunSpec:
    vod = setup["vod"]
    kw = {"data_root": vod["root"], "split_dir": vod["split_dir"], "base": vod["base"], "modality": "RL",
          "model_config": load_model_config(setup["model_yaml"], "learnable"),
          "train_config": load_train_config(setup["train_yaml"]), "weights_out": out / "weights.pt",
          "metrics_out": out / "metrics.json", "log": out / "train.log", "checkpoint_dir": out / "ckpt",
          "progress": False, "seed": 0}
    return RunSpec(**{**kw, **overrides})


def assert_same_metrics(ours: dict, reference: dict, where: str) -> None:
    """Every region, class and kind of two evaluator results agree (predictions went through files)."""
    assert ours.keys() == reference.keys(), where
    for region, per_class in reference.items():
        for cls, values in per_class.items():
            for kind, value in values.items():
                assert ours[region][cls][kind] == pytest.approx(value, abs=0.01), (where, region, cls, kind)


def label_files(setup, split: str) -> dict:
    vod = setup["vod"]
    return {f: read_labels(vod["layout"].label(f)) for f in read_frame_ids(vod["split_dir"] / f"{split}.txt")}


def predict_split(setup, weights: Path, split: str, out_dir: Path) -> dict:
    """`lerojd predict` of one split; the prediction files read back."""
    vod = setup["vod"]
    assert cli_main(["predict", "--weights", str(weights), "--data-root", str(vod["root"]),
                     "--split-dir", str(vod["split_dir"]), "--split", split, "--base", str(vod["base"]),
                     "--out-dir", str(out_dir)]) == 0
    return read_prediction_dir(out_dir)


@pytest.fixture(scope="module")
def reference(setup):
    out = setup["root"] / "reference"
    metrics = train(spec(setup, out))
    return out, metrics


@pytest.mark.slow
def test_outputs_describe_themselves(setup, reference):
    out, metrics = reference
    assert json.loads((out / "metrics.json").read_text()) == metrics
    assert metrics["seed"] == 0 and len(metrics["config_digest"]) == 64
    assert metrics["epochs_run"] == len(metrics["val_selection"]) == len(metrics["train_loss"])
    for split in ("val", "test"):
        assert set(metrics[split]) >= {"entire", "corridor", "sr", "mr"}
        assert "3d" in metrics[split]["sr"]["mAP"]
    assert metrics["wall_time_s"] > 0
    ckpt = torch.load(out / "weights.pt", weights_only=True)
    assert ckpt["epoch"] == metrics["best_epoch"]
    assert ckpt["model_config"]["pillar_size"] == [0.4, 0.4, 5.0]
    assert ckpt["train_config"]["batch_size"] == 1 and ckpt["run"]["modality"] == "RL"
    assert {"optimizer", "schedule", "rng", "code_version"} <= set(ckpt)
    assert not (out / "ckpt" / "last.pt").exists()  # epoch checkpoints are removed after success
    assert "done: best epoch" in (out / "train.log").read_text()


@pytest.mark.slow
def test_the_model_learns(reference):
    """Val and test mAP well above 0 (the val ceiling of R11 with 28 boxes a class is 7 / 11 = 63.6)."""
    _, metrics = reference
    val, test = metrics["val"]["entire"]["mAP"]["3d"], metrics["test"]["entire"]["mAP"]["3d"]
    assert val > 30.0 and test > 15.0, (val, test)
    for cls in ("Car", "Pedestrian", "Cyclist"):
        assert metrics["val"]["entire"][cls]["3d"] > 10.0, cls
    assert metrics["train_loss"][-1] < 0.5 * metrics["train_loss"][0]
    assert abs(val - test) > 1.0  # the two splits tell apart a model selected on one from one selected on the other


@pytest.mark.slow
def test_the_selected_epoch_is_the_first_best_on_val_and_not_the_last(reference):
    _, metrics = reference
    curve = metrics["val_selection"]
    best = int(np.argmax(curve)) + 1  # the first epoch of the highest val score
    assert metrics["best_epoch"] == best and metrics["selection"]["best"] == max(curve)
    # the curve peaked before the end and early stopping ended the run `patience` epochs later
    assert metrics["stopped_early"] and metrics["epochs_run"] == best + 3 and max(curve[best:]) < max(curve)
    assert metrics["val"]["entire"]["mAP"]["3d"] == pytest.approx(max(curve))


@pytest.mark.slow
def test_predict_reproduces_the_engines_val_and_test_metrics(setup, reference):
    """The written weights are the selected epoch's, and `lerojd predict` gives the detections the engine
    scored: evaluated against the label files on disk, the same val and test numbers."""
    ref_out, metrics = reference
    for split in ("val", "test"):
        predicted = predict_split(setup, ref_out / "weights.pt", split, setup["root"] / f"pred_{split}")
        gt = label_files(setup, split)
        assert sorted(predicted) == sorted(gt)
        assert sum(len(p) for p in predicted.values()) >= 0.8 * sum(len(g) for g in gt.values()), split
        for labels in predicted.values():
            assert set(labels.name) <= {"Car", "Pedestrian", "Cyclist"}
            assert ((labels.score >= 0.1) & (labels.score <= 1)).all()  # the model's score threshold
        assert_same_metrics(evaluate(gt, predicted), metrics[split], split)
    # a radar-only prediction of the same model needs no base set
    out = setup["root"] / "pred_r"
    n = predict(weights=ref_out / "weights.pt", data_root=setup["vod"]["root"],
                split_dir=setup["vod"]["split_dir"], split="val", out_dir=out, modality="R")
    assert sorted(p.stem for p in out.glob("*.txt")) == sorted(label_files(setup, "val")) and n > 0


@pytest.mark.slow
def test_same_seed_same_result_other_seed_other_result(setup, reference):
    out, metrics = reference
    again = train(spec(setup, setup["root"] / "again"))
    assert comparable(again) == comparable(metrics)
    assert_same_weights(out / "weights.pt", setup["root"] / "again" / "weights.pt")
    # two short runs (2 epochs, no early stop) that differ only in the seed
    short = dataclasses.replace(load_train_config(setup["train_yaml"]), max_epochs_first=2, min_epochs=2)
    w = []
    for seed in (0, 1):
        run = setup["root"] / f"short_seed{seed}"
        train(spec(setup, run, seed=seed, train_config=short))
        w.append(checkpoint.load(run / "weights.pt")["model"])
    assert any(not torch.equal(w[0][k], w[1][k]) for k in w[0] if w[0][k].is_floating_point())


@pytest.mark.slow
def test_resume_after_a_kill_past_the_best_epoch_gives_the_uninterrupted_result(setup, reference):
    ref_out, ref_metrics = reference
    best = ref_metrics["best_epoch"]
    out = setup["root"] / "killed"
    args = [sys.executable, "-m", "lerojd.cli", *cli_args(setup, out, "--keep-checkpoints")]
    env = {**os.environ, "PYTHONPATH": str(REPO), "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen(args, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    last = out / "ckpt" / "last.pt"
    deadline, seen, epoch = time.monotonic() + 300, None, 0
    while proc.poll() is None and time.monotonic() < deadline:
        stamp = last.stat().st_mtime_ns if last.exists() else None
        if stamp is not None and stamp != seen:
            seen, epoch = stamp, checkpoint.load(last)["epoch"]  # written whole (rename), so always readable
            if epoch > best:
                break
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read().decode()
    assert not (out / "metrics.json").exists()
    killed_at = checkpoint.load(last)["epoch"]
    assert best < killed_at <= ref_metrics["epochs_run"], (best, killed_at)  # after the best epoch
    assert checkpoint.load(out / "ckpt" / "best.pt")["epoch"] == best

    rerun = subprocess.run(args, cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert f"resumed from {last} after epoch {killed_at}" in (out / "train.log").read_text()
    metrics = json.loads((out / "metrics.json").read_text())
    assert comparable(metrics) == comparable(ref_metrics)
    assert_same_weights(ref_out / "weights.pt", out / "weights.pt")


@pytest.mark.slow
def test_the_engine_evaluates_and_outputs_the_average(setup):
    cfg = dataclasses.replace(load_train_config(setup["train_yaml"]), max_epochs_first=2, min_epochs=2)
    assert cfg.ema_decay > 0
    runs = {}
    for name, decay in (("ema", cfg.ema_decay), ("plain", 0.0)):
        out = setup["root"] / f"ema_{name}"
        train(dataclasses.replace(spec(setup, out, train_config=dataclasses.replace(cfg, ema_decay=decay)),
                                  keep_checkpoints=True))
        runs[name] = (checkpoint.load(out / "ckpt" / "last.pt"), checkpoint.load(out / "weights.pt"))
    last, weights = runs["ema"]
    # last.pt holds the trained weights for resumption and the average as "model"; the outputs only the average
    assert any(not torch.equal(last["model"][k], last["trained_model"][k]) for k in last["model"]
               if last["model"][k].is_floating_point())
    assert last["ema_updates"] > 0 and "trained_model" not in weights and "ema_updates" not in weights
    plain_last, _ = runs["plain"]
    assert "trained_model" not in plain_last
    # the same seed trains the same weights either way; only what is evaluated differs
    for k, v in plain_last["model"].items():
        assert torch.equal(v, last["trained_model"][k]), k


@pytest.mark.slow
def test_ties_keep_the_first_epoch(setup):
    """A model that learns nothing (LR ~ 0) scores 0 on val every epoch: the first epoch stays selected
    and the run stops `patience` epochs later."""
    cfg = load_train_config(setup["train_yaml"])
    frozen = dataclasses.replace(cfg, min_epochs=1, patience=1, max_epochs_first=3,
                                 schedule=dataclasses.replace(cfg.schedule, lr=1e-12))
    metrics = train(spec(setup, setup["root"] / "ties", train_config=frozen))
    assert metrics["val_selection"] == [0.0, 0.0]
    assert metrics["best_epoch"] == 1 and metrics["epochs_run"] == 2 and metrics["stopped_early"]


@pytest.mark.slow
def test_epochs_before_val_from_are_neither_validated_nor_selected(setup):
    """val_from 0.5 of 3 epochs: epoch 1 is not validated, so epoch 2 is the first that can be selected,
    and the patience counts from there (a stop after epoch 1 would leave no selected model)."""
    cfg = load_train_config(setup["train_yaml"])
    frozen = dataclasses.replace(cfg, min_epochs=1, patience=1, max_epochs_first=3, val_from=0.5,
                                 schedule=dataclasses.replace(cfg.schedule, lr=1e-12))
    metrics = train(spec(setup, setup["root"] / "val_from", train_config=frozen))
    assert metrics["val_selection"] == [None, 0.0, 0.0]
    assert metrics["best_epoch"] == 2 and metrics["epochs_run"] == 3
    assert "epoch 1/3: loss" in (log := (setup["root"] / "val_from" / "train.log").read_text())
    assert "no val before epoch 2" in log


@pytest.mark.slow
def test_init_starts_a_fresh_schedule_from_the_given_weights(setup, reference):
    ref_out, _ = reference
    still = dataclasses.replace(TrainConfig().schedule, lr=1e-12)
    frozen = dataclasses.replace(load_train_config(setup["train_yaml"]), weight_decay=0.0,
                                 max_epochs_refine=1, schedule=still)
    out = setup["root"] / "init"
    metrics = train(spec(setup, out, stage="refine", init=ref_out / "weights.pt", train_config=frozen,
                         modality="R"))
    assert metrics["init_digest"] == file_digest(ref_out / "weights.pt")
    init, result = checkpoint.load(ref_out / "weights.pt"), checkpoint.load(out / "weights.pt")
    for key, value in init["model"].items():  # LR ~ 0: the weights are the init's (BN statistics move)
        if value.is_floating_point() and "running" not in key:
            torch.testing.assert_close(result["model"][key], value, rtol=1e-6, atol=1e-9)
    assert result["schedule"] == {"step": STEPS_PER_EPOCH, "total_steps": STEPS_PER_EPOCH}
    assert result["global_epoch"] == 1


@pytest.mark.slow
def test_continue_schedule_takes_over_optimiser_and_schedule(setup, reference):
    ref_out, _ = reference
    # an init taken after epoch 1 of its 3-epoch schedule
    init = checkpoint.load(ref_out / "weights.pt")
    init.update(schedule={"step": STEPS_PER_EPOCH, "total_steps": 3 * STEPS_PER_EPOCH}, global_epoch=1)
    init_path = setup["root"] / "init_mid.pt"
    checkpoint.save(init_path, {k: v for k, v in init.items() if k not in ("format", "code_version")})
    out = setup["root"] / "continued"
    metrics = train(spec(setup, out, stage="refine", init=init_path, continue_schedule=True))
    assert metrics["max_epochs"] == 2  # min(max_epochs_refine 2, the 2 epochs left of the schedule)
    result = checkpoint.load(out / "weights.pt")
    assert result["schedule"] == {"step": STEPS_PER_EPOCH * (1 + result["epoch"]),
                                  "total_steps": 3 * STEPS_PER_EPOCH}
    assert result["global_epoch"] == 1 + result["epoch"]
    adam_before = min(float(s["step"]) for s in init["optimizer"]["state"].values())
    adam_after = min(float(s["step"]) for s in result["optimizer"]["state"].values())
    assert adam_after == adam_before + STEPS_PER_EPOCH * result["epoch"]  # Adam's moments and step count went on

    init.update(schedule={"step": 3 * STEPS_PER_EPOCH, "total_steps": 3 * STEPS_PER_EPOCH})
    checkpoint.save(init_path, {k: v for k, v in init.items() if k not in ("format", "code_version")})
    with pytest.raises(LerojdError, match="ended"):
        train(spec(setup, setup["root"] / "ended", stage="refine", init=init_path, continue_schedule=True))


def test_stopping_rule():
    cfg = TrainConfig(max_epochs_first=20, patience=3, min_epochs=6)
    assert keep_training(0, 0, 20, cfg)
    assert keep_training(5, 1, 20, cfg)  # 4 epochs without progress, but still within min_epochs
    assert not keep_training(6, 1, 20, cfg)
    assert keep_training(9, 7, 20, cfg) and not keep_training(10, 7, 20, cfg)
    assert not keep_training(20, 20, 20, cfg)


@pytest.mark.parametrize(("val_from", "max_epochs", "first"),
                         [(0.0, 10, 1), (0.5, 10, 5), (0.5, 3, 2), (0.5, 5, 3), (1.0, 10, 10), (0.01, 4, 1)])
def test_first_validated_epoch_is_the_ceiling_of_the_share(val_from, max_epochs, first):
    assert TrainConfig(val_from=val_from).first_val_epoch(max_epochs) == first


def test_no_stop_before_the_first_validated_epoch():
    """Without a validated epoch there is no selected model: the patience starts at the first val."""
    cfg = TrainConfig(max_epochs_first=10, patience=1, min_epochs=1, val_from=0.5)
    assert all(keep_training(done, 0, 10, cfg) for done in range(5))
    assert keep_training(5, 5, 10, cfg) and not keep_training(6, 5, 10, cfg)


def test_val_from_outside_0_to_1_is_refused():
    with pytest.raises(ConfigError, match="'val_from' must be in"):
        TrainConfig.from_dict({"val_from": 1.5})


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


@pytest.mark.slow
def test_the_configured_evaluation_selects_and_scores_the_run(setup, reference, tmp_path):
    """`--regions-file` / `--recall-points` (the workflow's `evaluation.*`) are the val and test evaluation
    of the run: a region subset plus a new region, over 40 recall points, gives exactly those regions,
    each the evaluator's number for the written weights with those settings, and a digest of its own;
    the default run's digest does not cover the evaluation (it is the evaluator's default)."""
    ref_out, ref_metrics = reference
    regions = {"entire": dataclasses.asdict(DEFAULT_REGIONS["entire"]), "near": {"z": [0.0, 8.0]}}
    regions_file = tmp_path / "regions.json"
    regions_file.write_text(json.dumps(regions))
    out = tmp_path / "run"
    assert cli_main(cli_args(setup, out, "--regions-file", str(regions_file), "--recall-points", "40")) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics["val"]) == set(metrics["test"]) == {"entire", "near"}
    assert metrics["evaluation"]["recall_points"] == 40 and set(metrics["evaluation"]["regions"]) == {"entire", "near"}
    assert metrics["config"]["evaluation"] == metrics["evaluation"] and "evaluation" not in ref_metrics["config"]
    assert metrics["config_digest"] != ref_metrics["config_digest"]
    predicted = predict_split(setup, out / "weights.pt", "test", tmp_path / "pred")
    expected = evaluate(label_files(setup, "test"), predicted, regions=load_regions_file(regions_file),
                        recall_points=40)
    assert_same_metrics(metrics["test"], expected, "test")
    assert expected["entire"] != evaluate(label_files(setup, "test"), predicted)["entire"]  # 40 points is not 11


def test_a_selection_region_outside_the_evaluation_regions_is_an_error(setup, tmp_path):
    with pytest.raises(ConfigError, match="select_region: 'entire' is not one of the evaluation regions \\(near\\)"):
        train(spec(setup, tmp_path / "out", regions={"near": DEFAULT_REGIONS["sr"]}))
    assert not (tmp_path / "out" / "metrics.json").exists()
