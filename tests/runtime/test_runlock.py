"""One writer per run folder (lerojd.runtime.runlock): a second process is refused with the folder and the holder's pid,
the kernel frees the lock of a killed holder, and `lerojd train` holds its run folder for its whole life."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from lerojd.runtime import runlock

HOLD = textwrap.dedent("""
    import sys, time
    from lerojd.runtime import runlock
    with runlock.hold(sys.argv[1], "a test holder"):
        print("held", flush=True)
        time.sleep(60)
""")


@pytest.fixture
def held(tmp_path):
    """A folder whose lock another process holds (killed at the end)."""
    folder = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-c", HOLD, str(folder)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline() == "held\n"
    yield folder, proc
    proc.kill()
    proc.wait()


def test_a_second_process_is_refused_with_the_folder_and_the_holders_pid(held):
    folder, proc = held
    with pytest.raises(runlock.FolderBusy) as refused:
        with runlock.hold(folder, "lerojd train"):
            pytest.fail("two holders")
    message = str(refused.value)
    assert message.startswith(f"{folder}: another process writes into this run folder (pid {proc.pid} on host ")
    assert "(a test holder)" in message
    assert runlock.holder(folder).startswith(f"pid {proc.pid} on host ")


def test_a_killed_holder_frees_the_folder(held):
    folder, proc = held
    proc.send_signal(signal.SIGKILL)  # no clean-up code runs: the kernel releases the lock
    proc.wait()
    assert runlock.holder(folder) is None
    with runlock.hold(folder, "lerojd train"):
        assert runlock.holder(folder) is not None  # held by this process now


def test_the_lock_file_goes_with_its_holder_and_a_folder_is_free_again(tmp_path):
    folder = tmp_path / "run"
    assert runlock.holder(folder) is None  # no folder, no lock file: nobody holds it
    with runlock.hold(folder, "one"):
        assert (folder / runlock.LOCK_FILE).read_text().startswith(f"pid={os.getpid()}\n")
    assert not (folder / runlock.LOCK_FILE).exists() and runlock.holder(folder) is None
    with runlock.hold(folder, "two"):
        pass


def test_a_lock_won_on_a_removed_lock_file_is_taken_again_on_the_path(tmp_path, monkeypatch):
    """A process that opened the lock file before its holder removed it and released it wins the lock of a
    file no path names: it must open the path again, or it and a later process would both hold 'the lock'."""
    folder = tmp_path / "run"
    folder.mkdir()
    opened = []
    real_open = os.open

    def open_then_lose_the_race(path, flags, mode=0o777):
        fd = real_open(path, flags, mode)
        opened.append(path)
        if len(opened) == 1:  # the first open: its file is removed (by the holder that ends) before flock
            os.unlink(path)
        return fd

    monkeypatch.setattr(os, "open", open_then_lose_the_race)
    with runlock.hold(folder, "lerojd train"):
        assert len(opened) == 2  # the path opened again after the lock was won on the removed file
        assert (folder / runlock.LOCK_FILE).read_text().startswith(f"pid={os.getpid()}\n")


def test_run_folder_of_an_output_inside_the_runs_folder_is_the_run():
    assert runlock.run_folder("r/run/predictions/test", "r/run/weights.pt") == Path("r/run").absolute()
    assert runlock.run_folder("elsewhere/test", "r/run/weights.pt") == Path("elsewhere").absolute()
    assert runlock.run_folder("r/run/test_metrics.json") == Path("r/run").absolute()


def test_train_refuses_a_run_folder_another_process_writes(held, tmp_path, capsys):
    """`lerojd train` takes the lock before it touches anything: no log, no checkpoint of a second writer."""
    from lerojd.cli import main as lerojd

    folder, proc = held
    status = lerojd(["train", "--data-root", str(tmp_path / "vod"), "--split-dir", str(tmp_path),
                     "--modality", "R", "--model-config", "config/models/pointpillars.yaml", "--scale", "small",
                     "--train-config", "config/train/quick.yaml", "--weights-out", str(folder / "weights.pt"),
                     "--metrics-out", str(folder / "metrics.json"), "--log", str(folder / "train.log"),
                     "--checkpoint-dir", str(folder / "checkpoints")])
    assert status == 2
    err = capsys.readouterr().err
    assert f"lerojd train: error: {folder}: another process writes into this run folder (pid {proc.pid}" in err
    assert sorted(p.name for p in folder.iterdir()) == [runlock.LOCK_FILE]  # nothing written
