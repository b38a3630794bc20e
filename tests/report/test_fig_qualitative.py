"""`lerojd fig-qualitative`: which test frames it shows, and which detections it draws (the figure's panels,
taken from the renderer's arguments)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import lerojd.commands.fig_qualitative as command
from lerojd.cli import main as lerojd
from lerojd.data.predictions import write_prediction_file
from lerojd.data.vod import VodLayout, write_labels
from tests.support.tiny_vod import to_labels, write_tiny_vod


def write_counts(root, counts: list[tuple[int, int]]) -> tuple[VodLayout, list[str]]:
    """Frames whose labels hold (detection-class boxes, other-class boxes)."""
    layout = VodLayout(root)
    frames = [f"{i:05d}" for i in range(len(counts))]
    for frame, (n_det, n_other) in zip(frames, counts, strict=True):
        boxes = np.tile([[10.0, 0.0, -0.5, 3.9, 1.6, 1.5, 0.0]], (n_det + n_other, 1))
        write_labels(layout.label(frame), to_labels(boxes, ["Car"] * n_det + ["bicycle_rack"] * n_other))
    return layout, frames


def test_the_busiest_frame_of_each_half_earlier_on_ties(tmp_path):
    layout, frames = write_counts(tmp_path, [(1, 0), (3, 0), (3, 0), (0, 9), (2, 5), (1, 0)])
    # first half: frames 1 and 2 tie (the earlier wins); second half: 4 has the most evaluated boxes
    assert command.busiest_frames(layout, frames, 2) == ["00001", "00004"]
    assert command.busiest_frames(layout, frames[:1], 2) == ["00000"]


@pytest.fixture
def captured(monkeypatch):
    calls = []
    monkeypatch.setattr(command, "render_detections", lambda *a, **k: calls.append(a))
    return calls


def test_detections_are_drawn_from_the_score_threshold_up(tmp_path, captured):
    vod = write_tiny_vod(tmp_path / "vod", n_frames=3, split=(1, 1, 1))
    frame = "00002"
    boxes = np.array([[12.0, 1.0, -0.5, 3.9, 1.6, 1.5, 0.2], [20.0, -3.0, -0.5, 3.9, 1.6, 1.5, 0.0],
                      [30.0, 2.0, -0.4, 0.8, 0.6, 1.7, 0.0]])
    (tmp_path / "pred").mkdir()
    write_prediction_file(tmp_path / "pred" / f"{frame}.txt",
                          to_labels(boxes, ["Car", "Car", "Pedestrian"], np.array([0.3, 0.29, 0.9])))
    manifest = {"runs_dir": "runs", "detectors": ["pointpillars"], "seeds": [0],
                "experiments": [{"id": "sstm-R", "chain": ["R"], "method": "sstm"}]}
    (tmp_path / "manifest.json").write_text(json.dumps(manifest))
    assert lerojd(["fig-qualitative", "--data-root", str(vod["root"]), "--frames", str(vod["split_dir"] / "test.txt"),
                   "--experiments", str(tmp_path / "manifest.json"), "--models", f"sstm-R={tmp_path / 'pred'}",
                   "--score-threshold", "0.3", "--out-png", str(tmp_path / "q.png"),
                   "--out-pdf", str(tmp_path / "q.pdf")]) == 0
    (panels, row_titles, column_titles, *_), = captured
    assert row_titles == [f"frame {frame}"] and column_titles == ["R$^{\\mathrm{SSTM}}$"]  # typeset as Fig. 3 does
    drawn = panels[0][0]
    assert drawn["names"] == ["Car", "Pedestrian"]
    np.testing.assert_allclose(drawn["boxes"][:, :2], boxes[[0, 2], :2], atol=0.01)
    assert len(drawn["gt"]) == len(vod["truth"][frame][0])


def test_busiest_names_the_default_choice_of_frames(tmp_path, captured):
    vod = write_tiny_vod(tmp_path / "vod", n_frames=4, split=(1, 1, 2))
    (tmp_path / "pred").mkdir()
    manifest = {"runs_dir": "runs", "detectors": ["pointpillars"], "seeds": [0],
                "experiments": [{"id": "sstm-R", "chain": ["R"], "method": "sstm"}]}
    (tmp_path / "manifest.json").write_text(json.dumps(manifest))
    base = ["fig-qualitative", "--data-root", str(vod["root"]), "--frames", str(vod["split_dir"] / "test.txt"),
            "--experiments", str(tmp_path / "manifest.json"), "--models", f"sstm-R={tmp_path / 'pred'}",
            "--out-png", str(tmp_path / "q.png"), "--out-pdf", str(tmp_path / "q.pdf")]
    assert lerojd(base) == 0 and lerojd([*base, "--frame", "busiest"]) == 0
    test = (vod["split_dir"] / "test.txt").read_text().split()
    assert lerojd([*base, "--frame", test[-1]]) == 0
    default, busiest, given = (call[1] for call in captured)
    assert default == busiest == [f"frame {f}" for f in command.busiest_frames(VodLayout(vod["root"]), test)]
    assert given == [f"frame {test[-1]}"]
