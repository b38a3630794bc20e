"""Per-frame index sets in one compact file: the de-duplicated base cloud and every thinned dataset.

File format (`.npz`, no pickles): `frames` (F,) unicode frame ids, `offsets` (F + 1,) int64 and
`indices` (sum of kept,) int32, so that frame i keeps `indices[offsets[i]:offsets[i + 1]]`. For the
base set the indices point into the raw lidar `.bin`; for a thinned set, into the base set's rows.
"""

from __future__ import annotations

import hashlib
import json
import zipfile
from pathlib import Path

import numpy as np

from lerojd.errors import DataError
from lerojd.io import atomic_path, verify_sha256


class IndexSet:
    """Kept indices per frame; `index_set[frame]` -> int array."""

    def __init__(self, frames: list[str], per_frame: list[np.ndarray]):
        if len(frames) != len(per_frame):
            raise ValueError("one index array per frame")
        self.frames = list(frames)
        sizes = np.array([len(a) for a in per_frame], dtype=np.int64)
        self.offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self.indices = (np.concatenate(per_frame) if per_frame else np.zeros(0)).astype(np.int32)
        self._row = {f: i for i, f in enumerate(self.frames)}

    def __getitem__(self, frame: str) -> np.ndarray:
        try:
            i = self._row[frame]
        except KeyError:
            raise DataError(f"frame {frame} is not in this index set") from None
        return self.indices[self.offsets[i]:self.offsets[i + 1]]

    def __contains__(self, frame: str) -> bool:
        return frame in self._row

    def sizes(self) -> np.ndarray:
        return np.diff(self.offsets)

    def save(self, path: str | Path) -> str:
        """Write atomically; returns the SHA-256 of the written file (recorded in manifests)."""
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as fh:
                frames = np.array(self.frames, dtype="U16")
                np.savez(fh, frames=frames, offsets=self.offsets, indices=self.indices)
            digest = hashlib.sha256(tmp.read_bytes()).hexdigest()
        return digest

    @classmethod
    def load(cls, path: str | Path) -> IndexSet:
        path = Path(path)
        if not path.is_file():
            raise DataError(f"{path}: index set is missing")
        verify_against_manifest(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                frames, offsets, indices = list(data["frames"]), data["offsets"], data["indices"]
        except (ValueError, KeyError, OSError, zipfile.BadZipFile) as err:  # a corrupt zip, without a manifest
            raise DataError(f"{path}: not an index set ({err})") from None
        out = cls.__new__(cls)
        out.frames, out.offsets, out.indices = [str(f) for f in frames], offsets, indices
        out._row = {f: i for i, f in enumerate(out.frames)}
        if len(offsets) != len(frames) + 1 or offsets[-1] != len(indices):
            raise DataError(f"{path}: offsets do not match indices (corrupt index set)")
        return out


def verify_against_manifest(path: Path) -> None:
    """Refuse an index set whose bytes differ from the SHA-256 its stage recorded in the manifest beside it."""
    manifest = path.with_name("manifest.json")
    if not manifest.is_file():
        return
    try:
        recorded = json.loads(manifest.read_text()).get("sha256")
    except (ValueError, AttributeError) as err:
        raise DataError(f"{manifest}: not a manifest ({err})") from None
    if recorded:
        verify_sha256(path, recorded, manifest)
