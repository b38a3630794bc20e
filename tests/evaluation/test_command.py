"""`lerojd evaluate`: files in, the metrics JSON out; frames, missing files and bad input."""

from __future__ import annotations

import json

import numpy as np

from lerojd.cli import main
from lerojd.data.predictions import read_prediction_dir
from lerojd.data.vod import read_labels, write_frame_ids
from lerojd.evaluation.folder import evaluate
from tests.support.evaluation_scenes import write_scene


def run(*argv: str) -> int:
    return main(["evaluate", *map(str, argv)])


def test_cli_writes_the_contract_and_equals_the_api(tmp_path, capsys):
    gt_dir, dt_dir = write_scene(tmp_path, 3, 12)
    out = tmp_path / "m" / "metrics.json"
    assert run("--gt-dir", gt_dir, "--pred-dir", dt_dir, "--out", out) == 0
    metrics = json.loads(out.read_text())
    assert list(metrics) == ["entire", "corridor", "sr", "mr"]
    for per_class in metrics.values():
        assert list(per_class) == ["Car", "Pedestrian", "Cyclist", "mAP"]
        assert all(set(v) == {"3d", "bev"} for v in per_class.values())
        assert per_class["mAP"]["3d"] == np.mean([per_class[c]["3d"] for c in ("Car", "Pedestrian", "Cyclist")])
    preds = read_prediction_dir(dt_dir)
    assert metrics == evaluate({f: read_labels(gt_dir / f"{f}.txt") for f in preds}, preds)
    assert "corridor" in capsys.readouterr().out
    # options: 40 recall points, another IoU set, a regions file in the config's own structure
    (tmp_path / "regions.yaml").write_text("evaluation:\n  regions:\n    near: {z: [0.0, 20.0]}\n")
    assert run("--gt-dir", gt_dir, "--pred-dir", dt_dir, "--out", out, "--recall-points", 40,
               "--iou", "Car=0.7,Pedestrian=0.5,Cyclist=0.5", "--regions-file", tmp_path / "regions.yaml") == 0
    assert list(json.loads(out.read_text())) == ["near"]
    (tmp_path / "regions.json").write_text(json.dumps({"sr": {"z": [0.0, 30.0]}}))  # the workflow's JSON
    assert run("--gt-dir", gt_dir, "--pred-dir", dt_dir, "--out", out, "--regions-file", tmp_path / "regions.json") == 0
    assert json.loads(out.read_text())["sr"] == metrics["sr"]


def test_frames_come_from_the_prediction_files(tmp_path):
    gt_dir, dt_dir = write_scene(tmp_path, 4, 10)
    out = tmp_path / "metrics.json"
    (dt_dir / "00009.txt").unlink()  # ground truth of frame 9 is then not evaluated at all
    assert run("--gt-dir", gt_dir, "--pred-dir", dt_dir, "--out", out) == 0
    preds = read_prediction_dir(dt_dir)
    assert "00009" not in preds
    assert json.loads(out.read_text()) == evaluate({f: read_labels(gt_dir / f"{f}.txt") for f in preds}, preds)


def test_listed_frame_without_prediction_counts_as_no_detections_and_says_so_once(tmp_path, capsys):
    gt_dir, dt_dir = write_scene(tmp_path, 5, 10)
    for f in ("00002", "00007"):
        (dt_dir / f"{f}.txt").unlink()
    frames = tmp_path / "val.txt"
    write_frame_ids(frames, [f"{i:05d}" for i in range(10)])
    out = tmp_path / "metrics.json"
    assert run("--gt-dir", gt_dir, "--pred-dir", dt_dir, "--out", out, "--frames", frames) == 0
    err = capsys.readouterr().err
    assert err.count("no prediction file") == 1 and "2 of 10 frames" in err and "00002" in err
    gt = {f"{i:05d}": read_labels(gt_dir / f"{i:05d}.txt") for i in range(10)}
    assert json.loads(out.read_text()) == evaluate(gt, read_prediction_dir(dt_dir), frames=list(gt))


def test_prediction_without_ground_truth_is_an_error(tmp_path, capsys):
    gt_dir, dt_dir = write_scene(tmp_path, 6, 5)
    (gt_dir / "00003.txt").unlink()
    out = tmp_path / "metrics.json"
    assert run("--gt-dir", gt_dir, "--pred-dir", dt_dir, "--out", out) == 2
    err = capsys.readouterr().err
    assert "00003" in err and "no ground-truth file" in err
    assert not out.exists() and not list(tmp_path.glob(".metrics.json*"))


def test_bad_input_stops_with_file_and_line(tmp_path, capsys):
    gt_dir, dt_dir = write_scene(tmp_path, 8, 5)
    out = tmp_path / "metrics.json"
    lines = (dt_dir / "00001.txt").read_text().splitlines() or ["Car 0 0 0 0 0 10 80 1 1 1 0 1 10 0 0.5"]
    fields = lines[0].split()
    fields[9] = "abc"
    (dt_dir / "00001.txt").write_text("\n".join([*lines, " ".join(fields)]) + "\n")
    assert run("--gt-dir", gt_dir, "--pred-dir", dt_dir, "--out", out) == 2
    assert f"00001.txt:{len(lines) + 1}: non-numeric field" in capsys.readouterr().err
    (dt_dir / "00001.txt").write_text("\n".join(lines) + "\n")
    (tmp_path / "bad.yaml").write_text("regions:\n  sr: {z: [30.0, 0.0]}\n")
    assert run("--gt-dir", gt_dir, "--pred-dir", dt_dir, "--out", out, "--regions-file", tmp_path / "bad.yaml") == 2
    assert "regions.sr.z" in capsys.readouterr().err
    assert run("--gt-dir", gt_dir, "--pred-dir", dt_dir, "--out", out, "--iou", "Car=0.7") == 2
    assert "iou.Pedestrian" in capsys.readouterr().err
    assert not out.exists()


def test_predictions_changed_after_they_were_written_are_refused(tmp_path, capsys):
    from lerojd.io import write_folder_manifest

    gt_dir, dt_dir = write_scene(tmp_path, 3, 12)
    write_folder_manifest(dt_dir)  # as `lerojd predict` leaves the folder
    assert run("--gt-dir", gt_dir, "--pred-dir", dt_dir, "--out", tmp_path / "m.json") == 0
    first = sorted(dt_dir.glob("*.txt"))[0]
    first.write_text(first.read_text().replace("0.", "1.", 1))
    assert run("--gt-dir", gt_dir, "--pred-dir", dt_dir, "--out", tmp_path / "m.json") == 2
    assert f"{first}: corrupt or changed" in capsys.readouterr().err
