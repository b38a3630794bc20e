"""Every field of the train config takes effect in the engine: changed from a base to another valid value,
it survives the loader and a checkpoint's copy, moves the run's config digest, and changes what a real
training (`lerojd.training.engine.train` on the learnable VoD, three epochs of a few steps) does: its weights, its
metrics and history, the epochs it ran, or, for the fields that by design leave the numbers alone (the
worker count, the frame cache, the evaluation batch, deterministic kernels), what the engine hands to the
loader, the dataset, the evaluation or torch. A new field without an entry here fails
`test_every_train_field_has_a_case`."""

from __future__ import annotations

import dataclasses
import hashlib
import json

import pytest
import torch

from lerojd.commands.predict import predict
from lerojd.config import digest
from lerojd.data.predictions import read_prediction_dir
from lerojd.models import load_model_config
from lerojd.runtime.threads import one_torch_thread
from lerojd.training import checkpoint, handoff
from lerojd.training import engine as engine
from lerojd.training.config import TrainConfig
from lerojd.training.engine import RunSpec, train
from tests.support.field_changes import changed
from tests.support.learnable import write_configs, write_learnable_vod
from tests.test_config_fields import fields_of, get
from tests.training.test_handoff import assert_same_detections

# A base in which every field decides something on 4 train frames: a last, smaller batch (3 + 1) for
# drop_last, active gradient clipping, augmentation on, an epoch limit the stopping rule cuts short (no
# improvement after epoch 1 stops a run with patience 1 at epoch 2).
BASE = TrainConfig.from_dict({
    "batch_size": 3, "eval_batch_size": 4, "max_epochs_first": 3, "max_epochs_refine": 2, "patience": 1,
    "min_epochs": 1, "val_from": 0.0, "weight_decay": 0.01, "grad_clip": 0.5, "precision": "fp32",
    "augment": {"flip_prob": 0.5, "scale_min": 0.95, "scale_max": 1.05, "shuffle_points": True},
    "schedule": {"lr": 0.003, "div_factor": 10.0, "pct_start": 0.4, "final_div": 100.0, "cube_root": False},
})

ALTERNATIVES = {
    "batch_size": 2, "eval_batch_size": 1, "max_epochs_first": 1, "max_epochs_refine": 1, "patience": 3,
    "min_epochs": 3, "val_from": 0.7, "select_region": "sr", "select_kind": "bev", "weight_decay": 0.5,
    "beta2": 0.9, "grad_clip": 10.0, "drop_last": True, "cache_frames": True, "num_workers": 1,
    "deterministic": False, "ema_decay": 0.5, "precision": "bf16",
    "schedule.lr": 0.03, "schedule.div_factor": 2.0, "schedule.pct_start": 0.1, "schedule.final_div": 2.0,
    "schedule.moms": (0.9, 0.8), "schedule.cube_root": True,
    "augment.flip_prob": 0.0, "augment.scale_min": 0.8, "augment.scale_max": 1.3, "augment.shuffle_points": False,
    "data.radar_scans": 1, "data.fov_only": False,
}


@pytest.fixture(scope="module")
def learnable(tmp_path_factory):
    root = tmp_path_factory.mktemp("train_fields")
    vod = write_learnable_vod(root / "vod")
    model_yaml, _ = write_configs(root)
    return root, vod, load_model_config(model_yaml, "learnable")


def state_digest(state: dict) -> str:
    return hashlib.sha256(b"".join(v.detach().float().numpy().tobytes() for v in state.values())).hexdigest()


class Probes:
    """What the engine hands to the loader, the datasets, the evaluation and torch during one training."""

    def __init__(self, monkeypatch):
        self.seen = {"workers": set(), "cache": set(), "eval_batch": set(), "deterministic": set()}
        self.epoch_weights: list[str] = []  # the weights after each epoch (not only the selected one)
        make_loader, build_datasets = engine.make_loader, engine.build_datasets
        evaluate_split, predict_labels, train_epoch = engine.evaluate_split, engine.predict_labels, engine.train_epoch

        def loader(dataset, batches, num_workers):
            self.seen["workers"].add(num_workers)
            return make_loader(dataset, batches, num_workers)

        def datasets(spec):
            out = build_datasets(spec)
            self.seen["cache"].update(ds.cache for ds in out.values())
            return out

        def evaluate(model, dataset, gt, device, batch_size, *args, **kwargs):
            self.seen["eval_batch"].add(batch_size)
            return evaluate_split(model, dataset, gt, device, batch_size, *args, **kwargs)

        def predict(model, dataset, device, batch_size):
            self.seen["eval_batch"].add(batch_size)
            return predict_labels(model, dataset, device, batch_size)

        def epoch(*args, **kwargs):
            self.seen["deterministic"].add(torch.are_deterministic_algorithms_enabled())
            out = train_epoch(*args, **kwargs)
            self.epoch_weights.append(state_digest(args[0].state_dict()))
            return out

        for name, fn in (("make_loader", loader), ("build_datasets", datasets), ("evaluate_split", evaluate),
                         ("predict_labels", predict), ("train_epoch", epoch)):
            monkeypatch.setattr(engine, name, fn)


def run_spec(learnable, cfg: TrainConfig, out, **extra) -> RunSpec:
    _, vod, model_cfg = learnable
    return RunSpec(data_root=vod["root"], split_dir=vod["split_dir"], base=vod["base"], modality="RL",
                   model_config=model_cfg, train_config=cfg, weights_out=out / "weights.pt",
                   metrics_out=out / "metrics.json", log=out / "train.log", checkpoint_dir=out / "ckpt",
                   progress=False, seed=0, device="cpu", **extra)


def trace(learnable, cfg: TrainConfig, out, monkeypatch, stage: str = "first", init=None) -> tuple:
    """What one training of `cfg` did: its weights, metrics (timings left out), and the probes."""
    probes = Probes(monkeypatch)
    spec = run_spec(learnable, cfg, out, stage=stage, init=init)
    with one_torch_thread():
        train(spec)
    metrics = json.loads((out / "metrics.json").read_text())
    # what the run did, not what it was told: the config, its digest, paths and times are left out
    done = {k: metrics[k] for k in ("epochs_run", "max_epochs", "best_epoch", "selection", "val_selection",
                                    "train_loss", "precision", "val", "test")}
    return (state_digest(checkpoint.load(out / "weights.pt")["model"]), tuple(probes.epoch_weights),
            json.dumps(done, sort_keys=True),
            tuple(sorted((k, tuple(sorted(v))) for k, v in probes.seen.items())))


@pytest.fixture(scope="module")
def base_traces(learnable):
    root = learnable[0]
    with pytest.MonkeyPatch.context() as mp:
        first = trace(learnable, BASE, root / "base", mp)
    with pytest.MonkeyPatch.context() as mp:
        refine = trace(learnable, BASE, root / "base-refine", mp, stage="refine", init=root / "base" / "weights.pt")
    return {"first": first, "refine": refine}


def test_every_train_field_has_a_case():
    assert sorted(ALTERNATIVES) == sorted(fields_of(TrainConfig))


@pytest.mark.parametrize("name", sorted(ALTERNATIVES))
def test_a_train_field_is_kept_and_changes_what_the_engine_does(name, learnable, base_traces, tmp_path,
                                                               monkeypatch):
    value = ALTERNATIVES[name]
    other = changed(BASE, name, value)
    assert get(other, name) == value and get(BASE, name) != value, f"{name}: the loader lost it"
    assert TrainConfig.from_dict(other.to_dict()) == other, f"{name}: a checkpoint's copy loses it"
    assert digest(other.to_dict()) != digest(BASE.to_dict())
    if name == "max_epochs_refine":  # read by refinement stages only
        ours = trace(learnable, other, tmp_path, monkeypatch, stage="refine",
                     init=learnable[0] / "base" / "weights.pt")
        assert ours != base_traces["refine"]
    else:
        assert trace(learnable, other, tmp_path, monkeypatch) != base_traces["first"], f"{name}: the engine ignores it"


def test_the_trace_of_one_config_is_reproducible(learnable, base_traces, tmp_path, monkeypatch):
    assert trace(learnable, dataclasses.replace(BASE), tmp_path, monkeypatch) == base_traces["first"]


@pytest.mark.parametrize("name", ["data.radar_scans", "data.fov_only", "precision", "eval_batch_size"])
def test_predict_rebuilds_the_engines_frames_and_model_from_the_checkpoint(name, learnable, tmp_path):
    # `lerojd predict` builds its frame assembler, detector and precision from the checkpoint, not from the
    # run's arguments: with a non-default value of each field, its test detections are the engine's own
    root, vod, _ = learnable
    # a detector that outputs boxes after two epochs: every score kept, the 20 best per frame
    model_yaml, _ = write_configs(tmp_path, model={"score_thresh": 0.0, "nms_pre_max": 100, "nms_post_max": 20})
    cfg = changed(BASE, name, ALTERNATIVES[name])
    spec = dataclasses.replace(run_spec(learnable, cfg, tmp_path / "run", handoff=tmp_path / "handoff"),
                               model_config=load_model_config(model_yaml, "learnable"))
    with one_torch_thread():
        train(spec)
        predict(weights=spec.weights_out, data_root=vod["root"], split_dir=vod["split_dir"], split="test",
                out_dir=tmp_path / "predict", base=vod["base"], device="cpu")
    assert sum(len(labels.name) for labels in read_prediction_dir(tmp_path / "predict").values()) == 4 * 20
    assert_same_detections(tmp_path / "predict", tmp_path / "handoff" / handoff.PREDICTIONS)
