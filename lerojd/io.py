"""Atomic writes: no stage leaves a partial output (write to a temporary name, then rename); checksums that
catch a file changed after it was written (a truncated copy, a flipped bit) before it is used."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import yaml

from lerojd.errors import DataError

# PyYAML's safe loader in C where the wheel has libyaml (the same documents, the same safety: no Python objects);
# the pure-Python one took most of the YAML time of each planning.
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def safe_load_yaml(text: str):
    """yaml.safe_load, with the C loader when there is one."""
    return yaml.load(text, Loader=SAFE_LOADER)  # noqa: S506 - a safe loader, like yaml.safe_load

FOLDER_MANIFEST = "SHA256SUMS.json"  # {file name: sha256} of a folder output (e.g. prediction files)
# What rebuilds a corrupt output, appended to every message that refuses one. Deleting it does not: Snakemake
# then sees the outputs made from it and plans nothing (README, "When something goes wrong").
REBUILD_HINT = ("`lerojd verify` in the workflow directory names every corrupt output and the `snakemake "
                "--forcerun` that rebuilds it and what was made from it (--rebuild runs it)")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside `path`; rename it onto `path` only if the block succeeds."""
    path = Path(path)
    tmp_path = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp" + path.suffix, dir=path.parent)
        os.close(fd)
        tmp_path = Path(tmp)
        os.chmod(tmp_path, 0o666 & ~_umask())  # mkstemp makes 0600; outputs get the usual permissions
        yield tmp_path
        os.replace(tmp_path, path)
    except OSError as err:
        # a full disk, a read-only or missing folder: one clear error naming the output (and no partial file)
        raise DataError(f"{path}: cannot write ({err.strerror or err})") from err
    finally:
        if tmp_path is not None and tmp_path.exists():
            tmp_path.unlink()


def sha256_file(path: str | os.PathLike) -> str:
    """SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def file_digest(path: str | os.PathLike | None) -> str | None:
    """SHA-256 of a file's bytes, or None for no file (an optional input of a run)."""
    return None if path is None else sha256_file(path)


def verify_sha256(path: str | os.PathLike, expected: str, recorded_in: str | os.PathLike) -> None:
    """Refuse a file whose bytes are not the ones recorded when it was written."""
    if sha256_file(path) != expected:
        raise DataError(f"{path}: corrupt or changed since it was written (its SHA-256 differs from the one "
                        f"recorded in {recorded_in}); {REBUILD_HINT}")


def write_folder_manifest(folder: str | os.PathLike) -> None:
    """Record the SHA-256 of every file of `folder` in its FOLDER_MANIFEST (call before publishing it)."""
    folder = Path(folder)
    sums = {p.name: sha256_file(p) for p in sorted(folder.iterdir())
            if p.is_file() and p.name != FOLDER_MANIFEST and not p.name.startswith(".")}
    write_json(folder / FOLDER_MANIFEST, sums)


def verify_folder_manifest(folder: str | os.PathLike) -> None:
    """Check a folder against its FOLDER_MANIFEST (when it has one): no file changed, missing or added."""
    folder = Path(folder)
    manifest = folder / FOLDER_MANIFEST
    if not manifest.is_file():
        return
    try:
        sums = json.loads(manifest.read_text())
    except ValueError as err:
        raise DataError(f"{manifest}: not a checksum manifest ({err}); {REBUILD_HINT}") from None
    # hidden files are not part of the output (Snakemake stamps directory outputs with .snakemake_timestamp)
    present = {p.name for p in folder.iterdir() if p.is_file() and p.name != FOLDER_MANIFEST
               and not p.name.startswith(".")}
    for name in sorted(present - set(sums)):
        raise DataError(f"{folder / name}: not recorded in {manifest} (added after the folder was written); "
                        f"{REBUILD_HINT}")
    for name, expected in sums.items():
        if name not in present:
            raise DataError(f"{folder / name}: missing (recorded in {manifest}); {REBUILD_HINT}")
        verify_sha256(folder / name, expected, manifest)


def plain(value):
    """Tuples -> lists, recursively, so that a config dict survives a JSON / YAML round trip unchanged."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    return value


def write_json(path: str | os.PathLike, obj) -> None:
    """Write `obj` as indented JSON, atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(obj, indent=2, sort_keys=False) + "\n")


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write a text file atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)
