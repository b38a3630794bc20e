"""The devkit's three real VoD frames (tests/support/data/vod_example, see its README) laid out as a VoD root."""

from __future__ import annotations

import shutil
from pathlib import Path

FRAMES = ("00549", "01047", "01201")
SOURCE = Path(__file__).parent / "data" / "vod_example"


def write_vod_example(root: Path, train: tuple[str, ...] = FRAMES[:2], val: tuple[str, ...] = FRAMES[2:],
                      rename: dict[str, str] | None = None) -> Path:
    """Copy the real frames into `root` in the layout lerojd and the release read; returns `root`.

    radar/ and radar_5frames/ both get the single radar scan, calib and the lidar's KITTI labels (the stand-ins
    of the release's layout); `rename` maps a real frame id to the id it gets in `root` (e.g. to make frames
    consecutive); ImageSets list `train` and `val` (real ids).
    """
    rename = rename or {}
    for frame in FRAMES:
        new = rename.get(frame, frame)
        copies = [(f"lidar/training/{sub}/{frame}.{ext}", [f"lidar/training/{sub}/{new}.{ext}"])
                  for sub, ext in (("velodyne", "bin"), ("calib", "txt"), ("label_2", "txt"), ("pose", "json"))]
        copies += [(f"radar/training/{sub}/{frame}.{ext}", [f"{d}/training/{sub}/{new}.{ext}"
                                                              for d in ("radar", "radar_5frames")])
                   for sub, ext in (("velodyne", "bin"), ("calib", "txt"))]
        copies += [(f"lidar/training/label_2/{frame}.txt", [f"{d}/training/label_2/{new}.txt"
                                                            for d in ("radar", "radar_5frames")])]
        for src, targets in copies:
            for target in targets:
                (root / target).parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(SOURCE / src, root / target)
    for sensor in ("lidar", "radar", "radar_5frames"):
        sets = root / sensor / "ImageSets"
        sets.mkdir(parents=True, exist_ok=True)
        for name, ids in (("train", train), ("val", val)):
            (sets / f"{name}.txt").write_text("".join(f"{rename.get(i, i)}\n" for i in ids))
    return root
