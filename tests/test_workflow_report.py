"""The reporting functions on hand-made data: paper notation, the paired bootstrap, the tables' marks."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from lerojd.data.vod import Labels
from lerojd.report.bootstrap import paired_bootstrap
from lerojd.report.notation import notation, parse_dataset
from lerojd.report.tables import _ranks, build, table_specs, to_latex, to_markdown


@pytest.mark.parametrize(
    ("chain", "method", "expected"),
    [
        (["R"], "sstm", "R^SSTM"),
        (["L-f1"], "sstm", "L^SSTM_{1}"),
        (["RL-knn-f4"], "sstm", "RL^SSTM_{1/4 / knn}"),
        (["L-f1", "L-voxel-f2", "L-voxel-f4", "L-voxel-f8"], "mstm", "L^MSTM_{1-1/8 / vox}"),
        (["RL-f1", "RL-voxel-f2", "RL-voxel-f4", "RL-voxel-f8", "RL-voxel-f16", "R"], "mstm",
         "RL^MSTM_{1-1/16 / vox} -> R"),
        # the paper counts the RL 1/16 step of the lidar chain in its range: L^MSTM_{1-1/16} -> R
        (["L-f1", "L-random-f2", "L-random-f4", "L-random-f8", "RL-random-f16", "R"], "mstm",
         "L^MSTM_{1-1/16 / rand} -> R"),
    ],
)
def test_notation_follows_the_papers_table_1(chain, method, expected):
    assert notation(chain, method) == expected


def test_parse_dataset_rejects_bad_ids():
    assert parse_dataset("RL-voxel-f4").den == 4
    with pytest.raises(ValueError, match="not a dataset id: 'RL-f4'"):
        parse_dataset("RL-f4")


def _labels(n: int, x: float, score: np.ndarray) -> Labels:
    """n cars in a row at camera depth x + 3i (camera frame), tall enough in the image to count."""
    loc = np.column_stack([np.zeros(n), np.full(n, 1.5), x + 3.0 * np.arange(n)])
    return Labels(name=np.array(["Car"] * n, dtype=object), truncated=np.zeros(n),
                  occluded=np.zeros(n, dtype=np.int64), alpha=np.zeros(n),
                  bbox=np.tile([100.0, 100.0, 200.0, 300.0], (n, 1)), dims_hwl=np.tile([1.5, 1.6, 3.9], (n, 1)),
                  loc=loc, ry=np.zeros(n), score=score)


@pytest.fixture
def scene():
    frames = [f"{i:05d}" for i in range(12)]
    gt = {f: _labels(3, 10.0, np.full(3, np.nan)) for f in frames}
    perfect = {f: _labels(3, 10.0, np.array([0.9, 0.8, 0.7])) for f in frames}
    # misses every second frame's boxes (placed far away)
    worse = {f: _labels(3, 10.0 if i % 2 else 60.0, np.array([0.9, 0.8, 0.7])) for i, f in enumerate(frames)}
    return frames, gt, perfect, worse


def test_bootstrap_of_an_experiment_against_itself_is_zero(scene):
    frames, gt, perfect, _ = scene
    result = paired_bootstrap(gt, [perfect], [perfect], frames, resamples=20, regions=("entire",))
    assert result[("entire", "Car", "3d")] == {"diff": 0.0, "ci_low": 0.0, "ci_high": 0.0}


def test_bootstrap_sees_a_better_model_and_is_seeded(scene):
    frames, gt, perfect, worse = scene
    a = paired_bootstrap(gt, [perfect], [worse], frames, resamples=30, seed=3, regions=("entire",))
    b = paired_bootstrap(gt, [perfect], [worse], frames, resamples=30, seed=3, regions=("entire",))
    car = a[("entire", "Car", "3d")]
    assert car == b[("entire", "Car", "3d")]
    assert car["diff"] > 0 and car["ci_low"] <= car["diff"] <= car["ci_high"]
    assert car["ci_low"] > 0  # every resample still favours the perfect model


def test_ranks_mark_best_and_second_distinct_values():
    assert _ranks([3.0, 5.0, 5.0, 1.0, float("nan")]) == [1, 0, 0, 2, 2]


def test_table_cells_are_seed_means_with_std():
    manifest = {"experiments": [
        {"id": "sstm-L-f1", "method": "sstm", "chain": ["L-f1"], "families": ["teachers"], "strategy": None,
         "modality": "L", "fraction": 1},
        {"id": "sstm-RL-f1", "method": "sstm", "chain": ["RL-f1"], "families": ["teachers"], "strategy": None,
         "modality": "RL", "fraction": 1}]}
    rows = []
    for exp, values in (("sstm-L-f1", [50.0, 54.0]), ("sstm-RL-f1", [60.0, 60.0])):
        for seed, ap in enumerate(values):
            rows.append({"experiment": exp, "detector": "pointpillars", "seed": seed, "split": "test",
                         "region": "sr", "class": "mAP", "kind": "3d", "AP": ap})
    spec = table_specs(manifest)[0]
    built = build(spec, manifest, pd.DataFrame(rows), None)
    assert built["cells"][("sstm-L-f1", ("mAP", "sr"))] == pytest.approx((52.0, np.sqrt(8.0)))
    md, tex = to_markdown(built), to_latex(built)
    assert "**60.0 ± 0.0**" in md and "<u>52.0 ± 2.8</u>" in md
    assert r"\textbf{60.0 $\pm$ 0.0}" in tex and r"\underline{52.0 $\pm$ 2.8}" in tex
    assert built["paper"]["sstm-RL-f1"][("mAP", "sr")] == 61.6


def test_anchor_heights_are_measured_in_the_radar_frame(tmp_path):
    # tiny_vod puts every box on flat ground at z = GROUND_Z (radar frame): bottoms at -0.5 m (to 0.005),
    # where the shipped (mini-VoD) config says -0.8 / -0.7
    import argparse

    import yaml

    from lerojd.commands import anchor_heights
    from lerojd.models.config import load_model_config
    from tests.tiny_vod import GROUND_Z, write_tiny_vod
    from tests.workflow_helpers import REPO

    vod = write_tiny_vod(tmp_path / "vod")
    out = tmp_path / "model.yaml"
    anchor_heights.main(argparse.Namespace(data_root=vod["root"], frames=vod["split_dir"] / "train.txt",
                                           model_config=REPO / "config/models/pointpillars.yaml", out=out))
    measured = {a.name: a.bottom_height for a in load_model_config(out, "paper").anchors}
    assert measured["Car"] == pytest.approx(GROUND_Z) and measured["Pedestrian"] == pytest.approx(GROUND_Z)
    assert measured["Cyclist"] == -0.8  # no cyclist in tiny_vod: the configured height is kept, and said
    assert "Cyclist: no boxes, configured value kept" in out.read_text()
    assert yaml.safe_load(out.read_text())["scales"]["small"]["pillar_size"] == [0.4, 0.4, 5.0]
