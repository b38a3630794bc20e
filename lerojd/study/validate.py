"""The checks of a study configuration that its schema cannot express, torch-free, each naming the config key:
the workflow runs `validate` once while it plans, before any job (workflow/rules/common.smk), so a bad value
stops the planning with the message a job would print hours later, and no job deletes anything first.

The schema (workflow/schemas/config.schema.yaml) has checked types, enums and unknown keys before.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

from lerojd.data import thinout
from lerojd.data.vod import check_layout
from lerojd.errors import ConfigError, DataError, LerojdError
from lerojd.kd.config import load_kd_config
from lerojd.kd.terms import VARIANTS, offered_variants, unsupported_terms
from lerojd.models.registry import load_model_config
from lerojd.study.plan import StudyPlan, detector_setting, model_config_detector
from lerojd.training.config import load_train_config


def validate(config: dict, resolve: Callable[[str], str]) -> None:
    """Every check below that needs no plan, in order: sources and split, fractions, detectors' files, the
    contents of every train, KD and model config file. ValueError (or ConfigError) naming the key."""
    check_sources(config)
    check_fractions(config)
    check_detectors(config, resolve)
    check_config_files(config, resolve)


def registered_strategies(config: dict, resolve: Callable[[str], str]) -> tuple[str, ...]:
    """The registered thin-out strategies once `thinout.plugins` are loaded; every configured strategy must be
    one (the schema checks the name's form only: the registry in lerojd.data.thinout is the list)."""
    for plugin in config["thinout"]["plugins"]:
        if not Path(resolve(plugin)).is_file():
            raise ValueError(f"config thinout.plugins: {plugin!r} is not a file (a Python file of strategies)")
        thinout.load_plugin(resolve(plugin))
    for name in config["thinout"]["strategies"]:
        if name not in thinout.REGISTRY:
            raise ValueError(
                f"config thinout.strategies: {name!r} is not a registered thin-out strategy (registered: "
                f"{', '.join(thinout.STRATEGIES)}); register one with @lerojd.data.thinout.register in "
                "lerojd/data/thinout.py or in a Python file listed in thinout.plugins"
            )
    return tuple(thinout.STRATEGIES)


def check_sources(config: dict) -> None:
    """The data source and its root, the split's ranges."""
    data = config["data"]
    if data["source"] == "vod" and not data["vod_root"]:
        raise ValueError("config data.vod_root: required when data.source is 'vod' "
                         "(on the command line: --config vod_root=/path/to/view_of_delft_PUBLIC)")
    if data["source"] == "vod":
        # at planning, before any job: a job of link_vod would first delete the results tree's data folder
        try:
            check_layout(data["vod_root"])
        except DataError as err:
            key = "vod_root" if config.get("vod_root") else "data.vod_root"
            raise ValueError(f"config {key}: {err}") from None
    if data["source"] == "synth" and data["vod_root"]:
        raise ValueError("config data.vod_root: set, but data.source is 'synth' (the workflow would generate the "
                         "mini-VoD and not read the root); set data.source: vod, or name the root with the "
                         "top-level vod_root, which does both")
    if config["split"]["method"] == "ranges" and not config["split"]["ranges"]:
        raise ValueError("config split.ranges: required when split.method is 'ranges'")


def fractions_named(text: str) -> list[int]:
    """The lidar fractions (denominators) an experiment or dataset id names: 'mstm-L-voxel-f8-RL-f16-R' -> 8, 16."""
    return [int(d) for d in re.findall(r"-f(\d+)(?=-|$)", f"-{text}")]


def fractions_asked(config: dict) -> list[tuple[str, str, int]]:
    """(config key, what, denominator) of every fraction a key other than thinout.denominators asks for: the
    figure's, Table 2's, the teachers' and each listed experiment's deepest fraction."""
    asked = [("figures.thinout_denominators", f"1/{d}", d) for d in config["figures"]["thinout_denominators"]]
    experiments = config["experiments"]
    families = experiments["families"]
    if "mstm_to_radar" in families:
        d = experiments["mstm_to_radar"]["denominator"]
        asked.append(("experiments.mstm_to_radar.denominator", f"1/{d}", d))
    for family, key in (("teachers", "datasets"), ("kd", "teachers")):
        if family in families:
            for dataset in experiments[family][key]:
                asked += [(f"experiments.{family}.{key}", dataset, max(fractions_named(dataset)))]
    for detector in config["detectors"]:
        listed = detector_setting(config, detector).experiments
        for exp_id in [] if listed == "all" else listed:
            asked += [(f"per_detector.{detector}.experiments", exp_id, max(fractions_named(exp_id) or [1]))]
    return asked


def check_fractions(config: dict) -> None:
    """Every fraction the study's other keys ask for is one of thinout.denominators (fraction 1, the whole
    cloud, needs no thinned set): derived lists never silently add thinned sets and trainings beyond the
    configured fractions (environment.md, "The configuration")."""
    configured = config["thinout"]["denominators"]
    missing: dict[str, list[str]] = {}
    for key, what, d in fractions_asked(config):
        if d > 1 and d not in configured:
            missing.setdefault(key, []).append(what if what == f"1/{d}" else f"{what} (1/{d})")
    if missing:
        lines = "\n".join(f"  {key}: {', '.join(whats)}" for key, whats in missing.items())
        raise ValueError(f"config thinout.denominators {configured}: other keys ask for fractions it does not list "
                         f"(add them to thinout.denominators, or change those keys):\n{lines}")


def check_detectors(config: dict, resolve: Callable[[str], str]) -> None:
    """Each detector's config files exist and its model config describes that detector; the error names the
    key the file comes from (the detector's per_detector entry, or the shared key it falls back to)."""
    for detector in config["detectors"]:
        setting = detector_setting(config, detector)
        for key in ("model_config", "train_config", "kd_config"):
            path = getattr(setting, key)
            if not Path(resolve(path)).is_file():
                raise ValueError(f"config {setting.key(detector, key)}: {path!r} is not a file "
                                 f"(detector {detector}; relative paths: to the working directory, else to the "
                                 "repository)")
        named, _ = model_config_detector(resolve(setting.model_config))
        if named != detector:
            raise ValueError(f"config {setting.key(detector, 'model_config')}: {setting.model_config} describes "
                             f"detector {named!r}, not {detector!r} (its `detector:` key)")


def check_file(key: str, load, *args) -> None:
    """Run one loader; its LerojdError again, naming the config key first."""
    try:
        load(*args)
    except LerojdError as err:
        raise ConfigError(f"config {key}: {err}") from None


def check_files(scale: str, train: list[tuple[str, str]], kd: list[tuple[str, str]],
                model: list[tuple[str, str]]) -> None:
    """Load every (config key, path) with the loader `lerojd train` uses; the first bad one is a ConfigError
    naming its key."""
    for key, path in train:
        check_file(key, load_train_config, path)
    for key, path in kd:
        check_file(key, load_kd_config, path)
    for key, path in model:
        check_file(key, load_model_config, path, scale)


def check_config_files(config: dict, resolve: Callable[[str], str]) -> None:
    """Read every train, KD and model config file a training job would read, each once."""
    files: dict[str, list[tuple[str, str]]] = {"train": [], "kd": [], "model": []}
    seen = set()
    for detector in config["detectors"]:
        setting = detector_setting(config, detector)
        for key, kind in (("train_config", "train"), ("kd_config", "kd"), ("model_config", "model")):
            path = resolve(getattr(setting, key))
            if (kind, path) not in seen:
                seen.add((kind, path))
                files[kind].append((setting.key(detector, key), path))
    check_files(config["model"]["scale"], files["train"], files["kd"], files["model"])


def check_kd_variants(plan: StudyPlan) -> None:
    """ValueError naming the config key when a detector is to train a KD variant it does not offer
    (lerojd/kd/terms.py; e.g. DSVT-P has no anchor head for logit-KD)."""
    for detector, exp_ids in plan.runs_of.items():
        for exp_id in exp_ids:
            method = plan.grid[exp_id].method
            if method in VARIANTS and unsupported_terms(detector, method):
                key = ("experiments.kd.variants" if plan.settings[detector].runs_all
                       else f"per_detector.{detector}.experiments")
                raise ValueError(f"config {key}: {exp_id!r} is a {method!r} KD student, which detector {detector!r} "
                                 f"cannot train (it offers the variants {offered_variants(detector)}; "
                                 "lerojd/kd/terms.py)")


def plan_study(config: dict, resolve: Callable[[str], str], detector_tables: dict[str, str]) -> StudyPlan:
    """The validated configuration's plan: `validate`, the plan (which names a listed id the grid lacks), then
    the KD variants each detector is asked for."""
    validate(config, resolve)
    plan = StudyPlan(config, resolve, detector_tables)
    check_kd_variants(plan)
    return plan
