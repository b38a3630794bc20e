"""Every key of the workflow's config schema takes effect: changed from the quick study's value to another valid
one, it changes the command some planned job runs (and Snakemake tracks the change: that job's params or
inputs differ too, so a finished study re-runs it), or it is one of the keys that select which jobs run, and
the set of jobs changes. A key of the schema without a case here fails the suite.

Planned in one process (tests/support/planning.py) on top of config/quick.yaml, as `--config` values."""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml

from tests.support.planning import plans
from tests.support.workflow_helpers import REPO, vod_like_root

SCHEMA = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())
# The record holds the whole configuration by design (lerojd.study.record): it re-runs on any key, so it shows
# nothing about the rules that should use one.
RECORD_JOB = "results/study.yaml"


def schema_leaves(node: dict, prefix: str = "") -> list[str]:
    """Dotted keys of the schema's leaves (a nullable object, e.g. split.ranges, is one value)."""
    if node.get("type") == "object" and node.get("properties"):
        return [leaf for key, sub in node["properties"].items() for leaf in schema_leaves(sub, f"{prefix}{key}.")]
    return [prefix.rstrip(".")]


@dataclass(frozen=True)
class Case:
    """A key, the `--config` values that change it (on top of `base`), and the kind of effect expected:
    "command" (a job planned either way runs another command) or "jobs" (other jobs are planned)."""

    key: str
    change: dict
    effect: str = "command"
    base: dict = field(default_factory=dict)
    why: str = ""  # for a "jobs" key: what it selects


def nested(key: str, value) -> dict:
    out = value
    for part in reversed(key.split(".")):
        out = {part: out}
    return out


def merge(a: dict, b: dict) -> dict:
    out = dict(a)
    for k, v in b.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, str]:
    """Other valid files for the keys that name one: copies elsewhere, two VoD-like roots, a plugin."""
    folder = tmp_path_factory.mktemp("files")
    out = {"root": str(vod_like_root(folder / "vod_a")), "root_b": str(vod_like_root(folder / "vod_b"))}
    for name, path in {"pp": "config/models/pointpillars.yaml", "dsvt": "config/models/dsvt_p.yaml",
                       "vrcnn": "config/models/voxel_rcnn.yaml", "train": "config/train/quick.yaml",
                       "kd": "config/kd/quick.yaml"}.items():
        out[name] = str(shutil.copy(REPO / path, folder / f"{name}_{Path(path).name}"))
    (folder / "alternate.py").write_text("import numpy as np\nfrom lerojd.data.thinout import register\n\n\n"
                                         "@register('alternate')\ndef halve_alternate(h):\n"
                                         "    return np.arange(1, len(h.lidar), 2)\n")
    out["plugin"] = str(folder / "alternate.py")
    return out


WITH_KNN = {"thinout": {"strategies": ["voxel", "knn"]}}
WITH_OTHERS = {"detectors": ["pointpillars", "dsvt_p", "voxel_rcnn"],
               "per_detector": {d: {"experiments": ["sstm-R", "kd-RL-voxel-f4-feature"]}
                                for d in ("dsvt_p", "voxel_rcnn")}}
RANGES = {"train": [[40, 159]], "val": [[0, 39]]}


def cases(f: dict[str, str]) -> list[Case]:
    c = [
        Case("vod_root", {"vod_root": f["root"]}, "jobs", why="link_vod instead of synth makes results/data/vod"),
        Case("data.source", {"data": {"source": "vod", "vod_root": f["root"]}}, "jobs", why="link_vod or synth"),
        Case("data.vod_root", {"data": {"vod_root": f["root_b"]}}, base={"data": {"source": "vod",
                                                                              "vod_root": f["root"]}}),
        Case("data.synth.frames", nested("data.synth.frames", 161)),
        Case("data.synth.seed", nested("data.synth.seed", 1)),
        Case("split.method", {"split": {"method": "ranges", "ranges": RANGES}}),
        Case("split.val_fraction", nested("split.val_fraction", 0.3)),
        Case("split.seed", nested("split.seed", 1)),
        Case("split.max_step", nested("split.max_step", 4.0)),
        Case("split.ranges", {"split": {"ranges": {**RANGES, "val": [[0, 29]]}}},
             base={"split": {"method": "ranges", "ranges": RANGES}}),
        Case("dedup.crop", nested("dedup.crop", [0.0, -20.0, 40.0, 20.0])),
        Case("dedup.crop_frame", nested("dedup.crop_frame", "lidar")),
        Case("thinout.strategies", nested("thinout.strategies", ["voxel", "random"])),
        Case("thinout.plugins", nested("thinout.plugins", [f["plugin"]])),
        Case("thinout.denominators", nested("thinout.denominators", [1, 2, 4, 8]), "jobs",
             why="the thinned sets and the MSTM chains' stages"),
        Case("thinout.seed", nested("thinout.seed", 1)),
        Case("thinout.voxel_size", nested("thinout.voxel_size", 0.5)),
        Case("thinout.knn_radar_scans", nested("thinout.knn_radar_scans", 1), base=WITH_KNN),
        Case("thinout.knn_empty_radar", nested("thinout.knn_empty_radar", "error"), base=WITH_KNN),
        Case("figures.frame", nested("figures.frame", "00050")),
        Case("figures.thinout_denominators", nested("figures.thinout_denominators", [1, 4])),
        Case("model.config", nested("model.config", f["pp"])),
        Case("model.scale", nested("model.scale", "paper")),
        Case("model.anchor_heights", nested("model.anchor_heights", "measure")),
        Case("training.config", nested("training.config", f["train"])),
        Case("seeds", {"seeds": [0, 1]}, "jobs", why="a run folder per seed"),
        Case("detectors", {"detectors": ["pointpillars", "dsvt_p"], "per_detector": {"dsvt_p": {"experiments": [
            "sstm-R"]}}}, "jobs", why="a run folder per detector"),
        Case("experiments.families", nested("experiments.families", ["sstm", "mstm"]), "jobs",
             why="the experiments of the study"),
        Case("experiments.sstm.modalities", nested("experiments.sstm.modalities", ["L"]), "jobs",
             why="the SSTM trainings"),
        Case("experiments.mstm.modalities", nested("experiments.mstm.modalities", ["L"]), "jobs",
             why="the MSTM chains"),
        Case("experiments.mstm.continue_schedule", nested("experiments.mstm.continue_schedule", True)),
        Case("experiments.mstm_to_radar.modalities", nested("experiments.mstm_to_radar.modalities", ["RL"]), "jobs",
             why="Table 2's chains"),
        Case("experiments.mstm_to_radar.denominator", nested("experiments.mstm_to_radar.denominator", 2), "jobs",
             why="Table 2's chains"),
        Case("experiments.teachers.datasets", nested("experiments.teachers.datasets", ["L-f1", "RL-f1"])),
        Case("experiments.kd.teachers", nested("experiments.kd.teachers", ["RL-f1"]), "jobs", why="KD students"),
        Case("experiments.kd.variants", nested("experiments.kd.variants", ["init"]), "jobs", why="KD students"),
        Case("experiments.kd.config", nested("experiments.kd.config", f["kd"])),
        Case("report.bootstrap_resamples", nested("report.bootstrap_resamples", 50)),
        Case("report.bootstrap_seed", nested("report.bootstrap_seed", 1)),
        Case("report.qualitative_frames", nested("report.qualitative_frames", ["00050", "00060"])),
        Case("report.qualitative_strategy", nested("report.qualitative_strategy", "knn"), base=WITH_KNN),
        Case("evaluation.recall_points", nested("evaluation.recall_points", 40)),
        Case("evaluation.regions", nested("evaluation.regions", {"entire": {}, "sr": {"z": [0.0, 25.0]},
                                                                 "mr": {"z": [25.0, 50.0]}})),
    ]
    for detector, model in (("pointpillars", f["pp"]), ("dsvt_p", f["dsvt"]), ("voxel_rcnn", f["vrcnn"])):
        base = {} if detector == "pointpillars" else WITH_OTHERS
        key = f"per_detector.{detector}"
        c += [Case(f"{key}.model_config", nested(f"{key}.model_config", model), base=base),
              Case(f"{key}.train_config", nested(f"{key}.train_config", f["train"]), base=base),
              Case(f"{key}.kd_config", nested(f"{key}.kd_config", f["kd"]), base=base),
              Case(f"{key}.experiments", nested(f"{key}.experiments", ["sstm-R"]), "jobs", base=base,
                   why="the detector's trainings")]
    return c


def test_every_key_with_a_command_effect_names_its_consumers():
    keys = cases({k: "x" for k in ("root", "root_b", "pp", "dsvt", "vrcnn", "train", "kd", "plugin")})
    assert sorted(c.key for c in keys if c.effect == "command") == sorted(CONSUMERS)


def test_every_schema_key_has_a_case():
    keys = [case.key for case in cases({k: "x" for k in ("root", "root_b", "pp", "dsvt", "vrcnn", "train", "kd",
                                                             "plugin")})]
    assert len(keys) == len(set(keys))
    assert sorted(keys) == sorted(schema_leaves(SCHEMA)), "a key of the schema without a test of its effect"


@pytest.fixture(scope="module")
def planned(files, tmp_path_factory):
    """(case, plan with the base, plan with the change) of every case, planned in one process."""
    chosen = cases(files)
    runs = []
    for case in chosen:
        runs += [case.base, merge(case.base, case.change)]
    out = plans(tmp_path_factory.mktemp("plans"), REPO / "config/quick.yaml", runs)
    return {case.key: (case, out[2 * i], out[2 * i + 1]) for i, case in enumerate(chosen)}


# The rules whose planned command each key changes: every rule that consumes it (a key dropped from one of
# several consumers is caught, not only a key no rule forwards). A new consumer is a decision: add it here.
CONSUMERS = {
    "data.vod_root": {"link_vod"},
    "data.synth.frames": {"synth"},
    "data.synth.seed": {"synth"},
    "split.method": {"split"},
    "split.val_fraction": {"split"},
    "split.seed": {"split"},
    "split.max_step": {"split"},
    "split.ranges": {"split"},
    "dedup.crop": {"dedup"},
    "dedup.crop_frame": {"dedup"},
    "thinout.strategies": {"bootstrap_table", "claims", "experiment_manifest", "fig_thinout"},
    "thinout.plugins": {"fig_thinout", "thin"},
    "thinout.seed": {"thin"},
    "thinout.voxel_size": {"thin"},
    "thinout.knn_radar_scans": {"thin"},
    "thinout.knn_empty_radar": {"thin"},
    "figures.frame": {"fig_frame", "fig_thinout"},
    "figures.thinout_denominators": {"fig_thinout"},
    "model.config": {"train"},
    "model.scale": {"train"},
    "model.anchor_heights": {"train"},
    "training.config": {"train"},
    "per_detector.pointpillars.model_config": {"train"},
    "per_detector.pointpillars.train_config": {"train"},
    "per_detector.pointpillars.kd_config": {"train"},
    "per_detector.dsvt_p.model_config": {"train"},
    "per_detector.dsvt_p.train_config": {"train"},
    "per_detector.dsvt_p.kd_config": {"train"},
    "per_detector.voxel_rcnn.model_config": {"train"},
    "per_detector.voxel_rcnn.train_config": {"train"},
    "per_detector.voxel_rcnn.kd_config": {"train"},
    "experiments.mstm.continue_schedule": {"train"},
    "experiments.teachers.datasets": {"experiment_manifest"},
    "experiments.kd.config": {"train"},
    "report.bootstrap_resamples": {"bootstrap", "claim_bootstrap"},
    "report.bootstrap_seed": {"bootstrap", "claim_bootstrap"},
    "report.qualitative_frames": {"fig_qualitative"},
    "report.qualitative_strategy": {"fig_qualitative"},
    "evaluation.recall_points": {"bootstrap", "claim_bootstrap", "evaluate", "train"},
    "evaluation.regions": {"evaluation_regions"},
}


def changed_commands(before: dict, after: dict) -> list[str]:
    return [job for job in before.keys() & after.keys() - {RECORD_JOB} if before[job]["shell"] != after[job]["shell"]]


@pytest.mark.parametrize("key", schema_leaves(SCHEMA))
def test_the_key_takes_effect_and_snakemake_tracks_it(planned, key):
    case, before, after = planned[key]
    assert isinstance(before, dict), f"{key}: the base configuration was refused: {before}"
    assert isinstance(after, dict), f"{key}: the changed configuration was refused: {after}"
    commands = changed_commands(before, after)
    jobs = set(before) ^ set(after)
    if case.effect == "command":
        assert commands, f"{key}: no planned job runs another command"
        rules = {before[job]["rule"] for job in commands}
        assert rules == CONSUMERS[key], f"{key}: commands of {sorted(rules)} change, not of {sorted(CONSUMERS[key])}"
    else:
        assert jobs, f"{key}: selects {case.why}, but the same jobs are planned"
    for job in commands:  # a changed command Snakemake does not see would not re-run a finished job
        b, a = before[job], after[job]
        assert b["params"] != a["params"] or b["input"] != a["input"], (
            f"{key}: {job}: its command changed, but neither its params nor its inputs: Snakemake would not "
            f"re-run it:\n{b['shell']}\n{a['shell']}")
