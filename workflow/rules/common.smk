# Experiment grid, names in paths, wildcard constraints and input functions (all helpers live here).
import json
import re
import sys
from pathlib import Path

# Rules call `lerojd`: the one installed beside the Python that runs Snakemake (.venv/bin), even when
# the environment is not activated.
shell.prefix(f'export PATH="{Path(sys.executable).parent}:$PATH"; ')

# Paths of the repository itself (code and shipped configs), so that --directory elsewhere works.
REPO = Path(workflow.basedir)


def repo_path(path):
    """A config path relative to the working directory if it exists there, else to the repository."""
    path = Path(path)
    return str(path if path.is_absolute() or path.exists() else REPO / path)


def code(*paths):
    """Package files to declare as inputs (Snakemake does not see changes in imported code by itself)."""
    return [str(REPO / p) for p in paths]


def code_dirs(*folders):
    """Every module of the given package folders, as inputs."""
    return sorted(str(p) for folder in folders for p in (REPO / folder).glob("*.py"))


# The package code a training runs (its data readers, model, engine, and the evaluator that scores val and
# test): a change to it re-runs the trainings (Snakemake does not see imports by itself).
READER_CODE = code("lerojd/data/vod.py", "lerojd/data/calib.py", "lerojd/data/features.py",
                   "lerojd/data/indexsets.py", "lerojd/boxes.py")
EVAL_CODE = code_dirs("lerojd/evaluation", "lerojd/ops") + code("lerojd/predictions.py")
MODEL_CODE = code_dirs("lerojd/models") + code("lerojd/checkpoint.py")
TRAIN_CODE = READER_CODE + EVAL_CODE + MODEL_CODE + code(
    "lerojd/train.py",
    "lerojd/train_config.py",
    "lerojd/datasets.py",
    "lerojd/augment.py",
    "lerojd/schedule.py",
)


DATA = "results/data"
RUNS = "results/runs"
PAPER = "results/paper"
LOGS = "results/logs"
BENCH = "results/benchmarks"

STRATEGIES = ("random", "knn", "voxel")
DENOMINATORS = tuple(2**k for k in range(9))  # fractions 2^-k, k = 0..8, written by their denominator
MODALITIES = ("L", "RL", "R")
# A thinned file exists for every D >= 2 a chain passes through, whatever the config lists.
THIN_DENOMINATORS = tuple(d for d in DENOMINATORS if d > 1)


def one_of(values):
    return "|".join(re.escape(str(v)) for v in values)


# dataset ids: R, L-f1, RL-f1, L-<strategy>-f<D>, RL-<strategy>-f<D>
DATASET_PATTERN = rf"R|(?:L|RL)-f1|(?:L|RL)-(?:{one_of(STRATEGIES)})-f(?:{one_of(THIN_DENOMINATORS)})"


wildcard_constraints:
    strategy=one_of(STRATEGIES),
    den=one_of(THIN_DENOMINATORS),
    dataset=DATASET_PATTERN,
    seed=r"\d+",


def parse_dataset(dataset):
    """'RL-voxel-f4' -> ('RL', 'voxel', 4); 'L-f1' -> ('L', None, 1); 'R' -> ('R', None, 1)."""
    parts = dataset.split("-")
    if parts == ["R"]:
        return "R", None, 1
    if len(parts) == 2:
        return parts[0], None, 1
    return parts[0], parts[1], int(parts[2][1:])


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


def dataset_thin(wildcards):
    """The thinned index set a dataset reads (none for R and fraction 1)."""
    modality, strategy, den = parse_dataset(wildcards.dataset)
    return {"thin": thin_path(strategy, den)} if strategy else {}


def dataset_args(wildcards, input):
    modality, _, _ = parse_dataset(wildcards.dataset)
    thin = f"--thin {input.thin}" if "thin" in input.keys() else ""
    return f"--modality {modality} {thin}".strip()


def fig2_inputs(wildcards):
    f = config["figures"]
    return [thin_path(s, d) for s in config["thinout"]["strategies"] for d in f["thinout_denominators"] if d > 1]


def example_frame(wildcards, input):
    """The configured example frame, else the first frame of the test split (read when the job runs)."""
    return config["figures"]["frame"] or Path(input.test).read_text().split()[0]


def split_files():
    return {name: f"{DATA}/split/{name}.txt" for name in ("train", "val", "test")}


def run_dir(dataset, seed):
    return f"{RUNS}/sstm/{dataset}/seed{seed}"


def thinned_targets():
    t = config["thinout"]
    return [thin_path(s, d) for s in t["strategies"] for d in t["denominators"] if d > 1]


def sstm_targets():
    return [f"{run_dir(d, s)}/test_metrics.json" for d in config["sstm"] for s in config["seeds"]]


def paper_figures():
    names = ("fig2_thinout_examples", "example_frame")
    return [f"{PAPER}/{name}.{ext}" for name in names for ext in ("png", "pdf")]


def all_targets():
    return (
        [f"{DATA}/base/indices.npz"]
        + thinned_targets()
        + paper_figures()
        + sstm_targets()
    )


def check_config():
    """Cross-key checks the schema cannot express, each naming the config key."""
    if config["data"]["source"] == "vod" and not config["data"]["vod_root"]:
        raise ValueError("config data.vod_root: required when data.source is 'vod'")
    if config["split"]["method"] == "ranges" and not config["split"]["ranges"]:
        raise ValueError("config split.ranges: required when split.method is 'ranges'")


check_config()
