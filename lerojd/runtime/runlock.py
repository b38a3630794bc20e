"""One writer per run folder: an exclusive lock that a command holds on the folder it writes into.

Snakemake's own locks do not keep two runs apart for long: every run that ends removes the whole lock folder
(`.snakemake/locks/`), the locks of runs still going included, so a third run can plan and start a training
that another run is still writing (README, "When something goes wrong"). `lerojd train`, `predict` and
`evaluate` therefore take `flock` on `<folder>/.lerojd.lock` for their whole life. The kernel releases it when
the process ends, however it ends (kill -9 included), so a crashed holder never blocks a rerun; a second
process is refused at once with the folder and the holder's pid and host (read from the lock file).

flock works on local file systems and on NFS (Linux maps it onto NFS byte-range locks), the shared folders of
a SLURM cluster. The lock file is removed by its holder as it releases it, so a finished run folder keeps no
trace of it.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import socket
from collections.abc import Iterator
from pathlib import Path

from lerojd.errors import LerojdError

LOCK_FILE = ".lerojd.lock"


class FolderBusy(LerojdError):
    """Another process holds the folder's lock."""


def run_folder(output: str | os.PathLike, weights: str | os.PathLike | None = None) -> Path:
    """The folder whose lock a command writing `output` holds: the run folder of `weights` (the folder that
    holds them) when the output lies inside it, e.g. `lerojd predict`'s `<run>/predictions/test`, else the
    output's own folder."""
    output = Path(output).absolute()
    if weights is not None:
        run = Path(weights).absolute().parent
        if output.is_relative_to(run):
            return run
    return output.parent


def holder(folder: str | os.PathLike) -> str | None:
    """'pid N on host H (command)' of the process holding `folder`'s lock, or None when none holds it."""
    path = Path(folder) / LOCK_FILE
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return _describe(os.read(fd, 4096).decode(errors="replace"))
        fcntl.flock(fd, fcntl.LOCK_UN)
        return None
    finally:
        os.close(fd)


def _describe(text: str) -> str:
    fields = dict(line.split("=", 1) for line in text.splitlines() if "=" in line)
    who = f"pid {fields.get('pid', '?')} on host {fields.get('host', '?')}"
    return f"{who} ({fields['command']})" if fields.get("command") else who


@contextlib.contextmanager
def hold(folder: str | os.PathLike, command: str) -> Iterator[Path]:
    """Hold the exclusive lock of `folder` (created if missing) for the block; FolderBusy if another process
    holds it. `command` names the holder for whoever is refused (e.g. 'lerojd train')."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / LOCK_FILE
    fd = _acquire(path, folder)
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"pid={os.getpid()}\nhost={socket.gethostname()}\ncommand={command}\n".encode(), 0)
        try:
            yield folder
        finally:
            # removed while still held: whoever opens the path afterwards creates a new file (_acquire)
            with contextlib.suppress(OSError):
                os.unlink(path)
    finally:
        os.close(fd)  # releases the lock


def _acquire(path: Path, folder: Path) -> int:
    """An fd of `path` holding its exclusive lock. A lock won on a file that its holder removed meanwhile
    (it opened the old file, the holder unlinked and released it) is no lock of the path: open it again."""
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            who = _describe(os.pread(fd, 4096, 0).decode(errors="replace"))
            os.close(fd)
            raise FolderBusy(f"{folder}: another process writes into this run folder ({who}); refusing to write "
                             "into it at the same time (wait for it to end, or end it)") from None
        try:
            if os.fstat(fd).st_ino == os.stat(path).st_ino:
                return fd
        except FileNotFoundError:
            pass
        os.close(fd)
