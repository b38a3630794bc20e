"""The study a configuration asks for, torch-free: which experiments each detector trains, with which files,
which comparisons get bootstrap CIs, which tables and figures the families provide. The workflow builds one
`StudyPlan` while it plans (workflow/rules/common.smk) and reads every target from it.

Detectors are a path dimension (results/runs/<detector>/...). Each has its model, training and KD configs
and runs either every experiment of experiments.families ("all") or a list of experiment ids plus the
stages they need (earlier stages of a chain, a KD student's teacher): `per_detector` in the config.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import yaml

from lerojd.io import safe_load_yaml
from lerojd.study import claims as study_claims
from lerojd.study.grid import FAMILIES, Experiment, build_experiments, needed_stages
from lerojd.study.layout import RUNS, run_dir
from lerojd.study.notation import dataset_id

# The shared config key a detector's file setting falls back to when its per_detector entry gives none.
SHARED_FILE_KEYS = {"model_config": "model.config", "train_config": "training.config",
                    "kd_config": "experiments.kd.config"}
# The detector of the families' tables and figures (Tables 2-4, Fig. 3, the qualitative figure), when it
# runs every family.
FAMILIES_DETECTOR = "pointpillars"


@dataclass(frozen=True)
class DetectorSetting:
    """A detector's `per_detector` entry with the shared configs filled in where it gives none (null)."""

    model_config: str
    train_config: str
    kd_config: str
    experiments: str | tuple[str, ...]  # "all", or the listed experiment ids
    explicit: frozenset[str]  # the file settings its own entry gives

    def key(self, detector: str, name: str) -> str:
        """The config key a file setting comes from: the detector's per_detector entry's, or the shared one."""
        return f"per_detector.{detector}.{name}" if name in self.explicit else SHARED_FILE_KEYS[name]

    @property
    def runs_all(self) -> bool:
        return self.experiments == "all"


def detector_setting(config: dict, detector: str) -> DetectorSetting:
    entry = config["per_detector"].get(detector) or {}
    listed = entry.get("experiments", "all")
    return DetectorSetting(
        model_config=entry.get("model_config") or config["model"]["config"],
        train_config=entry.get("train_config") or config["training"]["config"],
        kd_config=entry.get("kd_config") or config["experiments"]["kd"]["config"],
        experiments=listed if listed == "all" else tuple(listed),
        explicit=frozenset(k for k in SHARED_FILE_KEYS if entry.get(k)))


def model_config_detector(path: str) -> tuple[str, bool]:
    """(the `detector` a model YAML names, whether it has anchors): lerojd.models.registry reads PointPillars
    where it names none."""
    try:
        doc = safe_load_yaml(Path(path).read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ValueError(f"cannot read the model config {path}: {err}") from None
    return str((doc or {}).get("detector", "pointpillars")), bool(((doc or {}).get("base") or {}).get("anchors"))


def listed_experiments(config: dict, grid: dict[str, Experiment], configured: dict[str, Experiment],
                       detector: str) -> list[str]:
    """The ids a detector runs, in order: every configured experiment, or the listed ids and the stages they
    need (each once, a chain's earlier stages and a student's teacher before it)."""
    listed = detector_setting(config, detector).experiments
    if listed == "all":
        return list(configured)
    out = []
    for exp_id in listed:
        if exp_id not in grid:
            close = difflib.get_close_matches(exp_id, grid, n=3)
            raise ValueError(
                f"config per_detector.{detector}.experiments: {exp_id!r} is not an experiment id of the study's grid "
                f"(README, 'Experiment ids'; the grid follows thinout.* and experiments.*)"
                + (f"; did you mean {', '.join(close)}?" if close else ""))
        out += [e for e in needed_stages(grid, exp_id) if e not in out]
    return out


class StudyPlan:
    """Every experiment, per detector, of a validated configuration (lerojd.study.validate), and the study's
    derived targets. `resolve` turns a config path into the file to read (the workflow's repo_path);
    `detector_tables` maps a detector to the paper table of its rows (lerojd.report.paper.detector_tables)."""

    def __init__(self, config: dict, resolve: Callable[[str], str], detector_tables: dict[str, str]):
        self.config = config
        self.detectors: list[str] = list(config["detectors"])
        self.seeds: list[int] = list(config["seeds"])
        self.configured = build_experiments(config)  # the families of experiments.families
        # every experiment the grid's settings can name (all families), where a detector's listed ids resolve
        self.grid = build_experiments(config, FAMILIES)
        self.settings = {d: detector_setting(config, d) for d in self.detectors}
        self.runs_of = {d: listed_experiments(config, self.grid, self.configured, d) for d in self.detectors}
        self.experiments = {e: self.configured.get(e) or self.grid[e] for ids in self.runs_of.values() for e in ids}
        self.measured_detectors = [  # anchor heights measured on the train split: detectors with anchors
            d for d in self.detectors if config["model"]["anchor_heights"] == "measure"
            and model_config_detector(resolve(self.settings[d].model_config))[1]]
        self.detector_tables = {d: name for d, name in detector_tables.items()
                                if d in self.detectors and not self.settings[d].runs_all}
        self.families_detector = (FAMILIES_DETECTOR if FAMILIES_DETECTOR in self.detectors
                                  and self.settings[FAMILIES_DETECTOR].runs_all else None)
        self.comparisons = {d: self._comparisons(d) for d in self.detectors}

    def detectors_of(self, exp_id: str) -> list[str]:
        return [d for d in self.detectors if exp_id in self.runs_of[d]]

    def listed(self, detector: str) -> list[str]:
        """The ids the detector's entry lists (its table's rows), or every experiment it runs."""
        setting = self.settings[detector]
        return self.runs_of[detector] if setting.runs_all else list(setting.experiments)

    def _comparisons(self, detector: str) -> dict[str, tuple[str, str]]:
        """{experiment: (comparison, baseline)} of the differences the detector's tables report with bootstrap
        CIs. A detector of every family: table2, every MSTM chain ending on radar against R^SSTM; fig3, every
        MSTM stage below fraction 1 against the SSTM on the same data. A detector with a list: its table's
        rows against R^SSTM."""
        ids = self.runs_of[detector]
        if "sstm-R" in ids and detector in self.detector_tables:
            return {e: (self.detector_tables[detector], "sstm-R") for e in self.listed(detector) if e != "sstm-R"}
        out = {}
        if not self.settings[detector].runs_all:
            return out
        for exp_id in ids:
            exp = self.experiments[exp_id]
            if exp.method != "mstm":
                continue
            if "mstm_to_radar" in exp.families and exp.dataset == "R" and "sstm-R" in ids:
                out[exp.id] = ("table2", "sstm-R")
            elif "mstm" in exp.families and exp.dataset != "R" and f"sstm-{exp.dataset}" in ids:
                out[exp.id] = ("fig3", f"sstm-{exp.dataset}")
        return out

    def claim_pairs(self, claims: list[study_claims.Claim]) -> list[tuple[str, str, str]]:
        """(detector, experiment, baseline) of the claims' parts the study runs whose CI no table comparison
        already bootstraps (rule claim_bootstrap)."""
        runs = {d: set(self.runs_of[d]) for d in self.detectors}
        return [(d, e, b) for d, e, b in study_claims.needed_pairs(claims, runs)
                if self.comparisons[d].get(e, (None, None))[1] != b]

    def family_runs(self, detector: str, family: str) -> list[str]:
        """The ids of a family that the detector trains: those of the configured family; for a detector with
        a list, the listed ids of that family (in the grid) and the stages they need."""
        if self.settings[detector].runs_all:
            return [e for e in self.runs_of[detector] if family in self.experiments[e].families]
        out = []
        for exp_id in self.settings[detector].experiments:
            if family in self.grid[exp_id].families:
                out += [e for e in needed_stages(self.grid, exp_id) if e not in out]
        return out

    def run_table(self) -> list[dict]:
        """Every run: its experiment's record, detector, seed and folder, for the detectors that train it."""
        return [{**self.record(e), "detector": d, "seed": s, "dir": run_dir(d, e.id, s)}
                for e in self.experiments.values() for d in self.detectors_of(e.id) for s in self.seeds]

    def record(self, exp: Experiment) -> dict:
        return exp.record(self.detectors_of(exp.id))

    def manifest(self) -> dict:
        """results/experiments.json: every experiment (with the detectors that train it), the seeds, and each
        detector's listed experiments (its table's rows; null: every family)."""
        return {"runs_dir": RUNS, "detectors": self.detectors, "seeds": self.seeds,
                "detector_experiments": {d: None if self.settings[d].runs_all else self.listed(d)
                                         for d in self.detectors},
                "experiments": [self.record(e) for e in self.experiments.values()]}

    def _families_of_tables(self) -> list[str]:
        return self.config["experiments"]["families"] if self.families_detector else []

    def paper_table_names(self) -> list[str]:
        """The tables the configured families provide (PointPillars', when it runs every family), then each
        listing detector's own table."""
        families, names = self._families_of_tables(), []
        if "mstm_to_radar" in families:
            names.append("table2_mstm_to_radar")
        if "teachers" in families:
            names.append("table3_teachers")
        if "kd" in families:
            names += ["table4_kd", "tableS_kd_per_class"]
        if "sstm" in families and "L" in self.config["experiments"]["sstm"]["modalities"]:
            names += [f"tableS_lidar_sstm_{s}" for s in self.config["thinout"]["strategies"]]
        return names + list(self.detector_tables.values())

    def qualitative_experiments(self) -> list[str]:
        """R^SSTM and RL^MSTM_{1-1/D/<strategy>} -> R, when the configured families have them (PointPillars')."""
        strategy = self.config["report"]["qualitative_strategy"]
        if strategy not in self.config["thinout"]["strategies"]:
            strategy = self.config["thinout"]["strategies"][0]
        last = self.config["experiments"]["mstm_to_radar"]["denominator"]
        wanted = ["sstm-R", f"mstm-{dataset_id('RL', strategy, last)}-R"]
        return wanted if self.families_detector and all(w in self.configured for w in wanted) else []

    def result_figure_names(self) -> list[str]:
        families, names = self._families_of_tables(), []
        if "sstm" in families and "mstm" in families:
            names.append("fig3_mstm_vs_sstm")
        if self.qualitative_experiments():
            names.append("qualitative_bev")
        return names
