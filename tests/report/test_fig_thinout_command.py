"""`lerojd fig-thinout`: --thin arguments, and what the figure is given (taken from the renderer's arguments):
the first frame of the base set by default, its base lidar and its radar moved into the lidar frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import lerojd.commands.fig_thinout as command
from lerojd.cli import main as lerojd
from lerojd.data.calib import transform_points
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import VodLayout, read_lidar, read_radar
from lerojd.errors import ConfigError
from tests.support.tiny_vod import write_tiny_vod


def test_thin_arguments():
    assert command.parse_thin_arg("voxel:16:results/a.npz") == ("voxel", 16, Path("results/a.npz"))
    assert command.parse_thin_arg("knn:4:C:/data/x.npz") == ("knn", 4, Path("C:/data/x.npz"))  # the path may hold ':'
    for bad in ("voxel:16", "voxel:x:a.npz", "voxel"):
        with pytest.raises(ConfigError, match="STRATEGY:DENOMINATOR:PATH"):
            command.parse_thin_arg(bad)


def test_the_figure_shows_the_first_base_frame_with_radar_in_the_lidar_frame(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(command, "render_thinout_examples", lambda *a, **k: calls.append((a, k)))
    vod = write_tiny_vod(tmp_path / "vod", n_frames=3, split=(1, 1, 1))
    base = IndexSet.load(vod["base"])
    half = {f: np.arange(0, len(base[f]), 2) for f in base.frames}
    IndexSet(base.frames, [half[f] for f in base.frames]).save(tmp_path / "random2.npz")
    assert lerojd(["fig-thinout", "--data-root", str(vod["root"]), "--base", str(vod["base"]), "--strategies", "random",
                   "--thin", f"random:2:{tmp_path / 'random2.npz'}", "--out-png", str(tmp_path / "f.png"),
                   "--out-pdf", str(tmp_path / "f.pdf")]) == 0
    (lidar, radar, kept, *_), kwargs = calls[0]
    layout, frame = VodLayout(vod["root"]), base.frames[0]
    assert frame in kwargs["title"]
    np.testing.assert_array_equal(lidar, read_lidar(layout.lidar_bin(frame))[base[frame], :3])
    expected = transform_points(layout.calib(frame).T_lidar_radar, read_radar(layout.radar_bin(frame))[:, :3])
    np.testing.assert_allclose(radar, expected, atol=1e-5)
    assert sorted(kept) == [("random", 1), ("random", 2)]
    np.testing.assert_array_equal(kept[("random", 2)], half[frame])
