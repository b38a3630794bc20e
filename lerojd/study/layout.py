"""Where the study's outputs live, relative to the working directory (results/README.md lists them): the
folders of the results tree and the paths of its runs, thinned sets, tables, figures and claims, for the
workflow. (The aggregate CSVs and the manifest are still named in workflow/rules/report.smk.)"""

from __future__ import annotations

from lerojd.study.record import RECORD

DATA = "results/data"
RUNS = "results/runs"
PAPER = "results/paper"
LOGS = "results/logs"
BENCH = "results/benchmarks"
STUDY_RECORD = f"results/{RECORD}"


def thin_path(strategy: str, den: int | str, name: str = "indices.npz") -> str:
    """A thinned index set (or its manifest) of a strategy at lidar fraction 1/den."""
    return f"{DATA}/thin/{strategy}/f{den}/{name}"


def run_dir(detector: str, experiment: str, seed: int | str) -> str:
    return f"{RUNS}/{detector}/{experiment}/seed{seed}"


def code_digest(name: str) -> str:
    """The digest file of the code a per-run command runs (rule code_digest)."""
    return f"results/code/{name}.sha256"


def claim_bootstrap_csv(detector: str, experiment: str, baseline: str) -> str:
    return f"results/bootstrap/claims/{detector}/{experiment}/{baseline}.csv"


def measured_model_config(detector: str) -> str:
    """A detector's model config with anchor heights measured on the train split (rule anchor_heights)."""
    return f"{DATA}/model/{detector}.yaml"


def paper_table_files(names: list[str]) -> list[str]:
    """Each table as md/tex/csv/html, and its `_vs_paper` companion."""
    return [f"{PAPER}/{n}{suffix}.{ext}" for n in names for suffix in ("", "_vs_paper")
            for ext in ("md", "tex", "csv", "html")]


def figure_files(names: list[str] | tuple[str, ...]) -> list[str]:
    return [f"{PAPER}/{n}.{ext}" for n in names for ext in ("png", "pdf")]


def claims_outputs() -> list[str]:
    return [f"{PAPER}/claims.{ext}" for ext in ("csv", "md", "html")] + [f"{PAPER}/claims_parts.csv"]
