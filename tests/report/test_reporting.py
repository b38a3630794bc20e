"""The reporting functions on hand-made data: paper notation, the paired bootstrap, the tables' marks, their
titles, notes and HTML pages."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from lerojd.data.vod import Labels
from lerojd.evaluation.folder import evaluate
from lerojd.report.bootstrap import paired_bootstrap
from lerojd.report.cells import ranks
from lerojd.report.table_kd import build_kd, kd_table_spec, to_latex_kd, to_markdown_kd, vs_paper_frame_kd
from lerojd.report.tables import build, table_specs, to_html, to_latex, to_markdown
from lerojd.study.notation import notation, parse_dataset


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
        # KD students (Table 4 and the supplementary): the teacher's name -> R^<KD>, Init only without one
        (["RL-voxel-f4", "R"], "feature", "RL^SSTM_{1/4 / vox} -> R^feat"),
        (["L-f1", "R"], "init", "L^SSTM_{1} -> R"),
        (["RL-f1", "R"], "logit", "RL^SSTM_{1} -> R^log"),
    ],
)
def test_notation_follows_the_papers_table_1(chain, method, expected):
    assert notation(chain, method) == expected


def test_kd_notation_in_tex_and_bad_chains():
    assert notation(["RL-random-f4", "R"], "label", "tex") == (
        r"$\text{RL}^{\text{SSTM}}_{\text{\sfrac{1}{4} / rand}}\rightarrow\text{R}^{\text{lab}}$")
    with pytest.raises(ValueError, match="KD student's chain is \\[teacher dataset, 'R'\\]"):
        notation(["RL-f1"], "joint")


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


def _naive_bootstrap(gt, runs_a, runs_b, frames, resamples, seed, key):
    """The definition, evaluating every resample's relabelled frames from scratch (no shared overlaps)."""
    region, cls, kind = key

    def mean_ap(runs, picks, seeds):
        keys = [f"{frames[j]}#{i}" for i, j in enumerate(picks)]
        resampled_gt = {k: gt[frames[j]] for k, j in zip(keys, picks, strict=True)}
        return np.mean([evaluate(resampled_gt, {k: runs[s][frames[j]] for k, j in zip(keys, picks, strict=True)},
                                 frames=keys)[region][cls][kind] for s in seeds])

    everything = np.arange(len(frames))
    diff = mean_ap(runs_a, everything, range(len(runs_a))) - mean_ap(runs_b, everything, range(len(runs_b)))
    rng = np.random.default_rng(seed)
    draws = []
    for _ in range(resamples):
        picks = rng.integers(0, len(frames), size=len(frames))
        seeds_a = rng.integers(0, len(runs_a), size=len(runs_a))
        seeds_b = rng.integers(0, len(runs_b), size=len(runs_b))
        draws.append(mean_ap(runs_a, picks, seeds_a) - mean_ap(runs_b, picks, seeds_b))
    return {"diff": diff, "ci_low": float(np.percentile(draws, 2.5)), "ci_high": float(np.percentile(draws, 97.5))}


def test_bootstrap_over_seeds_equals_the_definition(scene):
    frames, gt, perfect, worse = scene
    shifted = {f: _labels(3, 10.6, np.array([0.5, 0.9, 0.7])) for f in frames}
    runs_a, runs_b = [perfect, shifted, worse], [worse, shifted]
    result = paired_bootstrap(gt, runs_a, runs_b, frames, resamples=12, seed=4, regions=("entire", "sr"))
    for key in [("entire", "Car", "3d"), ("sr", "Car", "bev"), ("entire", "mAP", "3d")]:
        assert result[key] == pytest.approx(_naive_bootstrap(gt, runs_a, runs_b, frames, 12, 4, key), abs=1e-12)
    assert result[("entire", "Car", "3d")]["ci_low"] < result[("entire", "Car", "3d")]["ci_high"]


def test_ranks_mark_best_and_second_distinct_values():
    assert ranks([3.0, 5.0, 5.0, 1.0, float("nan")]) == [1, 0, 0, 2, 2]


def test_ranks_are_on_the_printed_values_and_ties_share_the_mark():
    # 52.04 and 51.96 both print 52.0: both are the best; 50.0 is the second best
    assert ranks([52.04, 51.96, 50.0]) == [0, 0, 1]
    # cells that all print 0.0 (or a lone value) mark nothing: nothing is better than the rest
    assert ranks([0.04, 0.01, 0.0]) == [2, 2, 2]
    assert ranks([7.0, float("nan")]) == [2, 2]
    # the second best is the next printed value, however many share the best
    assert ranks([9.96, 10.04, 10.0, 3.0, 2.0]) == [0, 0, 0, 1, 2]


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
    md, tex, html = to_markdown(built), to_latex(built), to_html(built)
    assert "**60.0 ± 0.0**" in md and "<u>52.0 ± 2.8</u>" in md
    assert r"\textbf{60.0 $\pm$ 0.0}" in tex and r"\underline{52.0 $\pm$ 2.8}" in tex
    assert "<td><b>60.0 ± 0.0</b></td>" in html and "<td><u>52.0 ± 2.8</u></td>" in html
    assert built["paper"]["sstm-RL-f1"][("mAP", "sr")] == 61.6
    # what the cells are: two seeds, so mean ± std; the paper's table named; the packages the .tex needs
    assert "mean ± std over 2 seeds" in md and "(paper Table 3)" in md
    assert tex.startswith("% Teachers, each on the test set of its own data (paper Table 3).")
    assert r"% Needs \usepackage{amsmath,booktabs} in the preamble." in tex  # \text{...}, \toprule
    assert "<h1>Teachers, each on the test set of its own data (paper Table 3)</h1>" in html
    assert "L<sup>SSTM</sup><sub>1</sub> <code>sstm-L-f1</code>" in html  # the paper's notation, typeset


def _teachers_table(values: dict[str, list[float]]) -> dict:
    """Table 3 of two teachers whose SR mAP over seeds are `values`."""
    manifest = {"experiments": [
        {"id": e, "method": "sstm", "chain": [e.removeprefix("sstm-")], "families": ["teachers"], "strategy": None,
         "modality": e.split("-")[1], "fraction": 1} for e in values]}
    rows = [{"experiment": e, "detector": "pointpillars", "seed": s, "split": "test", "region": "sr", "class": "mAP",
             "kind": "3d", "AP": ap} for e, aps in values.items() for s, ap in enumerate(aps)]
    return build(table_specs(manifest)[0], manifest, pd.DataFrame(rows), None)


def test_cells_that_print_alike_share_the_mark_and_one_seed_prints_no_std():
    built = _teachers_table({"sstm-L-f1": [60.04], "sstm-RL-f1": [59.96], "sstm-RL-voxel-f4": [50.0]})
    md, html = to_markdown(built), to_html(built)
    assert md.count("| **60.0** |") == 2 and "| <u>50.0</u> |" in md  # a tie for the best, then the second
    assert html.count("<td><b>60.0</b></td>") == 2 and "<td><u>50.0</u></td>" in html
    assert "one seed" in md and "±" not in md  # one seed: no std, and the note says so
    alike = to_markdown(_teachers_table({"sstm-L-f1": [0.04], "sstm-RL-f1": [0.01], "sstm-RL-voxel-f4": [0.0]}))
    assert alike.count("| 0.0 |") == 3 and "**" not in alike.split("\n", 1)[1]  # all print 0.0: no mark


def test_a_table_says_the_most_seeds_behind_its_cells():
    # a 3-seed mean ± std beside a one-seed cell: the note says what the std is over
    md = to_markdown(_teachers_table({"sstm-L-f1": [50.0, 52.0, 54.0], "sstm-RL-f1": [60.0]}))
    assert "52.0 ± 2.0" in md and "mean ± std over 3 seeds" in md and "one seed" not in md


def _kd_manifest(teachers, variants):
    exps = [{"id": "sstm-R", "method": "sstm", "chain": ["R"], "families": ["sstm"], "strategy": None,
             "modality": "R", "fraction": None}]
    for dataset in teachers:
        exps.append({"id": f"sstm-{dataset}", "method": "sstm", "chain": [dataset], "families": ["kd"],
                     "strategy": None, "modality": dataset.split("-")[0], "fraction": 1})
        exps += [{"id": f"kd-{dataset}-{v}", "method": v, "chain": [dataset, "R"], "families": ["kd"],
                  "init": f"sstm-{dataset}", "strategy": None, "modality": "R", "fraction": None} for v in variants]
    return {"experiments": exps}


def test_table4_marks_columns_and_each_teachers_best():
    manifest = _kd_manifest(["L-f1", "RL-f1"], ["init", "feature"])
    sr = {"sstm-R": 99.0, "kd-L-f1-init": 30.0, "kd-L-f1-feature": 35.0, "kd-RL-f1-init": 40.0,
          "kd-RL-f1-feature": 20.0}
    rows = [{"experiment": e, "detector": "pointpillars", "seed": 0, "split": "test", "region": r, "class": "mAP",
             "kind": "3d", "AP": ap if r == "sr" else 10.0} for e, ap in sr.items() for r in ("sr", "mr")]
    spec = kd_table_spec(manifest)
    assert spec.rows == ["sstm-R", "sstm-L-f1", "sstm-RL-f1"] and spec.variants == ["init", "feature"]
    built = build_kd(spec, manifest, pd.DataFrame(rows))
    assert built["cells"][("sstm-RL-f1", "feature", "sr")] == (20.0, pytest.approx(np.nan, nan_ok=True))
    assert np.isnan(built["cells"][("sstm-R", "feature", "sr")][0])  # a reference row has its Init cell only
    md, tex = to_markdown_kd(built), to_latex_kd(built)
    # the reference (99.0) is not ranked; the column best is bold, the second underlined, the teacher's best marked
    assert "| 99.0 |" in md and "| **40.0**† |" in md and "| <u>30.0</u> |" in md and "| **35.0**† |" in md
    assert r"\textcolor{cyan}{\textbf{40.0}}" in tex and r"\underline{20.0}" in tex
    companion = vs_paper_frame_kd(built)
    paper = companion.set_index(["row", "variant", "region"])["paper"]
    assert paper[("sstm-RL-f1", "feature", "sr")] == 39.1 and paper[("sstm-R", "init", "mr")] == 11.9
    assert np.isnan(paper[("sstm-R", "feature", "sr")])


def test_per_class_kd_table_lists_students_in_the_supplementarys_order():
    manifest = _kd_manifest(["L-f1", "RL-f1"], ["joint", "init", "logit"])
    spec = next(t for t in table_specs(manifest) if t.name == "tableS_kd_per_class")
    assert spec.rows == ["kd-L-f1-init", "kd-L-f1-logit", "kd-L-f1-joint", "kd-RL-f1-init", "kd-RL-f1-logit",
                         "kd-RL-f1-joint"]
    assert spec.group_breaks == [3]


def test_anchor_heights_are_measured_in_the_radar_frame(tmp_path):
    # tiny_vod puts every box on flat ground at z = GROUND_Z (radar frame): bottoms at -0.5 m (to 0.005),
    # where the shipped (mini-VoD) config says -0.8 / -0.7
    import argparse

    import yaml

    from lerojd.commands import anchor_heights
    from lerojd.models import load_model_config
    from tests.support.tiny_vod import GROUND_Z, write_tiny_vod
    from tests.support.workflow_helpers import REPO

    vod = write_tiny_vod(tmp_path / "vod")
    out = tmp_path / "model.yaml"
    anchor_heights.main(argparse.Namespace(data_root=vod["root"], frames=vod["split_dir"] / "train.txt",
                                           model_config=REPO / "config/models/pointpillars.yaml", out=out))
    measured = {a.name: a.bottom_height for a in load_model_config(out, "paper").anchors}
    assert measured["Car"] == pytest.approx(GROUND_Z) and measured["Pedestrian"] == pytest.approx(GROUND_Z)
    assert measured["Cyclist"] == -0.8  # no cyclist in tiny_vod: the configured height is kept, and said
    assert "Cyclist: no boxes, configured value kept" in out.read_text()
    assert yaml.safe_load(out.read_text())["scales"]["small"]["pillar_size"] == [0.4, 0.4, 5.0]


def _exp(id_, chain, method, families, detectors, init=None):
    modality = chain[-1].split("-")[0]
    return {"id": id_, "method": method, "chain": chain, "families": families, "detectors": detectors, "init": init,
            "modality": modality, "strategy": "voxel" if any("voxel" in d for d in chain) else None,
            "fraction": None if modality == "R" else 1}


def _two_detector_manifest():
    """PointPillars runs every family (here a teacher and R^SSTM); DSVT-P the rows of Table 5."""
    rl_chain = ["RL-f1", "RL-voxel-f2", "RL-voxel-f4", "RL-voxel-f8", "RL-voxel-f16", "R"]
    rows = ["sstm-R", "mstm-RL-voxel-f16-R", "kd-RL-voxel-f4-init", "kd-RL-voxel-f4-feature"]
    exps = [_exp("sstm-R", ["R"], "sstm", ["sstm", "mstm_to_radar"], ["pointpillars", "dsvt_p"]),
            _exp("sstm-L-f1", ["L-f1"], "sstm", ["teachers"], ["pointpillars"]),
            _exp("mstm-RL-voxel-f16-R", rl_chain, "mstm", ["mstm_to_radar"], ["dsvt_p"]),
            _exp("sstm-RL-voxel-f4", ["RL-voxel-f4"], "sstm", ["teachers", "kd"], ["dsvt_p"])]
    exps += [_exp(f"kd-RL-voxel-f4-{v}", ["RL-voxel-f4", "R"], v, ["kd"], ["dsvt_p"], init="sstm-RL-voxel-f4")
             for v in ("init", "feature")]
    return {"runs_dir": "results/runs", "detectors": ["pointpillars", "dsvt_p"], "seeds": [0],
            "detector_experiments": {"pointpillars": None, "dsvt_p": rows}, "experiments": exps}


def test_a_detector_with_a_list_gets_its_paper_table_from_its_own_runs():
    from lerojd.report.aggregate import runs
    from lerojd.report.tables import vs_paper_frame

    manifest = _two_detector_manifest()
    assert [(e["id"], d) for e, d, _ in runs(manifest)] == [
        ("sstm-R", "pointpillars"), ("sstm-R", "dsvt_p"), ("sstm-L-f1", "pointpillars"),
        ("mstm-RL-voxel-f16-R", "dsvt_p"), ("sstm-RL-voxel-f4", "dsvt_p"), ("kd-RL-voxel-f4-init", "dsvt_p"),
        ("kd-RL-voxel-f4-feature", "dsvt_p")]  # each experiment for the detectors that train it
    specs = {t.name: t for t in table_specs(manifest)}
    # PointPillars' family tables see only its runs (DSVT-P's chain and students make no Table 2 or KD table)
    assert set(specs) == {"table3_teachers", "table5_dsvt_p"}
    assert specs["table3_teachers"].rows == ["sstm-L-f1"] and specs["table3_teachers"].detector == "pointpillars"
    table5 = specs["table5_dsvt_p"]
    assert table5.rows == ["sstm-R", "mstm-RL-voxel-f16-R", "kd-RL-voxel-f4-init", "kd-RL-voxel-f4-feature"]
    assert table5.group_breaks == [1, 2] and table5.baseline == "sstm-R" and table5.detector == "dsvt_p"
    # cells from DSVT-P's runs only; PointPillars' R^SSTM (99.0) is another detector's
    ap = {("pointpillars", "sstm-R"): 99.0, ("dsvt_p", "sstm-R"): 30.0, ("dsvt_p", "mstm-RL-voxel-f16-R"): 40.0,
          ("dsvt_p", "kd-RL-voxel-f4-init"): 35.0, ("dsvt_p", "kd-RL-voxel-f4-feature"): 20.0}
    metrics = pd.DataFrame([{"experiment": e, "detector": d, "seed": 0, "split": "test", "region": r,
                             "class": "mAP", "kind": "3d", "AP": v} for (d, e), v in ap.items() for r in ("sr", "mr")])
    bootstrap = pd.DataFrame([{"comparison": "table5_dsvt_p", "detector": d, "experiment": "mstm-RL-voxel-f16-R",
                               "baseline": "sstm-R", "region": "sr", "class": "mAP", "kind": "3d", "diff": diff,
                               "ci_low": diff - 1.0, "ci_high": diff + 1.0}
                              for d, diff in (("dsvt_p", 10.0), ("pointpillars", -5.0))])
    built = build(table5, manifest, metrics, bootstrap)
    assert built["cells"][("sstm-R", ("mAP", "sr"))][0] == 30.0
    assert built["deltas"] == {("mstm-RL-voxel-f16-R", "sr"): (10.0, 9.0, 11.0)}
    md, tex = to_markdown(built), to_latex(built)
    assert "| **40.0** |" in md and "<u>35.0</u>" in md and "+10.0 [+9.0, +11.0]" in md
    assert tex.count(r"\midrule") == 3  # the header's, then before the MSTM row and before the KD students
    assert r"$\text{RL}^{\text{SSTM}}_{\text{\sfrac{1}{4} / vox}}\rightarrow\text{R}^{\text{feat}}$" in tex
    companion = vs_paper_frame(built).set_index(["experiment", "class", "region"])
    assert companion.loc[("mstm-RL-voxel-f16-R", "mAP", "sr"), "paper"] == 41.5  # the source's Table 5
    assert companion.loc[("kd-RL-voxel-f4-feature", "mAP", "sr"), "ours_minus_paper"] == pytest.approx(20.0 - 34.7)
    assert set(companion["paper_label"]) == {"tab:VoxelRCNN"}


def test_a_detector_with_a_list_has_no_family_tables():
    manifest = _two_detector_manifest()
    manifest["detector_experiments"]["pointpillars"] = ["sstm-R", "sstm-L-f1"]
    assert [t.name for t in table_specs(manifest)] == ["table5_dsvt_p"]
    manifest["detectors"] = ["pointpillars"]  # a detector not in the study has no table
    assert table_specs(manifest) == []


def test_tables_command_writes_each_detectors_table_and_companion(tmp_path):
    import argparse
    import json

    from lerojd.commands import tables
    from lerojd.report.aggregate import METRIC_COLUMNS

    manifest = _two_detector_manifest()
    (tmp_path / "experiments.json").write_text(json.dumps(manifest))
    records = [{"experiment": e["id"], "detector": d, "method": e["method"], "stage": len(e["chain"]),
                "modality": e["modality"], "strategy": e["strategy"] or "", "fraction": e["fraction"], "seed": 0,
                "split": "test", "region": r, "class": c, "kind": "3d", "AP": 10.0 + i}
               for i, e in enumerate(manifest["experiments"]) for d in e["detectors"] for r in ("sr", "mr")
               for c in ("mAP", "Car", "Pedestrian", "Cyclist")]
    pd.DataFrame(records, columns=METRIC_COLUMNS).to_csv(tmp_path / "metrics.csv", index=False)
    args = argparse.Namespace(experiments=tmp_path / "experiments.json", metrics=tmp_path / "metrics.csv",
                              bootstrap=None, detector="pointpillars", out_dir=tmp_path / "paper")
    tables.main(args)
    written = sorted(p.name for p in (tmp_path / "paper").iterdir())
    assert written == sorted(f"{t}{s}.{x}" for t in ("table3_teachers", "table5_dsvt_p") for s in ("", "_vs_paper")
                             for x in ("md", "tex", "csv", "html"))
    table5 = pd.read_csv(tmp_path / "paper/table5_dsvt_p.csv")
    assert list(table5["experiment"]) == manifest["detector_experiments"]["dsvt_p"]
    assert list(table5["mAP_sr_mean"]) == [10.0, 12.0, 14.0, 15.0]  # each experiment's DSVT-P value
    companion = (tmp_path / "paper/table5_dsvt_p_vs_paper.md").read_text()
    assert "10.0 (38.3)" in companion
    assert "| training | mAP SR ours (paper) | mAP MR ours (paper) |" in companion  # each column says it
    assert ('paper numbers from the paper\'s Table 5 ("Radar-only detection performance utilizing DSVT-P as an '
            'object detector")') in companion
    assert "tab:VoxelRCNN" not in companion and "source's" not in companion
    # the title names the rows the config lists (here the chain to 1/16), not a fixed "1-1/16"
    assert companion.startswith("**DSVT-P on radar (paper Table 5): R^SSTM, RL^MSTM_{1-1/16 / vox} -> R, "
                                "RL^SSTM_{1/4 / vox} -> R, RL^SSTM_{1/4 / vox} -> R^feat: ours (paper)**")
    assert sorted(p.name for p in (tmp_path / "paper").glob("table5_dsvt_p*.html")) == [
        "table5_dsvt_p.html", "table5_dsvt_p_vs_paper.html"]
