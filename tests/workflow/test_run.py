"""The quick try for real, as a new user types it: `make quick` in a fresh checkout runs the whole study in
miniature (config/quick.yaml: 160 frames, one strategy, fractions 1, 1/2, 1/4, two KD students of one teacher)
into quick/. Every artifact exists, holds the numbers of results/metrics.csv and non-zero APs; the report
gathers them; re-run triggers; a configuration other than the study of record says so."""

from __future__ import annotations

import importlib.util
import json
import math
import os
import re
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from lerojd.data.indexsets import IndexSet
from lerojd.report.paper import paper_table
from lerojd.study.record import read_record
from lerojd.training import checkpoint
from tests.support.workflow_helpers import REPO, planned_jobs, snakemake, write_config

RUNS = "results/runs/pointpillars"
EXPERIMENTS = {  # the quick study: every family, shared stages once
    "sstm-R", "sstm-L-f1", "sstm-RL-f1", "sstm-L-voxel-f2", "sstm-L-voxel-f4", "sstm-RL-voxel-f2", "sstm-RL-voxel-f4",
    "mstm-L-voxel-f2", "mstm-L-voxel-f4", "mstm-RL-voxel-f2", "mstm-RL-voxel-f4",
    "mstm-L-voxel-f2-RL-f4", "mstm-L-voxel-f2-RL-f4-R", "mstm-RL-voxel-f4-R",
    "kd-RL-voxel-f4-init", "kd-RL-voxel-f4-feature",  # students of the teacher sstm-RL-voxel-f4
}
TABLES = ("table2_mstm_to_radar", "table3_teachers", "tableS_lidar_sstm_voxel", "tableS_kd_per_class")
QUICK = yaml.safe_load((REPO / "config/quick.yaml").read_text())
EPOCHS = yaml.safe_load((REPO / "config/train/quick.yaml").read_text())


@pytest.fixture(scope="module")
def study(quick_study):
    """quick/ of a fresh checkout after `make quick`, as typed (tests/conftest.py)."""
    return quick_study


def quick(study: Path):
    """The options `make quick` gives snakemake (Makefile), for snakemake() and planned_jobs()."""
    return {"snakefile": study.parent / "Snakefile", "configfile": study.parent / "config/quick.yaml"}


def quick_run(study: Path, *args: str, check: bool = True):
    return snakemake(study, *args, check=check, **quick(study))


def quick_plan(study: Path, *args: str) -> dict[str, int]:
    return planned_jobs(study, *args, **quick(study))


@pytest.mark.slow
def test_every_experiment_ran_once(study):
    runs = pd.read_csv(study / "results/runs.csv")
    assert set(runs["experiment"]) == EXPERIMENTS and len(runs) == len(EXPERIMENTS)
    assert runs["wall_time_s"].gt(0).all()
    stages = runs.set_index("experiment")["epochs_run"]
    assert stages["sstm-R"] <= EPOCHS["max_epochs_first"] and stages["mstm-RL-voxel-f4"] <= EPOCHS["max_epochs_refine"]
    chain = json.loads((study / f"{RUNS}/mstm-RL-voxel-f4-R/seed0/metrics.json").read_text())
    assert chain["stage"] == "refine" and chain["init"].endswith("mstm-RL-voxel-f4/seed0/weights.pt")
    assert quick_plan(study) == {}  # a second run has nothing to do


@pytest.mark.slow
def test_the_quick_study_learns_every_training_scores_above_zero(study):
    """The quick try shows the study working: test APs that are not all zero, each training's own."""
    for experiment in EXPERIMENTS:
        evaluated = json.loads((study / RUNS / experiment / "seed0/test_metrics.json").read_text())
        assert evaluated["entire"]["mAP"]["3d"] > 0, experiment


@pytest.mark.slow
def test_finished_runs_leave_no_empty_folder(study):
    empty = [p for p in (study / "results/runs").rglob("*") if p.is_dir() and not any(p.iterdir())]
    assert empty == []
    assert not list((study / "results/runs").rglob(".lerojd.lock"))  # every run folder's lock went with its holder


@pytest.mark.slow
def test_the_tree_records_the_study_that_made_it(study):
    """results/study.yaml is the merged configuration: config/quick.yaml with the schema's defaults (keys it
    leaves out), and passed back as --configfile it plans nothing."""
    recorded = read_record(study / "results/study.yaml")
    for key in ("data", "thinout", "experiments", "seeds", "detectors"):
        for sub, value in QUICK[key].items() if isinstance(QUICK[key], dict) else [(None, QUICK[key])]:
            assert (recorded[key][sub] if sub else recorded[key]) == value, (key, sub)
    assert recorded["dedup"] == {"crop": [0.0, -25.6, 51.2, 25.6], "crop_frame": "radar"}  # a default
    assert planned_jobs(study, snakefile=study.parent / "Snakefile", configfile=study / "results/study.yaml") == {}


@pytest.mark.slow
def test_another_configuration_says_how_it_differs_from_the_record(study):
    out = quick_run(study, "--dry-run", "--config", 'report={"bootstrap_seed": 1}', "seeds=[0]").stderr
    assert ("lerojd: this run's configuration differs from the study of record results/study.yaml in 1 key(s):\n"
            "  report.bootstrap_seed: 0 -> 1\n") in out
    assert "differs from the study of record" not in quick_run(study, "--dry-run").stderr


@pytest.mark.slow
def test_a_run_of_another_configuration_counts_the_outputs_it_remakes(study, tmp_path):
    copy = tmp_path / "checkout"
    shutil.copytree(study.parent, copy, symlinks=True)  # copy2: time stamps kept, so nothing else re-runs
    done = quick_run(copy / "quick", "results/study.yaml", "--config", 'report={"bootstrap_seed": 1}')
    assert "report.bootstrap_seed: 0 -> 1" in done.stderr
    assert "lerojd: against the study of record this run re-makes 1 output(s) in 1 job(s)" in done.stderr
    assert read_record(copy / "quick/results/study.yaml")["report"]["bootstrap_seed"] == 1


@pytest.mark.slow
def test_every_prediction_and_evaluation_was_handed_over_by_its_training(study):
    """Rules predict and evaluate copied each training's own test files and metrics (lerojd.training.handoff), which are
    the files and metrics of the run (the commands' equality with the hand-over: tests/training/test_handoff.py)."""
    for experiment in EXPERIMENTS:
        run = study / RUNS / experiment / "seed0"
        assert "copied to" in (run / "predict.log").read_text(), experiment
        assert "copied to" in (run / "evaluate.log").read_text(), experiment
        assert (run / "test_metrics.json").read_bytes() == (run / "handoff/metrics.json").read_bytes()


@pytest.mark.slow
def test_study_time_counts_every_job_of_the_run(study, capsys):
    spec = importlib.util.spec_from_file_location("study_time", REPO / "benchmarks/study_time.py")
    study_time = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(study_time)
    assert study_time.main(["--results", str(study / "results")]) == 0
    out = capsys.readouterr().out
    trains = re.search(r"^train\s+(\d+)\s", out, flags=re.MULTILINE)
    assert trains and int(trains.group(1)) == len(EXPERIMENTS), out
    families = dict(re.findall(r"^\s*(?:pointpillars)?\s+(sstm|mstm|mstm_to_radar|kd)\s+(\d+)\s", out,
                               flags=re.MULTILINE))
    # shared stages once, under their first family: 7 SSTM (R, L/RL at 1, 1/2, 1/4), 4 MSTM stages past the
    # first, the 3 stages of Table 2's chains that no other family holds, 2 KD students
    assert families == {"sstm": "7", "mstm": "4", "mstm_to_radar": "3", "kd": "2"}, out


@pytest.mark.slow
def test_thinned_sets_are_nested(study):
    base = IndexSet.load(study / "results/data/base/indices.npz")
    quarter = IndexSet.load(study / "results/data/thin/voxel/f4/indices.npz")
    half = IndexSet.load(study / "results/data/thin/voxel/f2/indices.npz")
    for frame in base.frames:
        assert len(quarter[frame]) == len(base[frame]) // 4
        assert np.isin(quarter[frame], half[frame]).all()


@pytest.mark.slow
def test_metrics_csv_holds_every_test_evaluation(study):
    metrics = pd.read_csv(study / "results/metrics.csv", keep_default_na=False, na_values={"fraction": [""]})
    assert set(metrics["split"]) == {"test", "val"} and set(metrics["kind"]) == {"3d", "bev"}
    assert np.isfinite(metrics["AP"]).all() and metrics["AP"].between(0, 100).all()
    for experiment in EXPERIMENTS:
        evaluated = json.loads((study / f"{RUNS}/{experiment}/seed0/test_metrics.json").read_text())
        rows = metrics[(metrics["experiment"] == experiment) & (metrics["split"] == "test")]
        assert len(rows) == sum(len(kinds) for per_class in evaluated.values() for kinds in per_class.values())
        for row in rows.to_dict("records"):
            assert row["AP"] == pytest.approx(evaluated[row["region"]][row["class"]][row["kind"]])
    radar = metrics[metrics["experiment"] == "mstm-RL-voxel-f4-R"]
    assert set(radar["modality"]) == {"R"} and set(radar["stage"]) == {4} and set(radar["strategy"]) == {"voxel"}
    student = metrics[metrics["experiment"] == "kd-RL-voxel-f4-feature"]
    assert set(student["method"]) == {"feature"} and set(student["modality"]) == {"R"}  # method: the KD variant


@pytest.mark.slow
def test_kd_students_start_from_their_teacher(study):
    for variant in ("init", "feature"):
        run = json.loads((study / f"{RUNS}/kd-RL-voxel-f4-{variant}/seed0/metrics.json").read_text())
        assert run["init"].endswith("sstm-RL-voxel-f4/seed0/weights.pt") and run["stage"] == "first"


@pytest.mark.slow
def test_table4_holds_metrics_csv_and_the_papers_numbers(study):
    from lerojd.report.table_kd import paper_kd_cells

    metrics = pd.read_csv(study / "results/metrics.csv", keep_default_na=False, na_values={"fraction": [""]})
    test_map = metrics[(metrics["split"] == "test") & (metrics["kind"] == "3d") & (metrics["class"] == "mAP")]
    for suffix in ("", "_vs_paper"):
        for ext in ("md", "tex", "csv"):
            assert (study / f"results/paper/table4_kd{suffix}.{ext}").stat().st_size > 0
    table = pd.read_csv(study / "results/paper/table4_kd.csv", keep_default_na=False, na_values=[""])
    assert list(table["experiment"]) == ["sstm-R", "sstm-RL-voxel-f4", "mstm-RL-voxel-f4-R"]
    teacher = table[table["experiment"] == "sstm-RL-voxel-f4"].iloc[0]
    for variant in ("init", "feature"):
        assert teacher[f"{variant}_experiment"] == f"kd-RL-voxel-f4-{variant}"
        for region in ("sr", "mr"):
            ours = test_map[(test_map["experiment"] == f"kd-RL-voxel-f4-{variant}")
                            & (test_map["region"] == region)]["AP"].mean()
            assert np.isfinite(teacher[f"{variant}_mAP_{region}_mean"])
            assert teacher[f"{variant}_mAP_{region}_mean"] == pytest.approx(ours, abs=1e-4)
    reference = table[table["experiment"] == "sstm-R"].iloc[0]
    assert np.isfinite(reference["init_mAP_sr_mean"]) and np.isnan(reference["feature_mAP_sr_mean"])
    companion = pd.read_csv(study / "results/paper/table4_kd_vs_paper.csv")
    published = paper_kd_cells()
    assert len(companion) == 3 * 2 * 2
    for row in companion.to_dict("records"):
        paper = published.get((row["row"], row["variant"], row["region"]))
        assert math.isnan(row["paper"]) if paper is None else row["paper"] == paper
    assert (companion["paper"] == 37.1).any()  # RL_1/4/vox -> R^feat SR, the paper's
    # the teacher's best variant is marked where its variants print apart (one run's tiny models may tie)
    printed = {f"{teacher[f'{v}_mAP_sr_mean']:.1f}" for v in ("init", "feature")}
    tex = (study / "results/paper/table4_kd.tex").read_text()
    assert (r"\textcolor{cyan}{" in tex) == (len(printed) > 1) and tex.startswith("% KD students on radar")


def _assert_marks_follow_the_printed_values(md: str) -> None:
    """In each AP column of a Markdown table, bold marks exactly the cells that print the column's best
    value, underline those that print the next one, and nothing is marked where every cell prints alike."""
    lines = [ln.strip("| ").split(" | ") for ln in md.splitlines() if ln.startswith("| ")]
    header, rows = lines[0], lines[1:]
    for col, name in enumerate(header):
        if not name.endswith((" SR", " MR")):  # the AP columns (not the row label, not the Δ columns)
            continue
        cells = [row[col] for row in rows]
        plain = [re.sub(r"\*\*|</?u>", "", c).split(" ±")[0] for c in cells]
        values = sorted({float(v) for v in plain if v != "-"}, reverse=True)
        for cell, value in zip(cells, plain, strict=True):
            rank = values.index(float(value)) if value != "-" and len(values) > 1 else None
            assert cell.startswith("**") == (rank == 0) and cell.startswith("<u>") == (rank == 1), (name, cells)


@pytest.mark.slow
def test_tables_hold_metrics_csv_and_the_papers_numbers(study):
    metrics = pd.read_csv(study / "results/metrics.csv", keep_default_na=False, na_values={"fraction": [""]})
    test3d = metrics[(metrics["split"] == "test") & (metrics["kind"] == "3d")]
    for name in TABLES:
        for suffix in ("", "_vs_paper"):
            for ext in ("md", "tex", "csv"):
                assert (study / f"results/paper/{name}{suffix}.{ext}").stat().st_size > 0
        table = pd.read_csv(study / f"results/paper/{name}.csv")
        for row in table.itertuples(index=False):
            ours = test3d[(test3d["experiment"] == row.experiment) & (test3d["class"] == "mAP")
                          & (test3d["region"] == "sr")]["AP"].mean()
            assert row.mAP_sr_mean == pytest.approx(ours, abs=1e-4)
        tex = (study / f"results/paper/{name}.tex").read_text()
        assert tex.count(r"\toprule") == 1 and r"% Needs \usepackage{amsmath,booktabs" in tex
        _assert_marks_follow_the_printed_values((study / f"results/paper/{name}.md").read_text())
        assert (study / f"results/paper/{name}.html").read_text().startswith("<!doctype html>")
        companion = pd.read_csv(study / f"results/paper/{name}_vs_paper.csv")
        paper = paper_table(name)
        for row in companion.to_dict("records"):
            published = paper.get(row["experiment"], {}).get((row["class"], row["region"]))
            assert math.isnan(row["paper"]) if published is None else row["paper"] == published
    # Table 2 carries the bootstrap CI of each chain's mAP difference to R^SSTM
    table2 = pd.read_csv(study / "results/paper/table2_mstm_to_radar.csv")
    chains = table2[table2["experiment"] != "sstm-R"]
    assert (chains["delta_mAP_sr_ci_low"] <= chains["delta_mAP_sr"] + 1e-9).all()
    assert np.isfinite(chains[["delta_mAP_sr", "delta_mAP_mr"]].to_numpy()).all()


@pytest.mark.slow
def test_figures_exist(study):
    for name in ("fig2_thinout_examples", "example_frame", "fig3_mstm_vs_sstm", "qualitative_bev"):
        assert (study / f"results/paper/{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert (study / f"results/paper/{name}.pdf").read_bytes()[:5] == b"%PDF-"
    differences = (study / "results/paper/fig3_mstm_vs_sstm_differences.md").read_text()
    assert "`mstm-RL-voxel-f4` | `sstm-RL-voxel-f4`" in differences


@pytest.mark.slow
def test_forcerun_of_a_stage_plans_it_and_its_consumers(study):
    out = quick_run(study, "--dry-run", "--forcerun", f"{RUNS}/mstm-RL-voxel-f2/seed0/weights.pt").stdout
    trained = set(_trained(out))
    assert trained == {"mstm-RL-voxel-f2", "mstm-RL-voxel-f4", "mstm-RL-voxel-f4-R"}


@pytest.mark.slow
def test_changing_a_stage_input_reruns_that_stage_and_its_consumers(study):
    # new weights of stage RL 1/2 (the input of stage RL 1/4): that stage and the one after it re-train
    weights = study / f"{RUNS}/mstm-RL-voxel-f2/seed0/weights.pt"
    kept, stat = weights.read_bytes(), weights.stat()
    shutil.copyfile(study / f"{RUNS}/sstm-RL-voxel-f2/seed0/weights.pt", weights)
    try:
        out = quick_run(study, "--dry-run").stdout
    finally:  # leave the shared study as it was, its time stamp too (Snakemake compares them)
        weights.write_bytes(kept)
        os.utime(weights, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert set(_trained(out)) == {"mstm-RL-voxel-f4", "mstm-RL-voxel-f4-R"}
    assert f"output: {RUNS}/mstm-RL-voxel-f2/seed0/predictions/test" in out  # its own evaluation too
    assert f"output: {RUNS}/sstm-R/seed0/predictions/test" not in out


@pytest.mark.slow
def test_changing_a_strategy_parameter_reruns_exactly_its_targets(study):
    change = ("--config", 'thinout={"voxel_size": 0.5}')
    jobs = quick_plan(study, *change)
    out = quick_run(study, "--dry-run", *change).stdout
    assert jobs["thin"] == 2 and jobs["fig_thinout"] == 1
    # every experiment that reads voxel data, or starts from one that does; not R, L-f1, RL-f1
    assert set(_trained(out)) == EXPERIMENTS - {"sstm-R", "sstm-L-f1", "sstm-RL-f1"}


@pytest.mark.slow
def test_changing_the_example_frame_reruns_both_example_figures(study):
    # figures.frame reaches the rules as a plain param, which Snakemake records (docs/snakemake.md, section 1)
    frame = (study / "results/data/split/test.txt").read_text().split()[1]
    jobs = quick_plan(study, "--config", f'figures={{"frame": "{frame}"}}')
    assert jobs == {"fig_frame": 1, "fig_thinout": 1, "study_record": 1, "all": 1}  # the record holds the key too


def _trained(dry_run: str) -> list[str]:
    return [block.split(f"output: {RUNS}/", 1)[1].split("/", 1)[0]
            for block in dry_run.split("rule train:")[1:]]


@pytest.mark.slow
def test_report_gathers_figures_and_tables(study):
    html = (study / "results/report.html").read_text(errors="replace")
    results = json.loads(re.search(r"^\s*var results = (\{.*\});$", html, flags=re.M).group(1))
    shown = {Path(path).name: entry for path, entry in results.items()}
    for name in ("fig3_mstm_vs_sstm.png", "fig2_thinout_examples.png", "qualitative_bev.png", "example_frame.png",
                 "table2_mstm_to_radar.html", "table2_mstm_to_radar_vs_paper.html", "table4_kd.html",
                 "fig3_mstm_vs_sstm_differences.html", "metrics.csv", "claims.html"):
        assert name in shown, name
    # listed by title, never by file name, and the verdicts' category sorts first (the report sorts by name)
    assert all(entry["labels"]["title"] != name for name, entry in shown.items())
    assert shown["table2_mstm_to_radar_vs_paper.html"]["labels"]["title"] == (
        "Table 2: MSTM with a last radar-only step, beside the paper")
    categories = json.loads(re.search(r"^\s*var categories = (\{.*\});$", html, flags=re.M).group(1))
    assert sorted(categories)[0] == "Claims"
    assert [Path(p).name for sub in categories["Claims"].values() for p in sub] == ["claims.html"]
    # tables are HTML pages (shown in the report, not offered as a download), each with its own caption
    tables = {n: e for n, e in shown.items() if n.startswith("table")}
    assert tables and all(e["mime_type"] == "text/html" for e in tables.values())
    assert "Paper Table 2" in shown["table2_mstm_to_radar.html"]["caption"]
    assert "Paper Table 3" in shown["table3_teachers.html"]["caption"]
    assert shown["table3_teachers.html"]["caption"] != shown["tableS_lidar_sstm_voxel.html"]["caption"]
    # the landing text beside the rule graph links every result
    landing = re.search(r"^\s*var workflow_desc = (.*);$", html, flags=re.M).group(1)
    assert all("showResultInfo" in landing and name in landing for name in shown)


@pytest.fixture(scope="module")
def other_detectors_study(tmp_path_factory):
    """DSVT-P and Voxel R-CNN for real through the DAG: R^SSTM and the feature-KD student of RL^SSTM_{1/4 / vox}
    (with that teacher), each with its own model config; no PointPillars. The quick study, on 24 frames and one
    epoch a stage: these detectors cost 3 to 8 times PointPillars' step (docs/protocol.md, section 8)."""
    directory = tmp_path_factory.mktemp("other_detectors")
    config = json.loads(json.dumps(QUICK))
    config["data"]["synth"] = {"frames": 24, "seed": 1}
    (directory / "train.yaml").write_text(yaml.safe_dump({**EPOCHS, "max_epochs_first": 1, "max_epochs_refine": 1,
                                                          "min_epochs": 1, "patience": 1}))
    kd = yaml.safe_load((REPO / config["experiments"]["kd"]["config"]).read_text())
    (directory / "kd.yaml").write_text(yaml.safe_dump({**kd, "epochs": 1}))
    config["training"]["config"] = str(directory / "train.yaml")
    config["experiments"]["kd"]["config"] = str(directory / "kd.yaml")
    config["experiments"].update(families=["sstm"], sstm={"modalities": []})
    rows = ["sstm-R", "kd-RL-voxel-f4-feature"]
    config["detectors"] = ["dsvt_p", "voxel_rcnn"]
    config["per_detector"] = {d: {"experiments": rows} for d in config["detectors"]}
    write_config(directory, config)
    snakemake(directory)  # rule all
    return directory


@pytest.mark.slow
def test_other_detectors_rows_reach_metrics_csv_and_their_tables(other_detectors_study):
    study = other_detectors_study
    runs = pd.read_csv(study / "results/runs.csv")
    assert sorted(zip(runs["detector"], runs["experiment"], strict=True)) == sorted(
        (d, e) for d in ("dsvt_p", "voxel_rcnn") for e in ("sstm-R", "sstm-RL-voxel-f4", "kd-RL-voxel-f4-feature"))
    for detector in ("dsvt_p", "voxel_rcnn"):  # each trained its own detector
        weights = checkpoint.load(study / f"results/runs/{detector}/kd-RL-voxel-f4-feature/seed0/weights.pt")
        assert weights["model_config"]["detector"] == detector
    metrics = pd.read_csv(study / "results/metrics.csv", keep_default_na=False, na_values={"fraction": [""]})
    test3d = metrics[(metrics["split"] == "test") & (metrics["kind"] == "3d") & (metrics["class"] == "mAP")
                     & (metrics["region"] == "sr")]
    for name, detector in (("table5_dsvt_p", "dsvt_p"), ("tableS_voxel_rcnn", "voxel_rcnn")):
        table = pd.read_csv(study / f"results/paper/{name}.csv")
        assert list(table["experiment"]) == ["sstm-R", "kd-RL-voxel-f4-feature"]
        for row in table.itertuples(index=False):
            ours = test3d[(test3d["experiment"] == row.experiment) & (test3d["detector"] == detector)]["AP"]
            assert len(ours) == 1 and row.mAP_sr_mean == pytest.approx(ours.iloc[0], abs=1e-4)
        student = table[table["experiment"] == "kd-RL-voxel-f4-feature"].iloc[0]
        assert np.isfinite(student["delta_mAP_sr"]) and student["delta_mAP_sr_ci_low"] <= student["delta_mAP_sr"]
        companion = pd.read_csv(study / f"results/paper/{name}_vs_paper.csv")
        paper = paper_table(name)
        assert (companion["paper"] == [paper[r["experiment"]][(r["class"], r["region"])]
                                       for r in companion.to_dict("records")]).all()
        assert (study / f"results/paper/{name}_vs_paper.md").stat().st_size > 0
    assert not list((study / "results/paper").glob("table2*"))  # no PointPillars, no family tables


def test_the_readme_offers_the_command_the_quick_study_runs():
    blocks = re.findall(r"```bash\n(.*?)```", (REPO / "README.md").read_text(), flags=re.S)
    assert "make quick" in [line.split(" # ")[0].strip() for block in blocks for line in block.splitlines()]


def test_the_verdicts_judge_the_studys_own_cis(study):
    """results/paper/claims*: every claim of the package, each part's effect the bootstrap row of its pair (the
    tables' or the claim's own job) and its verdict the rule's on that CI; the quick study's absent experiments
    (knn, random, 1/8 and below, DSVT-P, Voxel R-CNN) leave their parts not run."""
    from lerojd.study.claims import Effect, load_claims, part_verdict

    margin, claims = load_claims()
    table = pd.read_csv(study / "results/paper/claims.csv")
    assert list(table["claim"]) == [c.claim for c in claims]
    parts = pd.read_csv(study / "results/paper/claims_parts.csv")
    boot = pd.concat([pd.read_csv(p) for p in [study / "results/bootstrap.csv",
                                               *(study / "results/bootstrap/claims").rglob("*.csv")]])
    boot = boot[boot["kind"] == "3d"].set_index(["detector", "experiment", "baseline", "region", "class"])
    expects = {c.claim: c.expects for c in claims}
    ran = parts.dropna(subset=["ours"])
    assert len(ran) >= 10 and set(parts["verdict"]) >= {"not run"}
    for row in ran.to_dict("records"):
        cell = boot.loc[(row["detector"], row["experiment"], row["baseline"], row["region"], row["class"])]
        ours = (row["ours"], row["ci_low"], row["ci_high"])
        assert ours == pytest.approx((cell["diff"], cell["ci_low"], cell["ci_high"]))
        assert row["verdict"] == part_verdict(expects[row["claim"]], Effect(*ours, 1), margin)
    assert set(parts[parts["ours"].isna()]["verdict"]) == {"not run"}
    assert set(parts[parts["detector"] != "pointpillars"]["verdict"]) == {"not run"}
    md = (study / "results/paper/claims.md").read_text()
    assert md.startswith("**Reproduction verdicts") and f"of {len(claims)} claims" in md


def test_a_report_of_another_configuration_says_what_to_pass_once(study, tmp_path):
    done = snakemake(study, "--report", str(tmp_path / "report.html"), check=False,
                     snakefile=study.parent / "Snakefile", configfile=REPO / "config/config.yaml")
    out = done.stdout + done.stderr
    assert done.returncode != 0 and not (tmp_path / "report.html").exists()
    assert "Missing metadata" not in out
    assert ("the results were made by another configuration (data.synth.frames, detectors, "
            "experiments.kd.config, experiments.kd.teachers and") in out
    assert "make their report with --configfile results/study.yaml" in out
