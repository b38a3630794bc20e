"""lerojd.report.fig_thinout: the Figure 2 style grid renders to valid PNG and PDF, atomically."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.image import imread

from lerojd.data import thinout
from lerojd.errors import ConfigError, DataError
from lerojd.report.fig_thinout import render_thinout_examples


@pytest.fixture(scope="module")
def frame():
    rng = np.random.default_rng(0)
    r = 2.0 * 20.0 ** rng.random(1500)
    phi = rng.uniform(-0.8, 0.8, r.size)
    lidar = np.c_[r * np.cos(phi), r * np.sin(phi), rng.normal(-1.5, 0.1, r.size)]
    radar = lidar[rng.integers(0, len(lidar), 30)] + rng.normal(0, 0.3, (30, 3))
    kept = {(s, d): thinout.thin(s, lidar, d, radar, seed=0)
            for s in thinout.STRATEGIES for d in (1, 4, 16, 256)}
    return lidar, radar, kept


def test_renders_valid_png_and_pdf(frame, tmp_path):
    lidar, radar, kept = frame
    png, pdf = tmp_path / "fig" / "fig2.png", tmp_path / "fig" / "fig2.pdf"
    render_thinout_examples(lidar, radar, kept, png, pdf, title="frame 00042")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    image = imread(png)
    assert image.ndim == 3 and image.shape[0] > 200 and image.shape[1] > 200
    assert image[..., :3].std() > 0.05, "the image is blank"
    data = pdf.read_bytes()
    assert data.startswith(b"%PDF-") and b"%%EOF" in data[-1024:]
    assert sorted(p.name for p in png.parent.iterdir()) == ["fig2.pdf", "fig2.png"], "temporary files left"


def test_partial_grid_and_empty_radar(frame, tmp_path):
    lidar, _, kept = frame
    some = {("voxel", "f4"): kept[("voxel", 4)], ("knn", 0.0625): kept[("knn", 16)]}
    render_thinout_examples(lidar, np.zeros((0, 3)), some, tmp_path / "a.png", tmp_path / "a.pdf")
    assert (tmp_path / "a.png").stat().st_size > 0 and (tmp_path / "a.pdf").stat().st_size > 0


@pytest.mark.parametrize(
    ("kept", "error", "match"),
    [
        ({}, ConfigError, "at least one"),
        ({("grid", 4): [0, 1]}, ConfigError, "'grid'"),
        ({("random", 3): [0, 1]}, ConfigError, r"not 2\^-k"),
        ({("random", 4): [0, 5000]}, DataError, "outside"),
        ({("random", 4): [0.5, 1.0]}, DataError, "integer"),
    ],
)
def test_bad_input_writes_nothing(frame, tmp_path, kept, error, match):
    lidar, radar, _ = frame
    with pytest.raises(error, match=match):
        render_thinout_examples(lidar, radar, kept, tmp_path / "b.png", tmp_path / "b.pdf")
    assert list(tmp_path.iterdir()) == []
