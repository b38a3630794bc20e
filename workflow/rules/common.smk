# Experiment grid, names in paths, wildcard constraints and input functions (all helpers live here).
import contextlib
import difflib
import json
import os
import re
import sys
from pathlib import Path

import yaml
from snakemake.exceptions import WorkflowError

from lerojd.commands.check_config import check_files
from lerojd.data.vod import check_layout
from lerojd.errors import DataError
from lerojd.io import safe_load_yaml
from lerojd.kd.terms import VARIANTS, offered_variants, unsupported_terms
from lerojd.report.paper import detector_tables
from lerojd.runtime.code import command_code
from lerojd.study import claims as study_claims
from lerojd.study.notation import dataset_id, parse_dataset
from lerojd.study import record as study_record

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


def code_digest(name):
    return f"results/code/{name}.sha256"


DATA = "results/data"
RUNS = "results/runs"
PAPER = "results/paper"
LOGS = "results/logs"
BENCH = "results/benchmarks"

# The registered thin-out strategies (lerojd.data.thinout.REGISTRY, with thinout.plugins loaded; config.smk).
STRATEGIES = thinout_strategies(config, repo_path)
PLUGINS = [repo_path(p) for p in config["thinout"]["plugins"]]  # files registering strategies, rule inputs
DENOMINATORS = tuple(2**k for k in range(9))  # fractions 2^-k, k = 0..8, written by their denominator
MODALITIES = ("L", "RL", "R")
KD_VARIANTS = VARIANTS  # the KD student variants (lerojd.kd.terms; the schema's enum is tested equal to them)
# The experiment families (the schema's enum of experiments.families).
FAMILIES = tuple(safe_load_yaml((REPO / "workflow/schemas/config.schema.yaml").read_text())["properties"][
    "experiments"]["properties"]["families"]["items"]["enum"])
# A thinned file exists for every D >= 2 a chain passes through, whatever the config lists.
THIN_DENOMINATORS = tuple(d for d in DENOMINATORS if d > 1)


def one_of(values):
    return "|".join(re.escape(str(v)) for v in values)


# dataset ids: R, L-f1, RL-f1, L-<strategy>-f<D>, RL-<strategy>-f<D>
DATASET_PATTERN = rf"R|(?:L|RL)-f1|(?:L|RL)-(?:{one_of(STRATEGIES)})-f(?:{one_of(THIN_DENOMINATORS)})"


wildcard_constraints:
    strategy=one_of(STRATEGIES),
    den=one_of(THIN_DENOMINATORS),
    seed=r"\d+",


def thin_path(strategy, den, name="indices.npz"):
    return f"{DATA}/thin/{strategy}/f{den}/{name}"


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


def check_config():
    """Cross-key checks the schema cannot express, each naming the config key."""
    if config["data"]["source"] == "vod" and not config["data"]["vod_root"]:
        raise ValueError("config data.vod_root: required when data.source is 'vod' "
                         "(on the command line: --config vod_root=/path/to/view_of_delft_PUBLIC)")
    if config["data"]["source"] == "vod":
        # at planning, before any job: a job of link_vod would first delete the results tree's data folder
        try:
            check_layout(config["data"]["vod_root"])
        except DataError as err:
            key = "vod_root" if config.get("vod_root") else "data.vod_root"
            raise ValueError(f"config {key}: {err}") from None
    if config["data"]["source"] == "synth" and config["data"]["vod_root"]:
        raise ValueError("config data.vod_root: set, but data.source is 'synth' (the workflow would generate the "
                         "mini-VoD and not read the root); set data.source: vod, or name the root with the "
                         "top-level vod_root, which does both")
    if config["split"]["method"] == "ranges" and not config["split"]["ranges"]:
        raise ValueError("config split.ranges: required when split.method is 'ranges'")


check_config()


def fractions_named(text):
    """The lidar fractions (denominators) an experiment or dataset id names: 'mstm-L-voxel-f8-RL-f16-R' -> 8, 16."""
    return [int(d) for d in re.findall(r"-f(\d+)(?=-|$)", f"-{text}")]


def fractions_asked():
    """(config key, what, denominator) of every fraction a key other than thinout.denominators asks for: the
    figure's, Table 2's, the teachers' and each listed experiment's deepest fraction."""
    asked = [("figures.thinout_denominators", f"1/{d}", d) for d in config["figures"]["thinout_denominators"]]
    families = config["experiments"]["families"]
    if "mstm_to_radar" in families:
        d = config["experiments"]["mstm_to_radar"]["denominator"]
        asked.append(("experiments.mstm_to_radar.denominator", f"1/{d}", d))
    for family, key in (("teachers", "datasets"), ("kd", "teachers")):
        if family in families:
            for dataset in config["experiments"][family][key]:
                asked += [(f"experiments.{family}.{key}", dataset, max(fractions_named(dataset)))]
    for detector in config["detectors"]:
        listed = (config["per_detector"].get(detector) or {}).get("experiments", "all")
        for exp_id in [] if listed == "all" else listed:
            asked += [(f"per_detector.{detector}.experiments", exp_id, max(fractions_named(exp_id) or [1]))]
    return asked


def check_fractions():
    """Every fraction the study's other keys ask for is one of thinout.denominators (fraction 1, the whole
    cloud, needs no thinned set): derived lists never silently add thinned sets and trainings beyond the
    configured fractions (environment.md, "The configuration")."""
    configured = config["thinout"]["denominators"]
    missing = {}
    for key, what, d in fractions_asked():
        if d > 1 and d not in configured:
            missing.setdefault(key, []).append(what if what == f"1/{d}" else f"{what} (1/{d})")
    if missing:
        lines = "\n".join(f"  {key}: {', '.join(whats)}" for key, whats in missing.items())
        raise ValueError(f"config thinout.denominators {configured}: other keys ask for fractions it does not list "
                         f"(add them to thinout.denominators, or change those keys):\n{lines}")


check_fractions()


# ---------------------------------------------------------------------------------------------------
# The experiments (paper Sec. 4; ids in README "Experiment ids"). An experiment is a chain of training
# stages, each on one dataset, each but the first initialised from the previous stage's weights. Its id
# is `<method>-<first stage's dataset or the chain's last same-modality dataset>` plus `-<dataset>` for each
# step onto another modality, e.g.
#   sstm-R                    R^SSTM                       one stage on radar
#   sstm-RL-knn-f4            RL^SSTM_{1/4/knn}            one stage on radar + 1/4 knn lidar
#   mstm-L-voxel-f8           L^MSTM_{1-1/8/vox}           L-f1 -> L-voxel-f2 -> L-voxel-f4 -> L-voxel-f8
#   mstm-RL-voxel-f16-R       RL^MSTM_{1-1/16/vox} -> R    RL-f1 -> ... -> RL-voxel-f16 -> R
#   mstm-L-voxel-f8-RL-f16-R  L^MSTM_{1-1/16/vox} -> R     L-f1 -> ... -> L-voxel-f8 -> RL-voxel-f16 -> R
#   kd-RL-voxel-f4-feature    RL^SSTM_{1/4/vox} -> R^feat  a radar student of teacher sstm-RL-voxel-f4
# Stage k of a chain is the experiment of the chain's first k stages, so shared prefixes (L-f1 is SSTM,
# MSTM stage 1 and a teacher) are one target, trained once: the first stage of every chain is `sstm-*-f1`.


class Experiment:
    """One training target: its dataset, the experiment it is initialised from, and its chain."""

    def __init__(self, id, chain, method, init=None):
        self.id = id
        self.chain = tuple(chain)  # dataset ids of every stage, first to last
        self.method = method  # "sstm", "mstm" or a KD variant (KD_VARIANTS)
        self.init = init  # experiment id of the previous stage (a KD student's teacher); None: a first stage
        self.dataset = self.chain[-1]
        self.families = []
        self.detectors = []  # the detectors that train it (set once every detector's experiments are known)

    @property
    def stage(self):
        return "first" if self.init is None else "refine"

    @property
    def teacher(self):
        """A KD student's teacher (experiment id), else None."""
        return self.init if self.method in KD_VARIANTS else None

    def record(self):
        modality, strategy, den = parse_dataset(self.dataset)
        strategies = {parse_dataset(d)[1] for d in self.chain} - {None}
        return {"id": self.id, "method": self.method, "chain": list(self.chain), "init": self.init,
                "families": self.families, "detectors": self.detectors, "stage": len(self.chain),
                "modality": modality,
                "strategy": next(iter(strategies)) if strategies else None,
                "fraction": den if modality != "R" else None}


def chain_denominators(last):
    """1, 2, 4, ..., last: the fractions an MSTM chain passes through."""
    return [2**k for k in range(last.bit_length()) if 2**k <= last]


def build_experiments(cfg):
    """{id: Experiment} of the configured families, shared stages once; families listed per experiment."""
    exps = {}
    families = cfg["experiments"]["families"]
    strategies = cfg["thinout"]["strategies"]
    dens = sorted(cfg["thinout"]["denominators"])

    def add(exp, family):
        exp = exps.setdefault(exp.id, exp)
        if family not in exp.families:
            exp.families.append(family)
        return exp

    def sstm(dataset, family):
        return add(Experiment(f"sstm-{dataset}", [dataset], "sstm"), family)

    def mstm_chain(modality, strategy, last, family):
        """The chain's stages 1 .. last (each added); returns the last stage."""
        exp = sstm(dataset_id(modality, strategy, 1), family)
        for den in chain_denominators(last)[1:]:
            dataset = dataset_id(modality, strategy, den)
            exp = add(Experiment(f"mstm-{dataset}", exp.chain + (dataset,), "mstm", init=exp.id), family)
        return exp

    def step(exp, dataset, family):
        """The chain of `exp` plus one stage on another modality's `dataset` (RL-<s>-f<D> or R)."""
        modality, _, den = parse_dataset(dataset)
        suffix = "R" if modality == "R" else f"{modality}-f{den}"
        return add(Experiment(f"{exp.id}-{suffix}", exp.chain + (dataset,), "mstm", init=exp.id), family)

    if "sstm" in families:
        sstm("R", "sstm")
        for modality in cfg["experiments"]["sstm"]["modalities"]:
            for strategy in strategies:
                for den in dens:
                    sstm(dataset_id(modality, strategy, den), "sstm")
    if "mstm" in families:
        for modality in cfg["experiments"]["mstm"]["modalities"]:
            for strategy in strategies:
                mstm_chain(modality, strategy, max(dens), "mstm")
    if "mstm_to_radar" in families:
        last = cfg["experiments"]["mstm_to_radar"]["denominator"]
        sstm("R", "mstm_to_radar")  # the baseline of Table 2
        for modality in cfg["experiments"]["mstm_to_radar"]["modalities"]:
            for strategy in strategies:
                if modality == "RL":
                    exp = mstm_chain("RL", strategy, last, "mstm_to_radar")
                else:  # L_1 ... L_1/(D/2), then RL_1/D
                    exp = mstm_chain("L", strategy, last // 2, "mstm_to_radar")
                    exp = step(exp, dataset_id("RL", strategy, last), "mstm_to_radar")
                step(exp, "R", "mstm_to_radar")
    if "teachers" in families:
        for template in cfg["experiments"]["teachers"]["datasets"]:
            for strategy in strategies if "{strategy}" in template else [None]:
                sstm(template.replace("{strategy}", strategy or ""), "teachers")
    if "kd" in families:
        kd = cfg["experiments"]["kd"]
        for dataset in kd_teacher_datasets(kd["teachers"], strategies):
            teacher = sstm(dataset, "kd")  # trained once, shared with Table 3
            for variant in kd["variants"]:
                add(Experiment(f"kd-{dataset}-{variant}", teacher.chain + ("R",), variant, init=teacher.id), "kd")
    return exps


def kd_teacher_datasets(templates, strategies):
    """Teacher datasets, {strategy} expanded; fraction-1 ones are strategy-independent, so listed once."""
    out = []
    for template in templates:
        for strategy in strategies if "{strategy}" in template else [None]:
            dataset = template.replace("{strategy}", strategy or "")
            if dataset not in out:
                out.append(dataset)
    return out


# ---------------------------------------------------------------------------------------------------
# Detectors (a path dimension: results/runs/<detector>/...). Each has its model, training and KD configs and
# runs either every experiment of experiments.families ("all") or a list of experiment ids plus the stages
# they need (earlier stages of a chain, a KD student's teacher): `per_detector` in the config (schema).
DETECTORS = config["detectors"]
SEEDS = config["seeds"]
CONFIGURED = build_experiments(config)  # the families of experiments.families
# Every experiment the grid's settings can name (all families), where a detector's listed ids are resolved.
GRID = build_experiments({**config, "experiments": {**config["experiments"], "families": list(FAMILIES)}})


# The shared config key a detector's file setting falls back to when its per_detector entry gives none.
SHARED_FILE_KEYS = {"model_config": "model.config", "train_config": "training.config",
                    "kd_config": "experiments.kd.config"}


def detector_setting(detector):
    """The detector's `per_detector` entry with the shared configs filled in where it gives none (null)."""
    entry = config["per_detector"].get(detector) or {}
    return {"model_config": entry.get("model_config") or config["model"]["config"],
            "train_config": entry.get("train_config") or config["training"]["config"],
            "kd_config": entry.get("kd_config") or config["experiments"]["kd"]["config"],
            "experiments": entry.get("experiments", "all")}


def setting_key(detector, key):
    """The config key a detector's file setting comes from: its per_detector entry's, or the shared one."""
    entry = config["per_detector"].get(detector) or {}
    return f"per_detector.{detector}.{key}" if entry.get(key) else SHARED_FILE_KEYS[key]


def model_config_detector(path):
    """The `detector` a model YAML names (lerojd.models.registry: PointPillars when it names none)."""
    try:
        doc = safe_load_yaml(Path(path).read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ValueError(f"cannot read the model config {path}: {err}") from None
    return str((doc or {}).get("detector", "pointpillars")), bool(((doc or {}).get("base") or {}).get("anchors"))


def needed_stages(exp_id):
    """The ids of `exp_id` and the stages it needs, first to last (a chain's earlier stages, a student's teacher)."""
    init = GRID[exp_id].init
    return (needed_stages(init) if init is not None else []) + [exp_id]


def detector_experiments(detector):
    """The ids a detector runs, in order: every configured experiment, or the listed ids and the stages they
    need (each once, a chain's earlier stages and a student's teacher before it)."""
    listed = detector_setting(detector)["experiments"]
    if listed == "all":
        return list(CONFIGURED)
    out = []
    for exp_id in listed:
        if exp_id not in GRID:
            close = difflib.get_close_matches(exp_id, GRID, n=3)
            raise ValueError(
                f"config per_detector.{detector}.experiments: {exp_id!r} is not an experiment id of the study's grid "
                f"(README, 'Experiment ids'; the grid follows thinout.* and experiments.*)"
                + (f"; did you mean {', '.join(close)}?" if close else ""))
        out += [e for e in needed_stages(exp_id) if e not in out]
    return out


def check_kd_variants(detector, exp_ids):
    """ValueError naming the config key when a detector is to train a KD variant it does not offer
    (lerojd/kd/terms.py; e.g. DSVT-P has no anchor head for logit-KD)."""
    for exp_id in exp_ids:
        method = GRID[exp_id].method
        if method in KD_VARIANTS and unsupported_terms(detector, method):
            listed = detector_setting(detector)["experiments"]
            key = "experiments.kd.variants" if listed == "all" else f"per_detector.{detector}.experiments"
            raise ValueError(f"config {key}: {exp_id!r} is a {method!r} KD student, which detector {detector!r} "
                             f"cannot train (it offers the variants {offered_variants(detector)}; "
                             "lerojd/kd/terms.py)")


def check_detectors():
    """Each detector's config files exist and its model config describes that detector; the error names the
    key the file comes from (the detector's per_detector entry, or the shared key it falls back to)."""
    for detector in DETECTORS:
        setting = detector_setting(detector)
        for key in ("model_config", "train_config", "kd_config"):
            if not Path(repo_path(setting[key])).is_file():
                raise ValueError(f"config {setting_key(detector, key)}: {setting[key]!r} is not a file "
                                 f"(detector {detector}; relative paths: to the working directory, else to the "
                                 "repository)")
        named, _ = model_config_detector(repo_path(setting["model_config"]))
        if named != detector:
            raise ValueError(f"config {setting_key(detector, 'model_config')}: {setting['model_config']} describes "
                             f"detector {named!r}, not {detector!r} (its `detector:` key)")


check_detectors()


def check_config_files():
    """Read every train, KD and model config file a training job would read (each once) with the loaders of
    `lerojd train` (torch-free, lerojd.config): a bad key stops the planning with the message the training
    would print hours later, prefixed by the config key that names the file."""
    files, seen = {"train": [], "kd": [], "model": []}, set()
    for detector in DETECTORS:
        setting = detector_setting(detector)
        for key, kind in (("train_config", "train"), ("kd_config", "kd"), ("model_config", "model")):
            path = repo_path(setting[key])
            if (kind, path) not in seen:
                seen.add((kind, path))
                files[kind].append((setting_key(detector, key), path))
    check_files(config["model"]["scale"], files["train"], files["kd"], files["model"])


check_config_files()
RUNS_OF = {d: detector_experiments(d) for d in DETECTORS}  # detector -> experiment ids it trains
for _detector, _ids in RUNS_OF.items():
    check_kd_variants(_detector, _ids)
EXPERIMENTS = {e: CONFIGURED.get(e) or GRID[e] for ids in RUNS_OF.values() for e in ids}
for _exp in EXPERIMENTS.values():
    _exp.detectors = [d for d in DETECTORS if _exp.id in RUNS_OF[d]]
# Detectors whose anchor heights are measured (`model.anchor_heights: measure`): those with anchors.
MEASURED_DETECTORS = [d for d in DETECTORS if config["model"]["anchor_heights"] == "measure"
                      and model_config_detector(repo_path(detector_setting(d)["model_config"]))[1]]
# The paper table of each detector's rows (Table 5: DSVT-P; the supplementary Voxel R-CNN table), for a
# detector that runs a list of experiments; lerojd/report/paper_numbers.yaml names them.
DETECTOR_TABLES = {d: name for d, name in detector_tables().items()
                   if d in DETECTORS and detector_setting(d)["experiments"] != "all"}


def runs_all(detector):
    return detector_setting(detector)["experiments"] == "all"


# The detector of the families' tables and figures (Tables 2-4, Fig. 3, the qualitative figure; their
# commands' --detector default): PointPillars, when it runs every family.
FAMILIES_DETECTOR = "pointpillars" if "pointpillars" in DETECTORS and runs_all("pointpillars") else None


wildcard_constraints:
    detector=one_of(DETECTORS),
    experiment=one_of(sorted(EXPERIMENTS, key=len, reverse=True)),


def comparisons(detector):
    """{experiment: (comparison, baseline)} of the differences the detector's tables report with bootstrap
    CIs. A detector of every family: table2, every MSTM chain ending on radar against R^SSTM; fig3, every
    MSTM stage below fraction 1 against the SSTM on the same data. A detector with a list: its table's rows
    against R^SSTM."""
    ids = RUNS_OF[detector]
    if "sstm-R" in ids and detector in DETECTOR_TABLES:
        return {e: (DETECTOR_TABLES[detector], "sstm-R") for e in detector_experiments_listed(detector)
                if e != "sstm-R"}
    out = {}
    if not runs_all(detector):
        return out
    for exp_id in ids:
        exp = EXPERIMENTS[exp_id]
        if exp.method != "mstm":
            continue
        if "mstm_to_radar" in exp.families and exp.dataset == "R" and "sstm-R" in ids:
            out[exp.id] = ("table2", "sstm-R")
        elif "mstm" in exp.families and exp.dataset != "R" and f"sstm-{exp.dataset}" in ids:
            out[exp.id] = ("fig3", f"sstm-{exp.dataset}")
    return out


def detector_experiments_listed(detector):
    """The ids the detector's entry lists (its table's rows), or every experiment it runs."""
    listed = detector_setting(detector)["experiments"]
    return RUNS_OF[detector] if listed == "all" else list(listed)


COMPARISONS = {d: comparisons(d) for d in DETECTORS}  # detector -> {experiment: (comparison, baseline)}


# The paper's claims (lerojd/study/claims.yaml): each part the study runs needs the bootstrap CI of its pair;
# pairs the tables' comparisons do not already bootstrap get their own job (rule claim_bootstrap).
CLAIMS_FILE = str(study_claims.CLAIMS_FILE)
CLAIM_PAIRS = [(d, e, b) for d, e, b in study_claims.needed_pairs(study_claims.load_claims(CLAIMS_FILE)[1], {
    d: set(RUNS_OF[d]) for d in DETECTORS}) if COMPARISONS[d].get(e, (None, None))[1] != b]


def claim_bootstrap_csvs():
    return [f"results/bootstrap/claims/{d}/{e}/{b}.csv" for d, e, b in CLAIM_PAIRS]


def run_dir(detector, experiment, seed):
    return f"{RUNS}/{detector}/{experiment}/seed{seed}"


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
    return {"kd_config": repo_path(detector_setting(wildcards.detector)["kd_config"])}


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


def measured_model_config(detector):
    return f"{DATA}/model/{detector}.yaml"


def model_config(wildcards):
    """The detector's model configuration file: its configured file, or (`model.anchor_heights: measure`, a
    detector with anchors) the copy with anchor heights measured on the train split."""
    if wildcards.detector in MEASURED_DETECTORS:
        return measured_model_config(wildcards.detector)
    return repo_path(detector_setting(wildcards.detector)["model_config"])


def train_config(wildcards):
    return repo_path(detector_setting(wildcards.detector)["train_config"])


def family_runs(detector, family):
    """The ids of a family that the detector trains: those of the configured family; for a detector with a
    list, the listed ids of that family (in the grid) and the stages they need."""
    if runs_all(detector):
        return [e for e in RUNS_OF[detector] if family in EXPERIMENTS[e].families]
    out = []
    for exp_id in detector_setting(detector)["experiments"]:
        if family in GRID[exp_id].families:
            out += [e for e in needed_stages(exp_id) if e not in out]
    return out


def family_targets(family, name="test_metrics.json"):
    return [f"{run_dir(d, e, s)}/{name}" for d in DETECTORS for e in family_runs(d, family) for s in SEEDS]


def experiment_table():
    """Every run: (experiment record, detector, seed, folder), for the detectors that train the experiment."""
    return [{**e.record(), "detector": d, "seed": s, "dir": run_dir(d, e.id, s)}
            for e in EXPERIMENTS.values() for d in e.detectors for s in SEEDS]


def manifest():
    """results/experiments.json: every experiment (with the detectors that train it), the seeds, and each
    detector's listed experiments (its table's rows; null: every family)."""
    return {"runs_dir": RUNS, "detectors": DETECTORS, "seeds": SEEDS,
            "detector_experiments": {d: None if runs_all(d) else detector_experiments_listed(d) for d in DETECTORS},
            "experiments": [e.record() for e in EXPERIMENTS.values()]}


def all_runs(name):
    return [f"{r['dir']}/{name}" for r in experiment_table()]


PAPER_TABLES = ("table2_mstm_to_radar", "table3_teachers", "table4_kd", "tableS_kd_per_class",
                "tableS_lidar_sstm_knn", "tableS_lidar_sstm_random", "tableS_lidar_sstm_voxel")


def paper_tables():
    """Tables whose experiments the configured families provide, each as md/tex/csv and its _vs_paper: the
    families' tables are PointPillars' (when it runs every family); a detector with a list of experiments
    has its own table (DETECTOR_TABLES)."""
    families = config["experiments"]["families"] if FAMILIES_DETECTOR else []
    names = []
    if "mstm_to_radar" in families:
        names.append("table2_mstm_to_radar")
    if "teachers" in families:
        names.append("table3_teachers")
    if "kd" in families:
        names += ["table4_kd", "tableS_kd_per_class"]
    if "sstm" in families and "L" in config["experiments"]["sstm"]["modalities"]:
        names += [f"tableS_lidar_sstm_{s}" for s in config["thinout"]["strategies"]]
    names += list(DETECTOR_TABLES.values())
    return [f"{PAPER}/{n}{suffix}.{ext}" for n in names for suffix in ("", "_vs_paper")
            for ext in ("md", "tex", "csv", "html")]


# What the report lists each result as (its `labels`, sorted by the report): the paper's name and a few words,
# never the file name; a table's `_vs_paper` companion sorts right below it.
REPORT_TITLES = {
    "claims": "Claims of the paper: reproduction verdicts",
    "table2_mstm_to_radar": "Table 2: MSTM with a last radar-only step",
    "table3_teachers": "Table 3: the KD teachers",
    "table4_kd": "Table 4: KD students per teacher",
    "table5_dsvt_p": "Table 5: DSVT-P on radar",
    "tableS_kd_per_class": "Table S (supp.): KD students per class",
    "tableS_lidar_sstm_knn": "Table S (supp.): lidar-only SSTM, knn thin-out",
    "tableS_lidar_sstm_random": "Table S (supp.): lidar-only SSTM, random thin-out",
    "tableS_lidar_sstm_voxel": "Table S (supp.): lidar-only SSTM, voxel thin-out",
    "tableS_voxel_rcnn": "Table S (supp.): Voxel R-CNN on radar",
    "fig3_mstm_vs_sstm_differences": "Fig. 3's differences: MSTM - SSTM with 95 % CIs",
    "fig2_thinout_examples": "Fig. 2: thin-out examples",
    "fig3_mstm_vs_sstm": "Fig. 3: MSTM vs SSTM over the lidar fractions",
    "example_frame": "Example frame: lidar, radar and boxes in BEV",
    "qualitative_bev": "Qualitative: ground truth and radar-only detections",
    "metrics": "All test and val AP (metrics.csv)",
}


def report_labels(path):
    """The report's label of a result: its title; a `_vs_paper` companion's says so."""
    name = Path(path).stem
    base = name.removesuffix("_vs_paper")
    title = REPORT_TITLES.get(base, base)  # a table added later shows its name until it gets a title here
    return {"title": f"{title}, beside the paper" if name != base else title}


def table_caption(path):
    """The report caption (workflow/report/<table>.rst) of a table file and of its `_vs_paper` companion;
    one for the lidar-SSTM tables of every strategy."""
    name = Path(path).stem.removesuffix("_vs_paper")
    return "tableS_lidar_sstm" if name.startswith("tableS_lidar_sstm_") else name


def result_figures():
    families = config["experiments"]["families"] if FAMILIES_DETECTOR else []
    names = []
    if "sstm" in families and "mstm" in families:
        names.append("fig3_mstm_vs_sstm")
    if qualitative_experiments():
        names.append("qualitative_bev")
    return [f"{PAPER}/{n}.{ext}" for n in names for ext in ("png", "pdf")]


def qualitative_experiments():
    """R^SSTM and RL^MSTM_{1-1/D/<strategy>} -> R, when the configured families have them (PointPillars')."""
    strategy = config["report"]["qualitative_strategy"]
    if strategy not in config["thinout"]["strategies"]:
        strategy = config["thinout"]["strategies"][0]
    last = config["experiments"]["mstm_to_radar"]["denominator"]
    wanted = ["sstm-R", f"mstm-{dataset_id('RL', strategy, last)}-R"]
    return wanted if FAMILIES_DETECTOR and all(w in CONFIGURED for w in wanted) else []


def paper_figures():
    names = ("fig2_thinout_examples", "example_frame")
    return [f"{PAPER}/{name}.{ext}" for name in names for ext in ("png", "pdf")]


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


def claims_outputs():
    return [f"{PAPER}/claims.{ext}" for ext in ("csv", "md", "html")] + [f"{PAPER}/claims_parts.csv"]


# ---------------------------------------------------------------------------------------------------
# The study of record (lerojd.study.record): results/study.yaml holds the merged configuration of the run that
# built the study or one of its stage targets (rule study_record, an input of each); `lerojd verify` plans the
# rebuild with it. A run whose configuration differs says so first: the keys here, the outputs it re-makes as
# it starts (onstart, once the plan is known).
STUDY_RECORD = f"results/{study_record.RECORD}"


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
