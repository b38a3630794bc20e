"""The study's experiment grid (paper Sec. 4; ids in README "Experiment ids"), torch-free: the workflow plans
with it and `lerojd.study.notation.experiment_chain` reads its ids back.

An experiment is a chain of training stages, each on one dataset, each but the first initialised from the
previous stage's weights. Its id is `<method>-<first stage's dataset or the chain's last same-modality
dataset>` plus `-<dataset>` for each step onto another modality, e.g.

    sstm-R                    R^SSTM                       one stage on radar
    sstm-RL-knn-f4            RL^SSTM_{1/4/knn}            one stage on radar + 1/4 knn lidar
    mstm-L-voxel-f8           L^MSTM_{1-1/8/vox}           L-f1 -> L-voxel-f2 -> L-voxel-f4 -> L-voxel-f8
    mstm-RL-voxel-f16-R       RL^MSTM_{1-1/16/vox} -> R    RL-f1 -> ... -> RL-voxel-f16 -> R
    mstm-L-voxel-f8-RL-f16-R  L^MSTM_{1-1/16/vox} -> R     L-f1 -> ... -> L-voxel-f8 -> RL-voxel-f16 -> R
    kd-RL-voxel-f4-feature    RL^SSTM_{1/4/vox} -> R^feat  a radar student of teacher sstm-RL-voxel-f4

Stage k of a chain is the experiment of the chain's first k stages, so shared prefixes (L-f1 is SSTM, MSTM
stage 1 and a teacher) are one target, trained once: the first stage of every chain is `sstm-*-f1`.
"""

from __future__ import annotations

from dataclasses import dataclass

from lerojd.kd.terms import VARIANTS as KD_VARIANTS
from lerojd.study.notation import dataset_id, parse_dataset

# The experiment families, in the order the grid adds them (the schema's enum of experiments.families,
# which tests/study/test_grid.py holds equal to this).
FAMILIES = ("sstm", "mstm", "mstm_to_radar", "teachers", "kd")


@dataclass(frozen=True)
class Experiment:
    """One training target: the datasets of its chain, its method and the experiment it starts from."""

    id: str
    chain: tuple[str, ...]  # dataset ids of every stage, first to last
    method: str  # "sstm", "mstm" or a KD variant (lerojd.kd.terms.VARIANTS)
    init: str | None = None  # experiment id of the previous stage (a KD student's teacher); None: a first stage
    families: tuple[str, ...] = ()  # the families that list it (a shared stage is in several)

    @property
    def dataset(self) -> str:
        return self.chain[-1]

    @property
    def stage(self) -> str:
        return "first" if self.init is None else "refine"

    @property
    def teacher(self) -> str | None:
        """A KD student's teacher (experiment id), else None."""
        return self.init if self.method in KD_VARIANTS else None

    def record(self, detectors: list[str]) -> dict:
        """The experiment's entry of results/experiments.json, with the detectors that train it."""
        modality, _, den = parse_dataset(self.dataset)
        strategies = {parse_dataset(d).strategy for d in self.chain} - {None}
        return {"id": self.id, "method": self.method, "chain": list(self.chain), "init": self.init,
                "families": list(self.families), "detectors": detectors, "stage": len(self.chain),
                "modality": modality,
                "strategy": next(iter(strategies)) if strategies else None,
                "fraction": den if modality != "R" else None}


def chain_denominators(last: int) -> list[int]:
    """1, 2, 4, ..., last: the fractions an MSTM chain passes through."""
    return [2**k for k in range(last.bit_length()) if 2**k <= last]


def kd_teacher_datasets(templates: list[str], strategies: list[str]) -> list[str]:
    """Teacher datasets, {strategy} expanded; fraction-1 ones are strategy-independent, so listed once."""
    out = []
    for template in templates:
        for strategy in strategies if "{strategy}" in template else [None]:
            dataset = template.replace("{strategy}", strategy or "")
            if dataset not in out:
                out.append(dataset)
    return out


class _Grid:
    """The experiments as they are added: one entry per id, the families that add it in order."""

    def __init__(self):
        self.experiments: dict[str, Experiment] = {}
        self.families: dict[str, list[str]] = {}

    def add(self, exp: Experiment, family: str) -> Experiment:
        exp = self.experiments.setdefault(exp.id, exp)
        if family not in self.families.setdefault(exp.id, []):
            self.families[exp.id].append(family)
        return exp

    def sstm(self, dataset: str, family: str) -> Experiment:
        return self.add(Experiment(f"sstm-{dataset}", (dataset,), "sstm"), family)

    def mstm_chain(self, modality: str, strategy: str, last: int, family: str) -> Experiment:
        """The chain's stages 1 .. last (each added); returns the last stage."""
        exp = self.sstm(dataset_id(modality, strategy, 1), family)
        for den in chain_denominators(last)[1:]:
            dataset = dataset_id(modality, strategy, den)
            exp = self.add(Experiment(f"mstm-{dataset}", exp.chain + (dataset,), "mstm", init=exp.id), family)
        return exp

    def step(self, exp: Experiment, dataset: str, family: str) -> Experiment:
        """The chain of `exp` plus one stage on another modality's `dataset` (RL-<s>-f<D> or R)."""
        modality, _, den = parse_dataset(dataset)
        suffix = "R" if modality == "R" else f"{modality}-f{den}"
        return self.add(Experiment(f"{exp.id}-{suffix}", exp.chain + (dataset,), "mstm", init=exp.id), family)

    def frozen(self) -> dict[str, Experiment]:
        return {i: Experiment(e.id, e.chain, e.method, e.init, tuple(self.families[i]))
                for i, e in self.experiments.items()}


def build_experiments(cfg: dict, families: list[str] | tuple[str, ...] | None = None) -> dict[str, Experiment]:
    """{id: Experiment} of the families (default: the config's experiments.families), shared stages once and
    in the order the families add them; each experiment lists the families that add it."""
    grid = _Grid()
    families = cfg["experiments"]["families"] if families is None else families
    experiments = cfg["experiments"]
    strategies = cfg["thinout"]["strategies"]
    dens = sorted(cfg["thinout"]["denominators"])
    if "sstm" in families:
        grid.sstm("R", "sstm")
        for modality in experiments["sstm"]["modalities"]:
            for strategy in strategies:
                for den in dens:
                    grid.sstm(dataset_id(modality, strategy, den), "sstm")
    if "mstm" in families:
        for modality in experiments["mstm"]["modalities"]:
            for strategy in strategies:
                grid.mstm_chain(modality, strategy, max(dens), "mstm")
    if "mstm_to_radar" in families:
        last = experiments["mstm_to_radar"]["denominator"]
        grid.sstm("R", "mstm_to_radar")  # the baseline of Table 2
        for modality in experiments["mstm_to_radar"]["modalities"]:
            for strategy in strategies:
                if modality == "RL":
                    exp = grid.mstm_chain("RL", strategy, last, "mstm_to_radar")
                else:  # L_1 ... L_1/(D/2), then RL_1/D
                    exp = grid.mstm_chain("L", strategy, last // 2, "mstm_to_radar")
                    exp = grid.step(exp, dataset_id("RL", strategy, last), "mstm_to_radar")
                grid.step(exp, "R", "mstm_to_radar")
    if "teachers" in families:
        for template in experiments["teachers"]["datasets"]:
            for strategy in strategies if "{strategy}" in template else [None]:
                grid.sstm(template.replace("{strategy}", strategy or ""), "teachers")
    if "kd" in families:
        kd = experiments["kd"]
        for dataset in kd_teacher_datasets(kd["teachers"], strategies):
            teacher = grid.sstm(dataset, "kd")  # trained once, shared with Table 3
            for variant in kd["variants"]:
                grid.add(Experiment(f"kd-{dataset}-{variant}", teacher.chain + ("R",), variant, init=teacher.id),
                         "kd")
    return grid.frozen()


def needed_stages(grid: dict[str, Experiment], exp_id: str) -> list[str]:
    """The ids of `exp_id` and the stages it needs, first to last (a chain's earlier stages, a student's teacher)."""
    init = grid[exp_id].init
    return (needed_stages(grid, init) if init is not None else []) + [exp_id]
