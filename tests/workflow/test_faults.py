"""Faults injected into real workflow runs on a tiny mini-VoD, and what each loses (nothing): a SIGKILL in the
middle of a training, corrupted intermediates, a failing job among others, a second invocation, a full or
read-only disk, several GPUs on one machine, and untrusted files."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from lerojd.data.indexsets import IndexSet
from lerojd.errors import DataError, LerojdError
from lerojd.io import FOLDER_MANIFEST
from lerojd.runtime import devices, runlock
from lerojd.training import checkpoint
from lerojd.training.config import load_train_config
from tests.support.workflow_helpers import REPO, SNAKEMAKE, planned_jobs, snakemake, write_config

EPOCHS = 6
# Only what the faults change decides what re-runs: not the modification times of the package's code,
# which other work on a checkout may touch while the tests run.
TRIGGERS = ("--rerun-triggers", "input")
RUNS = "results/runs/pointpillars"


def run_dir(experiment: str) -> str:
    return f"{RUNS}/{experiment}/seed0"


R, RL = run_dir("sstm-R"), run_dir("sstm-RL-voxel-f2")


def tiny_config(directory: Path, train_config: Path) -> None:
    write_config(directory, {
        "data": {"synth": {"frames": 24, "seed": 1}},
        "thinout": {"strategies": ["voxel"], "denominators": [1, 2]},
        "figures": {"thinout_denominators": [1, 2]},
        "experiments": {"families": ["sstm"], "sstm": {"modalities": ["RL"]}},
        "training": {"config": str(train_config)},
    })


OUTSIDE_BEFORE: dict[Path, tuple] = {}  # files outside the project as the fixture wrote them


def file_state(path: Path) -> tuple:
    return path.read_bytes(), path.stat().st_mtime_ns, path.stat().st_mode


@pytest.fixture(scope="module")
def prepared(tmp_path_factory) -> Path:
    """A project directory with its data stage built; the training config lives outside it."""
    outside = tmp_path_factory.mktemp("outside")
    train = yaml.safe_load((REPO / "config/train/small.yaml").read_text())
    train.update(max_epochs_first=EPOCHS, min_epochs=EPOCHS, patience=EPOCHS)  # every epoch runs
    (outside / "train.yaml").write_text(yaml.safe_dump(train))
    (outside / "train.yaml").chmod(0o444)
    OUTSIDE_BEFORE[outside / "train.yaml"] = file_state(outside / "train.yaml")
    directory = tmp_path_factory.mktemp("prepared")
    tiny_config(directory, outside / "train.yaml")
    snakemake(directory, "thinned_datasets", f"{REPO_DATA}/evaluation_regions.json")
    return directory


REPO_DATA = "results/data"


def copy_of(prepared: Path, tmp_path: Path) -> Path:
    directory = tmp_path / "project"
    shutil.copytree(prepared, directory, symlinks=True)  # copy2: modification times kept, so nothing reruns
    return directory


@pytest.fixture(scope="module")
def uninterrupted(prepared, tmp_path_factory) -> Path:
    directory = copy_of(prepared, tmp_path_factory.mktemp("uninterrupted"))
    snakemake(directory, f"{R}/test_metrics.json")
    return directory


def outcome(directory: Path, run: str) -> dict:
    """What a training computed (all but wall times): metrics, final weights, test metrics."""
    metrics = json.loads((directory / run / "metrics.json").read_text())
    metrics.pop("wall_time_s")
    weights = checkpoint.load(directory / run / "weights.pt")["model"]
    return {"metrics": metrics, "weights": {k: v.tolist() for k, v in weights.items()},
            "test": json.loads((directory / run / "test_metrics.json").read_text())}


def snakemake_command(directory: Path, *args: str) -> list[str]:
    return [str(SNAKEMAKE), "-s", str(REPO / "Snakefile"), "--directory", str(directory),
            "--configfile", str(directory / "config.yaml"), "--cores", "2", *args]


def start_snakemake(directory: Path, *args: str) -> subprocess.Popen:
    env = dict(os.environ, PATH=f"{SNAKEMAKE.parent}{os.pathsep}{os.environ.get('PATH', '')}")
    return subprocess.Popen(snakemake_command(directory, *args), cwd=directory, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def wait_for(condition, what: str, proc: subprocess.Popen, timeout_s: float = 120) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if proc.poll() is not None:
            raise AssertionError(f"snakemake ended before {what}:\n{proc.stdout.read()[-3000:]}")
        if time.monotonic() > deadline:
            proc.kill()
            raise AssertionError(f"no {what} within {timeout_s} s")
        time.sleep(0.05)


def descendants(pid: int) -> list[int]:
    """Every process below `pid` (from /proc), deepest last."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(entry.name))
    out, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append(child)
            todo.append(child)
    return out


def epoch_lines(log: str) -> list[str]:
    """The per-epoch lines of a training log, without their time stamps and durations."""
    messages = [line.split(" ", 2)[2] for line in log.splitlines() if line.count(" ") >= 2]
    return [m.split(" (")[0] for m in messages if m.startswith("epoch ")]


@pytest.mark.slow
def test_sigkill_mid_training_then_the_same_command_resumes_and_matches_an_uninterrupted_run(
        prepared, uninterrupted, tmp_path):
    directory = copy_of(prepared, tmp_path)
    train_log = directory / R / "train.log"
    proc = start_snakemake(directory, f"{R}/test_metrics.json")
    wait_for(lambda: train_log.is_file() and f"epoch 2/{EPOCHS}" in train_log.read_text(), "second epoch", proc)
    victims = [proc.pid, *descendants(proc.pid)]  # Snakemake and its jobs (the shell, lerojd train)
    for pid in victims:
        os.kill(pid, signal.SIGKILL)
    proc.wait()
    done = checkpoint.load(directory / R / "checkpoints/last.pt")["epoch"]
    assert 2 <= done < EPOCHS and not (directory / R / "weights.pt").exists()

    # the same command: refused by the killed run's stale lock, with what to type
    again = snakemake(directory, f"{R}/test_metrics.json", check=False)
    assert again.returncode != 0 and "--unlock" in again.stdout + again.stderr
    snakemake(directory, "--unlock")
    snakemake(directory, f"{R}/test_metrics.json")

    log = train_log.read_text()
    assert f"resumed from {R}/checkpoints/last.pt after epoch {done}" in log
    # the whole history is in the declared log: every epoch once, the killed process' ones first
    assert epoch_lines(log) == epoch_lines((uninterrupted / R / "train.log").read_text())
    assert outcome(directory, R) == outcome(uninterrupted, R)
    assert not (directory / R / "checkpoints/train.log").exists()  # removed with the checkpoints


@contextlib.contextmanager
def paused_training(directory: Path, run: str, proc: subprocess.Popen):
    """The `lerojd train` of `run` stopped (SIGSTOP) while the block runs, once it holds its run folder
    (lerojd.runtime.runlock): whatever the block does happens while that training is in progress, however fast the
    machine. Yields the training's pid; continued (SIGCONT) afterwards."""
    folder = directory / run
    wait_for(lambda: runlock.holder(folder) is not None, "the training's run folder lock", proc)
    pid = int((folder / runlock.LOCK_FILE).read_text().split("pid=", 1)[1].split()[0])
    os.kill(pid, signal.SIGSTOP)
    try:
        yield pid
    finally:
        os.kill(pid, signal.SIGCONT)


@pytest.mark.slow
def test_a_second_invocation_on_the_same_directory_is_refused(prepared, uninterrupted, tmp_path):
    directory = copy_of(prepared, tmp_path)
    first = start_snakemake(directory, f"{R}/test_metrics.json")
    with paused_training(directory, R, first):
        second = snakemake(directory, f"{R}/test_metrics.json", check=False)
    assert second.returncode != 0 and "Directory cannot be locked" in second.stdout + second.stderr
    assert first.wait(timeout=300) == 0, first.stdout.read()[-3000:]
    assert outcome(directory, R) == outcome(uninterrupted, R)  # the refused run changed nothing


@pytest.mark.slow
def test_a_second_run_with_other_targets_runs_alongside(prepared, uninterrupted, tmp_path):
    # what Snakemake's lock guarantees (README, "When something goes wrong"): only runs that would write a
    # file the other reads or writes are refused (the test above); a figure while a training runs is not
    directory = copy_of(prepared, tmp_path)
    first = start_snakemake(directory, f"{R}/test_metrics.json")
    with paused_training(directory, R, first):
        second = snakemake(directory, "results/paper/example_frame.png", check=False)
        assert first.poll() is None
    assert second.returncode == 0, second.stderr[-3000:]
    assert (directory / "results/paper/example_frame.png").is_file()
    assert first.wait(timeout=300) == 0, first.stdout.read()[-3000:]
    assert outcome(directory, R) == outcome(uninterrupted, R)


@pytest.mark.slow
def test_after_snakemakes_lock_wipe_a_training_still_runs_once(prepared, uninterrupted, tmp_path):
    """Snakemake removes every run's locks as any run ends (README, "What Snakemake's locks do not protect"):
    run B ends while run A trains, so run C, A's command again, is let in and starts the same training. The
    run folder's own lock (lerojd.runtime.runlock) refuses C's training, naming the folder and A's pid; A's training
    ends as an uninterrupted one, its log whole though C's job deleted it as it prepared."""
    directory = copy_of(prepared, tmp_path)
    command = (f"{R}/test_metrics.json",)
    first = start_snakemake(directory, *command)
    with paused_training(directory, R, first) as pid:
        figure = snakemake(directory, "results/paper/example_frame.png", check=False)
        assert figure.returncode == 0, figure.stderr[-3000:]
        assert not (directory / ".snakemake/locks").exists()  # the wipe: A's locks are gone with B's
        again = snakemake(directory, *command, check=False)
    assert again.returncode != 0
    assert f"{R}: another process writes into this run folder (pid {pid} on host" in again.stdout + again.stderr
    assert first.wait(timeout=300) == 0, first.stdout.read()[-3000:]
    log = (directory / R / "train.log").read_text()
    assert log.count(" done: ") == 1 and [log.count(f" epoch {e}/{EPOCHS}:") for e in range(1, EPOCHS + 1)] == (
        [1] * EPOCHS), log
    assert outcome(directory, R) == outcome(uninterrupted, R)


@pytest.mark.slow
def test_a_mistyped_vod_root_stops_the_planning_and_deletes_nothing(prepared, tmp_path):
    directory = copy_of(prepared, tmp_path)
    before = sorted(p.relative_to(directory) for p in (directory / "results").rglob("*"))
    result = snakemake(directory, "thinned_datasets", "--config", "vod_root=/nonexistent", check=False)
    assert result.returncode != 0
    assert "config vod_root: /nonexistent: no such folder" in result.stderr + result.stdout
    assert sorted(p.relative_to(directory) for p in (directory / "results").rglob("*")) == before
    assert planned_jobs(directory, "thinned_datasets") == {}  # no stored params were poisoned


def flip_a_byte(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x01
    path.write_bytes(bytes(data))


@pytest.mark.slow
def test_a_failing_training_leaves_the_others_intact_and_a_rerun_retries_only_it(prepared, uninterrupted, tmp_path):
    # the bad input of one job: its thinned dataset truncated after it was built
    directory = copy_of(prepared, tmp_path)
    thin = directory / "results/data/thin/voxel/f2/indices.npz"
    thin.write_bytes(thin.read_bytes()[: thin.stat().st_size // 2])
    targets = (f"{R}/test_metrics.json", f"{RL}/test_metrics.json")
    failed = snakemake(directory, *targets, "--keep-going", *TRIGGERS, check=False)
    out = failed.stdout + failed.stderr
    assert failed.returncode != 0
    assert "Error in rule train" in out and f"{RL}/train.progress.log" in out
    # the failed job's log is shown, and it names the corrupt file
    assert "results/data/thin/voxel/f2/indices.npz: corrupt or changed since it was written" in out
    assert outcome(directory, R) == outcome(uninterrupted, R)  # the other training ran to the end
    assert not (directory / RL / "weights.pt").exists()

    # as the error says: `lerojd verify` names the file and the command that rebuilds it; only the failed
    # branch runs again (the finished training is kept), starting with rebuilding the file
    assert "`lerojd verify` in the workflow directory" in out
    found = subprocess.run([str(SNAKEMAKE.with_name("lerojd")), "verify"], cwd=directory, capture_output=True,
                           text=True)
    assert found.returncode == 1 and found.stdout.strip().endswith(
        "--forcerun results/data/thin/voxel/f2/indices.npz"), found.stdout
    assert planned_jobs(directory, *targets, *TRIGGERS, "--forcerun", "results/data/thin/voxel/f2/indices.npz") == {
        "thin": 1, "train": 1, "predict": 1, "evaluate": 1}


@pytest.mark.slow
def test_corrupt_weights_and_prediction_files_are_refused_with_their_path(uninterrupted, tmp_path):
    directory = copy_of(uninterrupted, tmp_path)
    target = f"{R}/test_metrics.json"
    predictions = sorted((directory / R / "predictions/test").glob("*.txt"))
    assert (directory / R / "predictions/test" / FOLDER_MANIFEST).is_file()
    with open(predictions[0], "a") as fh:  # a forged detection appended: a valid line the evaluator would score
        fh.write("Car 0.00 0 0.00 0.00 0.00 10.00 10.00 1.60 1.70 4.00 1.00 1.50 15.00 0.00 0.99\n")
    result = snakemake(directory, target, "--forcerun", "evaluate", "--allowed-rules", "evaluate", check=False)
    assert result.returncode != 0
    assert f"{R}/predictions/test/{predictions[0].name}: corrupt or changed" in result.stdout + result.stderr

    flip_a_byte(directory / R / "weights.pt")  # a flipped bit: torch.load alone would not notice
    result = snakemake(directory, f"{R}/predictions/test", "--forcerun", "predict", "--allowed-rules", "predict",
                       check=False)
    assert result.returncode != 0
    assert f"{R}/weights.pt: corrupt checkpoint" in result.stdout + result.stderr


def test_a_corrupt_epoch_checkpoint_is_refused(tmp_path):
    path = tmp_path / "last.pt"
    checkpoint.save(path, {"model": {"w": torch.arange(1000.0)}, "epoch": 3})
    assert checkpoint.load(path)["epoch"] == 3
    flip_a_byte(path)
    with pytest.raises(DataError, match=f"{path}: corrupt checkpoint"):
        checkpoint.load(path)
    path.write_bytes(path.read_bytes()[:300])  # truncated
    with pytest.raises(DataError, match=f"{path}: not a readable checkpoint"):
        checkpoint.load(path)


def run_in_small_mount(tmp_path: Path, options: str, code: str) -> subprocess.CompletedProcess:
    """Run python `code` with `tmp_path/mnt` a tmpfs mounted with `options` (a private user and mount
    namespace: no privileges needed and nothing mounted outside)."""
    (tmp_path / "mnt").mkdir()
    script = f'mount -t tmpfs -o {options} tmpfs "{tmp_path}/mnt" && exec "{sys.executable}" -c "$0"'
    return subprocess.run(["unshare", "--user", "--map-root-user", "--mount", "sh", "-c", script, code],
                          capture_output=True, text=True, cwd=tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize(("options", "reason"), [("size=16k", "No space left on device"),
                                                  ("ro", "Read-only file system")])
def test_a_full_or_read_only_disk_gives_one_clear_error_and_no_partial_output(prepared, tmp_path, options, reason):
    data = prepared / "results/data"
    code = f"""
import os, sys
from lerojd.cli import main
code = main(["thin", "--data-root", "{data}/vod", "--base", "{data}/base/indices.npz", "--strategy", "voxel",
             "--denominator", "2", "--out", "mnt/thin/indices.npz", "--manifest", "mnt/thin/manifest.json"])
print("exit", code, "left:", sorted(os.listdir("mnt/thin")) if os.path.isdir("mnt/thin") else None)
"""
    result = run_in_small_mount(tmp_path, options, code)
    assert "lerojd thin: error: mnt/thin" in result.stderr and f"cannot write ({reason})" in result.stderr
    assert "Traceback" not in result.stderr
    assert result.stdout.split("left:")[0].strip() == "exit 2"
    assert result.stdout.split("left:")[1].strip() in ("None", "[]")  # no file, temporary or final


@pytest.mark.slow
def test_a_checkpoint_write_on_a_full_disk_is_a_clear_error(tmp_path):
    code = """
import torch
from lerojd.training import checkpoint
from lerojd.errors import DataError, LerojdError
try:
    checkpoint.save("mnt/last.pt", {"model": {"w": torch.zeros(100000)}})
except DataError as err:
    print("error:", err)
import os; print("left:", os.listdir("mnt"))
"""
    result = run_in_small_mount(tmp_path, "size=64k", code)
    assert "error: mnt/last.pt: cannot write (No space left on device)" in result.stdout, result.stderr
    assert "left: []" in result.stdout


def test_synth_on_a_full_disk_is_one_clear_error_and_leaves_nothing(tmp_path):
    code = """
import os
from lerojd.cli import main
code = main(["synth", "--out", "mnt/vod", "--frames", "20"])
print("exit", code, "left:", sorted(os.listdir("mnt")))
"""
    result = run_in_small_mount(tmp_path, "size=256k", code)  # room for a few frames of the 20
    assert "lerojd synth: error: mnt/vod: cannot write (No space left on device)" in result.stderr, result.stderr
    assert "Traceback" not in result.stderr
    assert result.stdout.strip() == "exit 2 left: []"  # not the tree, nor its temporary folder


SLOT_HOLDER = """
import sys, time
from pathlib import Path
from lerojd.runtime import devices
env = {}
slot = devices.pin_gpu(env, count=int(sys.argv[2]), lock_dir=Path(sys.argv[1]))
print(slot, env.get("CUDA_VISIBLE_DEVICES"), flush=True)
sys.stdin.read()  # hold the slot until told to end
"""


def test_gpu_slots_spread_processes_over_the_gpus_and_free_on_exit(tmp_path):
    def holder():
        proc = subprocess.Popen([sys.executable, "-c", SLOT_HOLDER, str(tmp_path), "3"], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, text=True)
        return proc, proc.stdout.readline().split()

    procs = [holder() for _ in range(3)]
    assert [line for _, line in procs] == [["0", "0"], ["1", "1"], ["2", "2"]]  # one device each
    assert devices.try_claim(tmp_path, 3) is None  # all taken
    procs[1][0].kill()  # a SIGKILLed job gives its slot back
    procs[1][0].wait()
    fourth = holder()
    assert fourth[1] == ["1", "1"]
    for proc, _ in [*procs, fourth]:
        proc.kill()
        proc.wait()


def test_gpu_slots_leave_chosen_devices_and_single_gpus_alone(tmp_path):
    slurm = {"CUDA_VISIBLE_DEVICES": "3"}  # as SLURM sets it for a job's allocated GPU
    assert devices.pin_gpu(slurm, count=8, lock_dir=tmp_path) is None and slurm == {"CUDA_VISIBLE_DEVICES": "3"}
    one = {}
    assert devices.pin_gpu(one, count=1, lock_dir=tmp_path) is None and one == {}
    assert devices.try_claim(tmp_path, 1) == 0  # this process holds the only slot: others wait
    with pytest.raises(TimeoutError, match=f"{tmp_path}: all 1 GPU slots stayed taken"):
        devices.claim(tmp_path, 1, poll_s=0.01, timeout_s=0.05)
    devices.release_all()
    assert devices.try_claim(tmp_path, 1) == 0
    devices.release_all()


def test_a_processs_gpu_allocation_is_described_for_its_log():
    # what `lerojd train` logs: the variables that chose its GPUs (SLURM's job step, pin_gpu's slot), or none
    step = {"CUDA_VISIBLE_DEVICES": "0", "SLURM_STEP_GPUS": "0", "SLURM_JOB_ID": "7"}
    assert devices.allocation(step) == "CUDA_VISIBLE_DEVICES=0, SLURM_STEP_GPUS=0"
    assert devices.allocation({}).startswith("none chosen")


class _Payload:
    def __reduce__(self):
        return (Path.touch, (Path(os.environ["PAYLOAD_MARKER"]),))


def test_a_corrupt_index_set_without_a_manifest_is_one_clear_error(tmp_path):
    path = tmp_path / "indices.npz"
    IndexSet(["00000", "00001"], [np.arange(1000), np.arange(500)]).save(path)  # no manifest beside it
    flip_a_byte(path)  # the zip's CRC no longer matches (zipfile.BadZipFile inside numpy)
    with pytest.raises(DataError, match=rf"^{path}: not an index set \(Bad CRC-32"):
        IndexSet.load(path)


def test_untrusted_checkpoints_data_and_yaml_cannot_run_code(tmp_path, monkeypatch):
    marker = tmp_path / "code-ran"
    monkeypatch.setenv("PAYLOAD_MARKER", str(marker))
    evil = tmp_path / "weights.pt"
    torch.save({"format": checkpoint.FORMAT, "model": _Payload()}, evil)  # a pickle that would run code
    with pytest.raises(DataError, match=f"{evil}: not a readable checkpoint"):
        checkpoint.load(evil)
    npz = tmp_path / "indices.npz"
    np.savez(npz, frames=np.array(["00000"]), offsets=np.array([0, 1]), indices=np.array([_Payload()], dtype=object))
    with pytest.raises(DataError, match=f"{npz}: not an index set"):
        IndexSet.load(npz)
    config = tmp_path / "train.yaml"
    config.write_text(f"batch_size: !!python/object/apply:pathlib.Path.touch [{marker}]\n")
    with pytest.raises(LerojdError, match=str(config)):
        load_train_config(config)
    assert not marker.exists()


@pytest.mark.slow
def test_a_config_file_outside_the_project_is_only_read(uninterrupted):
    # the whole workflow ran on `uninterrupted` with its training config in a folder outside the project
    config = yaml.safe_load((uninterrupted / "config.yaml").read_text())
    train_config = Path(config["training"]["config"])
    assert uninterrupted not in train_config.parents and (uninterrupted / R / "test_metrics.json").is_file()
    assert file_state(train_config) == OUTSIDE_BEFORE[train_config]  # same bytes, time stamp and mode
    assert sorted(p.name for p in train_config.parent.iterdir()) == ["train.yaml"]  # nothing written beside it
