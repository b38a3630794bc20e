"""`lerojd verify`: every recorded digest of a results tree checked at once, and the one command that rebuilds
what fails and everything made from it; end to end on a tiny study (a flipped byte in a finished stage's
weights, which deleting the file would never have rebuilt)."""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from lerojd.cli import main as lerojd
from lerojd.data.indexsets import IndexSet
from lerojd.io import write_folder_manifest, write_json
from lerojd.runtime import runlock
from lerojd.study import record
from lerojd.training import checkpoint
from tests.support.workflow_helpers import REPO, SNAKEMAKE, planned_jobs, snakemake, write_config

RUN = "results/runs/pointpillars/sstm-R/seed0"
UNFINISHED = "results/runs/pointpillars/sstm-L-f1/seed0"


def flip_a_byte(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x01
    path.write_bytes(bytes(data))


def index_set(folder: Path) -> None:
    digest = IndexSet(["00000", "00001"], [np.arange(100), np.arange(50)]).save(folder / "indices.npz")
    write_json(folder / "manifest.json", {"sha256": digest})


@pytest.fixture
def tree(tmp_path, monkeypatch) -> Path:
    """A results tree as the stages write it: index sets with manifests, a finished run (weights, metrics,
    prediction folder), an unfinished run's epoch checkpoint."""
    monkeypatch.chdir(tmp_path)
    results = Path("results")
    index_set(results / "data/base")
    index_set(results / "data/thin/voxel/f2")
    run = Path(RUN)
    checkpoint.save(run / "weights.pt", {"model": {"w": torch.arange(1000.0)}})
    (run / "metrics.json").write_text("{}\n")
    (run / "train.log").write_text("")
    (run / "predictions/test").mkdir(parents=True)
    (run / "predictions/test/00000.txt").write_text("Car 0 0 0 0 0 10 10 1.6 1.7 4 1 1.5 15 0 0.9\n")
    write_folder_manifest(run / "predictions/test")
    checkpoint.save(Path(UNFINISHED) / "checkpoints/last.pt", {"model": {"w": torch.arange(1000.0)}, "epoch": 3})
    return tmp_path


def documented_verify_commands() -> list[str]:
    """The `.venv/bin/lerojd verify` lines of README.md's bash blocks."""
    blocks = re.findall(r"```bash\n(.*?)```", (REPO / "README.md").read_text(), flags=re.S)
    lines = [line.split(" # ")[0].strip() for block in blocks for line in block.splitlines()]
    return [line for line in lines if line.startswith(".venv/bin/lerojd verify")]


def test_the_documented_verify_commands_run_as_typed(tree):
    commands = documented_verify_commands()
    assert [c.split()[1:] for c in commands] == [["verify"], ["verify", "--rebuild"]]
    (tree / ".venv").symlink_to(Path(sys.executable).parents[1])
    for command in commands:  # a sound tree: nothing to rebuild, snakemake is not run
        result = subprocess.run(["bash", "-c", command], cwd=tree, capture_output=True, text=True)
        assert result.returncode == 0 and "every recorded digest matches" in result.stdout, result.stderr


def test_a_sound_tree_passes(tree, capsys):
    assert lerojd(["verify"]) == 0
    assert "every recorded digest matches (2 index sets, 2 checkpoints, 1 prediction folders checked)" in (
        capsys.readouterr().out)


def test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it(tree, capsys):
    flip_a_byte(Path("results/data/thin/voxel/f2/indices.npz"))
    flip_a_byte(Path(RUN) / "weights.pt")
    with open(Path(RUN) / "predictions/test/00000.txt", "a") as fh:
        fh.write("Car 0 0 0 0 0 10 10 1.6 1.7 4 1 1.5 15 0 0.9\n")
    flip_a_byte(Path(UNFINISHED) / "checkpoints/last.pt")
    assert lerojd(["verify", "--", "--configfile", "my.yaml"]) == 1
    out = capsys.readouterr().out
    assert ("results/data/thin/voxel/f2/indices.npz: corrupt or changed since it was written (its SHA-256 differs "
            "from the one recorded in results/data/thin/voxel/f2/manifest.json)\n") in out
    assert f"{RUN}/weights.pt: corrupt checkpoint (its content differs from its recorded SHA-256)\n" in out
    assert f"{RUN}/predictions/test/00000.txt: corrupt or changed" in out
    assert "lerojd verify" not in out  # the refusals' advice is this very command
    # an epoch checkpoint is no output: removed; the outputs (a folder output as a whole) forced
    assert f"  rm {UNFINISHED}/checkpoints/last.pt\n" in out
    program = os.path.relpath(Path(sys.executable).with_name("snakemake"))
    program = program if not program.startswith("..") else str(Path(sys.executable).with_name("snakemake"))
    assert (f"  {program} --cores all --configfile my.yaml --forcerun results/data/thin/voxel/f2/indices.npz "
            f"{RUN}/predictions/test {RUN}/weights.pt\n") in out


def test_an_output_deleted_by_hand_is_found(tree, capsys):
    # deleting a corrupt output, as the refusals once advised, leaves what was made from it: Snakemake would
    # plan nothing, so the missing file is a finding too
    (Path(RUN) / "weights.pt").unlink()
    (Path("results/data/base/indices.npz")).unlink()
    assert lerojd(["verify"]) == 1
    out = capsys.readouterr().out
    assert f"{RUN}/weights.pt: missing (its metrics.json and what was made from it remain)" in out
    assert "results/data/base/indices.npz: missing (its manifest.json remains)" in out
    assert f"--forcerun results/data/base/indices.npz {RUN}/weights.pt\n" in out


def test_a_corrupt_zip_whose_manifest_records_no_digest_is_found(tree, capsys):
    folder = Path("results/data/thin/voxel/f2")
    write_json(folder / "manifest.json", {"frames": 2})  # nothing to compare with: the file itself is read
    flip_a_byte(folder / "indices.npz")
    assert lerojd(["verify"]) == 1
    assert f"{folder}/indices.npz: not an index set (" in capsys.readouterr().out


def test_the_counts_are_of_the_files_read_failing_or_not(tree, capsys):
    flip_a_byte(Path("results/data/thin/voxel/f2/indices.npz"))
    flip_a_byte(Path(RUN) / "weights.pt")
    Path("results/data/base/indices.npz").unlink()  # missing: not read, so not counted
    assert lerojd(["verify"]) == 1
    assert "3 file(s) fail their check (1 index sets, 2 checkpoints, 1 prediction folders checked)" in (
        capsys.readouterr().out)


def test_a_metrics_file_outside_a_training_run_wants_no_weights(tree, capsys):
    # only a training's run folder (its train.log) holds weights.pt beside its metrics.json
    (Path("results/eval").mkdir(parents=True))
    (Path("results/eval/metrics.json")).write_text("{}\n")
    assert lerojd(["verify"]) == 0
    assert "every recorded digest matches" in capsys.readouterr().out


def test_a_corrupt_hand_over_is_left_to_the_commands_that_check_it(tree, capsys):
    """A run's hand-over (lerojd.training.handoff) is no output: `lerojd predict` computes afresh from a corrupt one,
    and no --forcerun could rebuild it, so verify neither counts nor reports it."""
    handoff = Path(RUN) / "handoff"
    shutil.copytree(Path(RUN) / "predictions/test", handoff / "predictions")
    (handoff / "metrics.json").write_text("{}\n")
    flip_a_byte(handoff / "predictions/00000.txt")
    assert lerojd(["verify"]) == 0
    assert "1 prediction folders checked" in capsys.readouterr().out


def test_a_results_folder_that_does_not_exist_is_an_error_not_a_pass(tree, capsys):
    assert lerojd(["verify", "--results", "nothere"]) == 2
    captured = capsys.readouterr()
    assert "nothere: no such folder" in captured.err and "matches" not in captured.out


@pytest.mark.parametrize("cores", ["--jobs=8", "--cores=4", "-j", "--cores"])
def test_the_runs_own_cores_option_replaces_cores_all(tree, capsys, cores):
    flip_a_byte(Path(RUN) / "weights.pt")
    extra = [cores, "4"] if cores in ("-j", "--cores") else [cores]
    assert lerojd(["verify", "--", *extra]) == 1
    out = capsys.readouterr().out
    assert f" {' '.join(extra)} --forcerun {RUN}/weights.pt\n" in out and "--cores all" not in out


FAKE_SNAKEMAKE = """import json, sys
with open(sys.argv[1], "w") as fh:
    json.dump(sys.argv[2:], fh)
"""


def test_rebuild_removes_epoch_checkpoints_and_runs_the_command(tree, tmp_path, capsys):
    flip_a_byte(Path(RUN) / "weights.pt")
    flip_a_byte(Path(UNFINISHED) / "checkpoints/last.pt")
    (tmp_path / "fake.py").write_text(FAKE_SNAKEMAKE)
    fake = f"{sys.executable} {tmp_path / 'fake.py'} {tmp_path / 'called.json'}"
    (tmp_path / "fake.sh").write_text(f"#!/bin/sh\nexec {fake} \"$@\"\n")
    (tmp_path / "fake.sh").chmod(0o755)
    status = lerojd(["verify", "--rebuild", "--snakemake", str(tmp_path / "fake.sh"), "--", "-j", "4"])
    assert status == 1  # the fake rebuilt nothing: the weights still fail, and it says so
    assert json.loads((tmp_path / "called.json").read_text()) == ["-j", "4", "--forcerun", f"{RUN}/weights.pt"]
    assert not (Path(UNFINISHED) / "checkpoints/last.pt").exists()
    assert capsys.readouterr().out.count(f"{RUN}/weights.pt: corrupt checkpoint") == 2  # before and after


def test_the_command_plans_the_study_of_record(tree, capsys):
    record.write_record(Path("results") / record.RECORD, {"seeds": [0]})
    flip_a_byte(Path(RUN) / "weights.pt")
    assert lerojd(["verify"]) == 1
    out = capsys.readouterr().out
    assert f" --cores all --configfile results/study.yaml --forcerun {RUN}/weights.pt\n" in out
    assert "no study of record" not in out
    assert lerojd(["verify", "--", "--configfile", "my.yaml"]) == 1  # the user's own options replace the record
    out = capsys.readouterr().out
    assert f" --cores all --configfile my.yaml --forcerun {RUN}/weights.pt\n" in out and "study.yaml" not in out


def test_without_a_record_the_command_says_it_plans_the_default_study(tree, capsys):
    flip_a_byte(Path(RUN) / "weights.pt")
    assert lerojd(["verify"]) == 1
    out = capsys.readouterr().out
    assert "note: the tree has no study of record (study.yaml" in out and "--configfile" not in out


def test_a_removed_epoch_checkpoint_is_rebuilt_by_training_its_run_again(tree, tmp_path, capsys):
    """verify --rebuild once removed a corrupt last.pt and ran nothing: the training it belonged to is the target."""
    flip_a_byte(Path(UNFINISHED) / "checkpoints/last.pt")
    (tmp_path / "fake.py").write_text(FAKE_SNAKEMAKE)
    (tmp_path / "fake.sh").write_text(f"#!/bin/sh\nexec {sys.executable} {tmp_path / 'fake.py'} "
                                      f"{tmp_path / 'called.json'} \"$@\"\n")
    (tmp_path / "fake.sh").chmod(0o755)
    assert lerojd(["verify", "--rebuild", "--snakemake", str(tmp_path / "fake.sh")]) == 0  # the checkpoint is gone
    assert json.loads((tmp_path / "called.json").read_text()) == [f"{UNFINISHED}/weights.pt", "--cores", "all"]
    assert not (Path(UNFINISHED) / "checkpoints/last.pt").exists()


def test_a_run_folder_a_running_command_holds_is_not_read(tree, capsys):
    """Its files are being written: a checkpoint mid-write, the temporary file of an atomic write."""
    flip_a_byte(Path(UNFINISHED) / "checkpoints/last.pt")
    (Path(UNFINISHED) / "checkpoints/.last.pt.x1y2.tmp.pt").write_bytes(b"half a checkpoint")
    with runlock.hold(UNFINISHED, "lerojd train"):
        assert lerojd(["verify"]) == 0
        out = capsys.readouterr().out
    assert f"verify: {UNFINISHED}: not checked, a running command writes into it (pid {os.getpid()}" in out
    assert "1 checkpoints, " in out  # the finished run's weights
    assert lerojd(["verify"]) == 1  # free again: the corrupt checkpoint is found, the temporary file is not read
    out = capsys.readouterr().out
    assert "last.pt: corrupt checkpoint" in out and ".tmp.pt" not in out


# --- end to end ------------------------------------------------------------------------------------------------

FIRST, SECOND = (f"results/runs/pointpillars/{e}/seed0" for e in ("sstm-RL-f1", "mstm-RL-voxel-f2"))


@pytest.fixture(scope="module")
def tiny_study(tmp_path_factory) -> Path:
    """The whole default target of a tiny study: an RL chain of two stages (f1 -> voxel 1/2), one epoch or two."""
    directory = tmp_path_factory.mktemp("study")
    train = yaml.safe_load((REPO / "config/train/small.yaml").read_text())
    train.update(max_epochs_first=2, max_epochs_refine=1, min_epochs=1, patience=1)
    (directory / "train.yaml").write_text(yaml.safe_dump(train))
    write_config(directory, {
        "data": {"synth": {"frames": 24, "seed": 1}},
        "thinout": {"strategies": ["voxel"], "denominators": [1, 2]},
        "figures": {"thinout_denominators": [1, 2]},
        "experiments": {"families": ["mstm"], "mstm": {"modalities": ["RL"]}},
        "training": {"config": str(directory / "train.yaml")},
    })
    snakemake(directory)
    return directory


def models(directory: Path) -> dict:
    return {run: {k: v.tolist() for k, v in checkpoint.load(directory / run / "weights.pt")["model"].items()}
            for run in (FIRST, SECOND)}


def job_counts(log: str) -> dict[str, int]:
    """Jobs per rule of a real run, from its "Job stats" table."""
    table = log.split("Job stats:", 1)[1].split("\n\n", 1)[0]
    return {rule: int(n) for rule, n in (line.split() for line in table.splitlines()[3:]) if rule != "total"}


@pytest.mark.slow
def test_a_corrupt_stage_is_rebuilt_with_everything_made_from_it(tiny_study):
    directory = tiny_study
    before = models(directory)
    metrics_time = (directory / SECOND / "test_metrics.json").stat().st_mtime_ns
    flip_a_byte(directory / FIRST / "weights.pt")
    # Snakemake alone never rebuilds it: a plain run would only re-run what reads it (those jobs refuse it)
    plain = snakemake(directory, "--dry-run").stdout
    assert f"output: {FIRST}/weights.pt" not in plain

    env = dict(os.environ, PATH=f"{SNAKEMAKE.parent}{os.pathsep}{os.environ.get('PATH', '')}")
    # the study's own options: the tree records its configuration (results/study.yaml); -s as the folder has no
    # Snakefile of its own
    found = subprocess.run([str(SNAKEMAKE.with_name("lerojd")), "verify", "--", "-s", str(REPO / "Snakefile")],
                           cwd=directory, env=env, capture_output=True, text=True)
    assert found.returncode == 1, found.stdout + found.stderr
    assert f"{FIRST}/weights.pt: corrupt checkpoint" in found.stdout
    command = found.stdout.strip().splitlines()[-1].strip()
    assert command.endswith(f"--configfile results/study.yaml -s {REPO / 'Snakefile'} --forcerun {FIRST}/weights.pt")

    rebuilt = subprocess.run(shlex.split(command), cwd=directory, env=env, capture_output=True, text=True)
    assert rebuilt.returncode == 0, rebuilt.stderr[-3000:]
    # the stage, its scoring, the stage initialised from it and its scoring, and the tidy table
    assert job_counts(rebuilt.stdout + rebuilt.stderr) == {"train": 2, "predict": 2, "evaluate": 2,
                                                           "aggregate": 1, "all": 1}
    assert models(directory) == before  # the same weights as first built (trainings are deterministic)
    assert (directory / SECOND / "test_metrics.json").stat().st_mtime_ns > metrics_time
    again = subprocess.run([str(SNAKEMAKE.with_name("lerojd")), "verify"], cwd=directory, capture_output=True,
                           text=True)
    assert again.returncode == 0 and "every recorded digest matches" in again.stdout
    assert planned_jobs(directory) == {}
