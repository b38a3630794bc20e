"""Every digest that decides whether work is reused covers each of its inputs: perturbed one at a time, each
input changes the key, and nothing else does. The keys: a training's resume key (lerojd.training.engine.resume_key),
the hand-over's keys of `lerojd predict` and `lerojd evaluate` (lerojd.training.handoff). A field of RunSpec that
is in neither list below fails the suite: a new input must say whether the resume key covers it."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from lerojd.evaluation import Region
from lerojd.io import write_folder_manifest
from lerojd.kd import KDSpec, load_kd_config
from lerojd.models import load_model_config
from lerojd.training import handoff
from lerojd.training.config import load_train_config
from lerojd.training.engine import RunSpec, resolved_config, resume_key, run_record
from tests.support.workflow_helpers import REPO


def write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


@pytest.fixture
def spec(tmp_path) -> RunSpec:
    """A KD student's run with every optional input given, each a file of its own."""
    split = tmp_path / "split"
    for name in ("train", "val", "test"):
        write(split / f"{name}.txt", f"0000{len(name)}\n")
    kd = KDSpec(config=load_kd_config(REPO / "config/kd/quick.yaml"), teacher_weights=write(tmp_path / "t.pt", "t"),
                teacher_modality="RL", teacher_thin=write(tmp_path / "tthin.npz", "tthin"),
                teacher_base=write(tmp_path / "tbase.npz", "tbase"))
    return RunSpec(data_root=tmp_path / "vod", split_dir=split, modality="R",
                   model_config=load_model_config(REPO / "config/models/pointpillars.yaml", "small"),
                   train_config=load_train_config(REPO / "config/train/quick.yaml"),
                   weights_out=tmp_path / "run/weights.pt", metrics_out=tmp_path / "run/metrics.json",
                   log=tmp_path / "run/train.log", checkpoint_dir=tmp_path / "run/checkpoints",
                   base=write(tmp_path / "base.npz", "base"), thin=write(tmp_path / "thin.npz", "thin"),
                   init=write(tmp_path / "init.pt", "init"), kd=kd, regions_file=tmp_path / "regions.json",
                   handoff=tmp_path / "run/handoff")


def key_of(spec: RunSpec, precision: str = "fp32", device: str = "cpu") -> str:
    return resume_key(spec, run_record(spec, resolved_config(spec), precision), device)


def in_place(path: Path) -> None:
    """The same file with other bytes."""
    path.write_text(path.read_text() + "x")


# Each input of a run: how to perturb it (a new spec, or None after changing a file in place).
RESUME_INPUTS = {
    "data_root": lambda s: dataclasses.replace(s, data_root=s.data_root.parent / "other_vod"),
    "split_dir/train.txt": lambda s: in_place(s.split_dir / "train.txt"),
    "split_dir/val.txt": lambda s: in_place(s.split_dir / "val.txt"),
    "split_dir/test.txt": lambda s: in_place(s.split_dir / "test.txt"),
    "modality": lambda s: dataclasses.replace(s, modality="RL"),
    "model_config": lambda s: dataclasses.replace(s, model_config=dataclasses.replace(s.model_config,
                                                                                     score_thresh=0.2)),
    "train_config": lambda s: dataclasses.replace(s, train_config=dataclasses.replace(s.train_config,
                                                                                     batch_size=3)),
    "stage": lambda s: dataclasses.replace(s, stage="refine"),
    "base": lambda s: in_place(s.base),
    "thin": lambda s: in_place(s.thin),
    "thin=None": lambda s: dataclasses.replace(s, thin=None),
    "init": lambda s: in_place(s.init),
    "continue_schedule": lambda s: dataclasses.replace(s, continue_schedule=True),
    "seed": lambda s: dataclasses.replace(s, seed=1),
    "kd.config": lambda s: dataclasses.replace(s, kd=dataclasses.replace(
        s.kd, config=dataclasses.replace(s.kd.config, roi_grid=5))),
    "kd.teacher_weights": lambda s: in_place(s.kd.teacher_weights),
    "kd.teacher_modality": lambda s: dataclasses.replace(s, kd=dataclasses.replace(s.kd, teacher_modality="L")),
    "kd.teacher_thin": lambda s: in_place(s.kd.teacher_thin),
    "kd.teacher_base": lambda s: in_place(s.kd.teacher_base),
    "kd=None": lambda s: dataclasses.replace(s, kd=None),
    "regions": lambda s: dataclasses.replace(s, regions={"entire": Region(), "sr": Region(z=(0.0, 20.0))}),
    "recall_points": lambda s: dataclasses.replace(s, recall_points=40),
}
# Fields that decide nothing of the result: where it is written, how it is shown, what is kept afterwards.
NOT_IN_THE_RESUME_KEY = {
    "weights_out": Path("elsewhere/weights.pt"), "metrics_out": Path("elsewhere/metrics.json"),
    "log": Path("elsewhere/train.log"), "checkpoint_dir": Path("elsewhere/checkpoints"), "progress": False,
    "keep_checkpoints": True, "regions_file": Path("elsewhere/regions.json"), "handoff": Path("elsewhere/h"),
}
# RunSpec field -> the inputs above that perturb it (device is a key argument: the resolved device)
FIELD_INPUTS = {"split_dir": "split_dir/train.txt", "kd": "kd.config", "device": None}


def test_every_field_of_a_run_is_an_input_of_the_resume_key_or_decides_nothing():
    for f in dataclasses.fields(RunSpec):
        covered = f.name in RESUME_INPUTS or f.name in NOT_IN_THE_RESUME_KEY or f.name in FIELD_INPUTS
        assert covered, f"RunSpec.{f.name}: say whether the resume key covers it (tests/training/test_keys.py)"


@pytest.mark.parametrize("name", sorted(RESUME_INPUTS))
def test_each_input_changes_the_resume_key(spec, name):
    before = key_of(spec)
    assert key_of(spec) == before  # nothing changed: the same key
    changed = RESUME_INPUTS[name](spec)
    assert key_of(changed or spec) != before, f"{name}: the resume key ignores it"


@pytest.mark.parametrize("name", sorted(NOT_IN_THE_RESUME_KEY))
def test_what_decides_nothing_leaves_the_resume_key(spec, name):
    assert key_of(dataclasses.replace(spec, **{name: NOT_IN_THE_RESUME_KEY[name]})) == key_of(spec)


def test_the_precision_and_the_device_are_part_of_the_resume_key(spec):
    assert len({key_of(spec), key_of(spec, precision="bf16"), key_of(spec, device="cuda")}) == 3


# --- the hand-over's keys ----------------------------------------------------------------------------------

@pytest.fixture
def predict_call(tmp_path) -> dict:
    return {"weights": write(tmp_path / "w.pt", "w"), "data_root": tmp_path / "vod",
            "split_file": write(tmp_path / "test.txt", "00001\n"), "base": write(tmp_path / "b.npz", "b"),
            "thin": write(tmp_path / "t.npz", "t"), "modality": None, "batch_size": None, "device": None}


PREDICT_INPUTS = {
    "weights": lambda c: in_place(c["weights"]), "data_root": lambda c: {**c, "data_root": c["data_root"].parent},
    "split_file": lambda c: in_place(c["split_file"]), "base": lambda c: in_place(c["base"]),
    "thin": lambda c: in_place(c["thin"]), "modality": lambda c: {**c, "modality": "RL"},
    "batch_size": lambda c: {**c, "batch_size": 1}, "device": lambda c: {**c, "device": "cpu"},
}


def test_every_option_of_predict_has_a_perturbation():
    assert sorted(PREDICT_INPUTS) == sorted(p for p in handoff.predict_key.__code__.co_varnames[
        :handoff.predict_key.__code__.co_kwonlyargcount])


@pytest.mark.parametrize("name", sorted(PREDICT_INPUTS))
def test_each_input_changes_the_predict_key(predict_call, name):
    before = handoff.predict_key(**predict_call)
    assert handoff.predict_key(**predict_call) == before
    changed = PREDICT_INPUTS[name](predict_call) or predict_call
    assert handoff.predict_key(**changed) != before, name


def test_the_package_code_is_part_of_both_keys(predict_call, evaluate_call, monkeypatch):
    before = handoff.predict_key(**predict_call), handoff.evaluate_key(**evaluate_call)
    monkeypatch.setattr(handoff, "package_digest", lambda command: "0" * 64)  # as after an edit of any module
    after = handoff.predict_key(**predict_call), handoff.evaluate_key(**evaluate_call)
    assert after[0] != before[0] and after[1] != before[1]


@pytest.fixture
def evaluate_call(tmp_path) -> dict:
    pred, gt = tmp_path / "eval/pred", tmp_path / "eval/gt"
    for frame in ("00001", "00002"):
        write(pred / f"{frame}.txt", "Car 0 0 0 0 0 10 10 1.6 1.7 4 1 1.5 15 0 0.9\n")
        write(gt / f"{frame}.txt", "Car 0 0 0 0 0 10 10 1.6 1.7 4 1 1.5 15 0\n")
    write_folder_manifest(pred)
    return {"pred_dir": pred, "gt_dir": gt, "frames_file": write(tmp_path / "eval/test.txt", "00001\n00002\n"),
            "regions_file": write(tmp_path / "eval/regions.json", "{}"), "recall_points": 11, "iou": "vod"}


def rewritten_predictions(c: dict) -> None:
    in_place(c["pred_dir"] / "00002.txt")
    write_folder_manifest(c["pred_dir"])  # a new, consistent folder: other predictions


EVALUATE_INPUTS = {
    "pred_dir": rewritten_predictions, "gt_dir/00001": lambda c: in_place(c["gt_dir"] / "00001.txt"),
    "gt_dir/00002 (past the first frame)": lambda c: in_place(c["gt_dir"] / "00002.txt"),
    "frames_file": lambda c: c["frames_file"].write_text("00001\n"),
    "regions_file": lambda c: in_place(c["regions_file"]), "recall_points": lambda c: {**c, "recall_points": 40},
    "iou": lambda c: {**c, "iou": "kitti"},
}


@pytest.mark.parametrize("name", sorted(EVALUATE_INPUTS))
def test_each_input_changes_the_evaluate_key(evaluate_call, name):
    before = handoff.evaluate_key(**evaluate_call)
    assert before is not None and handoff.evaluate_key(**evaluate_call) == before
    changed = EVALUATE_INPUTS[name](evaluate_call)
    after = handoff.evaluate_key(**(evaluate_call if changed is None or isinstance(changed, int) else changed))
    assert after is not None and after != before, name


def test_every_option_of_evaluate_has_a_perturbation():
    options = handoff.evaluate_key.__code__.co_varnames[:handoff.evaluate_key.__code__.co_kwonlyargcount]
    assert {name.split("/")[0].split(" ")[0] for name in EVALUATE_INPUTS} == set(options)
