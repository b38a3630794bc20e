"""User configs as a new user types them, each as a dry run: where the default config is found, how a
`--configfile` and `--config` combine with it, a VoD root given on the command line, fractions that other
keys ask for, and the planning errors of a bad key, a missing file or a bad train / KD / model config
(the message the training itself would print, under the config key that names the file)."""

from __future__ import annotations

import os
import re
import subprocess

import pytest
import yaml

from tests.support.workflow_helpers import REPO, SNAKEMAKE, vod_like_root

CHECKOUT = ("Snakefile", "workflow", "config", "lerojd", ".venv", "profiles")


@pytest.fixture
def checkout(tmp_path):
    """A folder that looks like a fresh checkout: links to the repository's files, no results yet."""
    folder = tmp_path / "checkout"
    folder.mkdir()
    for name in CHECKOUT:
        (folder / name).symlink_to(REPO / name)
    return folder


def run(cwd, *args: str) -> subprocess.CompletedProcess:
    """snakemake as typed in `cwd` (a dry run), with nothing from a surrounding Snakemake job."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("SNAKEMAKE")}
    env["PATH"] = f"{SNAKEMAKE.parent}{os.pathsep}{env.get('PATH', '')}"
    return subprocess.run([str(SNAKEMAKE), "--cores", "2", "--dry-run", *args], cwd=cwd, capture_output=True,
                          text=True, env=env)


def planned(result: subprocess.CompletedProcess) -> str:
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-3000:]
    return result.stdout


def refused(result: subprocess.CompletedProcess) -> str:
    assert result.returncode != 0, result.stdout[-2000:]
    return result.stdout + result.stderr


def trained(out: str, detector: str) -> set[str]:
    return set(re.findall(rf"output: results/runs/{detector}/([^/]+)/seed0/weights\.pt", out))


def thin_denominators(out: str) -> set[int]:
    return {int(d) for d in re.findall(r"output: results/data/thin/\w+/f(\d+)/indices\.npz", out)}


def write(path, config: dict):
    path.write_text(yaml.safe_dump(config))
    return path


# --- where the default config is found -------------------------------------------------------------------

def test_the_default_config_is_found_beside_the_snakefile_from_another_folder(tmp_path, checkout):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = planned(run(elsewhere, "-s", str(checkout / "Snakefile")))  # no --configfile
    assert "rule synth:" in out and trained(out, "dsvt_p")  # config/config.yaml: the default study
    out = planned(run(checkout, "--directory", str(elsewhere)))
    assert "rule synth:" in out and trained(out, "voxel_rcnn")


# --- --configfile replaces config/config.yaml; --config goes on top ----------------------------------------

def test_a_configfile_replaces_the_default_config(tmp_path, checkout):
    # README: "a config that does not name `detectors` trains PointPillars only", also in the checkout,
    # where config/config.yaml (three detectors) lies in the working directory
    user = write(tmp_path / "user.yaml", {"seeds": [0], "experiments": {"families": ["teachers"]}})
    out = planned(run(checkout, "--configfile", str(user)))
    assert trained(out, "pointpillars") == {"sstm-L-f1", "sstm-RL-f1", "sstm-RL-random-f4", "sstm-RL-knn-f4",
                                            "sstm-RL-voxel-f4"}
    assert "results/runs/dsvt_p" not in out and "results/runs/voxel_rcnn" not in out


def test_a_user_config_with_fewer_fractions_plans_only_those(tmp_path, checkout):
    user = write(tmp_path / "fewer.yaml", {"thinout": {"denominators": [1, 2, 4]},
                                           "figures": {"thinout_denominators": [1, 4]},
                                           "experiments": {"mstm_to_radar": {"denominator": 4}}})
    out = planned(run(checkout, "--configfile", str(user)))
    assert thin_denominators(out) == {2, 4} and "mstm-RL-voxel-f4-R" in trained(out, "pointpillars")


def test_config_values_go_on_top_of_the_default_config(checkout):
    out = planned(run(checkout, "--config", "detectors=[pointpillars]", 'thinout={"strategies": ["knn"]}'))
    assert trained(out, "pointpillars") and not trained(out, "dsvt_p")
    assert "--strategy knn" in out and "--strategy voxel" not in out
    assert "--frames 400" in out  # the rest of config/config.yaml holds (data.synth.frames)


# --- a VoD root on the command line ------------------------------------------------------------------------

def test_a_vod_root_on_the_command_line_is_used_with_the_default_config(tmp_path, checkout):
    root = vod_like_root(tmp_path / "view_of_delft_PUBLIC")
    out = planned(run(checkout, "--config", f"vod_root={root}"))  # without --configfile config/paper.yaml
    assert "rule link_vod:" in out and f"--vod-root {root}" in out and "rule synth:" not in out


def test_a_vod_root_that_the_source_would_ignore_is_refused(tmp_path, checkout):
    user = write(tmp_path / "user.yaml", {"data": {"vod_root": str(tmp_path / "vod")}})
    out = refused(run(checkout, "--configfile", str(user)))
    assert "config data.vod_root: set, but data.source is 'synth'" in out


# --- fractions that other keys ask for -----------------------------------------------------------------------

def test_fractions_beyond_thinout_denominators_are_refused_naming_both_keys(checkout):
    out = refused(run(checkout, "--config", 'thinout={"denominators": [1, 2, 4]}'))
    assert "config thinout.denominators [1, 2, 4]: other keys ask for fractions it does not list" in out
    assert "  figures.thinout_denominators: 1/16, 1/64, 1/256\n" in out
    assert "  experiments.mstm_to_radar.denominator: 1/16\n" in out
    assert "  per_detector.dsvt_p.experiments: mstm-RL-voxel-f16-R (1/16)" in out
    assert "is not an experiment id" not in out


def test_the_fractions_once_every_key_agrees(checkout):
    out = planned(run(checkout, "--config", "detectors=[pointpillars]", 'thinout={"denominators": [1, 2, 4]}',
                      'figures={"thinout_denominators": [1, 4]}', 'experiments={"mstm_to_radar": {"denominator": 4}}'))
    assert thin_denominators(out) == {2, 4}  # no thinned set (nor training) beyond the configured 1/4


# --- planning errors: one line, the key the user set, the training's own message ---------------------------

def test_an_unknown_key_is_one_line_not_the_schema(tmp_path, checkout):
    user = write(tmp_path / "user.yaml", {"detector": ["pointpillars"]})
    out = refused(run(checkout, "--configfile", str(user)))
    assert "config: unknown key 'detector'; did you mean 'detectors' or 'per_detector'?" in out
    assert "Failed validating" not in out and len(out.splitlines()) < 15


def test_a_missing_training_config_is_reported_under_the_key_the_user_set(tmp_path, checkout):
    user = write(tmp_path / "user.yaml", {"training": {"config": "nothere.yaml"}})
    out = refused(run(checkout, "--configfile", str(user)))
    assert "config training.config: 'nothere.yaml' is not a file" in out
    assert "per_detector.pointpillars" not in out


def bad_config(source: str, path, **changes):
    """A copy of a shipped config file with `changes` applied (top-level keys; dicts merged one level)."""
    doc = yaml.safe_load((REPO / source).read_text())
    for key, value in changes.items():
        doc[key] = {**doc[key], **value} if isinstance(value, dict) and isinstance(doc.get(key), dict) else value
    return write(path, doc)


def runtime_message(kind: str, path, scale: str = "small") -> str:
    """What `lerojd train` would print for that file (the loaders it calls)."""
    from lerojd.errors import LerojdError
    from lerojd.kd import load_kd_config
    from lerojd.models import load_model_config
    from lerojd.training.config import load_train_config

    load = {"train": load_train_config, "kd": load_kd_config,
            "model": lambda p: load_model_config(p, scale)}[kind]
    with pytest.raises(LerojdError) as err:
        load(path)
    return str(err.value)


def test_a_bad_train_config_stops_the_planning_with_the_trainings_message(tmp_path, checkout):
    train = bad_config("config/train/small.yaml", tmp_path / "train.yaml", bogus_key=1)
    user = write(tmp_path / "user.yaml", {"training": {"config": str(train)}})
    out = refused(run(checkout, "--configfile", str(user)))
    assert f"config training.config: {runtime_message('train', train)}" in out


def test_a_bad_kd_config_stops_the_planning_with_the_trainings_message(tmp_path, checkout):
    kd = bad_config("config/kd/small.yaml", tmp_path / "kd.yaml", tau="high")
    user = write(tmp_path / "user.yaml", {"experiments": {"kd": {"config": str(kd)}}})
    out = refused(run(checkout, "--configfile", str(user)))
    assert f"config experiments.kd.config: {runtime_message('kd', kd)}" in out


def test_a_bad_model_config_of_one_detector_stops_the_planning_naming_its_key(tmp_path, checkout):
    model = bad_config("config/models/dsvt_p.yaml", tmp_path / "dsvt_p.yaml", base={"bogus_key": 1})
    out = refused(run(checkout, "--config", f'per_detector={{"dsvt_p": {{"model_config": "{model}"}}}}'))
    assert f"config per_detector.dsvt_p.model_config: {runtime_message('model', model)}" in out
