"""`lerojd anchor-heights`: a model config whose anchor bottom heights are measured on a dataset's training
ground truth (the per-class median of the box bottom z in the radar frame, rounded to 0.05 m).

The shipped heights were measured on the mini-VoD (config/models/pointpillars.yaml says how); a real VoD
rig puts the ground elsewhere in the radar frame, so a paper-scale run measures its own (config key
`model.anchor_heights: measure`). The output is the input YAML with only `bottom_height` replaced, plus a
comment with the measured medians and box counts.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import yaml

from lerojd.commands import DATA_ROOT_HELP
from lerojd.data.boxes import label_boxes_in_radar
from lerojd.data.vod import VodLayout, read_frame_ids, read_labels
from lerojd.errors import ConfigError, DataError
from lerojd.io import write_text
from lerojd.models.parts.anchors import anchor_bottom_heights_from_boxes

STEP = 0.05  # m: the rounding of the shipped values


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data-root", type=Path, required=True, help=DATA_ROOT_HELP)
    parser.add_argument("--frames", type=Path, required=True, help="image set to measure on (the train split)")
    parser.add_argument("--model-config", type=Path, required=True, help="model config to copy")
    parser.add_argument("--out", type=Path, required=True, help="model config with measured anchor heights")


def measured_heights(layout: VodLayout, frames: list[str], classes: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """(median bottom z per class [m, radar frame], box count per class) over `frames`."""
    boxes, labels = [], []
    for frame in frames:
        gt = read_labels(layout.label(frame))
        keep = np.isin(gt.name, classes)
        if keep.any():
            boxes.append(label_boxes_in_radar(gt.select(keep), layout.calib(frame)))
            labels.append(np.array([classes.index(n) for n in gt.name[keep]]))
    if not boxes:
        raise DataError("no ground-truth box of an anchor class in the frames measured")
    labels_all = np.concatenate(labels)
    heights = anchor_bottom_heights_from_boxes(np.concatenate(boxes), labels_all, len(classes))
    return heights, np.bincount(labels_all, minlength=len(classes))


def main(args: argparse.Namespace) -> None:
    doc = yaml.safe_load(args.model_config.read_text())
    anchors = (doc or {}).get("base", {}).get("anchors")
    if not anchors:
        raise ConfigError(f"{args.model_config}: no base.anchors to measure")
    classes = [a["name"] for a in anchors]
    heights, counts = measured_heights(VodLayout(args.data_root), read_frame_ids(args.frames), classes)
    blocks = [anchors] + [s["anchors"] for s in (doc.get("scales") or {}).values() if s and "anchors" in s]
    for block in blocks:
        for anchor in block:
            height = heights[classes.index(anchor["name"])]
            if np.isfinite(height):  # a class without boxes keeps the configured height (said in the note)
                anchor["bottom_height"] = round(round(float(height) / STEP) * STEP, 2)
    note = ", ".join(f"{c} {h:.3f} m ({n} boxes)" if n else f"{c}: no boxes, configured value kept"
                     for c, h, n in zip(classes, heights, counts, strict=True))
    write_text(args.out, f"# {args.model_config.name} with anchor bottom heights measured by `lerojd anchor-heights` "
                         f"on {args.frames}:\n# radar-frame medians {note}\n" + yaml.safe_dump(doc, sort_keys=False))
    print(f"anchor-heights: {note}")
