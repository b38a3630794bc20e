"""The workflow's DAG (dry runs) and its configuration checks: the study's jobs per rule, shared stages
planned once, MSTM chains wired stage to stage, `--config` values typed against the schema."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from tests.support.workflow_helpers import REPO, planned_jobs, snakemake, vod_like_root, write_config

SCHEMA = REPO / "workflow/schemas/config.schema.yaml"
STRATEGIES, FRACTIONS = 3, 9
# trainings of one seed: R + (L, RL) x (f1 + 3 strategies x 8 thinned) SSTMs; (L, RL) x 3 x 8 MSTM stages;
# Table 2: per strategy L-..-f8 -> RL-f16 -> R (2) and RL-..-f16 -> R (1); the teachers are SSTMs already;
# Table 4: 5 teachers (L_1, RL_1, RL_1/4 per strategy) x 5 KD variants
KD_STUDENTS = (2 + STRATEGIES) * 5
TRAININGS_PER_SEED = 1 + 2 * (1 + STRATEGIES * 8) + 2 * STRATEGIES * 8 + STRATEGIES * 3 + KD_STUDENTS
COMPARISONS_PER_DETECTOR = 2 * STRATEGIES * 8 + 2 * STRATEGIES  # Fig. 3 stages vs SSTM; Table 2 vs R^SSTM
# DSVT-P and Voxel R-CNN (Table 5, the supplementary Voxel R-CNN table): their four rows and what those need
OTHER_DETECTORS = ("dsvt_p", "voxel_rcnn")
TABLE5_ROWS = ["sstm-R", "mstm-RL-voxel-f16-R", "kd-RL-voxel-f4-init", "kd-RL-voxel-f4-feature"]
TABLE5_RUNS = {"sstm-R", "sstm-RL-f1", "mstm-RL-voxel-f2", "mstm-RL-voxel-f4", "mstm-RL-voxel-f8", "mstm-RL-voxel-f16",
               "mstm-RL-voxel-f16-R", "sstm-RL-voxel-f4", "kd-RL-voxel-f4-init", "kd-RL-voxel-f4-feature"}
TABLE5_COMPARISONS = len(TABLE5_ROWS) - 1  # each row against R^SSTM


def train_job(dry_run: str, experiment: str, detector: str = "pointpillars") -> str:
    """The dry-run text of the train job of `experiment` (seed 0)."""
    blocks = dry_run.split("rule train:")[1:]
    mine = [b for b in blocks if f"output: results/runs/{detector}/{experiment}/seed0/weights.pt" in b]
    assert len(mine) == 1, experiment
    return mine[0].split("\n\n")[0]


def trained_runs(dry_run: str, detector: str) -> list[str]:
    """Experiment ids of the detector's planned trainings (seed 0), in plan order."""
    return re.findall(rf"output: results/runs/{detector}/([^/]+)/seed0/weights\.pt", dry_run)


def test_default_config_equals_schema_defaults():
    # config/config.yaml spells every default out for readers; it must not drift from the schema. Only the
    # detectors differ: the default study trains all three, a config that names none trains PointPillars.
    shipped = yaml.safe_load((REPO / "config/config.yaml").read_text())
    defaults: dict = {}
    validate(defaults, str(SCHEMA), set_default=True)
    validate(shipped, str(SCHEMA), set_default=True)
    assert defaults["detectors"] == ["pointpillars"]
    assert shipped == {**defaults, "detectors": ["pointpillars", *OTHER_DETECTORS]}
    assert [defaults["per_detector"][d]["experiments"] for d in OTHER_DETECTORS] == [TABLE5_ROWS, TABLE5_ROWS]


def test_the_schemas_detectors_are_the_registrys():
    from lerojd.models.registry import DETECTORS

    schema = yaml.safe_load(SCHEMA.read_text())["properties"]
    assert schema["detectors"]["items"]["enum"] == list(DETECTORS)
    assert list(schema["per_detector"]["properties"]) == list(DETECTORS)


def test_paper_config_is_valid():
    paper = yaml.safe_load((REPO / "config/paper.yaml").read_text())
    validate(paper, str(SCHEMA), set_default=True)
    assert paper["model"]["scale"] == "paper" and paper["seeds"] == [0, 1, 2]


DIGESTED_COMMANDS = {  # code digest (workflow/rules/code.smk) -> what its rule's jobs import
    "train": "import lerojd.commands.train",
    "predict": "import lerojd.commands.predict",
    "evaluate": "import lerojd.commands.evaluate",
    "bootstrap": "import lerojd.commands.bootstrap",
}


@pytest.mark.parametrize("name", sorted(DIGESTED_COMMANDS))
def test_each_code_digest_covers_every_module_its_jobs_import(tmp_path, name):
    """A change to any module a training imports (the detectors' subpackages, loaded through the registry,
    included) must re-run the trainings: Snakemake sees code changes only through the digest's inputs."""
    detectors = ("from lerojd.models import registry; [registry.detector_module(n) for n in registry.DETECTORS]; "
                 if name in ("train", "predict") else "")
    probe = (f"{DIGESTED_COMMANDS[name]}; import sys; {detectors}"
             "print('\\n'.join(sorted(m.__file__ for m in list(sys.modules.values()) "
             "if m.__name__.startswith('lerojd') and getattr(m, '__file__', None))))")
    imported = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True,
                              cwd=REPO).stdout.split()
    write_config(tmp_path, {})
    out = snakemake(tmp_path, f"results/code/{name}.sha256", "--dry-run", "--printshellcmds").stdout
    inputs = set(re.search(r"input: (.*)", out).group(1).split(", "))
    missing = sorted(str(Path(p).relative_to(REPO)) for p in set(imported) - inputs)
    assert not missing, f"{name}: modules missing from its code digest: {missing}"


def test_default_dag_plans_the_whole_study(tmp_path):
    write_config(tmp_path, {})
    jobs = planned_jobs(tmp_path)
    assert TRAININGS_PER_SEED == 108 + 25
    assert jobs["synth"] == jobs["split"] == jobs["dedup"] == 1
    assert jobs["thin"] == STRATEGIES * 8  # fractions 1/2 ... 1/256
    assert jobs["train"] == jobs["predict"] == jobs["evaluate"] == TRAININGS_PER_SEED
    assert jobs["bootstrap"] == COMPARISONS_PER_DETECTOR
    # PointPillars' 87 pairs of the claims (lerojd/study/claims.yaml), less the 17 that Fig. 3's and Table 2's
    # comparisons bootstrap already
    assert jobs["claim_bootstrap"] == 87 - 17
    for rule in ("aggregate", "bootstrap_table", "tables", "fig_mstm_vs_sstm", "fig_qualitative", "fig_thinout",
                 "experiment_manifest", "claims"):
        assert jobs[rule] == 1, rule


def test_the_default_study_tests_every_part_of_every_claim(tmp_path):
    """Every pair a claim rests on is bootstrapped (by a table's comparison or a claim's own job) and read by
    rule claims: the default study has no claim `not run`."""
    from lerojd.study.claims import load_claims

    write_config(tmp_path, yaml.safe_load((REPO / "config/config.yaml").read_text()))
    out = snakemake(tmp_path, "results/paper/claims.csv", "--dry-run", "--printshellcmds").stdout
    (command,) = re.findall(r"lerojd claims .*", out)
    own = set(re.findall(r"results/bootstrap/claims/(\w+)/([\w-]+)/([\w-]+)\.csv", command))
    assert "--bootstrap results/bootstrap.csv " in command
    tables = set(re.findall(r"--comparison \w+ --detector (\w+) --experiment (\S+) --baseline (\S+)", out)) - {
        (d, e, b) for d, e, b in re.findall(r"--comparison claim --detector (\w+) --experiment (\S+) --baseline (\S+)",
                                            out)}
    pairs = {p.pair for c in load_claims()[1] for p in c.parts}
    assert own | tables >= pairs and not own & tables
    assert len(pairs) == 93 and len(own) == 72


def test_paper_config_plans_three_seeds(tmp_path):
    # the documented way to name a VoD root: the top-level `vod_root` key (dotted keys are refused)
    write_config(tmp_path, yaml.safe_load((REPO / "config/paper.yaml").read_text()))
    vod_like_root(tmp_path / "view_of_delft_PUBLIC")
    jobs = planned_jobs(tmp_path, "--config", f"vod_root={tmp_path / 'view_of_delft_PUBLIC'}")
    assert jobs["link_vod"] == 1 and "synth" not in jobs
    trainings = TRAININGS_PER_SEED + len(OTHER_DETECTORS) * len(TABLE5_RUNS)
    assert jobs["train"] == jobs["predict"] == jobs["evaluate"] == 3 * trainings
    assert jobs["bootstrap"] == COMPARISONS_PER_DETECTOR + 2 * TABLE5_COMPARISONS  # each pools its seeds
    # paper scale measures VoD's anchor heights on its train split: PointPillars, Voxel R-CNN (DSVT-P has none)
    assert jobs["anchor_heights"] == 2
    targets = [f"results/runs/{d}/{e}/seed0/weights.pt" for d in ("pointpillars", *OTHER_DETECTORS)
               for e in ("sstm-R", "kd-RL-voxel-f4-feature")]
    out = snakemake(tmp_path, *targets, "--dry-run", "--config", f"vod_root={tmp_path / 'view_of_delft_PUBLIC'}").stdout
    assert "--model-config results/data/model/pointpillars.yaml --scale paper" in out
    # each detector with its paper learning rate: its own training config and its KD students' config
    dsvt, voxel_rcnn = (train_job(out, "kd-RL-voxel-f4-feature", d) for d in OTHER_DETECTORS)
    assert re.search(r"--kd-config \S*config/kd/paper_dsvt_p\.yaml .*--model-config \S*config/models/dsvt_p\.yaml"
                     r" --scale paper --train-config \S*config/train/paper_dsvt_p\.yaml", dsvt)
    assert re.search(r"--kd-config \S*config/kd/paper_voxel_rcnn\.yaml .*--model-config results/data/model/"
                     r"voxel_rcnn\.yaml --scale paper --train-config \S*config/train/paper_voxel_rcnn\.yaml",
                     voxel_rcnn)  # Voxel R-CNN has anchors: its heights are measured too
    assert re.search(r"--train-config \S*config/train/paper\.yaml ", train_job(out, "sstm-R"))


def test_shared_stages_are_planned_once_and_chains_wired(tmp_path):
    write_config(tmp_path, {})
    out = snakemake(tmp_path, "--dry-run").stdout
    trained = re.findall(r"output: (results/runs/pointpillars/[^/]+)/seed0/weights\.pt", out)
    assert len(trained) == len(set(trained)) == TRAININGS_PER_SEED
    assert trained.count("results/runs/pointpillars/sstm-L-f1") == 1  # SSTM, MSTM stage 1 and a teacher
    # each MSTM stage starts from the previous stage's weights, with the refine schedule
    job = train_job(out, "mstm-RL-voxel-f16")
    assert "--stage refine --init results/runs/pointpillars/mstm-RL-voxel-f8/seed0/weights.pt" in job
    assert "--thin results/data/thin/voxel/f16/indices.npz" in job and "--modality RL" in job
    assert "--stage first" in train_job(out, "sstm-RL-voxel-f16") and "--init" not in train_job(out, "sstm-R")
    assert "--init results/runs/pointpillars/sstm-RL-f1/seed0/weights.pt" in out  # stage 2 of the RL chains
    assert "--init results/runs/pointpillars/mstm-L-knn-f8/seed0/weights.pt" in out  # L chain -> RL_1/16
    assert "--init results/runs/pointpillars/mstm-L-knn-f8-RL-f16/seed0/weights.pt" in out  # -> R


def test_kd_students_are_planned_once_from_their_teachers(tmp_path):
    write_config(tmp_path, {})
    out = snakemake(tmp_path, "--dry-run").stdout
    trained = re.findall(r"output: results/runs/pointpillars/(kd-[^/]+)/seed0/weights\.pt", out)
    teachers = ["L-f1", "RL-f1"] + [f"RL-{s}-f4" for s in ("random", "knn", "voxel")]  # fraction 1 once
    assert sorted(trained) == sorted(f"kd-{t}-{v}" for t in teachers
                                     for v in ("init", "logit", "feature", "label", "joint"))
    job = train_job(out, "kd-RL-voxel-f4-feature")
    assert "input: " in job and "results/runs/pointpillars/sstm-RL-voxel-f4/seed0/weights.pt" in job
    assert re.search(r"--modality R --stage first --kd-config \S*config/kd/small\.yaml --kd-variant feature"
                     r" --teacher-weights results/runs/pointpillars/sstm-RL-voxel-f4/seed0/weights\.pt"
                     r" --teacher-modality RL --teacher-thin results/data/thin/voxel/f4/indices\.npz", job)
    job = train_job(out, "kd-L-f1-init")
    assert "--kd-variant init --teacher-weights results/runs/pointpillars/sstm-L-f1/seed0/weights.pt" in job
    assert "--teacher-modality L" in job and "--teacher-thin" not in job and "--thin" not in job
    # a student needs only its teacher's chain: the teacher, its thinned set (1/2 and 1/4 of voxel)
    jobs = planned_jobs(tmp_path, "results/runs/pointpillars/kd-RL-voxel-f4-label/seed0/test_metrics.json")
    assert jobs["train"] == 2 and jobs["thin"] == 2 and jobs["predict"] == jobs["evaluate"] == 1


def test_kd_config_chooses_teachers_and_variants(tmp_path):
    config = {"thinout": {"strategies": ["knn"], "denominators": [1, 4]}, "figures": {"thinout_denominators": [1, 4]},
              "experiments": {"families": ["kd"], "kd": {"teachers": ["RL-f1", "RL-{strategy}-f4", "RL-knn-f4"],
                                                         "variants": ["init", "joint"]}}}
    write_config(tmp_path, config)
    jobs = planned_jobs(tmp_path)
    assert jobs["train"] == 2 + 2 * 2  # two teachers (RL-knn-f4 listed twice), two variants each
    assert jobs["tables"] == 1  # Table 4 and the per-class KD table


def test_one_stage_target_builds_only_its_chain(tmp_path):
    # `snakemake <stage>` runs that stage and what it lacks: the RL voxel chain to 1/16, nothing else
    write_config(tmp_path, {})
    jobs = planned_jobs(tmp_path, "results/runs/pointpillars/mstm-RL-voxel-f16/seed0/test_metrics.json")
    assert jobs["train"] == 5 and jobs["thin"] == 4  # RL-f1, then 1/2 ... 1/16
    assert jobs["predict"] == jobs["evaluate"] == 1


def test_stage_targets(tmp_path):
    write_config(tmp_path, {})
    # R, L-f1, RL-f1; per strategy L 1/2..1/8 -> RL 1/16 -> R and RL 1/2..1/16 -> R
    assert planned_jobs(tmp_path, "mstm_to_radar")["train"] == 3 + STRATEGIES * (5 + 5)
    assert planned_jobs(tmp_path, "teachers")["train"] == 2 + STRATEGIES
    assert planned_jobs(tmp_path, "kd_students")["train"] == 2 + STRATEGIES + KD_STUDENTS  # teachers, then students
    assert planned_jobs(tmp_path, "sstm_grid")["train"] == 1 + 2 * (1 + STRATEGIES * 8)


def test_thinned_fractions_form_a_chain(tmp_path):
    # asking for 1/8 alone builds 1/2 and 1/4 of the same strategy first, and nothing else
    write_config(tmp_path, {})
    jobs = planned_jobs(tmp_path, "results/data/thin/voxel/f8/indices.npz")
    assert jobs["thin"] == 3
    out = snakemake(tmp_path, "results/data/thin/voxel/f8/indices.npz", "--dry-run").stdout
    assert "--parent results/data/thin/voxel/f4/indices.npz" in out
    assert "--parent results/data/thin/voxel/f2/indices.npz" in out


def test_families_select_experiments(tmp_path):
    config = {"thinout": {"strategies": ["knn"], "denominators": [1, 4]}, "figures": {"thinout_denominators": [1, 4]},
              "experiments": {"families": ["sstm"], "sstm": {"modalities": ["RL"]}}}
    write_config(tmp_path, config)
    jobs = planned_jobs(tmp_path)
    assert jobs["thin"] == 2  # 1/4 needs 1/2
    assert jobs["train"] == 3  # R, RL-f1, RL-knn-f4
    assert jobs["aggregate"] == 1  # no table or figure needs RL SSTMs alone: none is planned
    assert not {"bootstrap", "tables", "fig_mstm_vs_sstm", "fig_qualitative"} & set(jobs)


def test_the_default_study_trains_the_other_detectors_rows_only(tmp_path):
    # config/config.yaml, the default study: every family for PointPillars, the rows of Table 5 and of the
    # supplementary Voxel R-CNN table (with their chains and teacher) for DSVT-P and Voxel R-CNN
    write_config(tmp_path, yaml.safe_load((REPO / "config/config.yaml").read_text()))
    out = snakemake(tmp_path, "--dry-run").stdout
    assert len(trained_runs(out, "pointpillars")) == TRAININGS_PER_SEED
    for detector in OTHER_DETECTORS:
        runs = trained_runs(out, detector)
        assert len(runs) == len(set(runs)) and set(runs) == TABLE5_RUNS
        # their model config, the shared small-scale training and KD configs
        job = train_job(out, "kd-RL-voxel-f4-feature", detector)
        assert re.search(rf"--kd-config \S*config/kd/small\.yaml --kd-variant feature --teacher-weights "
                         rf"results/runs/{detector}/sstm-RL-voxel-f4/seed0/weights\.pt", job)
        assert re.search(rf"--model-config \S*config/models/{detector}\.yaml --scale small "
                         r"--train-config \S*config/train/small\.yaml", job)
        job = train_job(out, "mstm-RL-voxel-f16-R", detector)
        assert f"--stage refine --init results/runs/{detector}/mstm-RL-voxel-f16/seed0/weights.pt" in job
        assert f"--model-config {REPO}/config/models/{detector}.yaml" in train_job(out, "sstm-R", detector)
    for table in ("table5_dsvt_p", "tableS_voxel_rcnn"):  # both tables and their companions are targets
        for suffix in ("", "_vs_paper"):
            assert all(f"results/paper/{table}{suffix}.{ext}" in out for ext in ("md", "tex", "csv", "html")), table
    # their differences to R^SSTM, per detector; no Fig. 3 comparisons for them
    compared = re.findall(r"lerojd bootstrap --comparison table5_dsvt_p --detector dsvt_p --experiment (\S+) "
                          r"--baseline sstm-R", out)
    assert sorted(compared) == sorted(TABLE5_ROWS[1:])
    assert "--comparison fig3 --detector voxel_rcnn" not in out
    jobs = planned_jobs(tmp_path)
    assert jobs["train"] == TRAININGS_PER_SEED + 2 * len(TABLE5_RUNS)
    assert jobs["bootstrap"] == COMPARISONS_PER_DETECTOR + 2 * TABLE5_COMPARISONS and jobs["tables"] == 1
    assert "anchor_heights" not in jobs  # the default uses the model configs' heights


def test_per_detector_chooses_configs_and_experiments(tmp_path):
    # a detector with a list runs those ids and the stages they need (here from a family that is not
    # configured); its model, training and KD configs are its own; PointPillars is absent, so no family table
    train = tmp_path / "dsvt_train.yaml"
    train.write_text((REPO / "config/train/small.yaml").read_text())
    config = {"thinout": {"strategies": ["knn"], "denominators": [1, 4]}, "figures": {"thinout_denominators": [1, 4]},
              "experiments": {"families": ["sstm"]}, "detectors": ["dsvt_p"],
              "per_detector": {"dsvt_p": {"train_config": str(train), "kd_config": str(REPO / "config/kd/paper.yaml"),
                                          "experiments": ["sstm-R", "kd-RL-knn-f4-init"]}}}
    write_config(tmp_path, config)
    out = snakemake(tmp_path, "--dry-run").stdout
    assert sorted(trained_runs(out, "dsvt_p")) == ["kd-RL-knn-f4-init", "sstm-R", "sstm-RL-knn-f4"]
    assert "results/runs/pointpillars" not in out
    job = train_job(out, "kd-RL-knn-f4-init", "dsvt_p")
    assert f"--kd-config {REPO}/config/kd/paper.yaml" in job and f"--train-config {train}" in job
    jobs = planned_jobs(tmp_path)
    assert jobs["train"] == 3 and jobs["bootstrap"] == 1 and jobs["tables"] == 1  # kd-..-init vs R^SSTM
    assert "results/paper/table5_dsvt_p.md" in out and "table2_mstm_to_radar" not in out
    assert not {"fig_mstm_vs_sstm", "fig_qualitative"} & set(jobs)


def test_stage_targets_cover_the_other_detectors(tmp_path):
    write_config(tmp_path, yaml.safe_load((REPO / "config/config.yaml").read_text()))
    out = snakemake(tmp_path, "kd_students", "--dry-run").stdout
    # PointPillars' teachers and students, and each other detector's teacher and two students
    assert sorted(trained_runs(out, "dsvt_p")) == sorted(trained_runs(out, "voxel_rcnn")) == [
        "kd-RL-voxel-f4-feature", "kd-RL-voxel-f4-init", "sstm-RL-voxel-f4"]
    assert len(trained_runs(out, "pointpillars")) == 2 + STRATEGIES + KD_STUDENTS


def test_paper_scale_train_and_kd_configs_differ_in_the_learning_rate_only():
    from lerojd.kd import load_kd_config
    from lerojd.training.config import load_train_config

    def read(path):
        return yaml.safe_load((REPO / path).read_text())

    for detector, lr in (("dsvt_p", 0.0003), ("voxel_rcnn", 0.01)):  # the supplementary's tables
        train, kd = read(f"config/train/paper_{detector}.yaml"), read(f"config/kd/paper_{detector}.yaml")
        assert train["schedule"].pop("lr") == kd.pop("lr") == lr
        shared_train, shared_kd = read("config/train/paper.yaml"), read("config/kd/paper.yaml")
        shared_train["schedule"].pop("lr"), shared_kd.pop("lr")
        assert train == shared_train and kd == shared_kd
        assert load_train_config(REPO / f"config/train/paper_{detector}.yaml").schedule.lr == lr
        assert load_kd_config(REPO / f"config/kd/paper_{detector}.yaml").lr == lr
        paper = read("config/paper.yaml")["per_detector"][detector]
        assert (paper["train_config"], paper["kd_config"]) == (f"config/train/paper_{detector}.yaml",
                                                               f"config/kd/paper_{detector}.yaml")


def test_config_overrides_on_the_command_line_are_typed(tmp_path):
    # Snakemake parses these nested values as strings ('0', '1', '0.5'); they are typed against the schema
    config = {"experiments": {"families": ["sstm"], "sstm": {"modalities": ["RL"]}},
              "thinout": {"strategies": ["voxel"], "denominators": [1, 2]}, "figures": {"thinout_denominators": [1, 2]}}
    write_config(tmp_path, config)
    overrides = ["seeds=[0,1]", 'thinout={"seed": 1, "voxel_size": 0.5}', 'report={"bootstrap_resamples": 50}']
    out = snakemake(tmp_path, "--dry-run", "--config", *overrides).stdout
    assert len(re.findall(r"^rule train:", out, flags=re.MULTILINE)) == 3 * 2  # R, RL-f1, RL-voxel-f2 x 2 seeds
    assert "--seed 1 --voxel-size 0.5" in out


@pytest.mark.parametrize(
    ("config", "message"),
    [
        ({"thinout": {"strategies": ["voxel", "layer"]}},
         r"thinout\.strategies: 'layer' is not a registered thin-out strategy \(registered: random, knn, voxel\)"),
        ({"thinout": {"denominators": [1, 3]}}, r"3 is not one of \[1, 2, 4"),
        ({"thinout": {"fractions": [0.5]}}, r"config thinout: unknown key 'fractions'; known: strategies, plugins"),
        ({"experiments": {"teachers": {"datasets": ["RL-voxel-f3"]}}}, r"'RL-voxel-f3' does not match"),
        ({"experiments": {"families": ["distill"]}}, r"'distill' is not one of"),
        ({"experiments": {"kd": {"variants": ["init", "soft"]}}}, r"'soft' is not one of \['init', 'logit'"),
        ({"experiments": {"kd": {"teachers": []}}}, r"\[\] (should be non-empty|is too short)"),
        ({"data": {"source": "vod"}}, r"data\.vod_root: required when data\.source is 'vod'"),
        ({"detectors": ["pointpillars", "centerpoint"]}, r"'centerpoint' is not one of \['pointpillars', 'dsvt_p'"),
        ({"per_detector": {"centerpoint": {}}}, r"config per_detector: unknown key 'centerpoint'"),
        ({"per_detector": {"dsvt_p": {"lr": 0.0003}}}, r"config per_detector\.dsvt_p: unknown key 'lr'"),
        ({"detectors": ["dsvt_p"], "per_detector": {"dsvt_p": {"experiments": "every"}}},
         r"'every' does not match '\^all\$'"),
        ({"detectors": ["dsvt_p"], "per_detector": {"dsvt_p": {"experiments": ["mstm-RL-voxel-f16R"]}}},
         r"per_detector\.dsvt_p\.experiments: 'mstm-RL-voxel-f16R' is not an experiment id of the study's grid .*"
         r"did you mean mstm-RL-voxel-f16-R"),
        ({"detectors": ["dsvt_p"], "per_detector": {"dsvt_p": {"experiments": ["kd-RL-voxel-f4-logit"]}}},
         r"per_detector\.dsvt_p\.experiments: 'kd-RL-voxel-f4-logit' is a 'logit' KD student, which detector "
         r"'dsvt_p' cannot train \(it offers the variants \['init', 'feature'\]"),
        ({"detectors": ["dsvt_p"], "per_detector": {"dsvt_p": {"experiments": "all"}}},
         r"experiments\.kd\.variants: 'kd-L-f1-logit' is a 'logit' KD student, which detector 'dsvt_p' cannot"),
        ({"detectors": ["voxel_rcnn"], "per_detector": {"voxel_rcnn": {"model_config": "config/models/dsvt_p.yaml"}}},
         r"per_detector\.voxel_rcnn\.model_config: config/models/dsvt_p\.yaml describes detector 'dsvt_p', "
         r"not 'voxel_rcnn'"),
        ({"detectors": ["dsvt_p"], "per_detector": {"dsvt_p": {"train_config": "config/train/dsvt.yaml"}}},
         r"per_detector\.dsvt_p\.train_config: 'config/train/dsvt\.yaml' is not a file"),
    ],
)
def test_bad_config_names_the_key(tmp_path, config, message):
    write_config(tmp_path, config)
    result = snakemake(tmp_path, "--dry-run", check=False)
    assert result.returncode != 0
    assert re.search(message, result.stdout + result.stderr), result.stderr[-2000:]


def test_a_string_that_is_no_number_still_fails_validation(tmp_path):
    write_config(tmp_path, {})
    result = snakemake(tmp_path, "--dry-run", "--config", "seeds=[zero]", check=False)
    assert result.returncode != 0 and "'zero' is not of type 'integer'" in result.stdout + result.stderr


def test_schema_rejects_unknown_top_level_key():
    with pytest.raises(WorkflowError, match="Error validating config"):
        validate({"bogus": 1}, str(SCHEMA), set_default=True)


def test_every_planned_experiment_id_reads_back_as_its_chain_and_method(tmp_path):
    """lerojd.study.notation.experiment_chain, the id grammar the report reads (e.g. for a claim's experiment the
    study does not run), against the grid the workflow builds: every experiment of the default and the paper
    study (their manifests as planned), and the quick study's other detector lists."""
    import json

    from lerojd.study.notation import experiment_chain
    from tests.support.planning import plans

    vod_like_root(tmp_path / "vod")
    default, paper, quick = plans(tmp_path / "plan", REPO / "config/config.yaml", [
        {}, {**yaml.safe_load((REPO / "config/paper.yaml").read_text()), "vod_root": str(tmp_path / "vod")},
        yaml.safe_load((REPO / "config/quick.yaml").read_text())])
    seen = 0
    for planned in (default, paper, quick):
        assert isinstance(planned, dict), planned
        manifest = json.loads(planned["results/experiments.json"]["params"]["manifest"])
        for exp in manifest["experiments"]:
            assert experiment_chain(exp["id"]) == (exp["chain"], exp["method"]), exp["id"]
            seen += 1
    assert seen > 2 * TRAININGS_PER_SEED
    with pytest.raises(ValueError, match="not an experiment id: 'mstm-L-voxel'"):
        experiment_chain("mstm-L-voxel")
    with pytest.raises(ValueError, match="kd-<teacher dataset>"):
        experiment_chain("kd-RL-f1-distil")
