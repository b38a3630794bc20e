"""A training's own test predictions and their evaluation, handed over to `lerojd predict` and `lerojd evaluate`.

A training ends with its selected model, the test frames and the evaluator in memory. `lerojd train
--handoff DIR` writes that model's test prediction files and their evaluation into DIR, each beside a key:
the digest of every input that fixes the result (the code the command runs, the weights, the split, the lidar index
sets, the ground truth and the options). `lerojd predict --handoff DIR` and `lerojd evaluate --handoff DIR`
compute the key of their own call and, when it is the stored one, copy the stored result instead of computing
it again: the same files, without a second process that imports torch and reloads the model and the frames
(the two jobs took 5.2 s a run in the study on a 2-core CPU, now about 0.2 s; docs/protocol.md, section 8.5).

Any difference recomputes: another weights file, a changed module the command runs (its import closure,
lerojd.runtime.code: the same files its workflow rule declares, so a post-processing change re-runs the
prediction rule and it predicts afresh), other options, a stored result that fails its checksums. This
module imports neither torch nor the evaluator, so a hand-over costs a Python start-up.

What the key does not cover: the point clouds under the data root (it records the root's path). The
weights' digest ties a stored result to the training that wrote it, which read that root; the workflow
re-runs a training when its data change.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path

from lerojd.data.vod import read_frame_ids
from lerojd.errors import DataError
from lerojd.io import FOLDER_MANIFEST, file_digest, sha256_file, verify_folder_manifest, write_json
from lerojd.runtime.code import command_code, files_digest

PREDICTIONS = "predictions"  # DIR/predictions/: the test prediction files (with their manifest)
METRICS = "metrics.json"  # DIR/metrics.json: their evaluation, as `lerojd evaluate --out` writes it
CHECKSUM = "sha256"  # a stored file's checksum, in its key file


@functools.cache
def package_digest(command: str) -> str:
    """The identity of the code `lerojd <command>` runs (lerojd.runtime.code): the files of its import closure,
    the same files the workflow's rule declares as its code inputs."""
    return files_digest(command_code(command))


def predict_key(*, weights, data_root, split_file, base, thin, modality: str | None, batch_size: int | None,
                device: str | None) -> dict:
    """What fixes `lerojd predict`'s files (None options: the model's own modality, batch size, device); None
    when a file is missing (the prediction itself then says which)."""
    try:
        return {"result": "predictions", "package": package_digest("predict"), "weights": sha256_file(weights),
                "data_root": str(Path(data_root).resolve()), "split": sha256_file(split_file),
                "base": file_digest(base), "thin": file_digest(thin), "modality": modality, "batch_size": batch_size,
                "device": device}
    except OSError:
        return None


def evaluate_key(*, pred_dir, gt_dir, frames_file, regions_file, recall_points: int, iou: str) -> dict | None:
    """What fixes `lerojd evaluate`'s metrics; None when it cannot be known cheaply (no --frames, prediction
    files without a manifest or that fail it, a missing ground-truth file: the evaluation then says what is
    wrong). The manifest stands for the files only once they are checked against it, as the evaluation does."""
    if frames_file is None or not (Path(pred_dir) / FOLDER_MANIFEST).is_file():
        return None
    try:
        verify_folder_manifest(pred_dir)
        gt = hashlib.sha256()
        for frame in read_frame_ids(frames_file):
            gt.update(f"{frame} {sha256_file(Path(gt_dir) / f'{frame}.txt')}\n".encode())
        return {"result": "metrics", "package": package_digest("evaluate"),
                "predictions": sha256_file(Path(pred_dir) / FOLDER_MANIFEST), "ground_truth": gt.hexdigest(),
                "frames": sha256_file(frames_file), "regions": file_digest(regions_file),
                "recall_points": recall_points, "iou": iou}
    except (OSError, ValueError, DataError):
        return None


def _key_path(folder: Path, name: str) -> Path:
    return folder / f"{Path(name).stem}.key.json"


def clear(folder: str | os.PathLike) -> None:
    """Remove an earlier hand-over (its keys first, so that a half-removed one is never taken)."""
    folder = Path(folder)
    for name in (PREDICTIONS, METRICS):
        _key_path(folder, name).unlink(missing_ok=True)
    shutil.rmtree(folder / PREDICTIONS, ignore_errors=True)
    (folder / METRICS).unlink(missing_ok=True)


def store_key(folder: str | os.PathLike, name: str, key: dict) -> None:
    """Record the key of the result `name`, written before (a file's key also holds its checksum; a folder
    has its manifest): from now on it can be taken over."""
    result = Path(folder) / name
    checksum = {} if result.is_dir() else {CHECKSUM: sha256_file(result)}
    write_json(_key_path(Path(folder), name), {**key, **checksum})


def take(folder: str | os.PathLike, name: str, key: dict | None, destination: str | os.PathLike) -> str | None:
    """Copy the stored result `name` to `destination` if its key is `key`; returns why not, or None if taken.

    `destination` appears whole or not at all, as the command's own output would.
    """
    folder, destination = Path(folder), Path(destination)
    source, key_path = folder / name, _key_path(folder, name)
    if key is None:
        return "its key cannot be computed for this call"
    try:
        stored = json.loads(key_path.read_text())
    except FileNotFoundError:
        return f"{key_path} does not exist"
    except ValueError:
        stored = None
    if not isinstance(stored, dict):
        return f"{key_path} is not a key"
    checksum = stored.pop(CHECKSUM, None)
    if stored != key:
        changed = sorted(k for k in set(stored) | set(key) if stored.get(k) != key.get(k))
        return f"this call differs from the stored one in: {', '.join(changed)}"
    try:
        if source.is_dir():
            if not (source / FOLDER_MANIFEST).is_file():
                return f"{source} has no {FOLDER_MANIFEST}"
            verify_folder_manifest(source)
        elif sha256_file(source) != checksum:
            return f"{source} fails its checksum"
    except (DataError, OSError) as err:
        return str(err)
    _copy_atomically(source, destination)
    return None


def _copy_atomically(source: Path, destination: Path) -> None:
    try:
        destination.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{destination.name}.", dir=destination.parent))
    except OSError as err:
        raise DataError(f"{destination}: cannot write ({err.strerror or err})") from err
    try:
        staged = tmp / destination.name
        if source.is_dir():
            shutil.copytree(source, staged)
        else:
            shutil.copyfile(source, staged)
        if destination.is_dir():
            shutil.rmtree(destination)
        os.replace(staged, destination)
    except OSError as err:
        raise DataError(f"{destination}: cannot write ({err.strerror or err})") from err
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
