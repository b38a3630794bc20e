"""The study's grid, plan and checks as pure functions (lerojd.study.grid, plan, validate), without Snakemake's
planning: the experiments a configuration asks for, per detector, and the error a bad configuration gets.
(The workflow's plan of the same configurations is tests/workflow/test_dag.py's subject.)"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
from snakemake.utils import validate as schema_validate

from lerojd.io import safe_load_yaml
from lerojd.report.paper import detector_tables
from lerojd.report.titles import caption_name, result_title
from lerojd.study import claims as study_claims
from lerojd.study.grid import FAMILIES, build_experiments, chain_denominators, kd_teacher_datasets, needed_stages
from lerojd.study.layout import claims_outputs, paper_table_files, run_dir, thin_path
from lerojd.study.notation import experiment_chain
from lerojd.study.plan import StudyPlan, detector_setting
from lerojd.study.validate import check_fractions, check_kd_variants, check_sources, fractions_named, plan_study

REPO = Path(__file__).resolve().parents[2]
SCHEMA = REPO / "workflow/schemas/config.schema.yaml"


def study_config(name: str = "quick", **overrides) -> dict:
    """A shipped config with the schema's defaults filled in (as the workflow sees it), top-level keys replaced."""
    config = safe_load_yaml((REPO / f"config/{name}.yaml").read_text())
    config.update(copy.deepcopy(overrides))
    schema_validate(config, str(SCHEMA), set_default=True)
    return config


def resolve(path: str) -> str:
    return str(path if Path(path).is_absolute() else REPO / path)


def test_the_families_are_the_schemas():
    schema = safe_load_yaml(SCHEMA.read_text())
    assert FAMILIES == tuple(schema["properties"]["experiments"]["properties"]["families"]["items"]["enum"])


def test_a_chain_passes_through_every_halving():
    assert chain_denominators(1) == [1]
    assert chain_denominators(16) == [1, 2, 4, 8, 16]


def test_a_fraction_one_teacher_is_listed_once_for_all_strategies():
    assert kd_teacher_datasets(["RL-f1", "RL-{strategy}-f4", "RL-f1"], ["voxel", "knn"]) == [
        "RL-f1", "RL-voxel-f4", "RL-knn-f4"]


def test_the_quick_grid_shares_its_stages():
    grid = build_experiments(study_config())
    assert list(grid) == [
        "sstm-R", "sstm-L-f1", "sstm-L-voxel-f2", "sstm-L-voxel-f4", "sstm-RL-f1", "sstm-RL-voxel-f2",
        "sstm-RL-voxel-f4", "mstm-L-voxel-f2", "mstm-L-voxel-f4", "mstm-RL-voxel-f2", "mstm-RL-voxel-f4",
        "mstm-L-voxel-f2-RL-f4", "mstm-L-voxel-f2-RL-f4-R", "mstm-RL-voxel-f4-R",
        "kd-RL-voxel-f4-init", "kd-RL-voxel-f4-feature"]
    assert grid["sstm-L-f1"].families == ("sstm", "mstm", "mstm_to_radar", "teachers")
    assert grid["mstm-L-voxel-f2-RL-f4-R"].chain == ("L-f1", "L-voxel-f2", "RL-voxel-f4", "R")
    assert grid["mstm-L-voxel-f2-RL-f4-R"].init == "mstm-L-voxel-f2-RL-f4"
    student = grid["kd-RL-voxel-f4-feature"]
    assert (student.teacher, student.method, student.chain) == ("sstm-RL-voxel-f4", "feature", ("RL-voxel-f4", "R"))
    assert grid["mstm-RL-voxel-f4"].teacher is None and grid["sstm-R"].stage == "first"


def test_every_id_of_the_default_grid_reads_back_as_its_chain():
    grid = build_experiments(study_config("config"), FAMILIES)
    assert len(grid) > 100
    for exp in grid.values():
        assert experiment_chain(exp.id) == (list(exp.chain), exp.method), exp.id


def test_needed_stages_run_first_to_last():
    grid = build_experiments(study_config())
    assert needed_stages(grid, "kd-RL-voxel-f4-init") == ["sstm-RL-voxel-f4", "kd-RL-voxel-f4-init"]
    assert needed_stages(grid, "mstm-RL-voxel-f4-R") == [
        "sstm-RL-f1", "mstm-RL-voxel-f2", "mstm-RL-voxel-f4", "mstm-RL-voxel-f4-R"]


def three_detectors(**dsvt):
    return study_config(detectors=["pointpillars", "dsvt_p"], per_detector={
        "dsvt_p": {"model_config": "config/models/dsvt_p.yaml",
                   "experiments": ["sstm-R", "mstm-RL-voxel-f4-R", "kd-RL-voxel-f4-feature"], **dsvt}})


def test_a_listed_detector_trains_its_ids_and_the_stages_they_need():
    plan = StudyPlan(three_detectors(), resolve, detector_tables())
    assert plan.runs_of["dsvt_p"] == ["sstm-R", "sstm-RL-f1", "mstm-RL-voxel-f2", "mstm-RL-voxel-f4",
                                      "mstm-RL-voxel-f4-R", "sstm-RL-voxel-f4", "kd-RL-voxel-f4-feature"]
    assert plan.detectors_of("mstm-RL-voxel-f2") == ["pointpillars", "dsvt_p"]
    assert plan.detectors_of("sstm-L-f1") == ["pointpillars"]
    # its table's rows against R^SSTM; PointPillars' Table 2 and Fig. 3 comparisons
    assert plan.comparisons["dsvt_p"] == {"mstm-RL-voxel-f4-R": ("table5_dsvt_p", "sstm-R"),
                                          "kd-RL-voxel-f4-feature": ("table5_dsvt_p", "sstm-R")}
    assert plan.comparisons["pointpillars"]["mstm-RL-voxel-f4-R"] == ("table2", "sstm-R")
    assert plan.comparisons["pointpillars"]["mstm-L-voxel-f4"] == ("fig3", "sstm-L-voxel-f4")
    assert plan.paper_table_names()[-1] == "table5_dsvt_p" and plan.families_detector == "pointpillars"
    assert plan.family_runs("dsvt_p", "kd") == ["sstm-RL-voxel-f4", "kd-RL-voxel-f4-feature"]


def test_the_manifest_records_who_trains_what():
    plan = StudyPlan(three_detectors(), resolve, detector_tables())
    manifest = plan.manifest()
    assert manifest["detector_experiments"] == {"pointpillars": None, "dsvt_p": [
        "sstm-R", "mstm-RL-voxel-f4-R", "kd-RL-voxel-f4-feature"]}
    record = next(e for e in manifest["experiments"] if e["id"] == "mstm-RL-voxel-f4-R")
    assert record == {"id": "mstm-RL-voxel-f4-R", "method": "mstm",
                      "chain": ["RL-f1", "RL-voxel-f2", "RL-voxel-f4", "R"], "init": "mstm-RL-voxel-f4",
                      "families": ["mstm_to_radar"], "detectors": ["pointpillars", "dsvt_p"],
                      "stage": 4, "modality": "R", "strategy": "voxel", "fraction": None}
    assert len(plan.run_table()) == sum(len(ids) for ids in plan.runs_of.values())


def test_claim_pairs_leave_out_what_the_tables_bootstrap():
    plan = StudyPlan(study_config(), resolve, detector_tables())
    claims = study_claims.load_claims()[1]
    pairs = plan.claim_pairs(claims)
    assert pairs and all(plan.comparisons[d].get(e, (None, None))[1] != b for d, e, b in pairs)
    assert set(pairs) < set(study_claims.needed_pairs(claims, {"pointpillars": set(plan.runs_of["pointpillars"])}))


def test_a_file_setting_names_the_key_it_comes_from():
    config = three_detectors()
    assert detector_setting(config, "dsvt_p").key("dsvt_p", "model_config") == "per_detector.dsvt_p.model_config"
    assert detector_setting(config, "dsvt_p").key("dsvt_p", "train_config") == "training.config"
    assert detector_setting(config, "dsvt_p").train_config == config["training"]["config"]


def test_an_unknown_listed_id_is_named_with_the_ids_it_may_mean():
    config = study_config(detectors=["pointpillars", "dsvt_p"], per_detector={
        "dsvt_p": {"model_config": "config/models/dsvt_p.yaml", "experiments": ["kd-RL-f1-feature"]}})
    with pytest.raises(ValueError, match=r"config per_detector\.dsvt_p\.experiments: 'kd-RL-f1-feature' is not an "
                                         r"experiment id.*did you mean kd-RL-voxel-f4-feature"):
        StudyPlan(config, resolve, detector_tables())


def test_a_variant_the_detector_cannot_train_is_refused_with_its_key():
    plan = StudyPlan(three_detectors(experiments=["kd-RL-voxel-f4-init", "kd-RL-voxel-f4-feature"]), resolve,
                     detector_tables())
    check_kd_variants(plan)
    config = study_config(detectors=["dsvt_p"], per_detector={"dsvt_p": {"model_config": "config/models/dsvt_p.yaml",
                                                                     "experiments": "all"}},
                          experiments={**study_config()["experiments"],
                                       "kd": {"teachers": ["RL-{strategy}-f4"], "variants": ["logit"]}})
    with pytest.raises(ValueError, match=r"config experiments\.kd\.variants: 'kd-RL-voxel-f4-logit' is a 'logit' KD "
                                         r"student, which detector 'dsvt_p' cannot train"):
        plan_study(config, resolve, detector_tables())


def test_fractions_are_read_from_ids():
    assert fractions_named("mstm-L-voxel-f8-RL-f16-R") == [8, 16]
    assert fractions_named("RL-{strategy}-f4") == [4] and fractions_named("sstm-R") == []


def test_a_fraction_asked_for_but_not_thinned_is_named_by_its_key():
    config = study_config(figures={"frame": None, "thinout_denominators": [1, 8]})
    with pytest.raises(ValueError, match=r"(?s)thinout.denominators \[1, 2, 4\]: other keys ask.*"
                                         r"  figures.thinout_denominators: 1/8$"):
        check_fractions(config)


@pytest.mark.parametrize(("data", "split", "message"), [
    ({"source": "vod", "vod_root": None}, None, r"config data\.vod_root: required when data\.source is 'vod'"),
    ({"source": "vod", "vod_root": "/nonexistent"}, None, r"config data\.vod_root: /nonexistent: no such folder"),
    ({"source": "synth", "vod_root": "/somewhere"}, None, r"config data\.vod_root: set, but data\.source is 'synth'"),
    (None, {"method": "ranges", "ranges": None}, r"config split\.ranges: required when split\.method is 'ranges'"),
])
def test_sources_and_split_are_checked_by_key(data, split, message):
    config = study_config()
    config["data"].update(data or {})
    config["split"].update(split or {})
    with pytest.raises(ValueError, match=message):
        check_sources(config)


def test_every_path_of_a_run_and_a_table_follows_the_layout():
    assert run_dir("dsvt_p", "sstm-R", 2) == "results/runs/dsvt_p/sstm-R/seed2"
    assert thin_path("knn", 8) == "results/data/thin/knn/f8/indices.npz"
    assert paper_table_files(["table3_teachers"]) == [
        f"results/paper/table3_teachers{s}.{e}" for s in ("", "_vs_paper") for e in ("md", "tex", "csv", "html")]
    assert claims_outputs() == ["results/paper/claims.csv", "results/paper/claims.md", "results/paper/claims.html",
                                "results/paper/claims_parts.csv"]
    plan = StudyPlan(study_config(), resolve, detector_tables())
    assert {r["dir"] for r in plan.run_table()} == {run_dir("pointpillars", e, 0) for e in plan.runs_of["pointpillars"]}


def test_results_are_listed_by_title_and_companions_say_so():
    assert result_title("results/paper/table2_mstm_to_radar.html") == "Table 2: MSTM with a last radar-only step"
    assert result_title("results/paper/table2_mstm_to_radar_vs_paper.md") == (
        "Table 2: MSTM with a last radar-only step, beside the paper")
    assert result_title("results/paper/tableS_new_one.csv") == "tableS_new_one"  # no title yet: its name
    assert caption_name("results/paper/tableS_lidar_sstm_knn_vs_paper.html") == "tableS_lidar_sstm"
    assert caption_name("results/paper/table4_kd_vs_paper.html") == "table4_kd"


def test_the_whole_cloud_needs_no_thinned_set():
    check_fractions(study_config(thinout={**study_config()["thinout"], "denominators": [2, 4]}))
