# Glue between the study and the rules: the study's plan (lerojd.study.plan, validated by lerojd.study.validate),
# wildcard constraints, and the input and parameter functions of the rules. The grid, the ids and every path
# of the results tree live in lerojd/study/ (docs/architecture.md, section 2).
import json  # also for the rule files included after this one (report.smk)
import re
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError

from lerojd.errors import DataError
from lerojd.report.paper import detector_tables
from lerojd.report.titles import caption_name, result_title
from lerojd.runtime.code import command_code
from lerojd.study import claims as study_claims
from lerojd.study import record as study_record
from lerojd.study.layout import (BENCH, DATA, LOGS, PAPER, RUNS, STUDY_RECORD, claim_bootstrap_csv, claims_outputs,
                                 code_digest, figure_files, measured_model_config, paper_table_files, run_dir,
                                 thin_path)
from lerojd.study.notation import parse_dataset
from lerojd.study.validate import plan_study, registered_strategies

# Rules call `lerojd`: the one installed beside the Python that runs Snakemake (.venv/bin), even when
# the environment is not activated.
shell.prefix(f'export PATH="{Path(sys.executable).parent}:$PATH"; ')

# Paths of the repository itself (code and shipped configs), so that --directory elsewhere works.
REPO = Path(workflow.basedir)


def repo_path(path):
    """A config path relative to the working directory if it exists there, else to the repository."""
    path = Path(path)
    return str(path if path.is_absolute() or path.exists() else REPO / path)


def code(command):
    """The package files `lerojd <command>` runs (the import closure of its module, lerojd.runtime.code), as a
    rule's inputs: Snakemake does not see changes in imported code by itself, and a hand list goes stale."""
    return command_code(command)


# The per-run rules' code, each behind one digest file (made by the code_digest rule of workflow/rules/code.smk),
# so that their hundreds of jobs share one input instead of a hundred files each. (No "rule <name>" and a colon
# on one line here: snakemake --lint would take this file for one that mixes rules and functions.)
RUN_CODE = {name: code(name) for name in ("train", "predict", "evaluate", "bootstrap")}


# The registered thin-out strategies (lerojd.data.thinout.REGISTRY, with thinout.plugins loaded).
STRATEGIES = registered_strategies(config, repo_path)
PLUGINS = [repo_path(p) for p in config["thinout"]["plugins"]]  # files registering strategies, rule inputs
DENOMINATORS = tuple(2**k for k in range(9))  # fractions 2^-k, k = 0..8, written by their denominator
# A thinned file exists for every D >= 2 a chain passes through, whatever the config lists.
THIN_DENOMINATORS = tuple(d for d in DENOMINATORS if d > 1)


def one_of(values):
    return "|".join(re.escape(str(v)) for v in values)


wildcard_constraints:
    strategy=one_of(STRATEGIES),
    den=one_of(THIN_DENOMINATORS),
    seed=r"\d+",


def thin_parent(wildcards):
    den = int(wildcards.den)
    return {"parent": thin_path(wildcards.strategy, den // 2)} if den > 2 else {}


def thin_params(wildcards):
    """Only the parameters a strategy uses, so changing one re-runs exactly that strategy's targets."""
    t = config["thinout"]
    if wildcards.strategy == "knn":
        return f"--knn-radar-scans {t['knn_radar_scans']} --knn-empty-radar {t['knn_empty_radar']}"
    if wildcards.strategy == "voxel":
        return f"--seed {t['seed']} --voxel-size {t['voxel_size']}"
    return f"--seed {t['seed']}"


def thin_parent_arg(wildcards, input):
    return f"--parent {input.parent}" if "parent" in input.keys() else ""


def fig2_inputs(wildcards):
    f = config["figures"]
    return [thin_path(s, d) for s in config["thinout"]["strategies"] for d in f["thinout_denominators"] if d > 1]


def example_frame():
    """figures.frame, or "first" (the figure commands then show the first test frame): never empty, so that the
    report's job parameters read "frame=first". A plain value, so that Snakemake records it and re-runs the
    figures when it changes (a param computed from `input` is not recorded: docs/snakemake.md, section 1)."""
    return config["figures"]["frame"] or "first"


def split_files():
    return {name: f"{DATA}/split/{name}.txt" for name in ("train", "val", "test")}


def thinned_targets():
    t = config["thinout"]
    return [thin_path(s, d) for s in t["strategies"] for d in t["denominators"] if d > 1]


# ---------------------------------------------------------------------------------------------------
# The study: every cross-key check, then the plan (lerojd.study.validate.plan_study), before any job.
STUDY = plan_study(config, repo_path, detector_tables())
DETECTORS = STUDY.detectors
SEEDS = STUDY.seeds
EXPERIMENTS = STUDY.experiments  # id -> lerojd.study.grid.Experiment, of every detector
COMPARISONS = STUDY.comparisons  # detector -> {experiment: (comparison, baseline)}
MEASURED_DETECTORS = STUDY.measured_detectors
# The detector of the families' tables and figures (their commands' --detector default), or None.
FAMILIES_DETECTOR = STUDY.families_detector


wildcard_constraints:
    detector=one_of(DETECTORS),
    experiment=one_of(sorted(EXPERIMENTS, key=len, reverse=True)),


# The paper's claims (lerojd/study/claims.yaml): each part the study runs needs the bootstrap CI of its pair;
# pairs the tables' comparisons do not already bootstrap get their own job (rule claim_bootstrap).
CLAIMS_FILE = str(study_claims.CLAIMS_FILE)
CLAIM_PAIRS = STUDY.claim_pairs(study_claims.load_claims(CLAIMS_FILE)[1])


def claim_bootstrap_csvs():
    return [claim_bootstrap_csv(d, e, b) for d, e, b in CLAIM_PAIRS]


def detector_setting(detector):
    return STUDY.settings[detector]


def experiment_of(wildcards):
    return EXPERIMENTS[wildcards.experiment]


def train_data(wildcards):
    """The thinned index set the experiment's last stage reads (none for R and fraction 1), and the
    weights of the stage before it (a KD student's: its teacher's, with the teacher's thinned set)."""
    exp = experiment_of(wildcards)
    modality, strategy, den = parse_dataset(exp.dataset)
    inputs = {"thin": thin_path(strategy, den)} if strategy else {}
    if exp.init is not None:
        weights = f"{run_dir(wildcards.detector, exp.init, wildcards.seed)}/weights.pt"
        inputs["teacher" if exp.teacher else "init"] = weights
    if exp.teacher:
        _, t_strategy, t_den = parse_dataset(EXPERIMENTS[exp.teacher].dataset)
        if t_strategy:
            inputs["teacher_thin"] = thin_path(t_strategy, t_den)
    return inputs


def kd_inputs(wildcards):
    """A KD student's KD configuration file (variant weights, tau, its schedule); nothing for other runs."""
    if experiment_of(wildcards).teacher is None:
        return {}
    return {"kd_config": repo_path(detector_setting(wildcards.detector).kd_config)}


# Scheduling priority of a detector's trainings, in train.smk: the costliest first (docs/protocol.md, 8.5).
TRAIN_PRIORITY = {"voxel_rcnn": 2, "dsvt_p": 1}


def handoff_dir(wildcards):
    """A run's hand-over folder (lerojd.training.handoff): its training's test predictions and metrics, undeclared."""
    return f"{run_dir(wildcards.detector, wildcards.experiment, wildcards.seed)}/handoff"


def dataset_args(wildcards, input):
    modality, _, _ = parse_dataset(experiment_of(wildcards).dataset)
    thin = f"--thin {input.thin}" if "thin" in input.keys() else ""
    return f"--modality {modality} {thin}".strip()


def init_args(wildcards, input):
    """--stage and --init of a chain's stage; a KD student's --kd-* options (it starts from its teacher)."""
    exp = experiment_of(wildcards)
    if exp.teacher:
        teacher_modality = parse_dataset(EXPERIMENTS[exp.teacher].dataset)[0]
        thin = f" --teacher-thin {input.teacher_thin}" if "teacher_thin" in input.keys() else ""
        return (f"--stage first --kd-config {input.kd_config} --kd-variant {exp.method}"
                f" --teacher-weights {input.teacher} --teacher-modality {teacher_modality}{thin}")
    if "init" not in input.keys():
        return "--stage first"
    hand_over = " --continue-schedule" if config["experiments"]["mstm"]["continue_schedule"] else ""
    return f"--stage refine --init {input.init}{hand_over}"


def model_config(wildcards):
    """The detector's model configuration file: its configured file, or (`model.anchor_heights: measure`, a
    detector with anchors) the copy with anchor heights measured on the train split."""
    if wildcards.detector in MEASURED_DETECTORS:
        return measured_model_config(wildcards.detector)
    return repo_path(detector_setting(wildcards.detector).model_config)


def train_config(wildcards):
    return repo_path(detector_setting(wildcards.detector).train_config)


def family_targets(family, name="test_metrics.json"):
    return [f"{run_dir(d, e, s)}/{name}" for d in DETECTORS for e in STUDY.family_runs(d, family) for s in SEEDS]


def manifest():
    return STUDY.manifest()


def all_runs(name):
    return [f"{r['dir']}/{name}" for r in STUDY.run_table()]


def paper_tables():
    return paper_table_files(STUDY.paper_table_names())


def result_figures():
    return figure_files(STUDY.result_figure_names())


def qualitative_experiments():
    return STUDY.qualitative_experiments()


def paper_figures():
    return figure_files(("fig2_thinout_examples", "example_frame"))


def report_labels(path):
    return {"title": result_title(path)}


def table_caption(path):
    return caption_name(path)


def all_targets():
    return (
        [STUDY_RECORD, f"{DATA}/base/indices.npz"]
        + thinned_targets()
        + paper_figures()
        + all_runs("test_metrics.json")
        + ["results/metrics.csv", "results/runs.csv"]
        + paper_tables()
        + result_figures()
        + claims_outputs()
    )


# ---------------------------------------------------------------------------------------------------
# The study of record (lerojd.study.record): results/study.yaml holds the merged configuration of the run that
# built the study or one of its stage targets (rule study_record, an input of each); `lerojd verify` plans the
# rebuild with it. A run whose configuration differs says so first: the keys here, the outputs it re-makes as
# it starts (onstart, once the plan is known).
def record_differences():
    """The keys in which this configuration differs from the study of record (printed once, by the main
    Snakemake: a SLURM job's own Snakemake re-reads the Snakefile)."""
    if not workflow.is_main_process:
        return []
    try:
        recorded = study_record.read_record(STUDY_RECORD)
    except DataError as err:
        print(f"lerojd: warning: {err}; rule study_record writes it anew", file=sys.stderr)
        return []
    diffs = [] if recorded is None else study_record.differences(recorded, config)
    if diffs and "--report" in sys.argv:  # the report of a study the tree does not hold: say what to pass, once
        raise WorkflowError(study_record.report_mismatch(STUDY_RECORD, diffs))
    if diffs:
        print(study_record.describe_differences(STUDY_RECORD, diffs), file=sys.stderr)
    return diffs


RECORD_DIFFERENCES = record_differences()


onstart:
    if RECORD_DIFFERENCES:
        jobs = list(workflow.dag.needrun_jobs())
        print(f"lerojd: against the study of record this run re-makes {sum(len(j.output) for j in jobs)} "
              f"output(s) in {len(jobs)} job(s)", file=sys.stderr)
