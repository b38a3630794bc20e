"""A training's hand-over of its test predictions and their evaluation (lerojd.training.handoff): `lerojd predict` and
`lerojd evaluate --handoff` copy exactly the files they would compute, load no torch doing so, and compute
afresh whenever the call, the code or the stored files differ."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lerojd.cli import main as cli_main
from lerojd.data.predictions import read_prediction_dir
from lerojd.evaluation.folder import load_regions_file
from lerojd.io import FOLDER_MANIFEST, write_folder_manifest
from lerojd.models import load_model_config
from lerojd.runtime.code import command_code, files_digest
from lerojd.runtime.threads import one_torch_thread
from lerojd.training import handoff
from lerojd.training.config import load_train_config
from lerojd.training.engine import RunSpec, train
from tests.support.learnable import write_configs, write_learnable_vod

REPO = Path(__file__).resolve().parents[2]


# --- the store itself -------------------------------------------------------------------------------------
def stored_metrics(folder: Path, key: dict) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / handoff.METRICS).write_text('{"sr": 1}\n')
    handoff.store_key(folder, handoff.METRICS, key)
    return folder


def test_take_copies_a_result_whose_key_is_the_calls(tmp_path):
    folder = stored_metrics(tmp_path / "h", {"a": 1})
    assert handoff.take(folder, handoff.METRICS, {"a": 1}, tmp_path / "out/m.json") is None
    assert (tmp_path / "out/m.json").read_text() == '{"sr": 1}\n'


def test_take_names_the_inputs_that_differ(tmp_path):
    folder = stored_metrics(tmp_path / "h", {"a": 1, "b": 2, "c": 3})
    why = handoff.take(folder, handoff.METRICS, {"a": 1, "b": 5, "d": 3}, tmp_path / "m.json")
    assert why == "this call differs from the stored one in: b, c, d"
    assert not (tmp_path / "m.json").exists()


def test_take_refuses_a_stored_file_changed_after_its_key(tmp_path):
    folder = stored_metrics(tmp_path / "h", {"a": 1})
    (folder / handoff.METRICS).write_text('{"sr": 2}\n')
    assert "fails its checksum" in handoff.take(folder, handoff.METRICS, {"a": 1}, tmp_path / "m.json")
    assert not (tmp_path / "m.json").exists()


def test_take_refuses_a_folder_whose_files_fail_its_manifest(tmp_path):
    folder = tmp_path / "h"
    (folder / handoff.PREDICTIONS).mkdir(parents=True)
    (folder / handoff.PREDICTIONS / "00001.txt").write_text("Car 0 0 0 1 1 2 2 1 1 1 0 0 5 0 0.9\n")
    handoff.store_key(folder, handoff.PREDICTIONS, {"a": 1})
    assert "has no SHA256SUMS.json" in handoff.take(folder, handoff.PREDICTIONS, {"a": 1}, tmp_path / "p")
    write_folder_manifest(folder / handoff.PREDICTIONS)
    (folder / handoff.PREDICTIONS / "00001.txt").write_text("")
    assert "corrupt or changed" in handoff.take(folder, handoff.PREDICTIONS, {"a": 1}, tmp_path / "p")
    assert not (tmp_path / "p").exists()


def test_take_without_a_key_or_with_a_broken_one(tmp_path):
    folder = stored_metrics(tmp_path / "h", {"a": 1})
    assert handoff.take(folder, handoff.METRICS, None, tmp_path / "m.json") == (
        "its key cannot be computed for this call")
    (folder / "metrics.key.json").write_text("[1, 2]")
    assert handoff.take(folder, handoff.METRICS, {"a": 1}, tmp_path / "m.json").endswith("is not a key")
    (folder / "metrics.key.json").unlink()
    assert handoff.take(folder, handoff.METRICS, {"a": 1}, tmp_path / "m.json").endswith("does not exist")


def test_clear_removes_every_key_and_result(tmp_path):
    folder = stored_metrics(tmp_path / "h", {"a": 1})
    (folder / handoff.PREDICTIONS).mkdir()
    handoff.store_key(folder, handoff.PREDICTIONS, {"a": 1})
    handoff.clear(folder)
    assert list(folder.iterdir()) == []


def test_the_code_digest_covers_every_file_of_the_commands_closure(tmp_path):
    """A copy of predict's code digests as the original; one changed byte in any of its files changes it."""
    files = [Path(f) for f in command_code("predict")]
    assert REPO / "lerojd/data/boxes.py" in files and REPO / "lerojd/commands/predict.py" in files
    copies = []
    for f in files:
        copies.append(tmp_path / f.relative_to(REPO))
        copies[-1].parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(f, copies[-1])
    assert files_digest(copies, tmp_path) == files_digest(files) == handoff.package_digest("predict")
    boxes = tmp_path / "lerojd/data/boxes.py"
    boxes.write_text(boxes.read_text() + "\n")
    assert files_digest(copies, tmp_path) != files_digest(files)
    assert handoff.package_digest("evaluate") != handoff.package_digest("predict")  # each its own closure


def test_evaluate_key_needs_the_frames_and_every_ground_truth_file(tmp_path):
    pred, gt = tmp_path / "pred", tmp_path / "gt"
    pred.mkdir(), gt.mkdir()
    (pred / "00001.txt").write_text("")
    write_folder_manifest(pred)
    frames = tmp_path / "test.txt"
    frames.write_text("00001\n")
    args = {"pred_dir": pred, "gt_dir": gt, "regions_file": None, "recall_points": 11, "iou": "vod"}
    assert handoff.evaluate_key(frames_file=frames, **args) is None  # 00001's ground truth is missing
    (gt / "00001.txt").write_text("Car 0 0 0 1 1 2 2 1 1 1 0 0 5 0\n")
    key = handoff.evaluate_key(frames_file=frames, **args)
    assert key is not None and key["recall_points"] == 11
    assert handoff.evaluate_key(frames_file=None, **args) is None
    (gt / "00001.txt").write_text("Car 0 0 0 1 1 2 2 1 1 1 0 0 6 0\n")  # other ground truth: another key
    assert handoff.evaluate_key(frames_file=frames, **args)["ground_truth"] != key["ground_truth"]
    (pred / FOLDER_MANIFEST).unlink()
    assert handoff.evaluate_key(frames_file=frames, **args) is None


# --- a training's hand-over, taken over by the commands -----------------------------------------------------
@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A radar + lidar training with a hand-over folder, as rule train runs it."""
    root = tmp_path_factory.mktemp("handoff")
    vod = write_learnable_vod(root / "vod")
    model_yaml, train_yaml = write_configs(root)
    out = root / "run"
    regions = root / "regions.json"
    regions.write_text(json.dumps({"entire": {}, "sr": {"z": [0.0, 30.0]}}))
    with one_torch_thread():
        train(RunSpec(data_root=vod["root"], split_dir=vod["split_dir"], base=vod["base"], modality="RL",
                      model_config=load_model_config(model_yaml, "learnable"),
                      train_config=load_train_config(train_yaml), weights_out=out / "weights.pt",
                      metrics_out=out / "metrics.json", log=out / "train.log", checkpoint_dir=out / "ckpt",
                      progress=False, regions=load_regions_file(regions), regions_file=regions,
                      handoff=out / "handoff"))
    return {"vod": vod, "out": out, "regions": regions, "root": root}


def predict_args(trained, out_dir: Path, *extra: str) -> list[str]:
    vod = trained["vod"]
    return ["predict", "--weights", str(trained["out"] / "weights.pt"), "--data-root", str(vod["root"]),
            "--split-dir", str(vod["split_dir"]), "--split", "test", "--base", str(vod["base"]),
            "--modality", "RL", "--out-dir", str(out_dir), *extra]


def evaluate_args(trained, pred_dir: Path, out: Path, *extra: str) -> list[str]:
    vod = trained["vod"]
    return ["evaluate", "--gt-dir", str(vod["root"] / "lidar/training/label_2"), "--pred-dir", str(pred_dir),
            "--frames", str(vod["split_dir"] / "test.txt"), "--regions-file", str(trained["regions"]),
            "--out", str(out), *extra]


def files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if not p.name.startswith(".")}


def assert_same_detections(a: Path, b: Path) -> None:
    """The same frames, classes and detections, numbers equal to their printed precision: another batch size
    may run other kernels (oneDNN picks them per shape), so the last float digit of a score or box may differ."""
    ours, theirs = read_prediction_dir(a), read_prediction_dir(b)
    assert sorted(ours) == sorted(theirs)
    for frame, labels in ours.items():
        other = theirs[frame]
        assert list(labels.name) == list(other.name), frame
        for column in ("alpha", "bbox", "dims_hwl", "loc", "ry", "score"):
            np.testing.assert_allclose(getattr(labels, column), getattr(other, column), rtol=1e-4, atol=0.011,
                                       err_msg=f"{frame}: {column}")


def run_without_torch(argv: list[str]) -> subprocess.CompletedProcess:
    """`lerojd <argv>` in a fresh interpreter that fails if anything imported torch."""
    code = ("import sys; from lerojd.cli import main; status = main(sys.argv[1:]); "
            "sys.exit(3 if 'torch' in sys.modules else status)")
    return subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, cwd=REPO)


@pytest.fixture(scope="module")
def computed(trained):
    """What the two commands write without the hand-over."""
    pred, metrics = trained["root"] / "computed/test", trained["root"] / "computed/metrics.json"
    with one_torch_thread():
        assert cli_main(predict_args(trained, pred)) == 0
    assert cli_main(evaluate_args(trained, pred, metrics)) == 0
    return pred, metrics


@pytest.mark.slow
def test_the_hand_over_is_what_the_commands_compute_and_loads_no_torch(trained, computed, tmp_path):
    pred, metrics = computed
    taken = run_without_torch(predict_args(trained, tmp_path / "test", "--handoff", str(trained["out"] / "handoff")))
    assert taken.returncode == 0, taken.stderr
    assert "copied to" in taken.stdout and taken.stderr == ""
    assert files(tmp_path / "test") == files(pred) and len(files(pred)) > 1
    taken = run_without_torch(evaluate_args(trained, tmp_path / "test", tmp_path / "m.json", "--handoff",
                                            str(trained["out"] / "handoff")))
    assert taken.returncode == 0, taken.stderr
    assert (tmp_path / "m.json").read_bytes() == metrics.read_bytes()
    assert "sr  3D/BEV AP" in taken.stdout  # the metrics are printed as after an evaluation


@pytest.mark.slow
def test_another_call_computes_afresh_and_says_why(trained, computed, tmp_path, capsys):
    pred, metrics = computed
    handoff_dir = str(trained["out"] / "handoff")
    with one_torch_thread():
        assert cli_main(predict_args(trained, tmp_path / "test", "--handoff", handoff_dir, "--batch-size", "1")) == 0
    assert "differs from the stored one in: batch_size; predicting" in capsys.readouterr().err
    assert_same_detections(tmp_path / "test", pred)  # predicted afresh: the same detections, not the same bytes
    assert cli_main(evaluate_args(trained, pred, tmp_path / "m40.json", "--handoff", handoff_dir,
                                  "--recall-points", "40")) == 0
    assert "differs from the stored one in: recall_points; evaluating" in capsys.readouterr().err
    assert cli_main(evaluate_args(trained, pred, tmp_path / "r40.json", "--recall-points", "40")) == 0
    assert (tmp_path / "m40.json").read_bytes() == (tmp_path / "r40.json").read_bytes() != metrics.read_bytes()


@pytest.mark.slow
def test_changed_code_or_a_corrupt_hand_over_computes_afresh(trained, computed, tmp_path, monkeypatch, capsys):
    pred, _ = computed
    copy = tmp_path / "handoff"
    shutil.copytree(trained["out"] / "handoff", copy)
    monkeypatch.setattr(handoff, "package_digest", lambda command: "0" * 64)  # as after an edit of any module
    with one_torch_thread():
        assert cli_main(predict_args(trained, tmp_path / "a", "--handoff", str(copy))) == 0
    assert "differs from the stored one in: package; predicting" in capsys.readouterr().err
    monkeypatch.undo()
    victim = sorted((copy / handoff.PREDICTIONS).glob("*.txt"))[0]
    victim.write_text("")  # a stored file that no longer matches its manifest
    with one_torch_thread():
        assert cli_main(predict_args(trained, tmp_path / "b", "--handoff", str(copy))) == 0
    assert "corrupt or changed since it was written" in capsys.readouterr().err
    assert files(tmp_path / "a") == files(tmp_path / "b") == files(pred)


@pytest.mark.slow
def test_other_prediction_files_are_evaluated_not_taken_over(trained, computed, tmp_path, capsys):
    """The metrics belong to the handed-over files: another prediction folder is evaluated for itself."""
    pred, metrics = computed
    other = tmp_path / "other"
    shutil.copytree(pred, other)
    first = sorted(other.glob("*.txt"))[0]
    first.write_text(first.read_text() + "Car 0 0 0 100 100 200 200 1.5 1.6 4.0 1.0 1.5 10.0 0.0 0.5\n")
    write_folder_manifest(other)
    assert cli_main(evaluate_args(trained, other, tmp_path / "m.json", "--handoff",
                                  str(trained["out"] / "handoff"))) == 0
    assert "differs from the stored one in: predictions; evaluating" in capsys.readouterr().err
    assert cli_main(evaluate_args(trained, other, tmp_path / "ref.json")) == 0
    assert (tmp_path / "m.json").read_bytes() == (tmp_path / "ref.json").read_bytes()
