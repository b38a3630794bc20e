"""Mutation testing: apply small deliberate bugs to a scratch copy of the repository, one at a time, and
report which of them the test suite catches.

    .venv/bin/python benchmarks/mutations.py --check          # every snippet applies; mutants per module
    .venv/bin/python benchmarks/mutations.py --list           # the mutants and the tests each one runs
    .venv/bin/python benchmarks/mutations.py                  # every mutant against its own tests
    .venv/bin/python benchmarks/mutations.py --whole-suite    # ... then the whole suite for each survivor
    .venv/bin/python benchmarks/mutations.py --module lerojd/data/thinout.py --module lerojd/data/dataset.py
    .venv/bin/python benchmarks/mutations.py --only selection-keeps-last-epoch --only anchor-z-offset --whole-suite

A mutant is the kind of bug a refactor makes (off by one, swapped operands or columns, a wrong frame, a seed
or key that loses one of its inputs, a threshold on the wrong side or on the wrong quantity, a reduction over
the wrong axis), named by the behaviour it breaks, with the tests that should catch it. Every module of
`lerojd/` that holds logic has at least three (`--check` lists any that has fewer); the package `__init__`
files and the commands that only parse arguments and call one core
function (`MODULES_WITHOUT_LOGIC`) have none.

The working tree (not the last commit: uncommitted work is what is being checked) is copied with
`shutil.copytree` into a temporary folder, leaving out results, .git and caches, with a link to this
repository's .venv in place of a copy (the tests run the checkout's `.venv/bin/...`). First the
tests of every chosen mutant run there unchanged and must pass; then, for each mutant, one snippet of
one file is replaced (it must occur exactly once), that mutant's tests run with this repository's
.venv python (stopping at the first failure), and the file is restored. A mutant is caught when pytest
fails; it survives its tests when every one passes. `--whole-suite` then runs the whole suite (`tests/`,
as `make test`) on each survivor, so that a survivor is a gap of the suite and not of its test list: it is
"caught by the suite" or SURVIVED; the test that caught it runs once more without the mutant, and one that
fails there too (a broken copy, a flaky test) makes the result an error, not a catch. The scratch copy
comes first on PYTHONPATH, and the runner checks that `lerojd` is imported from it (not from the editable
install's tree). `--jobs N` runs N mutants at a time,
each in its own copy. Prints Markdown tables (mutant, module, tests, result, the first failing test,
seconds) and the share caught; `--markdown FILE` also writes them there. The surviving mutants the suite
cannot catch (equivalent ones) are listed, with the reason, in docs/conventions.md, section 11.

Mutants anchor on source text. Those of the modules in `MOVING_MODULES` (changed by other branches while
these were written) form their own table, so that they can be re-anchored after a merge: `--check` names a
snippet that no longer occurs exactly once.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import os
import queue
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PYTHON = REPO / ".venv" / "bin" / "python"
IGNORE = shutil.ignore_patterns(".venv", "results", ".git", "__pycache__", ".pytest_cache", ".ruff_cache",
                                ".snakemake", "*.egg-info", "*.pyc")
TIMEOUT_S = 900  # per pytest run of a mutant's own tests
SUITE_TIMEOUT_S = 3600  # per whole-suite run
WHOLE_SUITE = ("tests",)
# Modules other branches were changing when these mutants were written: their snippets may need re-anchoring.
MOVING_MODULES = ("lerojd/data/boxes.py", "lerojd/data/vod.py", "lerojd/data/synth/", "lerojd/commands/split.py",
                  "lerojd/kd/", "lerojd/report/", "lerojd/commands/fig_")
# Modules without logic of their own: package __init__ files (imports), a re-export, and commands that parse
# arguments and call one core function (which has the mutants).
MODULES_WITHOUT_LOGIC = ("lerojd/commands/aggregate.py", "lerojd/commands/bootstrap.py",
                         "lerojd/commands/dedup.py", "lerojd/commands/link_vod.py", "lerojd/commands/synth.py",
                         "lerojd/commands/tables.py", "lerojd/commands/train.py",
                         "lerojd/commands/fig_frame.py", "lerojd/commands/fig_mstm.py",
                         "lerojd/commands/record_study.py")
# Modules with logic but fewer than three distinct behaviours to break: path -> why.
FEWER_MUTANTS: dict[str, str] = {
    "lerojd/commands/check_config.py": "parses KEY=PATH only; its checks are lerojd/study/validate.py's mutants",
}


@dataclass(frozen=True)
class Mutant:
    name: str
    file: str  # path relative to the repository root
    old: str  # snippet that must occur exactly once in `file`
    new: str  # its replacement: the bug
    tests: tuple[str, ...]  # pytest arguments (files or node ids) that should catch it
    why: str  # the behaviour it breaks, in words

    @property
    def moving(self) -> bool:
        return self.file.startswith(MOVING_MODULES)


TRAIN_TESTS = ("tests/test_train.py",)
OVERFIT = "tests/test_models_overfit.py"

ISSUE7 = (
    # --- the bugs of issue 7 ------------------------------------------------------------------------
    Mutant("predict-writes-no-detections", "lerojd/data/predictions.py",
           'write_prediction_file(tmp / f"{frame}.txt", labels[frame])',
           'write_prediction_file(tmp / f"{frame}.txt", labels[frame].select(labels[frame].score > 1.0))',
           TRAIN_TESTS, "`lerojd predict` writes empty prediction files"),
    Mutant("selection-keeps-last-epoch", "lerojd/training/engine.py",
           "improved = score is not None and score > self.best_score", "improved = True",
           TRAIN_TESTS, "model selection always keeps the last epoch"),
    Mutant("selection-on-test-split", "lerojd/training/engine.py",
           'val = evaluate_split(self.evaluated, self.data["val"], self.val_gt, self.device,',
           'val = evaluate_split(self.evaluated, self.data["test"], ground_truth(self.data["test"]), self.device,',
           TRAIN_TESTS, "model selection scores the test split instead of val"),
    Mutant("direction-bin-flipped", "lerojd/models/parts/postprocess.py",
           "+ dir_offset + period * dir_labels", "+ dir_offset + period * (1 - dir_labels)",
           (OVERFIT,), "decoding takes the other direction bin: every heading off by pi"),
    Mutant("ry-sign-flipped", "lerojd/data/boxes.py",
           "yaw_lidar = -(np.asarray(ry, dtype=np.float64).reshape(-1) + np.pi / 2)",
           "yaw_lidar = np.asarray(ry, dtype=np.float64).reshape(-1) - np.pi / 2",
           (OVERFIT,), "labels -> sensor boxes with the sign of ry flipped"),
    Mutant("sensor-yaw-ignored", "lerojd/data/boxes.py",
           "yaw = np.arctan2(heading[:, 1], heading[:, 0])", "yaw = -ry - np.pi / 2",
           (OVERFIT,), "labels -> sensor boxes keep the lidar-frame yaw, ignoring the sensor's yaw against the lidar"),
    Mutant("anchor-z-offset", "lerojd/models/parts/anchors.py",
           "out[..., 2] = (bottom_heights + sizes[:, 2] / 2).view(1, 1, k, 1).float()",
           "out[..., 2] = bottom_heights.view(1, 1, k, 1).float()",
           (OVERFIT,), "anchor centres at the anchor bottom instead of half a height above it"),
    Mutant("code-weights-after-smooth-l1", "lerojd/models/parts/losses.py",
           "loc = smooth_l1((pred_s - tgt_s) * code_weights, smooth_l1_beta)",
           "loc = smooth_l1(pred_s - tgt_s, smooth_l1_beta) * code_weights",
           ("tests/test_models_losses.py",), "box-regression code weights applied after the smooth-L1"),
    Mutant("libm-fallback-silent", "lerojd/ops/rotated_iou.py",
           "    if trig == \"libm\":  # asked for the devkit's trig", "    if False:  # asked for the devkit's trig",
           ("tests/test_rotated_iou.py",), "float64 trig replaces libm's without a warning"),
    Mutant("sr-bin-closed-at-30m", "lerojd/evaluation/protocol.py",
           '"sr": {"z": [0.0, 30.0]},', '"sr": {"z": [0.0, 30.0], "closed": True},',
           ("tests/test_evaluate.py", "tests/test_evaluate_devkit.py"), "a box at exactly 30 m counted in SR too"),
    Mutant("mr-bin-to-55m", "lerojd/evaluation/protocol.py",
           '"mr": {"z": [30.0, 50.0]},', '"mr": {"z": [30.0, 55.0]},',
           ("tests/test_evaluate.py::test_range_bins_hold_the_boxes_on_their_side_of_0_30_and_50_m",
            "tests/test_evaluate_devkit.py"), "the mid-range bin reaches 55 m"),
    Mutant("bins-exclude-lower-bound", "lerojd/evaluation/protocol.py",
           "inside &= v >= lo", "inside &= v > lo",
           ("tests/test_evaluate.py::test_range_bins_hold_the_boxes_on_their_side_of_0_30_and_50_m",
            "tests/test_evaluate_devkit.py"), "a box at exactly 0 m (30 m) left out of SR (MR)"),
    # the same bin bugs against the devkit comparison alone (its bins no longer come from lerojd)
    Mutant("sr-bin-closed-at-30m-vs-devkit", "lerojd/evaluation/protocol.py",
           '"sr": {"z": [0.0, 30.0]},', '"sr": {"z": [0.0, 30.0], "closed": True},',
           ("tests/test_evaluate_devkit.py",), "a box at exactly 30 m counted in SR too"),
    Mutant("bins-exclude-lower-bound-vs-devkit", "lerojd/evaluation/protocol.py",
           "inside &= v >= lo", "inside &= v > lo",
           ("tests/test_evaluate_devkit.py",), "a box at exactly 0 m (30 m) left out of SR (MR)"),
    # --- more selection, resume and test-evaluation bugs -----------------------------------------------
    Mutant("selection-ties-keep-the-later-epoch", "lerojd/training/engine.py",
           "improved = score is not None and score > self.best_score",
           "improved = score is not None and score >= self.best_score",
           TRAIN_TESTS, "an epoch that only equals the best replaces it"),
    Mutant("val-from-ignored-by-the-stopping-rule", "lerojd/training/engine.py",
           "if epochs_done < max(cfg.min_epochs, cfg.first_val_epoch(max_epochs)):",
           "if epochs_done < cfg.min_epochs:",
           TRAIN_TESTS, "a run may stop before its first validated epoch, with no selected model"),
    Mutant("resume-before-the-first-val-starts-afresh", "lerojd/training/engine.py",
           "(self.best_path.is_file() or not validated_yet)", "self.best_path.is_file()",
           ("tests/test_faults.py::test_sigkill_mid_training_then_the_same_command_resumes_and_matches_an_"
            "uninterrupted_run",),
           "a run killed before its first validated epoch (no best.pt yet) restarts from epoch 0"),
    Mutant("val-from-epoch-one-late", "lerojd/training/engine.py",
           "validated = self.epoch >= cfg.first_val_epoch(self.max_epochs)",
           "validated = self.epoch > cfg.first_val_epoch(self.max_epochs)",
           TRAIN_TESTS, "the first epoch that val_from allows is not validated"),
    Mutant("test-scored-with-last-weights", "lerojd/training/engine.py",
           '        best = checkpoint.load(self.best_path)\n        self.evaluated.load_state_dict(best["model"])\n',
           "        best = checkpoint.load(self.best_path)\n",
           TRAIN_TESTS, "the test split is evaluated with the last epoch's weights, not the selected one's"),
    Mutant("weights-out-are-the-last-epochs", "lerojd/training/engine.py",
           "checkpoint.save(spec.weights_out, {k: v for k, v in best.items()",
           "checkpoint.save(spec.weights_out, {k: v for k, v in self.checkpoint().items()",
           TRAIN_TESTS, "the written weights are the last epoch's"),
    Mutant("resume-forgets-the-optimiser", "lerojd/training/engine.py",
           '        self.optimizer.load_state_dict(last["optimizer"])\n', "",
           TRAIN_TESTS, "a resumed run restarts Adam's moments"),
    Mutant("resume-forgets-the-trainer-state", "lerojd/training/engine.py",
           'self.state = TrainerState.from_dict(last["trainer"])', "pass",
           TRAIN_TESTS, "a resumed run forgets its best epoch and history"),
    Mutant("patience-off-by-one", "lerojd/training/engine.py",
           "epochs_done - best_epoch < cfg.patience", "epochs_done - best_epoch <= cfg.patience",
           TRAIN_TESTS, "early stopping waits one epoch too many"),
    Mutant("direction-target-offset-sign", "lerojd/models/parts/losses.py",
           "offset_rot = limit_period(yaw - dir_offset, 0.0, 2 * math.pi)",
           "offset_rot = limit_period(yaw + dir_offset, 0.0, 2 * math.pi)",
           ("tests/test_models_losses.py", OVERFIT), "direction targets binned about the wrong offset"),
    Mutant("sensor-yaw-ignored-on-output", "lerojd/data/boxes.py",
           "return loc, np.column_stack([h, w, l]), _wrap(-yaw_lidar - np.pi / 2)",
           "return loc, np.column_stack([h, w, l]), _wrap(-yaw - np.pi / 2)",
           (OVERFIT,), "sensor boxes -> camera labels ignoring the sensor's yaw against the lidar"),
)


# ============================================================================================================
# Every other module of lerojd/ (issue 23). `M` adds a mutant; the tests named are the fast ones that should
# catch it (the whole-suite mode checks the rest of the suite for the survivors).
# ============================================================================================================

_ADDED: list[Mutant] = []


def M(name: str, file: str, old: str, new: str, tests: tuple[str, ...], why: str) -> None:  # noqa: N802
    _ADDED.append(Mutant(name, file, old, new, tuple(tests), why))


# --- lerojd/data/thinout.py -------------------------------------------------------------------------------------
THIN = "tests/test_thinout.py"
MAT = "tests/test_materialise.py"
M("thin-step-not-in-the-seed", "lerojd/data/thinout.py",
  "np.random.SeedSequence([*entropy, int(step)])", "np.random.SeedSequence(entropy)",
  (f"{THIN}::test_steps_draw_from_different_streams",), "every halving step draws the same stream")
M("thin-frame-not-in-the-seed", "lerojd/data/thinout.py",
  "entropy = [int(v) for v in seed] if isinstance(seed, tuple) else [int(seed)]",
  "entropy = [int(seed[0])] if isinstance(seed, tuple) else [int(seed)]",
  (f"{THIN}::test_tuple_seed_per_frame",), "a tuple seed keeps only its first part: every frame draws alike")
M("knn-keeps-the-farthest", "lerojd/data/thinout.py",
  'np.argsort(distance, kind="stable")', 'np.argsort(-distance, kind="stable")',
  (f"{THIN}::test_knn_keeps_the_points_nearest_the_radar",), "knn keeps the points farthest from the radar")
M("voxel-pool-skips-rank-p-min", "lerojd/data/thinout.py",
  "pool = grouped[rank_in_voxel >= p_min]", "pool = grouped[rank_in_voxel > p_min]",
  (f"{THIN}::test_voxel_halve_matches_loop_reference",), "each voxel keeps p_min + 1 points, not p_min")
M("voxel-p-min-share-strict", "lerojd/data/thinout.py",
  "ok = (share.denominator * dense_points >= share.numerator * n)",
  "ok = (share.denominator * dense_points > share.numerator * n)",
  (f"{THIN}::test_voxel_p_min_hand_cases", f"{THIN}::test_voxel_p_min_matches_brute_force_on_random_counts"),
  "p_min needs more than 75 % of the points in dense voxels (the release's >, not the paper's >=)")
M("fraction-1-256-refused", "lerojd/data/thinout.py",
  "if d == 1 << k and k <= MAX_EXPONENT:", "if d == 1 << k and k < MAX_EXPONENT:",
  (f"{THIN}::test_fraction_spellings",), "the fraction 1/256 is refused")
M("voxel-keys-collide", "lerojd/data/thinout.py",
  "dims = ijk.max(axis=0) + 1", "dims = ijk.max(axis=0)",
  (f"{THIN}::test_voxel_halve_matches_loop_reference",), "the voxel key's strides are one short: voxels merge")

# --- lerojd/data/dedup.py -----------------------------------------------------------------------------------
DEDUP = "tests/test_split_dedup.py"
M("crop-keeps-the-far-edge", "lerojd/data/dedup.py",
  "(xyz[:, 0] < x_max)", "(xyz[:, 0] <= x_max)",
  (DEDUP, "tests/test_crop_and_split.py"), "a point at exactly x_max (51.2 m) is kept by the open crop")
M("crop-y-max-on-x", "lerojd/data/dedup.py",
  "(xyz[:, 1] < y_max)", "(xyz[:, 0] < y_max)",
  (DEDUP,), "the crop's upper y bound is tested on x")
M("base-rows-of-the-cropped-cloud", "lerojd/data/dedup.py",
  "kept = inside[unique_rows(points[inside])]", "kept = unique_rows(points[inside])",
  (DEDUP,), "base indices point into the cropped rows, not the raw file's")
M("crop-in-the-wrong-frame", "lerojd/data/dedup.py",
  "else transform_points(T_crop_lidar, points[:, :3])",
  "else transform_points(np.linalg.inv(T_crop_lidar), points[:, :3])",
  (DEDUP,), "the crop box is applied through the inverse transform (radar -> lidar)")
M("dedup-sorted-by-value", "lerojd/data/dedup.py",
  "return np.sort(first).astype(np.int64)", "return first.astype(np.int64)",
  (DEDUP,), "de-duplicated rows come sorted by value, not in file order")

# --- lerojd/data/split.py -----------------------------------------------------------------------------------
M("sequence-break-one-frame-late", "lerojd/data/split.py",
  "breaks = np.nonzero((np.diff(ids) != 1) | (steps > max_step))[0] + 1",
  "breaks = np.nonzero((np.diff(ids) != 1) | (steps > max_step))[0] + 2",
  (f"{DEDUP}::test_sequences_break_on_gaps_and_jumps",), "a sequence ends one frame after the gap")
M("split-may-take-every-sequence", "lerojd/data/split.py",
  "for i in order[:-1]:", "for i in order:",
  (DEDUP, "tests/test_crop_and_split.py"), "a large val fraction can draw every sequence into val, leaving train empty")
M("split-seed-ignored", "lerojd/data/split.py",
  "np.random.default_rng(seed).permutation(len(sequences))", "np.random.default_rng(0).permutation(len(sequences))",
  (f"{DEDUP}::test_split_whole_sequences_near_target_and_seeded",), "the split's seed is not used")
M("ranges-exclude-the-last-frame", "lerojd/data/split.py",
  "lo <= int(f) <= hi", "lo <= int(f) < hi",
  (f"{DEDUP}::test_ranges",), "an id range [first, last] leaves out `last`")

# --- lerojd/data/indexsets.py -------------------------------------------------------------------------------
IO = "tests/test_data_io.py"
M("indexset-rows-off-by-one", "lerojd/data/indexsets.py",
  "self._row = {f: i for i, f in enumerate(self.frames)}", "self._row = {f: i for i, f in enumerate(self.frames, 1)}",
  ("tests/test_indexsets.py", MAT), "a freshly built index set answers each frame with the next frame's indices")
M("indexset-frame-ids-truncated", "lerojd/data/indexsets.py",
  'frames = np.array(self.frames, dtype="U16")', 'frames = np.array(self.frames, dtype="U4")',
  (IO,), "saved frame ids are cut to 4 characters")
M("indexset-load-skips-the-manifest", "lerojd/data/indexsets.py",
  "        verify_against_manifest(path)\n        try:", "        try:",
  ("tests/test_indexsets.py",), "a changed index set loads without a check")
M("indexset-offsets-not-checked", "lerojd/data/indexsets.py",
  "offsets[-1] != len(indices)", "offsets[-1] > len(indices)",
  ("tests/test_indexsets.py",), "an index set with more indices than its offsets cover loads")

# --- lerojd/data/thinned.py ---------------------------------------------------------------------------------
M("thinned-seed-without-the-frame", "lerojd/data/thinned.py",
  "seed=(p.seed, int(frame))", "seed=p.seed",
  (MAT,), "every frame of a thinned set draws from the same seed")
M("thinned-knn-radar-in-the-radar-frame", "lerojd/data/thinned.py",
  "layout.calib(frame).T_lidar_radar", "layout.calib(frame).T_radar_lidar",
  (MAT,), "knn matches lidar to radar moved by the inverse transform")
M("thinned-indices-into-the-parent", "lerojd/data/thinned.py",
  "return parent_rows[kept], radar_xyz", "return kept, radar_xyz",
  (MAT,), "a thinned set's indices point into its parent's rows, not the base rows")
M("thinned-cloud-from-raw-rows", "lerojd/data/thinned.py",
  "[base_rows[parent_rows], :3]", "[parent_rows, :3]",
  (MAT,), "the halving sees raw .bin rows instead of the base cloud's")
M("dedup-radar-crop-in-the-lidar-frame", "lerojd/data/thinned.py",
  'crop is not None and crop_frame == "radar" else None', 'crop is not None and crop_frame == "lidar" else None',
  (f"{DEDUP}::test_dedup_command_crops_in_the_radar_frame_and_keeps_the_release_crop_as_an_option",),
  "the default radar-frame crop is applied to lidar-frame points")

# --- lerojd/data/calib.py -----------------------------------------------------------------------------------
M("calib-rectification-before-the-transform", "lerojd/data/calib.py",
  "return R0 @ self.Tr_velo_to_cam", "return self.Tr_velo_to_cam @ R0",
  (IO, "tests/test_calib.py"), "R0_rect is applied before Tr_velo_to_cam")
M("calib-lidar-radar-composed-backwards", "lerojd/data/calib.py",
  "return self.T_radar_cam @ self.T_cam_lidar", "return self.T_cam_lidar @ self.T_radar_cam",
  (IO,), "lidar -> radar composed in the wrong order")
M("fov-width-against-the-height", "lerojd/data/calib.py",
  "(uv[:, 0] < width)", "(uv[:, 0] < height)",
  (IO, "tests/test_calib.py"),
  "the image's right edge taken at 1216 px (its height)")
M("projection-drops-p2-translation", "lerojd/data/calib.py",
  "uvw = xyz_cam @ P2[:3, :3].T + P2[:3, 3]", "uvw = xyz_cam @ P2[:3, :3].T",
  (IO, "tests/test_calib.py"), "P2's fourth column (the baseline term) is dropped")
M("transform-without-transpose", "lerojd/data/calib.py",
  "out = xyz.astype(np.float64) @ T[:3, :3].T + T[:3, 3]", "out = xyz.astype(np.float64) @ T[:3, :3] + T[:3, 3]",
  (IO,), "points are rotated by the transpose of the rotation")

# --- lerojd/data/features.py --------------------------------------------------------------------------------
DS = "tests/test_datasets.py"
M("lidar-reflectance-in-rcs", "lerojd/data/features.py",
  'out[:, COLUMN["intensity"]] = intensity', 'out[:, COLUMN["rcs"]] = intensity',
  (DS, "tests/test_features.py"), "lidar reflectance lands in the radar RCS column")
M("radar-flag-in-intensity", "lerojd/data/features.py",
  'out[:, COLUMN["is_radar"]] = 1.0', 'out[:, COLUMN["intensity"]] = 1.0',
  (DS, "tests/test_features.py"), "radar points get intensity 1 instead of the is_radar flag")
M("velocity-columns-swapped", "lerojd/data/features.py",
  '"v_r", "v_r_comp",', '"v_r_comp", "v_r",',
  ("tests/test_features.py", DS), "the column named v_r_comp holds the uncompensated velocity")

# --- lerojd/data/dataset.py -------------------------------------------------------------------------------------
M("augmentation-draw-ignores-the-epoch", "lerojd/data/dataset.py",
  "np.random.default_rng([seed, epoch, index])", "np.random.default_rng([seed, index])",
  (DS,), "a sample gets the same flip, scale and shuffle every epoch")
M("epoch-order-ignores-the-epoch", "lerojd/data/dataset.py",
  "np.random.default_rng([seed, epoch, 2**31 - 1])", "np.random.default_rng([seed, 2**31 - 1])",
  (DS,), "every epoch visits the frames in the same order")
M("lidar-rows-before-radar", "lerojd/data/dataset.py",
  "cloud = np.concatenate(parts, axis=0)", "cloud = np.concatenate(parts[::-1], axis=0)",
  (DS,), "RL clouds stack lidar first")
M("fov-through-the-lidar-calibration", "lerojd/data/dataset.py",
  "fov_mask(cloud[:, :3], calib.T_cam_radar, calib.P2)", "fov_mask(cloud[:, :3], calib.T_cam_lidar, calib.P2)",
  (DS,), "radar-frame points are tested for the field of view with the lidar's calibration")
M("thin-indices-taken-as-raw-rows", "lerojd/data/dataset.py",
  "rows = rows[keep]", "rows = keep",
  (DS,), "a thinned set's indices are read as raw rows, not base rows")
M("point-range-y-max-on-x", "lerojd/data/dataset.py",
  "(points[:, 1] >= y0) & (points[:, 1] <= y1)", "(points[:, 1] >= y0) & (points[:, 0] <= y1)",
  (DS,), "the point-range mask tests y_max on x (drops points beyond x = 25.6 m)")
M("box-range-needs-every-corner", "lerojd/data/dataset.py",
  ".all(axis=2).any(axis=1)", ".all(axis=2).all(axis=1)",
  (DS,), "training drops boxes with a corner outside the range, not only those with none inside")
M("drop-last-drops-a-full-batch", "lerojd/data/dataset.py",
  "len(batches[-1]) < batch_size", "len(batches[-1]) <= batch_size",
  (DS,), "drop_last also drops a last batch that is full")

# --- lerojd/data/augment.py --------------------------------------------------------------------------------------
M("flip-keeps-the-yaw", "lerojd/data/augment.py",
  "        out[:, 1] = -out[:, 1]\n        out[:, 6] = -out[:, 6]\n", "        out[:, 1] = -out[:, 1]\n",
  (DS,), "a flipped box keeps its heading")
M("scale-leaves-z", "lerojd/data/augment.py",
  "out[:, :3] *= np.float32(params.scale)", "out[:, :2] *= np.float32(params.scale)",
  (DS,), "global scaling leaves the points' z unscaled")
M("flip-decision-inverted", "lerojd/data/augment.py",
  "flip = bool(rng.random() < config.flip_prob)", "flip = bool(rng.random() > config.flip_prob)",
  (DS,), "flips with probability 1 - flip_prob")
M("scale-includes-the-yaw", "lerojd/data/augment.py",
  "out[:, :6] *= np.float32(params.scale)", "out[:, :7] *= np.float32(params.scale)",
  (DS,), "global scaling also scales the box yaw")

# --- lerojd/models/parts/pillars.py -------------------------------------------------------------------------------
PIL = "tests/test_models_pillars.py"
M("pillar-top-edge-inside", "lerojd/models/parts/pillars.py",
  "inside = ((cell >= 0) & (cell < torch.tensor(grid, device=device))).all(dim=1)",
  "inside = ((cell >= 0) & (cell <= torch.tensor(grid, device=device))).all(dim=1)",
  (PIL,), "points on the grid's top edge are kept")
M("pillar-lidar-before-radar", "lerojd/models/parts/pillars.py",
  '(feats[:, COLUMN["is_radar"]] < 0.5).long()', '(feats[:, COLUMN["is_radar"]] > 0.5).long()',
  (PIL,), "lidar points fill a pillar before radar points")
M("pillar-limit-one-too-many", "lerojd/models/parts/pillars.py",
  "keep_pillar[by_first] = rank_sorted < max_pillars", "keep_pillar[by_first] = rank_sorted <= max_pillars",
  (PIL,), "max_pillars + 1 pillars kept per sample")
M("pillar-coords-x-and-y-swapped", "lerojd/models/parts/pillars.py",
  "(kept_key // nx) % ny, kept_key % nx], dim=1)", "kept_key % nx, (kept_key // nx) % ny], dim=1)",
  (PIL,), "pillar coords come out (sample, ix, iy)")
M("pillar-capacity-one-too-many", "lerojd/models/parts/pillars.py",
  "keep = keep_pillar[pid] & (slot < max_points)", "keep = keep_pillar[pid] & (slot <= max_points)",
  (PIL,), "a pillar keeps max_points + 1 points")

# --- lerojd/models/pointpillars/vfe.py ----------------------------------------------------------------------------
VFE = "tests/test_models_vfe.py"
M("vfe-centre-x-from-the-row", "lerojd/models/pointpillars/vfe.py",
  "c[:, 2].to(xyz.dtype) * dx", "c[:, 1].to(xyz.dtype) * dx",
  (VFE,), "the pillar centre's x is taken from the pillar's row")
M("vfe-mean-over-the-capacity", "lerojd/models/pointpillars/vfe.py",
  "padded.sum(dim=1) / pillars.num_points.clamp(min=1).to(xyz.dtype)[:, None]",
  "padded.sum(dim=1) / float(pillars.max_points)",
  (VFE,), "the cluster mean divides by the pillar capacity, not the point count")
M("vfe-variance-without-padding", "lerojd/models/pointpillars/vfe.py",
  "var = (((y - mean) ** 2).sum(dim=0) + (n_rows - y.shape[0]) * mean ** 2) / n_rows",
  "var = ((y - mean) ** 2).sum(dim=0) / n_rows",
  (VFE,), "BatchNorm's batch variance leaves out the padded slots")
M("vfe-running-variance-biased", "lerojd/models/pointpillars/vfe.py",
  "mom * var * n_rows / max(n_rows - 1, 1)", "mom * var",
  (VFE,), "the running variance is updated with the biased variance")
M("vfe-full-pillars-get-the-pad-value", "lerojd/models/pointpillars/vfe.py",
  "not_full = (pillars.num_points < p)[:, None]", "not_full = (pillars.num_points <= p)[:, None]",
  (VFE,), "full pillars also take ReLU(BN(0)) into their max")

# --- lerojd/models/parts/scatter.py -------------------------------------------------------------------------------
M("scatter-column-major", "lerojd/models/parts/scatter.py",
  "canvas[coords[:, 0], coords[:, 1] * self.nx + coords[:, 2]] = features.to(dtype)",
  "canvas[coords[:, 0], coords[:, 2] * self.ny + coords[:, 1]] = features.to(dtype)",
  (f"{VFE}::test_scatter_places_pillars_at_row_y_column_x",), "pillars scattered column-major (transposed canvas)")
M("scatter-grid-axes-swapped", "lerojd/models/parts/scatter.py",
  "self.nx, self.ny = grid_size[0], grid_size[1]", "self.ny, self.nx = grid_size[0], grid_size[1]",
  (f"{VFE}::test_scatter_places_pillars_at_row_y_column_x",), "the canvas is (nx, ny) instead of (ny, nx)")
M("scatter-into-the-first-frame", "lerojd/models/parts/scatter.py",
  "canvas[coords[:, 0], coords[:, 1] * self.nx + coords[:, 2]] = features.to(dtype)",
  "canvas[torch.zeros_like(coords[:, 0]), coords[:, 1] * self.nx + coords[:, 2]] = features.to(dtype)",
  (f"{VFE}::test_scatter_places_pillars_at_row_y_column_x",), "every frame's pillars land on frame 0's canvas")

# --- lerojd/models/parts/backbone.py ------------------------------------------------------------------------------
DET = "tests/test_models_detector.py"
M("backbone-one-conv-short", "lerojd/models/parts/backbone.py",
  "        for _ in range(layer_num):\n            layers +=",
  "        for _ in range(layer_num - 1):\n            layers +=",
  (DET,), "every block has one 3x3 conv fewer than layer_nums says")
M("backbone-strides-ignored", "lerojd/models/parts/backbone.py",
  "layers = _conv_bn_relu(c_in, c_out, stride, eps, momentum)", "layers = _conv_bn_relu(c_in, c_out, 1, eps, momentum)",
  (DET,), "the blocks' first convs do not downsample")
M("backbone-input-channels-of-the-upsampled-map", "lerojd/models/parts/backbone.py",
  "            c_in = c\n", "            c_in = c_up\n",
  (DET,), "each block reads as many channels as the previous block's upsampled map")

# --- lerojd/models/parts/head.py ----------------------------------------------------------------------------------
M("head-prior-sign-flipped", "lerojd/models/parts/head.py",
  "-math.log((1 - cls_prior) / cls_prior)", "math.log((1 - cls_prior) / cls_prior)",
  (DET,), "the initial class probability is 1 - cls_prior (0.99), not cls_prior")
M("head-transposes-the-map", "lerojd/models/parts/head.py",
  "out = F.linear(x.permute(0, 2, 3, 1), weight, bias)", "out = F.linear(x.permute(0, 3, 2, 1), weight, bias)",
  (DET,), "head maps come out (B, W, H, C): anchors read the transposed location")
M("head-biases-misassigned", "lerojd/models/parts/head.py",
  "bias = torch.cat([c.bias for c in convs])", "bias = torch.cat([c.bias for c in reversed(convs)])",
  (DET,), "the three convs' biases are concatenated in reverse order")

# --- lerojd/models/parts/box_coder.py -----------------------------------------------------------------------------
BCT = "tests/test_models_box_coder.py"
M("coder-z-over-the-diagonal", "lerojd/models/parts/box_coder.py",
  "(zg - za) / ha,", "(zg - za) / diag,", (BCT,), "the z residual is normalised by the BEV diagonal")
M("coder-decodes-l-and-w-swapped", "lerojd/models/parts/box_coder.py",
  "torch.exp(dl) * la, torch.exp(dw) * wa", "torch.exp(dl) * wa, torch.exp(dw) * la", (BCT,),
  "decoding scales l by the anchor's w and w by its l")
M("coder-yaw-residual-reversed", "lerojd/models/parts/box_coder.py",
  "rg - ra], dim=-1)", "ra - rg], dim=-1)", (BCT,), "the yaw residual is anchor minus ground truth")

# --- lerojd/models/parts/anchors.py -------------------------------------------------------------------------------
ANC = "tests/test_models_anchors.py"
M("anchor-classes-rotation-major", "lerojd/models/parts/anchors.py",
  "return ids.expand(h * w, num_classes, num_rotations).reshape(-1)",
  "return ids.expand(h * w, num_classes, num_rotations).transpose(1, 2).reshape(-1)",
  (f"{ANC}::test_layout_positions_and_heights", f"{ANC}::test_detector_anchors_match_the_head_layout"),
  "anchor class ids in (rotation, class) order, not the anchors' (class, rotation)")
M("anchor-bottom-from-the-length", "lerojd/models/parts/anchors.py",
  "bottom = boxes[:, 2] - boxes[:, 5] / 2", "bottom = boxes[:, 2] - boxes[:, 3] / 2",
  (f"{ANC}::test_bottom_heights_are_per_class_medians",), "a box's bottom is its z minus half its length")
M("anchor-bottom-mean", "lerojd/models/parts/anchors.py",
  "np.median(bottom[labels == c])", "np.mean(bottom[labels == c])",
  (f"{ANC}::test_bottom_heights_are_per_class_medians",), "anchor heights are per-class means, not medians")
M("anchor-y-over-the-x-range", "lerojd/models/parts/anchors.py",
  "ys = torch.linspace(point_cloud_range[1], point_cloud_range[4], h,",
  "ys = torch.linspace(point_cloud_range[0], point_cloud_range[3], h,",
  (f"{ANC}::test_layout_positions_and_heights",), "anchor rows spread over the x range")

# --- lerojd/models/parts/targets.py -------------------------------------------------------------------------------
TGT = "tests/test_models_targets.py"
M("nearest-bev-swaps-at-a-right-angle", "lerojd/models/parts/targets.py",
  "swap = (yaw >= math.pi / 4)[:, None]", "swap = (yaw >= math.pi / 2)[:, None]",
  (TGT,), "nearest-BEV boxes swap l and w only at 90 degrees")
M("targets-no-ignore-band", "lerojd/models/parts/targets.py",
  "neg = anchor_max < unmatched[cand_cls]", "neg = anchor_max < matched[cand_cls]",
  (TGT,), "batched assignment: anchors between the thresholds become background, not ignored")
M("targets-unmatched-gt-forces-anchors", "lerojd/models/parts/targets.py",
  '"amax")\n    gt_max = torch.where(gt_max > 0,', '"amax")\n    gt_max = torch.where(gt_max >= 0,',
  (TGT,), "batched assignment: a GT box that overlaps nothing forces every zero-IoU candidate positive")
M("targets-class-ids-not-shifted", "lerojd/models/parts/targets.py",
  "classes = gt_boxes[..., :7], (gt_boxes[..., 7].long() - 1).clamp(min=0)",
  "classes = gt_boxes[..., :7], gt_boxes[..., 7].long().clamp(min=0)",
  (TGT,), "batched assignment reads class id + 1 as the class: cars match pedestrian anchors")
M("targets-candidate-reach-too-short", "lerojd/models/parts/targets.py",
  "reach = torch.stack([half[slot_class == c].max() for c in range(k)]) + 1e-3",
  "reach = torch.stack([half[slot_class == c].min() for c in range(k)]) + 1e-3",
  (TGT,), "candidate anchors searched within the smallest half-extent of the class's anchors")

# --- lerojd/models/parts/losses.py (two more mutants in the issue-7 block above) ----------------------------------
LOSS = "tests/test_models_losses.py"
M("focal-alpha-on-the-negatives", "lerojd/models/parts/losses.py",
  "alpha_t = (1 - alpha) + targets * (2 * alpha - 1)", "alpha_t = alpha + targets * (1 - 2 * alpha)",
  (LOSS,), "focal alpha weighs the negatives, 1 - alpha the positives")
M("loss-normalised-by-cared-anchors", "lerojd/models/parts/losses.py",
  "normaliser = positives.sum(dim=1, keepdim=True).clamp(min=1)",
  "normaliser = cared.sum(dim=1, keepdim=True).clamp(min=1)",
  (LOSS,), "losses divided by the non-ignored anchors instead of the positives")
M("sin-difference-cancels", "lerojd/models/parts/losses.py",
  "target = torch.cat([target[..., :6], torch.cos(p) * torch.sin(t)], dim=-1)",
  "target = torch.cat([target[..., :6], torch.sin(p) * torch.cos(t)], dim=-1)",
  (LOSS,), "both angle slots hold sin(p)cos(t): no angle loss")
M("ignored-anchors-weighed", "lerojd/models/parts/losses.py",
  "cls_w = cared.to(cls_preds.dtype) / normaliser",
  "cls_w = torch.ones_like(labels, dtype=cls_preds.dtype) / normaliser",
  (LOSS,), "ignored anchors (-1) count in the classification loss")
M("direction-loss-scaled-by-lambda-cls", "lerojd/models/parts/losses.py",
  "dir_weight=c.dir_weight * lambda_reg)", "dir_weight=c.dir_weight * lambda_cls)",
  ("tests/test_kd_losses.py::test_weighted_loss_scales_the_parts_of_the_plain_detection_loss",),
  "KD's lambda_cls scales the direction loss, not lambda_reg")

# --- lerojd/models/parts/postprocess.py ---------------------------------------------------------------------------
NMS = "tests/test_models_nms.py"
M("score-threshold-strict", "lerojd/models/parts/postprocess.py",
  "mask = scores >= score_thresh", "mask = scores > score_thresh",
  (NMS,), "a detection scoring exactly score_thresh is dropped")
M("nms-keeps-one-too-many", "lerojd/models/parts/postprocess.py",
  "if len(keep) >= max_keep:", "if len(keep) > max_keep:", (NMS,), "NMS keeps max_keep + 1 boxes")
M("nms-lowest-score-first", "lerojd/models/parts/postprocess.py",
  "order = torch.sort(scores, descending=True, stable=True).indices",
  "order = torch.sort(scores, descending=False, stable=True).indices", (NMS,), "NMS walks the boxes lowest score first")
M("direction-period-halved", "lerojd/models/parts/postprocess.py",
  "period = 2 * math.pi / num_dir_bins", "period = math.pi / num_dir_bins", (NMS,),
  "decoding folds the yaw into a quarter-turn")

# --- lerojd/models/parts/batch.py ---------------------------------------------------------------------------------
M("collate-class-ids-not-shifted", "lerojd/models/parts/batch.py",
  "(lab + 1).astype(np.float32)", "lab.astype(np.float32)",
  (f"{DET}::test_collate_pads_boxes_and_prefixes_the_sample_index",), "class 0 (Car) looks like padding")
M("collate-sample-index-zero", "lerojd/models/parts/batch.py",
  "np.full((len(p), 1), i, dtype=np.float32)", "np.full((len(p), 1), 0, dtype=np.float32)",
  (f"{DET}::test_collate_pads_boxes_and_prefixes_the_sample_index",), "every point is tagged as sample 0")
M("collate-padding-first", "lerojd/models/parts/batch.py",
  "gt[i, : len(b)] = b", "gt[i, g_max - len(b):] = b",
  (f"{DET}::test_collate_pads_boxes_and_prefixes_the_sample_index",), "ground-truth padding rows come first")

# --- lerojd/models/pointpillars/config.py -------------------------------------------------------------------------
MCFG = "tests/test_models_config.py"
M("feature-map-width-and-height-swapped", "lerojd/models/pointpillars/config.py",
  "return ny // self.feature_stride, nx // self.feature_stride",
  "return nx // self.feature_stride, ny // self.feature_stride",
  (MCFG, DET), "the head's map is (W, H): anchors and maps disagree on a non-square range")
M("anchor-thresholds-checked-the-wrong-way", "lerojd/models/pointpillars/config.py",
  "if not 0.0 < a.unmatched_threshold <= a.matched_threshold <= 1.0:",
  "if not 0.0 < a.matched_threshold <= a.unmatched_threshold <= 1.0:",
  (MCFG,), "the shipped anchors (matched 0.6 > unmatched 0.45) are refused")
M("config-integers-truncated", "lerojd/models/pointpillars/config.py",
  "if kind is int and (isinstance(value, bool) or float(value) != int(float(value))):",
  "if kind is int and isinstance(value, bool):",
  (MCFG,), "a non-integer count (layer_nums 2.5) is truncated to 2 silently")
M("config-z-pillar-check-off", "lerojd/models/pointpillars/config.py",
  "if cfg.grid_size[2] != 1:", "if cfg.grid_size[2] < 1:",
  (MCFG,), "a pillar size that cuts z into several layers is accepted")

# --- lerojd/models/parts/config_io.py -----------------------------------------------------------------------------
M("grid-size-truncated", "lerojd/models/parts/config_io.py",
  "int(round((r[i + 3] - r[i]) / s[i]))", "int((r[i + 3] - r[i]) / s[i])",
  (MCFG,), "51.2 / 0.16 = 319.99... gives 319 cells")
M("anchors-per-location-summed", "lerojd/models/parts/config_io.py",
  "return len(self.anchors) * len(self.anchor_rotations)", "return len(self.anchors) + len(self.anchor_rotations)",
  (ANC,), "classes + rotations anchors per location")
M("config-dict-keeps-the-layout", "lerojd/models/parts/config_io.py",
  '        d.pop("feature_columns", None)\n', "",
  (MCFG,), "to_dict writes the fixed point layout, which from_dict refuses")

# --- lerojd/models/registry.py ------------------------------------------------------------------------------------
M("scale-overridden-by-base", "lerojd/models/registry.py",
  'merged = {**(doc["base"] or {}), **(scales[scale] or {})}',
  'merged = {**(scales[scale] or {}), **(doc["base"] or {})}',
  (MCFG,), "the base block overrides the scale's keys")
M("registry-default-detector-for-all", "lerojd/models/registry.py",
  'name = str(d.get("detector", DEFAULT_DETECTOR))', "name = DEFAULT_DETECTOR",
  ("tests/test_models_dsvt.py::test_config_round_trips_and_bad_keys_name_themselves",),
  "a checkpoint's model config is always read as PointPillars'")
M("registry-scale-check-inverted", "lerojd/models/registry.py",
  "if scale not in scales:", "if scale in scales:",
  (MCFG,), "every known scale is refused")

# --- lerojd/models/pointpillars/detector.py -----------------------------------------------------------------------
M("decode-every-frame-with-frame-0", "lerojd/models/pointpillars/detector.py",
  "select_detections(boxes[i], cls_preds[i].float(),", "select_detections(boxes[i], cls_preds[0].float(),",
  (DET,), "every frame of a batch is scored with frame 0's class map")
M("pillar-limits-swapped", "lerojd/models/pointpillars/detector.py",
  "cfg.max_pillars_train, cfg.max_pillars_eval, cfg.radar_priority)",
  "cfg.max_pillars_eval, cfg.max_pillars_train, cfg.radar_priority)",
  (DET,), "training uses the eval pillar limit and evaluation the training one")
M("detector-loss-weights-swapped", "lerojd/models/pointpillars/detector.py",
  "return anchor_head_loss(self, preds, gt_boxes, lambda_cls, lambda_reg)",
  "return anchor_head_loss(self, preds, gt_boxes, lambda_reg, lambda_cls)",
  ("tests/test_kd_losses.py::test_weighted_loss_scales_the_parts_of_the_plain_detection_loss",),
  "KD's lambda_cls and lambda_reg swapped")

# --- lerojd/models/dsvt/sets.py -----------------------------------------------------------------------------------
DSVT = "tests/test_models_dsvt.py"
M("dsvt-windows-mix-samples", "lerojd/models/dsvt/sets.py",
  "window_id = (coords[:, 0] * per_x + x // wx) * per_y + y // wy", "window_id = (x // wx) * per_y + y // wy",
  (DSVT,), "pillars of different frames share a window (the sample is dropped from the window key)")
M("dsvt-local-y-modulo-wx", "lerojd/models/dsvt/sets.py",
  "local=torch.stack([x % wx, y % wy], dim=1)", "local=torch.stack([x % wx, y % wx], dim=1)",
  (DSVT,), "in-window y taken modulo the window's width")
M("dsvt-set-rank-rounded-up", "lerojd/models/dsvt/sets.py",
  'torch.div(slot * n_w, k_w, rounding_mode="floor")', 'torch.div(slot * n_w + k_w - 1, k_w, rounding_mode="floor")',
  (DSVT,), "slot j takes the pillar of rank ceil(j n / k), not floor: Eq. 3 off by one")
M("dsvt-padding-marks-the-first-slot", "lerojd/models/dsvt/sets.py",
  "padding[..., 1:] = indices[..., 1:] == indices[..., :-1]",
  "padding[..., :-1] = indices[..., 1:] == indices[..., :-1]",
  (DSVT,), "the first of two repeated slots is marked padding, not the repeat")
M("dsvt-pool-position-y-major", "lerojd/models/dsvt/sets.py",
  "position = (coords[:, 2] % sx) * sy + coords[:, 1] % sy", "position = (coords[:, 1] % sy) * sx + coords[:, 2] % sx",
  (DSVT,), "a fine pillar's cell in its coarse pillar counted y-major")

# --- lerojd/models/dsvt/attention.py ------------------------------------------------------------------------------
M("dsvt-position-from-the-window-corner", "lerojd/models/dsvt/attention.py",
  "pos = local.to(torch.float32) - half", "pos = local.to(torch.float32)",
  (DSVT,), "in-window positions measured from the corner, not the window centre")
M("attention-scaled-by-the-model-width", "lerojd/models/dsvt/attention.py",
  "* (c // h) ** -0.5", "* c ** -0.5", (DSVT,), "scores scaled by 1/sqrt(d_model) instead of 1/sqrt(head width)")
M("attention-masks-padded-queries", "lerojd/models/dsvt/attention.py",
  "padding[:, None, None, :]", "padding[:, None, :, None]", (DSVT,),
  "padding masked as queries, so padded slots still serve as keys")
M("attention-position-in-the-values", "lerojd/models/dsvt/attention.py",
  "v = self.v(x)\n", "v = self.v(x + pos)\n", (DSVT,), "the position embedding is added to the values too")
M("encoder-drops-the-outer-residual", "lerojd/models/dsvt/attention.py",
  "return self.norm_out(y + x)", "return self.norm_out(y)", (DSVT,),
  "the encoder layer loses its outer residual add")

# --- lerojd/models/dsvt/transformer.py ----------------------------------------------------------------------------
M("dsvt-blocks-all-on-partition-0", "lerojd/models/dsvt/transformer.py",
  "positions, sets = parts[b % 2]", "positions, sets = parts[0]", (DSVT,),
  "the shifted hybrid partition is never used")
M("dsvt-block-residual-dropped", "lerojd/models/dsvt/transformer.py",
  "return self.norm(y + x)", "return self.norm(y)", (DSVT,), "a DSVT block loses its residual add")
M("dsvt-hybrid-window-not-scaled-in-y", "lerojd/models/dsvt/transformer.py",
  "return (wx, wy), (wx * hx, wy * hy)", "return (wx, wy), (wx * hx, wy)", (DSVT,),
  "the hybrid windows grow along x only")

# --- lerojd/models/dsvt/vfe.py ------------------------------------------------------------------------------------
M("dsvt-vfe-centre-x-from-the-row", "lerojd/models/dsvt/vfe.py",
  "centre = torch.stack([c[:, 2].to(xyz.dtype) * dx", "centre = torch.stack([c[:, 1].to(xyz.dtype) * dx",
  (DSVT,), "the dynamic VFE's pillar centre x is taken from the row")
M("dsvt-vfe-no-radar-priority", "lerojd/models/dsvt/vfe.py",
  "max_pillars=everything, radar_priority=True)", "max_pillars=everything, radar_priority=False)",
  (DSVT,), "the point cap keeps the first points in input order, not radar first")
M("dsvt-vfe-pillar-max-not-repeated", "lerojd/models/dsvt/vfe.py",
  "torch.repeat_interleave(pillar_max, counts, dim=0)",
  "pillar_max[torch.repeat_interleave(torch.arange(counts.numel(), device=counts.device), counts).flip(0)]",
  (DSVT,), "each point is concatenated with another pillar's max")
M("dsvt-vfe-mean-is-a-max", "lerojd/models/dsvt/vfe.py",
  'mean = torch.segment_reduce(xyz, "mean", lengths=pillars.counts, unsafe=True)',
  'mean = torch.segment_reduce(xyz, "max", lengths=pillars.counts, unsafe=True)',
  (DSVT,), "the cluster offset is taken from the pillar's max, not its mean")

# --- lerojd/models/dsvt/center_targets.py -------------------------------------------------------------------------
M("center-sigma-too-wide", "lerojd/models/dsvt/center_targets.py",
  "sigma = (2 * r + 1).double() / 6", "sigma = (2 * r + 1).double() / 3", (DSVT,), "gaussians twice as wide")
M("center-heatmap-transposed", "lerojd/models/dsvt/center_targets.py",
  "flat = (bi * num_classes + cls)[:, None, None] * (h * w) + y * w + x",
  "flat = (bi * num_classes + cls)[:, None, None] * (h * w) + x * h + y",
  (DSVT,), "heatmap peaks drawn at (x, y) transposed")
M("center-codes-offsets-swapped", "lerojd/models/dsvt/center_targets.py",
  "codes = torch.stack([cx - ix, cy - iy,", "codes = torch.stack([cy - iy, cx - ix,", (DSVT,),
  "the sub-cell offsets are coded (y, x)")
M("center-keeps-one-object-too-many", "lerojd/models/dsvt/center_targets.py",
  "real &= rank < num_max_objs", "real &= rank <= num_max_objs", (DSVT,), "num_max_objs + 1 objects kept per frame")

# --- lerojd/models/dsvt/center_head.py ----------------------------------------------------------------------------
M("center-focal-squared-penalty", "lerojd/models/dsvt/center_head.py",
  "* (1 - target) ** 4", "* (1 - target) ** 2", (DSVT,), "the penalty reduction is (1 - t)^2, not ^4")
M("center-decode-yaw-swapped", "lerojd/models/dsvt/center_head.py",
  "yaw = torch.atan2(codes[..., 7], codes[..., 6])", "yaw = torch.atan2(codes[..., 6], codes[..., 7])",
  (DSVT,), "the yaw is decoded as atan2(cos, sin)")
M("center-decode-cell-x-and-y-swapped", "lerojd/models/dsvt/center_head.py",
  "x = (index % width).to(codes.dtype) + codes[..., 0]",
  "x = torch.div(index, width, rounding_mode=\"floor\").to(codes.dtype) + codes[..., 0]",
  (DSVT,), "a cell's column taken from its row")
M("center-rectifier-exponents-swapped", "lerojd/models/dsvt/center_head.py",
  "scores = scores.pow(1 - r) * iou.pow(r)", "scores = scores.pow(r) * iou.pow(1 - r)", (DSVT,),
  "IoU rectification weighs the score by r and the IoU by 1 - r")
M("center-labels-from-the-wrong-division", "lerojd/models/dsvt/center_head.py",
  'labels = torch.div(which, top, rounding_mode="floor")', "labels = which % k", (DSVT,),
  "a candidate's class taken from its rank within the class, not its class block")

# --- lerojd/models/dsvt/detector.py -------------------------------------------------------------------------------
M("dsvt-loss-lambdas-swapped", "lerojd/models/dsvt/detector.py",
  'lambda_cls if k == "hm" else lambda_reg', 'lambda_reg if k == "hm" else lambda_cls', (DSVT,),
  "KD's lambda_cls scales the regression terms, lambda_reg the heatmap")
M("dsvt-canvas-of-the-first-stage", "lerojd/models/dsvt/detector.py",
  "nx, ny = cfg.stage_shapes[-1]", "nx, ny = cfg.stage_shapes[0]", (DSVT,),
  "the BEV canvas has the first stage's size after downsampling")
M("dsvt-rectification-always-off", "lerojd/models/dsvt/detector.py",
  "iou_rectifier=self.iou_rectifier if c.use_iou_to_rectify_score else None",
  "iou_rectifier=None", (DSVT,), "scores are never rectified by the IoU map")

# --- lerojd/models/dsvt/config.py ---------------------------------------------------------------------------------
M("dsvt-feature-map-transposed", "lerojd/models/dsvt/config.py",
  "return ny // self.feature_stride, nx // self.feature_stride",
  "return nx // self.feature_stride, ny // self.feature_stride", (DSVT,),
  "the head's map size is (W, H): targets and maps disagree on a non-square range")
M("dsvt-feature-stride-inverted", "lerojd/models/dsvt/config.py",
  "return self.bev_stride * self.layer_strides[0] // self.upsample_strides[0]",
  "return self.bev_stride * self.upsample_strides[0] // self.layer_strides[0]", (DSVT,),
  "the head's stride is upsample / layer stride")
M("dsvt-heads-need-not-divide", "lerojd/models/dsvt/config.py",
  "if any(cfg.d_model % h for h in cfg.num_heads) or min(cfg.num_heads) < 1:",
  "if min(cfg.num_heads) < 1:", (DSVT,), "a head count that does not divide d_model is accepted")

# --- lerojd/models/dsvt/bev_backbone.py ---------------------------------------------------------------------------
M("resblock-no-final-relu", "lerojd/models/dsvt/bev_backbone.py",
  "return torch.relu(self.body(x) + self.shortcut(x))", "return self.body(x) + self.shortcut(x)", (DSVT,),
  "a residual block returns negative values (no ReLU after the add)")
M("resblock-one-short", "lerojd/models/dsvt/bev_backbone.py",
  "for _ in range(layer_num)]", "for _ in range(layer_num - 1)]", (DSVT,),
  "every level has one plain residual block fewer than layer_nums says")
M("resblock-shortcut-unprojected", "lerojd/models/dsvt/bev_backbone.py",
  "blocks = [BasicBlock(c_in, c_out, stride, True, eps, momentum)]",
  "blocks = [BasicBlock(c_in, c_out, stride, c_in != c_out, eps, momentum)]", (DSVT,),
  "a level's first block projects its shortcut only when the width changes (not for the stride)")

# --- lerojd/models/voxel_rcnn/backbone3d.py -----------------------------------------------------------------------
VR = "tests/test_models_voxel_rcnn.py"
M("voxel-z-from-y", "lerojd/models/voxel_rcnn/backbone3d.py",
  "z = torch.floor((vox.features[first, 2] - lo) / dz).long()",
  "z = torch.floor((vox.features[first, 1] - lo) / dz).long()",
  (VR,), "a voxel's z layer computed from its first point's y")
M("voxel-coords-x-and-y-swapped", "lerojd/models/voxel_rcnn/backbone3d.py",
  "coords = torch.stack([vox.coords[:, 0], z, vox.coords[:, 1], vox.coords[:, 2]], dim=1)",
  "coords = torch.stack([vox.coords[:, 0], z, vox.coords[:, 2], vox.coords[:, 1]], dim=1)",
  (VR,), "voxel coords come out (sample, z, x, y)")
M("height-compression-z-major", "lerojd/models/voxel_rcnn/backbone3d.py",
  "canvas[k[:, 0], k[:, 2] * w + k[:, 3], :, k[:, 1]] = feats.to(dtype)",
  "canvas.view(volume.batch_size, h * w, d, c)[k[:, 0], k[:, 2] * w + k[:, 3], k[:, 1]] = feats.to(dtype)",
  (VR,), "BEV channels stacked z * C + c, not c * D + z")
M("mean-vfe-voxel-limits-swapped", "lerojd/models/voxel_rcnn/backbone3d.py",
  "limit = self.max_voxels_train if self.training else self.max_voxels_eval",
  "limit = self.max_voxels_eval if self.training else self.max_voxels_train",
  (VR,), "training uses the eval voxel limit and evaluation the training one")

# --- lerojd/models/voxel_rcnn/roi_head.py -------------------------------------------------------------------------
M("refined-centre-turned-backwards", "lerojd/models/voxel_rcnn/roi_head.py",
  "centre = rotate_z(local[:, None, 0:3], rois[:, 6])[:, 0] + rois[:, 0:3]",
  "centre = rotate_z(local[:, None, 0:3], -rois[:, 6])[:, 0] + rois[:, 0:3]",
  (VR,), "refined boxes turn the canonical residual by -yaw back into the radar frame")
M("refined-yaw-not-added", "lerojd/models/voxel_rcnn/roi_head.py",
  "local[:, 6:7] + rois[:, 6:7]], dim=1)", "local[:, 6:7]], dim=1)", (VR,),
  "a refined box's yaw is the residual alone, without the RoI's yaw")
M("rcnn-regression-over-all-rois", "lerojd/models/voxel_rcnn/roi_head.py",
  ".sum() / n_fg * cfg.rcnn_reg_weight", ".sum() / max(fg.numel(), 1) * cfg.rcnn_reg_weight", (VR,),
  "the RoI regression loss is divided by every RoI, not the regressed ones")
M("local-anchors-keep-the-yaw", "lerojd/models/voxel_rcnn/roi_head.py",
  "return torch.cat([torch.zeros_like(rois[:, :3]), rois[:, 3:6], torch.zeros_like(rois[:, 6:])], dim=1)",
  "return torch.cat([torch.zeros_like(rois[:, :3]), rois[:, 3:6], rois[:, 6:]], dim=1)", (VR,),
  "the canonical reference keeps the RoI's yaw")

# --- lerojd/models/voxel_rcnn/proposals.py ------------------------------------------------------------------------
M("nms-bound-extents-swapped", "lerojd/models/voxel_rcnn/proposals.py",
  "half = torch.stack([boxes[:, 3] * c + boxes[:, 4] * s, boxes[:, 3] * s + boxes[:, 4] * c], dim=1) / 2",
  "half = torch.stack([boxes[:, 3] * s + boxes[:, 4] * c, boxes[:, 3] * c + boxes[:, 4] * s], dim=1) / 2",
  (VR,), "the overlap bound's rectangle is turned 90 degrees")
M("foreground-above-the-larger-threshold", "lerojd/models/voxel_rcnn/proposals.py",
  "fg = (max_iou >= min(reg_fg_thresh, cls_fg_thresh))", "fg = (max_iou >= max(reg_fg_thresh, cls_fg_thresh))",
  (VR,), "foreground RoIs need IoU >= 0.75 instead of 0.55")
M("hard-background-share-of-the-easy", "lerojd/models/voxel_rcnn/proposals.py",
  "n_hard = min(int(n_bg_take * hard_bg_ratio), hard.numel())",
  "n_hard = min(int(n_bg_take * (1 - hard_bg_ratio)), hard.numel())", (VR,),
  "hard background drawn at 1 - hard_bg_ratio")
M("roi-score-target-inverted", "lerojd/models/voxel_rcnn/proposals.py",
  "cls = ((iou - cls_bg_thresh) / (cls_fg_thresh - cls_bg_thresh)).clamp(0.0, 1.0)",
  "cls = ((cls_fg_thresh - iou) / (cls_fg_thresh - cls_bg_thresh)).clamp(0.0, 1.0)", (VR,),
  "the IoU-guided score target falls with the IoU")
M("canonical-frame-turned-backwards", "lerojd/models/voxel_rcnn/proposals.py",
  "centre = rotate_z((gt[:, None, 0:3] - rois[:, None, 0:3]), -yaw_roi)[:, 0]",
  "centre = rotate_z((gt[:, None, 0:3] - rois[:, None, 0:3]), yaw_roi)[:, 0]", (VR,),
  "GT centres turned by +yaw into the RoI's frame")
M("corner-loss-takes-the-worse-heading", "lerojd/models/voxel_rcnn/proposals.py",
  "dist = torch.minimum(", "dist = torch.maximum(", (VR,), "the corner loss takes the flipped box when it is worse")
M("iou3d-height-overlap-from-the-bottoms", "lerojd/models/voxel_rcnn/proposals.py",
  "top = torch.minimum((a[:, 2] + a[:, 5] / 2)[:, None], (b[:, 2] + b[:, 5] / 2)[None, :])",
  "top = torch.minimum((a[:, 2] + a[:, 5])[:, None], (b[:, 2] + b[:, 5])[None, :])", (VR,),
  "box tops at z + h instead of z + h / 2 (z taken as the bottom)")

# --- lerojd/models/voxel_rcnn/detector.py -------------------------------------------------------------------------
M("rcnn-decode-every-frame-from-frame-0", "lerojd/models/voxel_rcnn/detector.py",
  'm = (preds["roi_batch"] == i) & (scores >= c.score_thresh)',
  'm = (preds["roi_batch"] == 0) & (scores >= c.score_thresh)',
  (VR,), "every frame of a batch gets frame 0's refined boxes")
M("rcnn-eval-proposals-of-training", "lerojd/models/voxel_rcnn/detector.py",
  "c.proposal_pre_eval, c.proposal_post_eval,", "c.proposal_pre_train, c.proposal_post_train,",
  (VR,), "evaluation keeps the training proposal counts (9000 / 512 instead of 2048 / 100)")
M("rcnn-corner-loss-scaled-by-lambda-cls", "lerojd/models/voxel_rcnn/detector.py",
  '"rcnn_corner": rcnn["rcnn_corner"] * lambda_reg}', '"rcnn_corner": rcnn["rcnn_corner"] * lambda_cls}',
  (VR,), "KD's lambda_cls scales the corner loss, not lambda_reg")

# --- lerojd/models/voxel_rcnn/config.py ---------------------------------------------------------------------------
M("sparse-shape-without-the-extra-layer", "lerojd/models/voxel_rcnn/config.py",
  "return nz + 1, ny, nx", "return nz, ny, nx", (VR,), "the backbone grid lacks OpenPCDet's extra z layer")
M("rcnn-feature-map-transposed", "lerojd/models/voxel_rcnn/config.py",
  "        _, h, w = self.level_shapes[5]\n        return h, w",
  "        _, h, w = self.level_shapes[5]\n        return w, h",
  (VR,), "the RPN map size is (W, H)")
M("rcnn-threshold-order-unchecked", "lerojd/models/voxel_rcnn/config.py",
  "0.0 <= cfg.cls_bg_thresh_lo <= cfg.cls_bg_thresh < cfg.cls_fg_thresh <= 1.0",
  "0.0 <= cfg.cls_bg_thresh_lo <= cfg.cls_fg_thresh <= 1.0", (VR,),
  "a score-target band with cls_bg_thresh >= cls_fg_thresh is accepted")

# --- lerojd/ops/sparse_conv.py ------------------------------------------------------------------------------
SC = "tests/test_sparse_conv.py"
M("sparse-keys-x-and-y-swapped", "lerojd/ops/sparse_conv.py",
  "return ((coords[:, 0] * z + coords[:, 1]) * y + coords[:, 2]) * x + coords[:, 3]",
  "return ((coords[:, 0] * z + coords[:, 1]) * x + coords[:, 3]) * y + coords[:, 2]",
  (SC,), "linear keys order sites (z, x, y): the rows are no longer sorted by key")
M("strided-non-integral-positions", "lerojd/ops/sparse_conv.py",
  "per_axis.append((o, (num == o * st[a]) & (o >= 0) & (o < out_shape[a])))",
  "per_axis.append((o, (o >= 0) & (o < out_shape[a])))", (SC,),
  "a strided conv also links inputs that fall between output sites")
M("conv-output-one-short", "lerojd/ops/shapes.py",
  "(n + 2 * p - k) // s + 1 for n", "(n + 2 * p - k) // s for n", (SC,), "the output grid is one site short per axis")
M("neighbour-past-the-top-edge", "lerojd/ops/sparse_conv.py",
  "((coords[:, 1 + a, None] + d) < index.shape[a])", "((coords[:, 1 + a, None] + d) <= index.shape[a])",
  (SC,), "a neighbour one past the grid's far edge wraps into the next row")
M("submanifold-centre-weight-of-offset-0", "lerojd/ops/sparse_conv.py",
  "out = features @ weight[rules.centre]", "out = features @ weight[0]", (SC,),
  "every site's self-link uses the first kernel offset's weight")

# --- lerojd/ops/voxel_roi_pool.py ---------------------------------------------------------------------------
M("rotate-z-clockwise", "lerojd/ops/voxel_roi_pool.py",
  "return torch.stack([x * c - y * s, x * s + y * c, points[..., 2]], dim=-1)",
  "return torch.stack([x * c + y * s, -x * s + y * c, points[..., 2]], dim=-1)", (VR,),
  "RoI grid points turned clockwise")
M("roi-grid-points-at-the-corners", "lerojd/ops/voxel_roi_pool.py",
  "local = (idx[None] + 0.5) / grid_size * size - size / 2", "local = idx[None] / grid_size * size - size / 2",
  (VR,), "grid points at the sub-voxels' corners, not their centres")
M("query-offsets-prune-reachable", "lerojd/ops/voxel_roi_pool.py",
  "max(abs(d) - 0.5, 0.0) * s", "abs(d) * s", (VR,), "offsets whose voxels a query can reach are pruned")
M("voxel-centres-z-first", "lerojd/ops/voxel_roi_pool.py",
  "xyz = coords[:, [3, 2, 1]].to(torch.float32) + 0.5", "xyz = coords[:, [1, 2, 3]].to(torch.float32) + 0.5",
  (VR,), "voxel centres read (z, y, x) as (x, y, z)")
M("unfilled-slots-repeat-the-last", "lerojd/ops/voxel_roi_pool.py",
  "idx = torch.where(slot < count[:, None], idx, idx[:, :1])",
  "idx = torch.where(slot < count[:, None], idx, idx[:, -1:])", (VR,),
  "unfilled neighbour slots repeat the last slot (0) instead of the first neighbour")

# --- lerojd/ops/rotated_iou.py (one more mutant in the issue-7 block above) ---------------------------------
RIOU = "tests/test_rotated_iou.py"
M("sensor-yaw-not-negated", "lerojd/ops/rotated_iou.py",
  "boxes[:, 3], boxes[:, 4], -boxes[:, 6]], dim=1)", "boxes[:, 3], boxes[:, 4], boxes[:, 6]], dim=1)",
  (RIOU,), "sensor-frame boxes enter the clockwise kernel with their counter-clockwise yaw")
M("iou-union-with-a-squared-length", "lerojd/ops/rotated_iou.py",
  "union = (a[:, 2] * a[:, 3] + b[:, 2] * b[:, 3]).to(torch.float64) - inter",
  "union = (a[:, 2] * a[:, 3] + b[:, 2] * b[:, 2]).to(torch.float64) - inter", (RIOU,),
  "the second box's area is l * l")
M("inside-test-strict", "lerojd/ops/rotated_iou.py",
  "return (abab >= abap) & (abap >= 0) & (adad >= adap) & (adap >= 0)",
  "return (abab > abap) & (abap > 0) & (adad > adap) & (adap > 0)", (RIOU,),
  "a corner on the other box's edge is not inside (the devkit's test is inclusive)")

# --- lerojd/evaluation/core.py ------------------------------------------------------------------------------
EV = "tests/test_evaluate.py"
M("metrics-bev-and-3d-swapped", "lerojd/evaluation/core.py",
  'overlap = {"bev": pairs.bev, "3d": pairs.d3}', 'overlap = {"bev": pairs.d3, "3d": pairs.bev}', (EV,),
  "BEV AP computed from 3D overlaps and 3D AP from BEV ones")
M("frames-default-to-the-ground-truth", "lerojd/evaluation/core.py",
  "frames = list(predictions) if frames is None else list(frames)",
  "frames = list(gt) if frames is None else list(frames)",
  (EV,), "evaluate scores every ground-truth frame, not the predicted ones")
M("taken-pairs-gt-and-dt-swapped", "lerojd/evaluation/core.py",
  "take_pairs(self.pairs, self.gt, self.dt, gt, dt, picks)", "take_pairs(self.pairs, self.gt, self.dt, dt, gt, picks)",
  (EV,), "a taken frame set shifts gt rows by the detections' starts")
M("occlusion-and-height-swapped", "lerojd/evaluation/core.py",
  "gt_flags = gt_ignore_flags(gt_boxes, cls, region, min_height, max_occlusion)",
  "gt_flags = gt_ignore_flags(gt_boxes, cls, region, max_occlusion, min_height)", (EV,),
  "ground truth filtered with the height and occlusion limits swapped")

# --- lerojd/evaluation/matching.py --------------------------------------------------------------------------
M("gt-height-limit-inclusive", "lerojd/evaluation/matching.py",
  "(gt.height <= min_height)", "(gt.height < min_height)", (EV, "tests/test_evaluate_devkit.py"),
  "ground truth exactly 40 px high is counted")
M("overlap-threshold-inclusive", "lerojd/evaluation/matching.py",
  "keep = (overlap > min_overlap)", "keep = (overlap >= min_overlap)", (EV, "tests/test_evaluate_devkit.py"),
  "an overlap equal to the IoU threshold matches")
M("r11-without-recall-0", "lerojd/evaluation/matching.py",
  "points, divisor = range(0, N_SAMPLE_PTS, 4), 11", "points, divisor = range(4, N_SAMPLE_PTS + 1, 4), 11",
  (EV,), "11-point AP samples recall 0.1 .. 1.0 instead of 0 .. 1.0")
M("precision-prefix-max", "lerojd/evaluation/matching.py",
  "precision = np.maximum.accumulate(precision[::-1])[::-1]", "precision = np.maximum.accumulate(precision)",
  (EV,), "precision interpolated by the maximum over lower recalls, not higher ones")
M("threshold-step-of-41-points", "lerojd/evaluation/matching.py",
  "current += 1 / (num_sample_pts - 1.0)", "current += 1 / num_sample_pts", (EV, "tests/test_evaluate_devkit.py"),
  "score thresholds sampled at recall steps of 1/41 instead of 1/40")
M("tp-takes-the-lowest-score", "lerojd/evaluation/matching.py",
  "pick = s.argmax(axis=1)", "pick = np.where(free, s, np.inf).argmin(axis=1)",
  (EV, "tests/test_evaluate_devkit.py"), "the threshold pass matches each box to its lowest-scoring candidate")

# --- lerojd/evaluation/overlaps.py --------------------------------------------------------------------------
M("rotation-offset-on-the-ground-truth", "lerojd/evaluation/overlaps.py",
  "gt_bev, dt_bev = _bev_rows(gt, 0.0), _bev_rows(dt, DT_ROTATION_OFFSET)",
  "gt_bev, dt_bev = _bev_rows(gt, DT_ROTATION_OFFSET), _bev_rows(dt, 0.0)", ("tests/test_evaluate_devkit.py",),
  "the devkit's 0.01 rad goes on the ground truth instead of the detections")
M("dims-h-and-w-swapped", "lerojd/evaluation/overlaps.py",
  'dims_lhw=cat("dims_hwl", (3,), np.float64)[:, [2, 0, 1]]',
  'dims_lhw=cat("dims_hwl", (3,), np.float64)[:, [2, 1, 0]]',
  (EV, "tests/test_evaluate_devkit.py"), "label dims read as (l, w, h) where (l, h, w) is meant")
M("height-overlap-upwards", "lerojd/evaluation/overlaps.py",
  "iw = np.minimum(dy, gy) - np.maximum(dy - dh, gy - gh)", "iw = np.minimum(dy, gy) - np.maximum(dy - dh, gy - dh)",
  (EV, "tests/test_evaluate_devkit.py"), "the ground truth's top taken at its bottom minus the detection's height")
M("pairs-of-the-first-frame", "lerojd/evaluation/overlaps.py",
  "d = np.repeat(dt_start[gt_frame] - first_pair, per_gt) + np.arange(total)",
  "d = np.repeat(dt_start[0] - first_pair, per_gt) + np.arange(total)", (EV,),
  "every ground-truth box is paired with the first frame's detections")

# --- lerojd/evaluation/protocol.py (five more in the issue-7 block above) -----------------------------------
M("iou-threshold-one-allowed", "lerojd/evaluation/protocol.py",
  "not 0.0 <= value < 1.0", "not 0.0 <= value <= 1.0", (EV,),
  "an IoU threshold of 1 (no box can match) is accepted")

# --- lerojd/data/predictions.py ----------------------------------------------------------------------------------
PRED = "tests/test_evaluate_predictions.py"
M("alpha-with-swapped-atan2", "lerojd/data/predictions.py",
  "alpha = ry - np.arctan2(loc[:, 0], loc[:, 2])", "alpha = ry - np.arctan2(loc[:, 2], loc[:, 0])", (PRED,),
  "alpha = ry - atan2(z, x) instead of atan2(x, z)")
M("image-box-clipped-at-the-size", "lerojd/data/predictions.py",
  "limit = np.array([width - 1, height - 1], dtype=np.float64)", "limit = np.array([width, height], dtype=np.float64)",
  (PRED,), "2D boxes clipped at 1936 x 1216 instead of 1935 x 1215")
M("predictions-through-the-lidar-calibration", "lerojd/data/predictions.py",
  "loc, dims_hwl, ry = radar_boxes_to_camera(boxes, calib)",
  "loc, dims_hwl, ry = radar_boxes_to_camera(boxes, FrameCalib(calib.lidar, calib.lidar))",
  (PRED,), "radar-frame detections converted with the lidar's calibration")
M("corners-behind-the-camera-kept", "lerojd/data/predictions.py",
  "uv, front = uv.reshape(-1, 8, 2), (depth > 0).reshape(-1, 8)",
  "uv, front = uv.reshape(-1, 8, 2), (depth > -np.inf).reshape(-1, 8)",
  (PRED,), "corners behind the camera enter the 2D box")

# --- lerojd/training/checkpoint.py -----------------------------------------------------------------------------------
CK = "tests/test_faults.py::test_a_corrupt_epoch_checkpoint_is_refused"
M("digest-ignores-dtype-and-shape", "lerojd/training/checkpoint.py",
  '            h.update(f"T{t.dtype}{tuple(t.shape)}".encode())\n', "",
  ("tests/test_checkpoint.py",), "a reshaped or retyped tensor keeps the checkpoint's digest")
M("load-skips-the-digest", "lerojd/training/checkpoint.py",
  "if recorded is not None and recorded != content_digest(ckpt):",
  "if recorded is None and recorded != content_digest(ckpt):",
  (CK,), "a changed checkpoint loads without complaint")
M("seed-ignored-by-torch", "lerojd/training/checkpoint.py",
  "torch.manual_seed(seed)", "torch.manual_seed(0)", ("tests/test_checkpoint.py",),
  "every seed initialises the weights alike")
M("digest-ignores-dict-keys", "lerojd/training/checkpoint.py",
  "                h.update(repr(key).encode())\n", "", ("tests/test_checkpoint.py",),
  "two checkpoints that differ only in a key name share a digest")

# --- lerojd/training/ema.py -------------------------------------------------------------------------------
WA = "tests/test_weight_average.py"
M("ema-warmup-too-slow", "lerojd/training/ema.py",
  "(1.0 + updates) / (5.0 + updates)", "(1.0 + updates) / (10.0 + updates)", (WA,), "the EMA warm-up is slower")
M("ema-weights-reversed", "lerojd/training/ema.py",
  "torch._foreach_lerp_(avg, cur, 1.0 - d)", "torch._foreach_lerp_(avg, cur, d)", (WA,),
  "the average moves by d towards the model, not 1 - d")
M("ema-buffers-copied", "lerojd/training/ema.py",
  "if value.dtype.is_floating_point:", "if value.requires_grad:", (WA,),
  "BatchNorm's running statistics are copied, not averaged")
M("ema-counter-frozen", "lerojd/training/ema.py",
  "        self.updates += 1\n", "", (WA,), "the decay never leaves its first warm-up value")

# --- lerojd/training/schedule.py -------------------------------------------------------------------------------------
SCH = "tests/test_schedule.py"
M("anneal-cubed", "lerojd/training/schedule.py",
  "g = pct ** (1.0 / 3.0) if cube_root else pct", "g = pct ** 3.0 if cube_root else pct", (SCH,),
  "the adapted schedule anneals with cos(pi pct^3)")
M("decay-phase-from-step-0", "lerojd/training/schedule.py",
  "pct = (step - warm) / max(total_steps - warm, 1)", "pct = step / max(total_steps, 1)", (SCH,),
  "the decay phase measures progress from step 0")
M("final-lr-without-div-factor", "lerojd/training/schedule.py",
  "anneal(config.lr, low / config.final_div, pct, config.cube_root)",
  "anneal(config.lr, config.lr / config.final_div, pct, config.cube_root)", (SCH,),
  "the LR ends at lr / final_div, not lr / div_factor / final_div")
M("warm-up-momentum-rises", "lerojd/training/schedule.py",
  "anneal(mom_hi, mom_lo, pct, config.cube_root)", "anneal(mom_lo, mom_hi, pct, config.cube_root)", (SCH,),
  "beta1 rises during the warm-up instead of falling")

# --- lerojd/runtime/precision.py ------------------------------------------------------------------------------------
PREC = "tests/test_precision.py"
M("bf16-needs-every-flag", "lerojd/runtime/precision.py",
  "any(f in cpu_flags() for f in CPU_BF16_FLAGS)", "all(f in cpu_flags() for f in CPU_BF16_FLAGS)",
  (f"{PREC}::test_auto_picks_bf16_only_where_the_cpu_has_bf16_units",), "auto needs both AMX-BF16 and AVX-512 BF16")
M("auto-inverted", "lerojd/runtime/precision.py",
  'return "bf16" if fast_bf16(device) else "fp32"', 'return "fp32" if fast_bf16(device) else "bf16"',
  (f"{PREC}::test_auto_picks_bf16_only_where_the_cpu_has_bf16_units",), "auto picks bf16 where it is slow")
M("autocast-in-float16", "lerojd/runtime/precision.py",
  "torch.autocast(device.type, dtype=torch.bfloat16)", "torch.autocast(device.type, dtype=torch.float16)",
  (f"{PREC}::test_bf16_forward_gives_float32_head_maps_close_to_fp32", SC), "bf16 runs autocast in float16")

# --- lerojd/runtime/devices.py --------------------------------------------------------------------------------------
FLT = "tests/test_faults.py"
M("gpu-slot-lock-shared", "lerojd/runtime/devices.py",
  "fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)", "fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)",
  (f"{FLT}::test_gpu_slots_spread_processes_over_the_gpus_and_free_on_exit",), "two processes can hold one GPU slot")
M("gpu-pinning-on-one-gpu", "lerojd/runtime/devices.py",
  "    if count <= 1:\n        return None", "    if count < 1:\n        return None",
  (f"{FLT}::test_gpu_slots_leave_chosen_devices_and_single_gpus_alone",), "a single-GPU machine is pinned too")
M("gpu-slots-from-the-last", "lerojd/runtime/devices.py",
  "    for slot in range(slots):\n", "    for slot in reversed(range(slots)):\n",
  (f"{FLT}::test_gpu_slots_spread_processes_over_the_gpus_and_free_on_exit",), "slots are claimed from the last one")

# --- lerojd/io.py -------------------------------------------------------------------------------------------
M("plain-keeps-tuples", "lerojd/io.py",
  "if isinstance(value, list | tuple):", "if isinstance(value, list):", (MCFG,),
  "config tuples survive plain(): a JSON round trip no longer gives back the same dict")
M("folder-manifest-ignores-added-files", "lerojd/io.py",
  "    present = {p.name for p in folder.iterdir() if p.is_file() and p.name != FOLDER_MANIFEST\n"
  "               and not p.name.startswith(\".\")}\n",
  "    present = set(sums)\n",
  ("tests/test_io.py",), "a file added to a checked folder goes unnoticed")
M("atomic-write-publishes-a-failed-block", "lerojd/io.py",
  "        yield tmp_path\n        os.replace(tmp_path, path)\n",
  "        try:\n            yield tmp_path\n        finally:\n            os.replace(tmp_path, path)\n",
  ("tests/test_io.py",), "a block that fails half-way still publishes its partial output")
M("sha-check-inverted", "lerojd/io.py",
  "if sha256_file(path) != expected:", "if sha256_file(path) == expected:", ("tests/test_io.py",),
  "intact files are refused and changed ones accepted")

# --- lerojd/training/config.py ---------------------------------------------------------------------------------
TR = "tests/test_train.py"
M("refine-stage-gets-the-first-limit", "lerojd/training/config.py",
  'return self.max_epochs_first if stage == "first" else self.max_epochs_refine',
  'return self.max_epochs_refine if stage == "first" else self.max_epochs_first', ("tests/test_train_config.py",),
  "a first stage runs the refinement epoch limit and vice versa")
M("first-val-epoch-rounded-down", "lerojd/training/config.py",
  "return min(max_epochs, max(1, math.ceil(self.val_from * max_epochs)))",
  "return min(max_epochs, max(1, math.floor(self.val_from * max_epochs)))", (TR,),
  "val_from's first validated epoch is rounded down, one epoch early for an odd epoch limit")
M("first-val-epoch-past-the-limit", "lerojd/training/config.py",
  "return min(max_epochs, max(1, math.ceil(self.val_from * max_epochs)))",
  "return max(1, math.ceil(self.val_from * max_epochs) + 1)", (TR,),
  "val_from 1 validates no epoch of the stage")
M("digest-depends-on-key-order", "lerojd/config.py",
  'json.dumps(plain(obj), sort_keys=True, separators=(",", ":"))', 'json.dumps(plain(obj), separators=(",", ":"))',
  ("tests/test_train_config.py",), "the config digest changes with the order of the keys")
M("unknown-keys-reversed", "lerojd/config.py",
  "unknown = sorted(set(data) - set(names))", "unknown = sorted(set(names) - set(data))",
  (f"{TR}::test_bad_config_keys_are_errors",), "unknown keys pass, and a config missing keys is refused")
M("config-floats-truncated-to-int", "lerojd/config.py",
  "if isinstance(value, bool) or (kind is int and isinstance(value, float) and not value.is_integer()):",
  "if isinstance(value, bool):", ("tests/test_train_config.py",), "batch_size: 2.5 is read as 2")

# --- lerojd/kd/terms.py -------------------------------------------------------------------------------------
M("unsupported-terms-reversed", "lerojd/kd/terms.py",
  "return sorted(VARIANT_TERMS[variant] - DETECTOR_TERMS.get(detector, frozenset()))",
  "return sorted(DETECTOR_TERMS.get(detector, frozenset()) - VARIANT_TERMS[variant])",
  ("tests/test_kd_distill.py::test_a_variant_the_detector_does_not_offer_is_refused",),
  "the terms a detector offers beyond the variant are reported as missing")
M("dsvt-offers-label-kd", "lerojd/kd/terms.py",
  '"dsvt_p": frozenset({"feature"}),', '"dsvt_p": frozenset({"feature", "label"}),',
  ("tests/test_kd_distill.py::test_a_variant_the_detector_does_not_offer_is_refused", "tests/test_kd_terms.py"),
  "DSVT-P is offered label-KD, which no test trains")
M("offered-variants-inverted", "lerojd/kd/terms.py",
  "return [v for v in VARIANTS if not unsupported_terms(detector, v)]",
  "return [v for v in VARIANTS if unsupported_terms(detector, v)]",
  ("tests/test_kd_distill.py::test_a_variant_the_detector_does_not_offer_is_refused", "tests/test_kd_terms.py"),
  "offered_variants lists the variants a detector cannot train")

# --- lerojd/cli.py ------------------------------------------------------------------------------------------
M("cli-error-status-1", "lerojd/cli.py",
  "        return 2\n    return status or 0", "        return 1\n    return status or 0",
  (f"{TR}::test_cli_reports_a_bad_key_without_a_traceback",),
  "a LerojdError exits with status 1 instead of 2")
M("cli-pins-gpus-for-cpu-stages", "lerojd/cli.py",
  "if known.stage in GPU_STAGES:", "if known.stage not in GPU_STAGES:", ("tests/test_cli.py",),
  "the data stages claim a GPU slot and train / predict do not")
M("cli-error-as-a-traceback", "lerojd/cli.py",
  "    except LerojdError as err:\n", "    except NotImplementedError as err:\n",
  (f"{TR}::test_cli_reports_a_bad_key_without_a_traceback",), "a bad input ends in a traceback")

M("cli-drops-the-commands-exit-status", "lerojd/cli.py",
  "        return 2\n    return status or 0", "        return 2\n    return 0",
  ("tests/test_verify.py::test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it",),
  "a command's own exit status (lerojd verify: 1 = files fail) is lost: the CLI exits 0")

# --- lerojd/study/verify.py ---------------------------------------------------------------------------------------
VERIFY = tuple(f"tests/test_verify.py::{name}" for name in (
    "test_the_documented_verify_commands_run_as_typed", "test_a_sound_tree_passes",
    "test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it", "test_an_output_deleted_by_hand_is_found",
    "test_a_corrupt_zip_whose_manifest_records_no_digest_is_found",
    "test_rebuild_removes_epoch_checkpoints_and_runs_the_command",
    "test_the_counts_are_of_the_files_read_failing_or_not",
    "test_a_metrics_file_outside_a_training_run_wants_no_weights",
    "test_a_results_folder_that_does_not_exist_is_an_error_not_a_pass",
    "test_the_runs_own_cores_option_replaces_cores_all"))  # the slow end-to-end test left out
M("verify-checked-counts-only-the-sound-files", "lerojd/study/verify.py",
  "checked[kind] = sum(1 for o in outcomes if o is None or o.path.exists())",
  "checked[kind] = sum(1 for o in outcomes if o is None)", VERIFY,
  "the counts of files checked leave out the files that were read and failed")
M("verify-epoch-checkpoint-forced", "lerojd/study/verify.py",
  "yield Finding(path, problem_of(err), None if is_epoch_checkpoint(path) else path)",
  "yield Finding(path, problem_of(err), path)", VERIFY,
  "a corrupt epoch checkpoint (no output) is given to --forcerun instead of being removed")
M("verify-any-metrics-json-wants-weights", "lerojd/study/verify.py",
  'if (metrics.parent / "train.log").exists() and not weights.exists():', "if not weights.exists():", VERIFY,
  "a metrics.json of a folder that is no training's run (no train.log) reports its weights.pt as missing")
M("verify-a-missing-results-folder-passes", "lerojd/study/verify.py",
  "    if not results.is_dir():\n", "    if results.is_file():\n", VERIFY,
  "a results path that does not exist is checked as an empty tree: every digest 'matches'")
M("verify-forcerun-in-discovery-order", "lerojd/study/verify.py",
  "return sorted({f.rebuild for f in self.findings if f.rebuild is not None})",
  "return [f.rebuild for f in self.findings if f.rebuild is not None]", VERIFY,
  "the outputs to force are neither sorted nor deduplicated")

# --- lerojd/commands/verify.py ------------------------------------------------------------------------------
M("verify-cores-option-with-a-value-missed", "lerojd/commands/verify.py",
  'cores = [] if any(a.split("=")[0] in CORES_OPTIONS for a in extra) else ["--cores", "all"]',
  'cores = [] if any(a in CORES_OPTIONS for a in extra) else ["--cores", "all"]', VERIFY,
  "after `-- --jobs=8` (or --cores=4) the command adds --cores all as well")
M("verify-passes-the-double-dash-on", "lerojd/commands/verify.py",
  'extra = args.snakemake_args[1:] if args.snakemake_args[:1] == ["--"] else args.snakemake_args',
  "extra = args.snakemake_args", VERIFY, "the `--` before snakemake's options goes into the printed command")
M("verify-failures-exit-0", "lerojd/commands/verify.py",
  "    if not args.rebuild:\n        return 1\n", "    if not args.rebuild:\n        return 0\n", VERIFY,
  "lerojd verify exits 0 although files fail their check")
M("verify-rebuild-deletes-the-outputs", "lerojd/commands/verify.py",
  "    for path in report.removals:\n", "    for path in report.forcerun:\n", VERIFY,
  "--rebuild deletes the outputs to force and keeps the corrupt epoch checkpoints")
M("verify-program-path-relative-from-anywhere", "lerojd/commands/verify.py",
  'return relative if not relative.startswith("..") else str(program)', "return relative", VERIFY,
  "the printed snakemake is a ../../ path outside the folder when .venv does not lie below it")

# --- lerojd/commands/check_config.py ------------------------------------------------------------------------
CC = "tests/test_check_config.py"
M("check-config-path-split-at-the-last-equals", "lerojd/commands/check_config.py",
  'key, sep, path = text.partition("=")', 'key, sep, path = text.rpartition("=")', (CC,),
  "KEY=PATH is split at the last '=': a path that holds one is cut")
M("check-config-empty-key-or-path-accepted", "lerojd/commands/check_config.py",
  "if not sep or not key or not path:", "if not sep:", (CC,), "'=PATH' and 'KEY=' are accepted")
M("check-config-model-scale-ignored", "lerojd/study/validate.py",
  "check_file(key, load_model_config, path, scale)", 'check_file(key, load_model_config, path, "small")', (CC,),
  "model configs are read at the small scale whatever --scale says")
M("check-config-kd-read-as-training-config", "lerojd/study/validate.py",
  "check_file(key, load_kd_config, path)", "check_file(key, load_train_config, path)", (CC,),
  "KD config files are read with the training config's loader")
M("check-config-error-without-its-key", "lerojd/study/validate.py",
  'raise ConfigError(f"config {key}: {err}") from None', "raise ConfigError(str(err)) from None", (CC,),
  "a bad file's message does not name the workflow config key that names the file")

# --- lerojd/study/grid.py, plan.py, layout.py, validate.py; lerojd/report/titles.py ---------------------------------
SG = ("tests/test_study_grid.py",)
M("grid-mstm-chain-stops-one-halving-short", "lerojd/study/grid.py",
  "return [2**k for k in range(last.bit_length()) if 2**k <= last]",
  "return [2**k for k in range(last.bit_length() - 1)]", SG, "an MSTM chain stops one fraction before the one it names")
M("grid-shared-stage-keeps-one-family", "lerojd/study/grid.py",
  "if family not in self.families.setdefault(exp.id, []):", "if not self.families.setdefault(exp.id, []):", SG,
  "a stage several families share lists only the first that added it")
M("grid-lidar-to-radar-skips-the-mixed-step", "lerojd/study/grid.py",
  'exp = grid.step(exp, dataset_id("RL", strategy, last), "mstm_to_radar")', "pass", SG,
  "L^MSTM -> R goes from lidar straight to radar, without the RL_{1/D} step")
M("grid-fraction-one-teacher-per-strategy", "lerojd/study/grid.py",
  "            if dataset not in out:\n                out.append(dataset)", "            out.append(dataset)", SG,
  "a fraction-1 teacher template is trained once per strategy")
M("grid-needed-stages-last-to-first", "lerojd/study/grid.py",
  "return (needed_stages(grid, init) if init is not None else []) + [exp_id]",
  "return [exp_id] + (needed_stages(grid, init) if init is not None else [])", SG,
  "a listed experiment's stages are planned before the stages they start from")
M("plan-listed-detector-drops-needed-stages", "lerojd/study/plan.py",
  "out += [e for e in needed_stages(grid, exp_id) if e not in out]", "out += [exp_id] if exp_id not in out else []",
  SG, "a detector with a list trains its ids without the earlier stages and teachers they start from")
M("plan-file-setting-always-shared-key", "lerojd/study/plan.py",
  'return f"per_detector.{detector}.{name}" if name in self.explicit else SHARED_FILE_KEYS[name]',
  "return SHARED_FILE_KEYS[name]", SG, "a bad per-detector file is reported under the shared key")
M("plan-fig3-against-the-radar-baseline", "lerojd/study/plan.py",
  'out[exp.id] = ("fig3", f"sstm-{exp.dataset}")', 'out[exp.id] = ("fig3", "sstm-R")', SG,
  "Fig. 3's MSTM stages are compared with R^SSTM instead of the SSTM on the same data")
M("plan-claim-pairs-keep-table-pairs", "lerojd/study/plan.py",
  "if self.comparisons[d].get(e, (None, None))[1] != b]", "]", SG,
  "claim pairs the tables already bootstrap get a second bootstrap job")
M("plan-manifest-lists-every-run-as-all", "lerojd/study/plan.py",
  '"detector_experiments": {d: None if self.settings[d].runs_all else self.listed(d)',
  '"detector_experiments": {d: None', SG, "the manifest forgets which experiments a listing detector's table has")
M("layout-run-folder-without-seed-prefix", "lerojd/study/layout.py",
  'return f"{RUNS}/{detector}/{experiment}/seed{seed}"', 'return f"{RUNS}/{detector}/{experiment}/{seed}"', SG,
  "run folders are named by the bare seed number")
M("layout-tables-without-their-html-view", "lerojd/study/layout.py",
  'for ext in ("md", "tex", "csv", "html")]', 'for ext in ("md", "tex", "csv")]', SG,
  "the tables' HTML views are no target (the report shows none)")
M("layout-claims-without-their-parts", "lerojd/study/layout.py",
  ' + [f"{PAPER}/claims_parts.csv"]', "", SG, "the claims' per-part table is no target")
M("titles-companion-not-named", "lerojd/report/titles.py",
  'return f"{title}, beside the paper" if name != base else title', "return title", SG,
  "a table and its _vs_paper companion get the same title")
M("titles-lidar-sstm-caption-per-strategy", "lerojd/report/titles.py",
  'return "tableS_lidar_sstm" if name.startswith("tableS_lidar_sstm_") else name', "return name", SG,
  "the lidar-SSTM tables ask for a caption file per strategy, which does not exist")
M("titles-unknown-table-without-name", "lerojd/report/titles.py",
  "title = TITLES.get(base, base)", 'title = TITLES.get(base, "")', SG, "a table without a title is listed blank")
M("validate-ranges-split-without-ranges", "lerojd/study/validate.py",
  'if config["split"]["method"] == "ranges" and not config["split"]["ranges"]:', "if False:", SG,
  "a ranges split without ranges is planned")
M("validate-fraction-one-asked-as-missing", "lerojd/study/validate.py",
  "if d > 1 and d not in configured:", "if d not in configured:", SG,
  "fraction 1 (the whole cloud) is refused when thinout.denominators leaves it out")

SS = ("tests/test_study_schema.py",)
M("schema-enum-number-stays-a-string", "lerojd/study/schema.py",
  "if not isinstance(option, str) and str(option) == value:", "if False:", SS,
  "`--config 'thinout={\"denominators\": [4]}'` keeps '4' a string, which the enum of numbers refuses")
M("schema-integer-before-number-dropped", "lerojd/study/schema.py",
  '    if "integer" in types:\n        try:\n            return int(text)',
  '    if False:\n        try:\n            return int(text)', SS,
  "an integer key typed on the command line stays a string")
M("schema-unknown-key-without-suggestion", "lerojd/study/schema.py",
  "close = difflib.get_close_matches(key, known, n=2)", "close = []", SS,
  "a misspelt key is named without the keys it may have meant")
M("schema-vod-root-keeps-synth", "lerojd/study/schema.py",
  'data["vod_root"], data["source"] = config["vod_root"], "vod"', 'data["vod_root"] = config["vod_root"]', SS,
  "`--config vod_root=/path` keeps data.source synth and generates the mini-VoD instead")

# --- lerojd/training/inference.py ------------------------------------------------------------------------------
INFER = ("tests/test_predict.py",)
M("inference-device-ignores-the-request", "lerojd/training/inference.py",
  'return torch.device(name or ("cuda" if torch.cuda.is_available() else "cpu"))',
  'return torch.device("cuda" if torch.cuda.is_available() else "cpu")', INFER,
  "--device is ignored: a run asked for on another device runs on the default one")
M("inference-lidar-without-base-accepted", "lerojd/training/inference.py",
  "if use_lidar and base is None:", "if False:", INFER,
  "a lidar modality without the base index set reads every lidar row, with no clear error")
M("inference-thin-set-ignored", "lerojd/training/inference.py",
  "thin=load_index_set(thin), config=config)", "thin=None, config=config)", INFER,
  "predictions and the training's evaluation read the full lidar instead of the thinned set")
M("inference-detections-of-the-wrong-frame", "lerojd/training/inference.py",
  "for sample, det in zip(samples, dets, strict=True):", "for sample, det in zip(samples, dets[::-1], strict=True):",
  INFER, "a batch's detections are written to the frames in reverse order")

# --- lerojd/runtime/parallel.py -------------------------------------------------------------------------------------
M("map-frames-pool-out-of-order", "lerojd/runtime/parallel.py",
  "for result in pool.map(fn, items, chunksize=max(1, len(items) // (8 * workers))):",
  "for result in reversed(list(pool.map(fn, items, chunksize=max(1, len(items) // (8 * workers))))):",
  (f"{MAT}::test_thin_is_deterministic_and_seeded", "tests/test_parallel.py"),
  "with several workers, results come back in reverse order")
M("map-frames-drops-the-last", "lerojd/runtime/parallel.py",
  "            for item in items:\n", "            for item in items[:-1]:\n", (MAT,),
  "one worker skips the last frame")
M("map-frames-workers-capped-by-one", "lerojd/runtime/parallel.py",
  "workers = max(1, min(workers, os.cpu_count() or 1, len(items) or 1))",
  "workers = max(1, min(workers, os.cpu_count() or 1, len(items) - 1))", ("tests/test_parallel.py",),
  "two items never run in two processes (the worker count is capped one short)")

# --- lerojd/runtime/threads.py --------------------------------------------------------------------------------
M("thread-count-not-restored", "lerojd/runtime/threads.py",
  "        torch.set_num_threads(threads)\n", "        pass\n", ("tests/test_parallel.py",),
  "one_torch_thread leaves torch at one thread")
M("thread-count-restored-to-one", "lerojd/runtime/threads.py",
  "    threads = torch.get_num_threads()\n    torch.set_num_threads(1)",
  "    torch.set_num_threads(1)\n    threads = torch.get_num_threads()", ("tests/test_parallel.py",),
  "the count is read after it was set: the block ends at one thread")
M("thread-count-restored-only-on-success", "lerojd/runtime/threads.py",
  "    try:\n        yield\n    finally:\n        torch.set_num_threads(threads)",
  "    yield\n    torch.set_num_threads(threads)", ("tests/test_parallel.py",),
  "an exception in the block leaves torch at one thread")

# --- lerojd/errors.py ---------------------------------------------------------------------------------------
M("data-error-not-a-lerojd-error", "lerojd/errors.py",
  "class DataError(LerojdError):", "class DataError(Exception):", (f"{THIN}::test_errors_are_lerojd_errors",),
  "a malformed file escapes the CLI's error handling")
M("config-error-not-a-lerojd-error", "lerojd/errors.py",
  "class ConfigError(LerojdError):", "class ConfigError(Exception):", (f"{THIN}::test_errors_are_lerojd_errors",),
  "a bad config value escapes the CLI's error handling")
M("config-error-is-a-data-error", "lerojd/errors.py",
  "class ConfigError(LerojdError):", "class ConfigError(DataError):", ("tests/test_cli.py",),
  "a bad config value is reported as a data (file) error")

# --- lerojd/commands/anchor_heights.py ----------------------------------------------------------------------
WR = ("tests/test_workflow_report.py::test_anchor_heights_are_measured_in_the_radar_frame",
      "tests/test_anchor_heights.py")
M("anchor-heights-in-the-lidar-frame", "lerojd/commands/anchor_heights.py",
  "boxes.append(label_boxes_in_radar(gt.select(keep), layout.calib(frame)))",
  "from lerojd.data.boxes import camera_to_sensor\n"
  "            boxes.append(camera_to_sensor(gt.loc[keep], gt.dims_hwl[keep], gt.ry[keep],\n"
  "                                          layout.calib(frame).T_cam_lidar))",
  WR, "bottom heights measured on lidar-frame boxes (camera_to_sensor without the lidar -> radar transform)")
M("anchor-heights-rounding-step", "lerojd/commands/anchor_heights.py",
  'anchor["bottom_height"] = round(round(float(height) / STEP) * STEP, 2)',
  'anchor["bottom_height"] = round(float(height), 1)',
  WR, "heights rounded to 0.1 m instead of 0.05 m")
M("anchor-heights-of-the-base-block-only", "lerojd/commands/anchor_heights.py",
  'blocks = [anchors] + [s["anchors"] for s in (doc.get("scales") or {}).values() if s and "anchors" in s]',
  "blocks = [anchors]", WR, "a scale's own anchors keep their configured heights")

# --- lerojd/commands/thin.py --------------------------------------------------------------------------------
M("thin-parent-check-inverted", "lerojd/commands/thin.py",
  "if (step == 1) != (args.parent is None):", "if (step == 1) == (args.parent is None):", (MAT,),
  "thin refuses 1/2 without a parent and 1/4 with one")
M("thin-step-of-the-denominator", "lerojd/commands/thin.py",
  'step = thinout.fraction_exponent(f"1/{args.denominator}")', "step = args.denominator // 2", (MAT,),
  "the halving step is D / 2 instead of log2 D")
M("thin-manifest-parent-is-base", "lerojd/commands/thin.py",
  'manifest["parent"] = str(args.parent) if args.parent else "base"', 'manifest["parent"] = "base"',
  (MAT,), "every manifest says it was built from the base set")

# --- lerojd/commands/export.py ------------------------------------------------------------------------------
EXP = "tests/test_export.py"
M("export-edges-of-the-first-box", "lerojd/commands/export.py",
  "edges = (BOX_EDGES[None] + 8 * np.arange(len(boxes))[:, None, None]).reshape(-1, 2)",
  "edges = np.tile(BOX_EDGES, (len(boxes), 1))", (EXP,), "every box's edges join the first box's corners")
M("export-boxes-in-the-lidar-frame", "lerojd/commands/export.py",
  "boxes = label_boxes_in_radar(labels, layout.calib(frame))",
  "from lerojd.data.boxes import camera_to_sensor\n"
  "    boxes = camera_to_sensor(labels.loc, labels.dims_hwl, labels.ry, layout.calib(frame).T_cam_lidar)",
  (EXP,), "exported boxes are in the lidar frame, the clouds in the radar frame")
M("export-thin-without-the-base", "lerojd/commands/export.py",
  'assembler = FrameAssembler(layout, "L", base=base_set, thin=_load_for(spec.path, frame), config=config)',
  'assembler = FrameAssembler(layout, "L", base=None, thin=_load_for(spec.path, frame), config=config)',
  (EXP,), "thinned clouds index the raw rows instead of the base rows")

# --- lerojd/evaluation/folder.py (the evaluation of a prediction folder) ---------------------------------------------
EVC = "tests/test_evaluate_cli.py"
M("evaluate-cli-frames-of-the-ground-truth", "lerojd/evaluation/folder.py",
  "frames = read_frame_ids(frames_file) if frames_file is not None else list(pred_files)",
  "frames = read_frame_ids(frames_file) if frames_file is not None else list(gt_files)", (EVC,),
  "without --frames, every ground-truth frame is scored")
M("evaluate-cli-skips-the-manifest", "lerojd/evaluation/folder.py",
  "    verify_folder_manifest(pred_dir)", "    pass", (EVC, "tests/test_io.py"),
  "a prediction folder changed after `lerojd predict` is scored")
M("evaluate-cli-missing-gt-tolerated", "lerojd/evaluation/folder.py",
  "        if frame not in gt_files:\n", "        if frame not in gt_files and frame not in pred_files:\n", (EVC,),
  "a prediction without a ground-truth file is not named")

# --- lerojd/training/handoff.py and the commands that take a hand-over over -----------------------------------------
HANDOFF = "tests/test_handoff.py"
M("handoff-digest-of-the-module-names-only", "lerojd/runtime/code.py",
  '        h.update(path.read_bytes() + b"\\0")', "        pass",
  (f"{HANDOFF}::test_the_code_digest_covers_every_file_of_the_commands_closure",),
  "an edited module (a post-processing change) still takes the old predictions over")
M("handoff-stored-file-not-checked", "lerojd/training/handoff.py",
  "        elif sha256_file(source) != checksum:", "        elif False:", (HANDOFF,),
  "a stored metrics file changed after its key is copied")
M("handoff-folder-not-checked", "lerojd/training/handoff.py",
  "            verify_folder_manifest(source)", "            pass", (HANDOFF,),
  "stored prediction files that fail their manifest are copied")
M("handoff-clear-keeps-the-keys", "lerojd/training/handoff.py",
  "        _key_path(folder, name).unlink(missing_ok=True)", "        pass", (HANDOFF,),
  "a training that fails after clearing leaves the old keys, which then vouch for other files")
M("handoff-key-ignores-the-ground-truth", "lerojd/training/handoff.py",
  "            gt.update(f\"{frame} {sha256_file(Path(gt_dir) / f'{frame}.txt')}\\n\".encode())",
  "            gt.update(frame.encode())", (HANDOFF,), "metrics are taken over for changed ground truth")
M("handoff-train-keys-another-modality", "lerojd/training/engine.py",
  "base=spec.base, thin=spec.thin, modality=spec.modality, batch_size=None,",
  "base=spec.base, thin=spec.thin, modality=None, batch_size=None,", (HANDOFF,),
  "the training keys its predictions for a call the workflow never makes: nothing is taken over")
M("handoff-predict-key-ignores-the-batch", "lerojd/commands/predict.py",
  "modality=args.modality, batch_size=args.batch_size, device=args.device)",
  "modality=args.modality, batch_size=None, device=args.device)", (HANDOFF,),
  "a call with another batch size takes the stored predictions over")
M("handoff-evaluate-key-ignores-the-recall-points", "lerojd/commands/evaluate.py",
  "regions_file=args.regions_file, recall_points=args.recall_points, iou=args.iou)\n        why_not",
  "regions_file=args.regions_file, recall_points=11, iou=args.iou)\n        why_not", (HANDOFF,),
  "a 40-point evaluation takes the stored 11-point metrics over")
M("verify-reports-the-hand-over", "lerojd/study/verify.py",
  "        if sums.parent.parent.name == HANDOFF:\n            continue\n", "", ("tests/test_verify.py",),
  "verify names a corrupt hand-over with a --forcerun that no rule can build")
M("handoff-evaluate-key-of-unchecked-files", "lerojd/training/handoff.py",
  "        verify_folder_manifest(pred_dir)\n", "", ("tests/test_faults.py", HANDOFF),
  "prediction files changed after `lerojd predict` get the metrics of the unchanged ones")
M("handoff-evaluate-key-of-the-stored-files", "lerojd/commands/evaluate.py",
  "key = handoff.evaluate_key(pred_dir=args.pred_dir,",
  "key = handoff.evaluate_key(pred_dir=args.handoff / handoff.PREDICTIONS,", (HANDOFF,),
  "other prediction files get the metrics of the handed-over ones")
M("handoff-evaluate-ignores-the-answer", "lerojd/commands/evaluate.py",
  "        if why_not is None:\n            print(f\"evaluate:", "        if True:\n            print(f\"evaluate:",
  (HANDOFF,), "a call that was not taken over writes no metrics")

# --- lerojd/commands/predict.py (one more mutant in the issue-7 block above) --------------------------------
M("predict-modality-of-the-checkpoint-always", "lerojd/commands/predict.py",
  'frame_assembler(data_root, modality or ckpt["run"]["modality"],',
  'frame_assembler(data_root, ckpt["run"]["modality"],',
  ("tests/test_predict.py",), "--modality is ignored")
M("predict-split-ignored", "lerojd/commands/predict.py",
  'frames = read_frame_ids(Path(split_dir) / f"{split}.txt")', 'frames = read_frame_ids(Path(split_dir) / "test.txt")',
  ("tests/test_predict.py",), "--split is ignored: the test split is always predicted")
M("predict-in-fp32-always", "lerojd/commands/predict.py",
  'model.precision = ckpt["run"].get("precision") or resolve_precision(train_cfg.precision, dev)',
  'model.precision = "fp32"', ("tests/test_predict.py",), "a bf16 training is predicted in fp32")


# ============================================================================================================
# Mutants in MOVING_MODULES: boxes.py, data/vod.py, data/synth/* and commands/split.py (issue 18), kd/*
# (issue 19), report/* and commands/fig_*.py (issue 21). Their snippets were taken from the tree this branch
# started from; after a merge, `--check --group moving` names those that need re-anchoring.
# ============================================================================================================
KDL, KDR, KDD = "tests/test_kd_losses.py", "tests/test_kd_roi_align.py", "tests/test_kd_distill.py"
SYN, PHY, REP = "tests/test_synth.py", "tests/test_synth_physics.py", "tests/test_workflow_report.py"

# --- lerojd/data/boxes.py (three more in the issue-7 block) ------------------------------------------------------
M("points-in-boxes-height-of-the-length", "lerojd/data/boxes.py",
  "& (np.abs(d[..., 2]) <= boxes[:, 5] / 2)", "& (np.abs(d[..., 2]) <= boxes[:, 3] / 2)",
  (IO, DS), "points inside a box are tested against half its length vertically")

# --- lerojd/data/vod.py -------------------------------------------------------------------------------------
M("radar-folders-swapped", "lerojd/data/vod.py",
  'RADAR_DIRS = {1: "radar", 5: "radar_5frames"}', 'RADAR_DIRS = {1: "radar_5frames", 5: "radar"}',
  (f"{DS}::test_single_scan_radar_is_configurable", "tests/test_vod_layout.py"),
  "radar_scans 1 reads the 5-scan folder and 5 the single scan")
M("label-location-off-by-one", "lerojd/data/vod.py",
  "loc=values[:, 10:13], ry=values[:, 13],", "loc=values[:, 9:12], ry=values[:, 13],", (IO,),
  "a label's location is read from the length and the first two coordinates")
M("frame-ids-of-any-length", "lerojd/data/vod.py",
  "if not (token.isdigit() and len(token) == 5):", "if not token.isdigit():", ("tests/test_vod_layout.py",),
  "an image set with 4- or 6-digit ids is accepted")
M("infinite-points-accepted", "lerojd/data/vod.py",
  "bad = ~np.isfinite(points)", "bad = np.isnan(points)", ("tests/test_vod_layout.py",),
  "a point cloud with inf coordinates is read without complaint")

# --- lerojd/data/synth/sensors.py ---------------------------------------------------------------------------
M("rig-calib-composed-backwards", "lerojd/data/synth/sensors.py",
  "Tr_velo_to_cam=self.T_cam_ego @ T_ego_sensor", "Tr_velo_to_cam=T_ego_sensor @ self.T_cam_ego",
  (f"{SYN}::test_layout_reads_back",), "the calib files compose the sensor and camera poses in the wrong order")
M("principal-point-swapped", "lerojd/data/synth/sensors.py",
  "return np.array([[FX, 0.0, CX, 0.0], [0.0, FY, CY, 0.0], [0.0, 0.0, 1.0, 0.0]])",
  "return np.array([[FX, 0.0, CY, 0.0], [0.0, FY, CX, 0.0], [0.0, 0.0, 1.0, 0.0]])",
  (f"{SYN}::test_layout_reads_back",), "P2 holds the principal point (cy, cx)")
M("camera-axes-not-transposed", "lerojd/data/synth/sensors.py",
  "T[:3, :3] = rotation(yaw, pitch, roll) @ SENSOR_TO_CAMERA_AXES.T",
  "T[:3, :3] = rotation(yaw, pitch, roll) @ SENSOR_TO_CAMERA_AXES",
  (f"{SYN}::test_layout_reads_back", f"{SYN}::test_labels_are_vod_like"),
  "the camera is mounted with the inverse axis rotation (it looks backwards and sideways)")

# --- lerojd/data/synth/labels.py ----------------------------------------------------------------------------
M("label-corners-below-the-ground", "lerojd/data/synth/labels.py",
  "image_boxes(camera_to_sensor(loc, dims, ry, T_cam_lidar), T_cam_lidar, P2)",
  "image_boxes(np.column_stack([transform_points(np.linalg.inv(T_cam_lidar), loc), dims[:, ::-1], -(ry + np.pi / 2)]),"
  " T_cam_lidar, P2)",
  (f"{SYN}::test_2d_boxes_are_projected_3d_corners",),
  "2D boxes from 3D boxes centred on the label's bottom centre (half of each below the ground)")
M("label-corners-l-and-w-swapped", "lerojd/data/synth/labels.py",
  "image_boxes(camera_to_sensor(loc, dims, ry, T_cam_lidar), T_cam_lidar, P2)",
  "image_boxes(camera_to_sensor(loc, dims[:, [0, 2, 1]], ry, T_cam_lidar), T_cam_lidar, P2)",
  (f"{SYN}::test_2d_boxes_are_projected_3d_corners",), "2D boxes from corners spanning the width along the heading")
M("label-range-along-x-only", "lerojd/data/synth/labels.py",
  "(np.hypot(centre_lidar[:, 0], centre_lidar[:, 1]) <= MAX_LABEL_RANGE)", "(centre_lidar[:, 0] <= MAX_LABEL_RANGE)",
  (f"{SYN}::test_labels_are_vod_like", "tests/test_synth_units.py"),
  "objects up to 50 m ahead are labelled however far to the side")

# --- lerojd/data/synth/frame.py -----------------------------------------------------------------------------
M("lidar-written-once", "lerojd/data/synth/frame.py",
  "write_points(layout.lidar_bin(frame), np.repeat(data.lidar, 2, axis=0))",
  "write_points(layout.lidar_bin(frame), data.lidar)", (f"{SYN}::test_every_lidar_point_is_written_twice",),
  "the lidar files hold every point once, not twice as VoD's")
M("single-scan-holds-every-scan", "lerojd/data/synth/frame.py",
  "data.radar[data.radar[:, 6] == 0]", "data.radar[data.radar[:, 6] <= 0]", (f"{SYN}::test_radar_time_columns",),
  "radar/ holds all five scans")
M("pose-files-hold-world-to-camera", "lerojd/data/synth/frame.py",
  "return Frame(sweep.points, radar, labels, T_world_ego @ rig.T_ego_cam)",
  "return Frame(sweep.points, radar, labels, rig.T_cam_ego @ np.linalg.inv(T_world_ego))",
  (f"{SYN}::test_poses_follow_ego_motion_and_separate_sequences", "tests/test_synth_units.py"),
  "pose files hold world -> camera, the inverse of the camera's pose that VoD's odomToCamera is")

# --- lerojd/data/synth/radar.py -----------------------------------------------------------------------------
M("compensation-subtracts-the-ego", "lerojd/data/synth/radar.py",
  "v_comp = v_r + ego_radial", "v_comp = v_r - ego_radial",
  (f"{SYN}::test_compensated_velocity_matches_ego_speed_from_poses",), "ego-motion compensation has the wrong sign")
M("older-scans-in-the-future", "lerojd/data/synth/radar.py",
  "np.full(len(r), float(-k))", "np.full(len(r), float(k))", (f"{SYN}::test_radar_time_columns",),
  "older scans get time +k instead of -k")
M("merge-keeps-the-weakest", "lerojd/data/synth/radar.py",
  "order = np.lexsort((-snr, *cell.T[::-1]))", "order = np.lexsort((snr, *cell.T[::-1]))",
  (f"{PHY}::test_detections_of_one_actor_in_one_resolution_cell_merge_into_the_strongest",),
  "a resolution cell keeps its weakest detection")
M("radar-range-law-squared", "lerojd/data/synth/radar.py",
  "- 40.0 * np.log10(np.maximum(r, spec.min_range) / 10.0)", "- 20.0 * np.log10(np.maximum(r, spec.min_range) / 10.0)",
  (f"{PHY}::test_detection_probability_falls_with_range_and_rises_with_rcs",), "the SNR falls with r^2, not r^4")

# --- lerojd/data/synth/lidar.py -----------------------------------------------------------------------------
M("lidar-farther-hit-wins", "lerojd/data/synth/lidar.py",
  "better = t < sub", "better = t > sub", (f"{SYN}::test_lidar_occlusion_by_hand",),
  "the depth buffer keeps the farthest hit: no occlusion")
M("lidar-return-law-base-e", "lerojd/data/synth/lidar.py",
  "return (1.0 - np.exp2(-power)) * (1.0 - spec.dropout)", "return (1.0 - np.exp(-power)) * (1.0 - spec.dropout)",
  (f"{PHY}::test_lidar_returns_thin_out_with_range_and_darkness",),
  "a reference surface at the reference range returns 63 % of its beams, not 50 %")
M("lidar-hits-behind-the-origin", "lerojd/data/synth/lidar.py",
  "hit = (t_far >= t_near) & (t_near > 0)", "hit = t_far >= t_near",
  (f"{SYN}::test_lidar_occlusion_by_hand", "tests/test_synth_units.py"),
  "boxes behind the lidar block its rays")

# --- lerojd/data/synth/scene.py -----------------------------------------------------------------------------
M("ego-speed-doubled", "lerojd/data/synth/scene.py",
  "return ((self.pose(t + h) @ p) - (self.pose(t - h) @ p))[:3] / (2 * h)",
  "return ((self.pose(t + h) @ p) - (self.pose(t - h) @ p))[:3] / h",
  (f"{SYN}::test_compensated_velocity_matches_ego_speed_from_poses",), "the radar's own velocity is twice the ego's")
M("ego-turned-backwards", "lerojd/data/synth/scene.py",
  "T[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]",
  "T[:2, :2] = [[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]]",
  (f"{SYN}::test_compensated_velocity_matches_ego_speed_from_poses",), "the ego faces the mirror of its heading")
M("actor-parts-turned-backwards", "lerojd/data/synth/scene.py",
  "offset = np.column_stack([c * x - s * y, s * x + c * y, self.part_centre[:, 2]])",
  "offset = np.column_stack([c * x + s * y, -s * x + c * y, self.part_centre[:, 2]])",
  ("tests/test_synth_actors.py",), "a turned actor's parts are placed by the inverse rotation")

# --- lerojd/data/synth/actors.py ----------------------------------------------------------------------------
M("sizes-l-and-w-swapped", "lerojd/data/synth/actors.py",
  "return np.clip(rng.normal(mean, std), low, high)", "return np.clip(rng.normal(mean, std), low, high)[[1, 0, 2]]",
  (f"{SYN}::test_labels_are_vod_like", "tests/test_synth_actors.py"), "label sizes come out (w, l, h)")
M("car-body-to-the-length", "lerojd/data/synth/actors.py",
  "body_top = 0.62 * h", "body_top = 0.62 * l", ("tests/test_synth_actors.py",),
  "a car's body reaches 0.62 of its length up, out of its label box")
M("car-cabin-behind-the-car", "lerojd/data/synth/actors.py",
  "(*_box(-0.08 * l, 0.0, body_top, h, 0.55 * l, 0.92 * w), 0.6 * refl)]",
  "(*_box(-0.8 * l, 0.0, body_top, h, 0.55 * l, 0.92 * w), 0.6 * refl)]", ("tests/test_synth_actors.py",),
  "a car's cabin sits behind the car, outside its label box")

# --- lerojd/data/synth/__init__.py --------------------------------------------------------------------------
M("synth-overwrites-an-existing-tree", "lerojd/data/synth/__init__.py",
  "if out_root.exists() and not overwrite:", "if out_root.exists() and overwrite:",
  (f"{SYN}::test_existing_tree_is_not_overwritten",), "generate replaces an existing tree without --force")
M("sequence-lengths-one-short", "lerojd/data/synth/__init__.py",
  "lengths = 1 + np.floor(raw).astype(int)", "lengths = np.floor(raw).astype(int)",
  (f"{SYN}::test_plan_keeps_whole_sequences_and_two_training_sequences",), "sequences can have no frame")
M("plan-leaves-one-training-sequence", "lerojd/data/synth/__init__.py",
  "if n_seq - len(val) <= 2:", "if n_seq - len(val) <= 1:",
  (f"{SYN}::test_plan_keeps_whole_sequences_and_two_training_sequences", "tests/test_synth_units.py"),
  "the official val set may leave a single training sequence (the split stage needs two)")

# --- lerojd/commands/split.py -------------------------------------------------------------------------------
SPL = "tests/test_split_command.py"
M("split-test-is-the-official-train", "lerojd/commands/split.py",
  'test = sorted(read_frame_ids(layout.image_set("val")))', 'test = sorted(read_frame_ids(layout.image_set("train")))',
  (SPL,), "the test split is VoD's official training set")
M("split-ego-position-inverted", "lerojd/commands/split.py",
  "positions = [camera_position(read_pose(layout.pose(f)), layout.pose(f)) for f in frames]",
  'positions = [np.linalg.inv(read_pose(layout.pose(f))["odomToCamera"])[:3, 3] for f in frames]',
  (SPL,), "sequences are cut on the odometry origin seen from the camera (odomToCamera read as odometry -> "
  "camera), not on the camera's position")
M("split-ranges-overlap-allowed", "lerojd/commands/split.py",
  "if set(train) & set(val):", "if set(train) & set(val) and not val:", (SPL,),
  "overlapping train and val ranges are accepted")

# --- lerojd/commands/fig_qualitative.py ---------------------------------------------------------------------
FQ = "tests/test_fig_qualitative.py"
M("busiest-frame-ties-to-the-later", "lerojd/commands/fig_qualitative.py",
  "key=lambda i: (counts[i], -i)", "key=lambda i: (counts[i], i)", (FQ,), "ties between frames go to the later one")
M("busiest-frame-counts-every-class", "lerojd/commands/fig_qualitative.py",
  "counts = [int(np.isin(read_labels(layout.label(f)).name, DETECTION_CLASSES).sum()) for f in frames]",
  "counts = [len(read_labels(layout.label(f))) for f in frames]", (FQ,),
  "the busiest frame counts the classes the evaluation ignores too")
M("qualitative-score-threshold-strict", "lerojd/commands/fig_qualitative.py",
  "det.select(np.asarray(det.score) >= args.score_threshold)",
  "det.select(np.asarray(det.score) > args.score_threshold)",
  (FQ,), "a detection scoring exactly the threshold is not drawn")

# --- lerojd/commands/fig_thinout.py -------------------------------------------------------------------------
M("fig-thinout-radar-in-the-radar-frame", "lerojd/commands/fig_thinout.py",
  "transform_points(layout.calib(frame).T_lidar_radar,", "transform_points(layout.calib(frame).T_radar_lidar,",
  ("tests/test_fig_thinout_command.py",), "the figure's radar points are moved by the inverse transform")
M("fig-thinout-frame-of-the-last", "lerojd/commands/fig_thinout.py",
  "frame = chosen_frame(args.frame, args.frames) if given or args.frames else base.frames[0]",
  "frame = chosen_frame(args.frame, args.frames) if given or args.frames else base.frames[-1]",
  ("tests/test_fig_thinout_command.py",), "without --frame, the last frame is drawn instead of the first")
M("fig-thinout-thin-arg-split-at-every-colon", "lerojd/commands/fig_thinout.py",
  'parts = text.split(":", 2)', 'parts = text.split(":")', ("tests/test_fig_thinout_command.py",),
  "a --thin path that holds a colon is refused")

# --- lerojd/kd/losses.py ------------------------------------------------------------------------------------
M("kd-confident-threshold-strict", "lerojd/kd/losses.py",
  ".max(dim=-1).values >= score_thresh", ".max(dim=-1).values > score_thresh", (KDL, "tests/test_kd_units.py"),
  "an anchor whose teacher probability equals the threshold is not distilled")
M("kd-logit-reg-normalised-over-the-batch", "lerojd/kd/losses.py",
  "normaliser = anchors.sum(dim=1).clamp(min=1).to(student_box.dtype)  # (B,)",
  "normaliser = anchors.sum().clamp(min=1).to(student_box.dtype).expand(b)  # (B,)", (KDL,),
  "logit-KD regression normalised by the batch's distilled anchors, not each sample's")
M("kd-logit-cls-on-teacher-logits", "lerojd/kd/losses.py",
  "squared = (p_s - torch.sigmoid(teacher_cls).to(p_s.dtype)) ** 2",
  "squared = (p_s - teacher_cls.to(p_s.dtype)) ** 2",
  (KDL,), "student probabilities compared with teacher logits")
M("kd-logit-cls-mean-over-every-channel", "lerojd/kd/losses.py",
  "return squared.sum(dim=-1).mean()", "return squared.mean()", (KDL,),
  "logit-KD classification averaged over every anchor-class channel too, not summed over them per location "
  "(an A*K-th of the release's term)")
M("kd-positive-anchors-include-background", "lerojd/kd/losses.py",
  "    return labels > 0\n", "    return labels >= 0\n", (KDL, "tests/test_kd_units.py"),
  "logit-KD regression on the student's positive set regresses its background anchors too")
M("kd-label-duplicates-kept", "lerojd/kd/losses.py",
  "keep &= (iou <= duplicate_iou).all(dim=1)", "keep &= (iou <= duplicate_iou).any(dim=1)", (KDL,),
  "a teacher box duplicating one GT box is kept when another GT box is far")
M("kd-label-tau-inclusive", "lerojd/kd/losses.py",
  'keep = det["scores"] > tau[labels]', 'keep = det["scores"] >= tau[labels]', (KDL,),
  "a teacher box scoring exactly tau is added")

# --- lerojd/kd/roi_align.py ---------------------------------------------------------------------------------
M("roi-samples-across-the-length", "lerojd/kd/roi_align.py",
  "across = steps.view(1, grid, 1) * boxes[:, 4].view(-1, 1, 1)",
  "across = steps.view(1, grid, 1) * boxes[:, 3].view(-1, 1, 1)",
  (KDR,), "samples across a box span its length")
M("roi-y-normalised-by-the-x-range", "lerojd/kd/roi_align.py",
  "2 * (pts[..., 1] - ymin) / (ymax - ymin) - 1", "2 * (pts[..., 1] - ymin) / (xmax - xmin) - 1",
  (KDR, "tests/test_kd_units.py"), "sample y normalised by the x extent of the range")
M("roi-align-corners", "lerojd/kd/roi_align.py",
  'padding_mode="zeros",\n                               align_corners=False)',
  'padding_mode="zeros",\n                               align_corners=True)',
  (KDR,), "grid_sample with align_corners: samples half a cell off")
M("roi-turned-clockwise", "lerojd/kd/roi_align.py",
  "y = boxes[:, 1].view(-1, 1, 1) + s * along + c * across", "y = boxes[:, 1].view(-1, 1, 1) - s * along + c * across",
  (KDR,), "a turned box's samples run along the mirrored heading")

# --- lerojd/kd/config.py ------------------------------------------------------------------------------------
M("student-epochs-to-the-refine-limit", "lerojd/kd/config.py",
  "return dataclasses.replace(train, max_epochs_first=kd.epochs,",
  "return dataclasses.replace(train, max_epochs_refine=kd.epochs,",
  (KDL,), "the student's epoch limit lands on the refinement stage it never runs")
M("student-keeps-the-train-lr", "lerojd/kd/config.py",
  "schedule=dataclasses.replace(train.schedule, lr=kd.lr))", "schedule=train.schedule)",
  (KDL, "tests/test_kd_units.py"),
  "the student trains at the train config's peak LR, not the KD config's")
M("kd-tau-range-unchecked", "lerojd/kd/config.py",
  "if not self.tau or not all(0.0 <= t <= 1.0 for t in self.tau):", "if not self.tau:", (KDL,),
  "a label-KD threshold above 1 is accepted")

# --- lerojd/kd/distill.py -----------------------------------------------------------------------------------
M("kd-logit-weights-swapped", "lerojd/kd/distill.py",
  'out["l_cls"] = w.l_cls * logit_cls_loss', 'out["l_cls"] = w.l_reg * logit_cls_loss', (KDL,),
  "logit-KD classification weighed by lambda_l-reg")
M("kd-label-gt-unused", "lerojd/kd/distill.py",
  "        total, parts = model.weighted_loss(preds, gt, w.cls, w.reg)\n        kd = kd_losses(",
  '        total, parts = model.weighted_loss(preds, batch["gt_boxes"], w.cls, w.reg)\n        kd = kd_losses(',
  (KDD,), "label-KD's merged boxes never reach the detection loss")
M("kd-adapter-always-training", "lerojd/kd/distill.py",
  "self.adapter.train(model.training)", "self.adapter.train(True)", (KDD,),
  "the feature adapter's BatchNorm stays in training mode while the student evaluates")

# --- lerojd/kd/teacher.py -----------------------------------------------------------------------------------
M("teacher-tracks-running-stats", "lerojd/kd/teacher.py",
  "                    module.track_running_stats = False  # batch statistics, buffers left as they are\n", "",
  (f"{KDD}::test_teacher_in_train_bn_mode_uses_batch_statistics_but_never_updates",),
  "a train-mode teacher updates its BatchNorm running statistics")
M("teacher-sees-the-student-cloud", "lerojd/kd/teacher.py",
  '"points": s["teacher_points"]}', '"points": s["points"]}', (KDD,),
  "collate_with_teacher puts the student's points in the teacher's batch")
M("teacher-modality-unchecked", "lerojd/kd/teacher.py",
  "if modality is not None and trained_on is not None and trained_on != modality:",
  "if modality is not None and trained_on is None and trained_on != modality:", (KDD,),
  "a teacher trained on another modality than --teacher-modality is accepted")

# --- lerojd/kd/engine.py ------------------------------------------------------------------------------------
KDT = "tests/test_kd_train.py"
M("teacher-on-the-run-base", "lerojd/kd/engine.py",
  "base = kd.teacher_base if kd.teacher_base is not None else run_base", "base = run_base",
  ("tests/test_kd_engine.py",), "the teacher's own base index set is ignored")
M("teacher-thin-dropped", "lerojd/kd/engine.py",
  "thin=load_index_set(kd.teacher_thin), config=data)", "thin=None, config=data)", ("tests/test_kd_engine.py",),
  "the teacher sees its full lidar instead of its thinned set")
M("resume-key-without-the-teacher", "lerojd/kd/engine.py",
  "return [self.teacher_weights, self.teacher_thin, self.teacher_base]",
  "return [self.teacher_thin, self.teacher_base]", ("tests/test_kd_engine.py",),
  "a student resumes a checkpoint made against another teacher")

# --- lerojd/report/aggregate.py -----------------------------------------------------------------------------
AGG = "tests/test_report_aggregate.py"
M("aggregate-every-detector-for-every-experiment", "lerojd/report/aggregate.py",
  'for detector in exp.get("detectors", manifest["detectors"]):', 'for detector in manifest["detectors"]:',
  (AGG,), "every detector is expected to have run every experiment")
M("aggregate-val-from-test", "lerojd/report/aggregate.py",
  '(("test", test, test_path), ("val", train.get("val") or {}, train_path))',
  '(("test", test, test_path), ("val", train.get("test") or {}, train_path))', (AGG,),
  "the val rows hold the training's own test AP")
M("aggregate-accepts-nan", "lerojd/report/aggregate.py",
  "if not isinstance(ap, int | float) or not math.isfinite(ap):", "if not isinstance(ap, int | float):",
  (AGG,), "a NaN AP reaches the tables")

# --- lerojd/report/bootstrap.py -----------------------------------------------------------------------------
M("bootstrap-90-percent-interval", "lerojd/report/bootstrap.py",
  '"ci_low": float(np.percentile(draws[key], 2.5)),', '"ci_low": float(np.percentile(draws[key], 5.0)),',
  (REP,), "the interval's lower end is the 5th percentile")
M("bootstrap-one-seed-per-resample", "lerojd/report/bootstrap.py",
  "seeds_a = rng.integers(0, len(runs_a), size=len(runs_a))", "seeds_a = rng.integers(0, len(runs_a), size=1)",
  (REP,), "each resample draws one of A's seeds instead of as many as A has")
M("bootstrap-difference-reversed", "lerojd/report/bootstrap.py",
  '{"diff": point_a[key] - point_b[key],', '{"diff": point_b[key] - point_a[key],', (REP,),
  "the point estimate is B - A")

# --- lerojd/study/notation.py ------------------------------------------------------------------------------
M("experiment-chain-skips-the-full-cloud", "lerojd/study/notation.py",
  "for k in range(first.den.bit_length())]", "for k in range(1, first.den.bit_length())]",
  ("tests/test_workflow_dag.py::test_every_planned_experiment_id_reads_back_as_its_chain_and_method",),
  "an MSTM id read back as a chain without its first, full-cloud stage")
M("notation-mstm-share-of-the-first-stage", "lerojd/study/notation.py",
  'share = f"1-{_fraction(max(lidar_dens), style)}"', 'share = f"1-{_fraction(min(lidar_dens), style)}"',
  (REP,), "an MSTM chain is named by its first lidar fraction, not its last")
M("notation-knn-abbreviated", "lerojd/study/notation.py",
  'SHORT = {"random": "rand", "knn": "knn", "voxel": "vox"}',
  'SHORT = {"random": "rand", "knn": "kNN", "voxel": "vox"}',
  (REP,), "knn is written kNN, not as the paper's knn")
M("notation-dataset-needs-no-f", "lerojd/study/notation.py",
  'parts[2].startswith("f") and parts[2][1:].isdigit()', "parts[2][1:].isdigit()", (REP, "tests/test_report_units.py"),
  "a dataset id with x16 for f16 is accepted")

# --- lerojd/report/paper.py ---------------------------------------------------------------------------------
PWT = "tests/test_workflow_paper_numbers.py"
M("paper-table-columns-shifted", "lerojd/report/paper.py",
  "return {exp: dict(zip(columns, values, strict=True)) for exp, values in rows.items()}",
  "return {exp: dict(zip(columns[1:] + columns[:1], values, strict=True)) for exp, values in rows.items()}",
  (REP, PWT), "the paper's numbers are read one column to the left")
M("paper-detector-tables-of-every-table", "lerojd/report/paper.py",
  'if "detector" in block}', "}", (REP,), "every paper table counts as a detector's own table")
M("paper-label-of-the-caption", "lerojd/report/paper.py",
  'return paper_numbers()["tables"].get(name, {}).get("label")',
  'return paper_numbers()["tables"].get(name, {}).get("caption")',
  (REP, PWT), "a table's source label is its caption")

# --- lerojd/report/tables.py --------------------------------------------------------------------------------
M("table-cells-of-bev-ap", "lerojd/report/tables.py",
  'sel = metrics[(metrics["split"] == "test") & (metrics["kind"] == "3d") & (metrics["detector"] == detector)',
  'sel = metrics[(metrics["split"] == "test") & (metrics["kind"] == "bev") & (metrics["detector"] == detector)',
  (REP,), "table cells hold BEV AP instead of 3D AP")
M("table-std-of-the-population", "lerojd/report/tables.py",
  '"std": grouped.std(ddof=1)', '"std": grouped.std(ddof=0)', (REP,), "the std over seeds divides by n, not n - 1")
M("table-deltas-of-the-bev", "lerojd/report/tables.py",
  'sel = bootstrap[(bootstrap["baseline"] == table.baseline) & (bootstrap["kind"] == "3d")',
  'sel = bootstrap[(bootstrap["baseline"] == table.baseline) & (bootstrap["kind"] == "bev")', (REP,),
  "Table 2's differences are taken from the BEV bootstrap")

# --- lerojd/report/cells.py ---------------------------------------------------------------------------------
CELLS = ("tests/test_workflow_report.py::test_ranks_mark_best_and_second_distinct_values",
         "tests/test_workflow_report.py::test_ranks_are_on_the_printed_values_and_ties_share_the_mark",
         "tests/test_workflow_report.py::test_table_cells_are_seed_means_with_std",
         "tests/test_workflow_report.py::test_cells_that_print_alike_share_the_mark_and_one_seed_prints_no_std",
         "tests/test_workflow_report.py::test_a_table_says_the_most_seeds_behind_its_cells")
M("ranks-lowest-first", "lerojd/report/cells.py",
  "distinct = sorted({v for v in shown if v is not None}, reverse=True)",
  "distinct = sorted({v for v in shown if v is not None})", CELLS, "the lowest AP of a column is marked best")
M("ranks-on-the-unrounded-values", "lerojd/report/cells.py",
  "shown = [float(printed(v)) if np.isfinite(v) else None for v in values]",
  "shown = [float(v) if np.isfinite(v) else None for v in values]", CELLS,
  "cells ranked on their unrounded means: cells that print alike get different marks")
M("ranks-a-column-that-prints-alike-is-marked", "lerojd/report/cells.py",
  "    if len(distinct) < 2:\n", "    if len(distinct) < 1:\n", CELLS,
  "a column whose cells all print alike marks every one of them best")
M("ranks-every-lower-cell-second", "lerojd/report/cells.py",
  "min(distinct.index(v), 2) for v in shown]", "min(distinct.index(v), 1) for v in shown]", CELLS,
  "every cell below the best is underlined as second best")
M("tables-say-the-fewest-seeds", "lerojd/report/cells.py",
  "return max(counts, default=1)", "return min(counts, default=1)", CELLS + ("tests/test_report_captions.py",),
  "a table whose cells have different seed counts says the fewest ('one seed' beside a 3-seed mean ± std)")

# --- lerojd/report/html.py ----------------------------------------------------------------------------------
HTML = ("tests/test_report_html.py", "tests/test_workflow_report.py::test_table_cells_are_seed_means_with_std")
M("html-rule-one-row-late", "lerojd/report/html.py",
  "css = ' class=\"break\"' if i in table.breaks and i > 0 else",
  "css = ' class=\"break\"' if i - 1 in table.breaks and i > 0 else", HTML,
  "the rule between groups of rows is drawn one row below the group's first row")
M("html-unnamed-group-spans-one-column", "lerojd/report/html.py",
  """else f'<th colspan="{span}"></th>'""", """else '<th></th>'""", HTML,
  "an unnamed header group (over the row labels) spans one column: every named group sits too far left")
M("html-title-tag-keeps-markup", "lerojd/report/html.py",
  "f\"<title>{re.sub('<[^>]+>', '', table.title)}</title>", "f\"<title>{table.title}</title>", HTML,
  "the page's <title> (the browser tab) shows the title's <sup>/<sub> tags as text")
M("html-code-unescaped", "lerojd/report/html.py",
  'return f"<code>{escape(text)}</code>"', 'return f"<code>{text}</code>"', HTML,
  "an id with <, > or & is written into the page unescaped")

# --- lerojd/report/table_kd.py ------------------------------------------------------------------------------
M("kd-table-references-fill-every-column", "lerojd/report/table_kd.py",
  'return row if variant == "init" else None', "return row", (REP,),
  "reference rows fill every variant's column with their own run")
M("kd-table-ranks-the-references", "lerojd/report/table_kd.py",
  "means = [cells[(t, variant, region)][0] for t in spec.teachers]\n"
  "            rank.update({(t, variant, region): r for t, r in zip(spec.teachers,",
  "means = [cells[(t, variant, region)][0] for t in spec.rows]\n"
  "            rank.update({(t, variant, region): r for t, r in zip(spec.rows,",
  (REP,), "reference rows take part in the column ranking")
M("kd-table-teacher-best-of-the-column", "lerojd/report/table_kd.py",
  "means = [cells[(teacher, v, region)][0] for v in spec.variants]",
  "means = [cells[(t, spec.variants[0], region)][0] for t in spec.teachers]", (REP,),
  "each teacher's best variant marked from the Init column of all teachers")

# --- lerojd/report/fig_mstm.py ------------------------------------------------------------------------------
FM = "tests/test_report_fig_mstm.py"
M("curve-fraction-1-of-the-method", "lerojd/report/fig_mstm.py",
  '        return f"sstm-{modality}-f1"', '        return f"{method}-{modality}-f1"', (FM,),
  "the MSTM curve's fraction-1 point looks for an mstm-*-f1 run, which does not exist")
M("curves-of-val", "lerojd/report/fig_mstm.py",
  'sel = metrics[(metrics["split"] == "test") & (metrics["kind"] == "3d") & (metrics["class"] == "mAP")',
  'sel = metrics[(metrics["split"] == "val") & (metrics["kind"] == "3d") & (metrics["class"] == "mAP")', (FM,),
  "Fig. 3 plots the val mAP")
M("differences-star-when-the-interval-holds-0", "lerojd/report/fig_mstm.py",
  'r["ci_low"] > 0 or r["ci_high"] < 0)\n',
  'r["ci_low"] > 0 and r["ci_high"] < 0)\n',
  (FM,), "no difference is ever starred")

# --- lerojd/report/figures.py -------------------------------------------------------------------------------
FIGS = "tests/test_figures.py"
M("figure-without-the-pdf", "lerojd/report/figures.py",
  "tmp_pdf = stack.enter_context(atomic_path(out_pdf)) if out_pdf is not None else None", "tmp_pdf = None",
  (FIGS, f"{SYN}::test_render_frame_writes_png_and_pdf"), "save_figure never writes the PDF asked for")
M("chosen-frame-of-the-last-test-frame", "lerojd/report/figures.py",
  "    return frames[0]\n", "    return frames[-1]\n", (FIGS,),
  "without --frame, the example figures show the last test frame, not the first")
M("dataset-name-drops-seed-0", "lerojd/report/figures.py",
  'f" (seed {seed})" if seed is not None else ""', 'f" (seed {seed})" if seed else ""', (FIGS,),
  "a mini-VoD generated with seed 0 is titled without its seed")
M("legend-never-in-one-row", "lerojd/report/figures.py",
  "for ncol in range(len(labels), 0, -1):", "for ncol in range(len(labels) - 1, 0, -1):", (FIGS,),
  "a legend that fits in one row is broken into two")
M("title-wider-than-the-figure-kept", "lerojd/report/figures.py",
  "if extent.width <= fig.bbox.width * 0.98 or width <= 20:",
  "if extent.width <= fig.bbox.width * 1.98 or width <= 20:", (FIGS,),
  "a title up to twice the figure's width is not broken (cut at both sides)")

# --- lerojd/report/fig_thinout.py ---------------------------------------------------------------------------
FT = "tests/test_fig_thinout.py"
M("fig-thinout-index-past-the-cloud", "lerojd/report/fig_thinout.py",
  "if index.size and (index.min() < 0 or index.max() >= n):", "if index.size and (index.min() < 0 or index.max() > n):",
  (FT, "tests/test_report_units.py"), "an index equal to the cloud size passes the check")
M("fig-thinout-float-indices", "lerojd/report/fig_thinout.py",
  "if index.ndim != 1 or (index.size and not np.issubdtype(index.dtype, np.integer)):", "if index.ndim != 1:",
  (FT,), "float kept-index arrays are accepted")
M("fig-thinout-strategy-unchecked", "lerojd/report/fig_thinout.py",
  "if strategy not in STRATEGIES:", "if not strategy:", (FT,), "an unknown strategy's cell is drawn")

# --- lerojd/report/fig_frame.py -----------------------------------------------------------------------------
FIG = "tests/test_report_figures.py"
M("frame-figure-mirrored", "lerojd/report/fig_frame.py",
  "ax.set_xlim(y_max, y_min)  # y points left", "ax.set_xlim(y_min, y_max)  # y points left", (FIG,),
  "the BEV shows the sensor's left on the right")
M("frame-figure-names-unchecked", "lerojd/report/fig_frame.py",
  "    if len(names) != len(boxes):\n        raise ValueError(f\"{len(boxes)} boxes but {len(names)} names\")\n", "",
  (f"{SYN}::test_render_frame_writes_png_and_pdf",), "boxes and names of different lengths are not named as such")
M("frame-figure-without-the-pdf", "lerojd/report/fig_frame.py",
  "**view), out_png, out_pdf, tight=True)", "**view), out_png, None, tight=True)",
  (f"{SYN}::test_render_frame_writes_png_and_pdf",), "the PDF asked for is never written")

# --- lerojd/report/fig_qualitative.py -----------------------------------------------------------------------
M("qualitative-figure-mirrored", "lerojd/report/fig_qualitative.py",
  "            ax.set_xlim(y_max, y_min)\n", "            ax.set_xlim(y_min, y_max)\n", (FIG,),
  "the qualitative panels show the sensor's left on the right")
M("qualitative-radar-x-across", "lerojd/report/fig_qualitative.py",
  "ax.scatter(radar[:, 1], radar[:, 0], s=2.0", "ax.scatter(radar[:, 0], radar[:, 1], s=2.0", (FIG,),
  "radar points drawn with x across and y up")
M("qualitative-gt-in-detection-blue", "lerojd/report/fig_qualitative.py",
  "[CLASS_COLOURS.get(n, OTHER_COLOUR)\n" + " " * 65 + 'for n in panel["gt_names"]]',
  '[CLASS_COLOURS["Car"]\n' + " " * 65 + 'for n in panel["gt_names"]]', (FIG,),
  "every ground-truth box drawn in the cars' blue, whatever its class")


# --- mutants of omission (issue 31): an input dropped from a key, a key from a rule, an option from a factory,
# an offset past the first chunk or class, a table's structure one off. Each class is named in `why`.
CK, KEYS, TF = "tests/test_config_keys.py", "tests/test_keys.py", "tests/test_train_config_fields.py"
KF, RS, OV = "tests/test_kd_config_fields.py", "tests/test_report_structure.py", "tests/test_evaluation_overlaps.py"
M("omit-train-rule-recall-points", "workflow/rules/train.smk",
  '" --regions-file {input.regions} --recall-points {params.recall_points}"', '" --regions-file {input.regions}"',
  (CK,), "key not passed on: the training rule drops evaluation.recall_points (its val / test use 11)")
M("omit-bootstrap-rule-resamples", "workflow/rules/report.smk",
  '" --resamples {params.resamples} --seed {params.seed} --out {output} > {log} 2>&1"',
  '" --seed {params.seed} --out {output} > {log} 2>&1"', (CK,),
  "key not passed on: report.bootstrap_resamples never reaches lerojd bootstrap")
M("omit-train-command-recall-points", "lerojd/commands/train.py",
  "recall_points=args.recall_points, regions_file=args.regions_file,", "regions_file=args.regions_file,",
  ("tests/test_train.py", "tests/test_evaluate_cli.py"),
  "option dropped: lerojd train parses --recall-points and evaluates with 11")
M("omit-resume-key-data-root", "lerojd/training/engine.py",
  '"data_root": str(Path(spec.data_root).resolve()),', "", (KEYS,),
  "key input dropped: a checkpoint of another data root is continued")
M("omit-resume-key-kd-inputs", "lerojd/training/engine.py",
  "inputs += [] if spec.kd is None else spec.kd.input_files()", "inputs += []", (KEYS,),
  "key input dropped: a KD student continues after its teacher's weights changed")
M("omit-predict-key-thin", "lerojd/training/handoff.py",
  '"thin": file_digest(thin), ', "", (KEYS,), "key input dropped: a hand-over of other thinned data is taken")
M("omit-teacher-factory-bn-mode", "lerojd/kd/teacher.py",
  "return cls(model.to(device), bn_eval=bn_eval)", "return cls(model.to(device))", (KF,),
  "factory drops a mode: a teacher loaded from its checkpoint always normalises in eval mode")
M("omit-distiller-teacher-bn-mode", "lerojd/kd/engine.py",
  "bn_eval=kd.config.teacher_bn_eval,", "", (KF,),
  "factory drops a mode: build_distiller ignores teacher_bn_eval")
M("omit-predict-assembly-config", "lerojd/commands/predict.py",
  "base, thin, train_cfg.data)", "base, thin, type(train_cfg.data)())", (TF,),
  "factory drops a mode: lerojd predict assembles frames with the default radar scans and FOV filter")
M("omit-train-cache-frames", "lerojd/training/engine.py",
  "training=training, cache=cfg.cache_frames,", "training=training,", (TF,),
  "key not passed on: train config cache_frames never reaches the datasets")
M("omit-train-beta2", "lerojd/training/engine.py",
  "set_hyperparameters(optimizer, lr, beta1, cfg.beta2)", "set_hyperparameters(optimizer, lr, beta1, 0.99)",
  (TF,), "key not passed on: every step sets Adam's beta2 to the default (the optimiser's own is overwritten)")
M("overlaps-second-chunk-offset", "lerojd/evaluation/overlaps.py",
  "bev[s:s + chunk_pairs] = iou_from_intersection(gt_t[gc], dt_t[dc], inter[s:s + chunk_pairs])",
  "bev[s:s + chunk_pairs] = iou_from_intersection(gt_t[gc], dt_t[dc], inter[:len(gc)])", (OV,),
  "past the first chunk: every chunk's BEV IoU divides the first chunk's intersections")
M("label-kd-tau-of-the-next-class", "lerojd/kd/losses.py",
  "keep = det[\"scores\"] > tau[labels]", "keep = det[\"scores\"] > tau[(labels + 1) % len(tau)]", (KF,),
  "per class: label-KD thresholds a class's teacher boxes by the next class's tau")
M("latex-rule-one-row-late", "lerojd/report/tables.py",
  "if i in table.group_breaks and i > 0:", "if i - 1 in table.group_breaks and i > 1:", (RS,),
  "structure: the .tex rule between groups is drawn one row late")
M("table2-groups-swapped", "lerojd/report/tables.py",
  'rows = ["sstm-R"] + [e["id"] for e in lidar + mixed]', 'rows = ["sstm-R"] + [e["id"] for e in mixed + lidar]',
  (RS,), "structure: Table 2 lists the RL chains before the L chains")

# --- lerojd/runtime/runlock.py, lerojd/study/record.py (issue 30) ----------------------------------------------------
LOCK, REC = "tests/test_runlock.py", "tests/test_study_record.py"
M("runlock-shared-lock", "lerojd/runtime/runlock.py",
  "fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)", "fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)", (LOCK,),
  "two writers share a run folder: the lock is shared, not exclusive")
M("runlock-stale-inode-kept", "lerojd/runtime/runlock.py",
  "if os.fstat(fd).st_ino == os.stat(path).st_ino:", "if True:", (LOCK,),
  "a lock won on a lock file its holder removed counts, though a third process locks the new file")
M("runlock-output-folder-not-the-run", "lerojd/runtime/runlock.py",
  "        if output.is_relative_to(run):\n            return run\n", "", (LOCK,),
  "lerojd predict locks <run>/predictions, not the run folder the training writes")
M("record-diff-misses-removed-keys", "lerojd/study/record.py",
  "keys = sorted(set(before) | set(after))", "keys = sorted(set(after))", (REC,),
  "a key the record has and the run lacks is not named")
M("record-flatten-empty-mapping-dropped", "lerojd/study/record.py",
  "if isinstance(value, dict) and value:", "if isinstance(value, dict):", (REC,),
  "an empty mapping vanishes from the flattened keys (a key set to {} is never a difference)")
M("record-list-truncation-off-by-one", "lerojd/study/record.py",
  "if len(diffs) > shown:", "if len(diffs) > shown + 1:", (REC,),
  "one key past the shown ones is neither shown nor counted")

# --- the reproduction verdicts (issue 33) ----------------------------------------------------------------
CLAIMS_T = "tests/test_claims.py"
M("claims-no-effect-ignores-the-margin", "lerojd/study/claims.py",
  "if -margin <= low and high <= margin:", "if low > 0 or high < 0:", (CLAIMS_T,),
  "a no-effect claim is never reproduced: an effect inside the margin counts as excluding 0 or not")
M("claims-gain-touching-zero-excludes-it", "lerojd/study/claims.py",
  "above, below = low > 0, high < 0", "above, below = low >= 0, high <= 0", (CLAIMS_T,),
  "a CI that touches 0 is taken to exclude it")
M("claims-all-ignores-not-run", "lerojd/study/claims.py",
  '        if "not run" in verdicts:\n            return "not run"\n        return "reproduced" if all(',
  '        return "reproduced" if all(', (CLAIMS_T,),
  "a claim tested only in part is judged on the parts that ran")
M("claims-deciding-part-most-favourable", "lerojd/study/claims.py",
  "deciding = max(ran, key=lambda p: _unfavourable(claim.expects, p.effect)) if ran else None",
  "deciding = min(ran, key=lambda p: _unfavourable(claim.expects, p.effect)) if ran else None", (CLAIMS_T,),
  "the row shows the part most in the claim's favour, hiding the one that failed")
M("claims-needed-pairs-one-experiment-enough", "lerojd/study/claims.py",
  "if part.experiment in ids and part.baseline in ids and part.pair not in out:",
  "if part.experiment in ids and part.pair not in out:", (CLAIMS_T,),
  "a pair whose baseline the study does not run is bootstrapped (and its claim never not run)")
M("claims-effects-take-bev-rows", "lerojd/report/claims.py",
  'for r in rows[rows["kind"] == "3d"].to_dict("records")}', 'for r in rows.to_dict("records")}', (CLAIMS_T,),
  "the BEV rows of the bootstrap overwrite the 3D ones a claim rests on")
M("claims-row-paper-of-the-first-part", "lerojd/report/claims.py",
  '"expects": r.claim.expects, "paper": (d or r.parts[0]).part.paper,',
  '"expects": r.claim.expects, "paper": r.parts[0].part.paper,', (CLAIMS_T,),
  "a claim's row puts the first part's paper number beside the deciding part's effect")
M("claims-rounded-zero-loses-its-side", "lerojd/report/claims.py",
  'return f"{value:+.2f}" if value != 0 and text in ("+0.0", "-0.0") else text', "return text", (CLAIMS_T,),
  "a CI bound of -0.02 prints as -0.0, as if it touched 0")
M("claims-command-skips-the-lacking-pair-check", "lerojd/commands/claims.py",
  "    if lacking:\n", "    if False:\n", (CLAIMS_T,),
  "a pair the study ran without bootstrap rows is judged not run instead of refused")
M("claims-command-reads-the-first-detector-only", "lerojd/commands/claims.py",
  '        for detector in exp.get("detectors", []):', '        for detector in exp.get("detectors", [])[:1]:',
  (CLAIMS_T,), "the other detectors' runs never reach the claims (their parts stay not run)")
M("claims-command-writes-the-parts-as-claims", "lerojd/commands/claims.py",
  'for name, frame in (("claims.csv", claims_frame(results, manifest)),',
  'for name, frame in (("claims.csv", parts_frame(results, manifest)),', (CLAIMS_T,),
  "claims.csv holds one row per part instead of one per claim")
M("claims-rule-drops-the-claim-pairs", "workflow/rules/report.smk",
  '"lerojd claims --experiments {input.manifest} --bootstrap {input.bootstrap} {input.pairs}"',
  '"lerojd claims --experiments {input.manifest} --bootstrap {input.bootstrap}"', ("tests/test_workflow_dag.py",),
  "the claims' own bootstrap CSVs never reach lerojd claims")

# --- lerojd/runtime/code.py, lerojd/ops/shapes.py (issue 32) ------------------------------------------------
CODE_ID, SHAPES = "tests/test_code_identity.py", "tests/test_sparse_conv.py"
M("closure-skips-module-names-in-strings", "lerojd/runtime/code.py",
  "    out |= set(MODULE_STRING.findall(text))\n", "", (CODE_ID,),
  "the detectors the registry loads by name are not part of the training's code")
M("closure-misses-parenthesised-imports", "lerojd/runtime/code.py",
  r'import[ \t]+(\([^)]*\)|[^\n#]+)", re.M)', r'import[ \t]+([^\n#(]+)", re.M)',
  (CODE_ID, "tests/test_workflow_dag.py::test_each_code_digest_covers_every_module_its_jobs_import"),
  "the names of a `from lerojd.x import (a, b)` spread over lines are not part of the code")
M("closure-skips-enclosing-packages", "lerojd/runtime/code.py",
  'return {".".join(parts[:i]) for i in range(1, len(parts) + 1)}', "return {name}", (CODE_ID,),
  "a package's __init__, run before its modules, is not part of the code")
M("as-triple-reversed", "lerojd/ops/shapes.py",
  "else tuple(v)  # type: ignore[return-value]", "else tuple(v)[::-1]  # type: ignore[return-value]", (SHAPES,),
  "a kernel size given per axis is read x, y, z")
M("conv-output-ignores-padding", "lerojd/ops/shapes.py",
  "(n + 2 * p - k) // s + 1 for n", "(n - k) // s + 1 for n", (SHAPES,),
  "the output grid of a padded convolution is computed without its padding")

MUTANTS: tuple[Mutant, ...] = (*ISSUE7, *_ADDED)


# ------------------------------------------------------------------------------------------------ the runner


def copy_tree(dst: Path) -> Path:
    root = dst / "repo"
    shutil.copytree(REPO, root, ignore=IGNORE, symlinks=True)
    # the copy's .venv is this repository's (not copied): tests run `.venv/bin/lerojd` and `.venv/bin/snakemake`
    # of the checkout, and link it into checkout-like folders; without it they fail whatever the mutant
    (root / ".venv").symlink_to((REPO / ".venv").resolve(), target_is_directory=True)
    return root


def env_for(root: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(root), "PYTHONDONTWRITEBYTECODE": "1"}


def check_import(root: Path) -> None:
    out = subprocess.run([str(PYTHON), "-c", "import lerojd; print(lerojd.__file__)"], cwd=root,
                         env=env_for(root), capture_output=True, text=True, check=True)
    if not Path(out.stdout.strip()).resolve().is_relative_to(root.resolve()):
        sys.exit(f"error: lerojd is imported from {out.stdout.strip()}, not from the scratch copy {root}")


def run_tests(root: Path, tests: tuple[str, ...], timeout: float = TIMEOUT_S) -> tuple[int, float, str]:
    """(pytest exit status, seconds, the first failed test or else the last lines of the output);
    status -1 on a timeout."""
    cmd = [str(PYTHON), "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=root, env=env_for(root), capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return -1, time.perf_counter() - t0, "timeout"
    lines = (proc.stdout + proc.stderr).strip().splitlines()
    failed = [line.split()[1] for line in lines if line.startswith(("FAILED ", "ERROR "))]
    return proc.returncode, time.perf_counter() - t0, failed[0] if failed else "\n".join(lines[-3:])


def snippet_count(root: Path, mutant: Mutant) -> int:
    path = root / mutant.file
    return path.read_text().count(mutant.old) if path.is_file() else 0


def apply(root: Path, mutant: Mutant) -> str:
    """Patch the scratch file; returns its original text."""
    path = root / mutant.file
    text = path.read_text()
    count = text.count(mutant.old)
    if count != 1:
        raise SystemExit(f"error: mutant {mutant.name}: the snippet occurs {count} times in {mutant.file} "
                         f"(expected once): {mutant.old!r}")
    path.write_text(text.replace(mutant.old, mutant.new))
    return text


def outcome(status: int) -> str:
    if status == 0:
        return "SURVIVED"
    if status == 1:
        return "caught"
    if status in (2, 3, 4, 5):  # interrupted, internal error, usage error (a test that does not exist), none ran
        return f"error (pytest status {status})"
    return "timeout" if status == -1 else f"caught (pytest status {status})"


def run_mutant(root: Path, mutant: Mutant, tests: tuple[str, ...], timeout: float) -> tuple[str, str, float]:
    """(result, first failing test, seconds) of `tests` with `mutant` applied in the scratch copy `root`."""
    original = apply(root, mutant)
    try:
        status, seconds, tail = run_tests(root, tests, timeout)
    finally:
        (root / mutant.file).write_text(original)
    caught_by = tail.replace("tests/", "") if status == 1 and "::" in tail else ""
    return outcome(status), caught_by, seconds


def run_all(roots: list[Path], chosen: list[Mutant], tests_of, timeout: float, label: str) -> dict[str, tuple]:
    """Run every chosen mutant against `tests_of(mutant)`, len(roots) at a time (one scratch copy each)."""
    free: queue.Queue[Path] = queue.Queue()
    for root in roots:
        free.put(root)

    def job(mutant: Mutant) -> tuple[str, tuple]:
        root = free.get()
        try:
            result = run_mutant(root, mutant, tests_of(mutant), timeout)
        finally:
            free.put(root)
        print(f"{label} {mutant.name}: {result[0]} {result[1]} ({result[2]:.0f} s)", flush=True)
        return mutant.name, result

    with concurrent.futures.ThreadPoolExecutor(max_workers=len(roots)) as pool:
        return dict(pool.map(job, chosen))


def modules() -> list[str]:
    """Every module of lerojd/ with logic (package __init__ files and MODULES_WITHOUT_LOGIC left out)."""
    return sorted(str(p.relative_to(REPO)) for p in (REPO / "lerojd").rglob("*.py")
                  if p.name != "__init__.py" and str(p.relative_to(REPO)) not in MODULES_WITHOUT_LOGIC)


def check(chosen: list[Mutant]) -> int:
    """Every snippet occurs exactly once in the working tree and its replacement compiles and differs;
    every module with logic has >= 3 mutants."""
    problems = []
    for m in chosen:
        count = snippet_count(REPO, m)
        if count != 1:
            problems.append(f"{'moving ' if m.moving else ''}mutant {m.name}: the snippet occurs {count} times "
                            f"in {m.file}")
        elif m.old == m.new:
            problems.append(f"mutant {m.name}: the replacement equals the snippet")
        else:
            try:  # a mutant is a bug, not a syntax error (Snakemake files: snakemake's own parser, when run)
                if m.file.endswith(".py"):
                        compile((REPO / m.file).read_text().replace(m.old, m.new), m.file, "exec")
            except SyntaxError as err:
                problems.append(f"mutant {m.name}: the mutated {m.file} does not compile ({err})")
    per_module = {path: sum(m.file == path for m in MUTANTS) for path in modules()}
    few = {path: n for path, n in per_module.items() if n < 3 and path not in FEWER_MUTANTS}
    problems += [f"module {path}: {n} mutant(s), fewer than 3" for path, n in few.items()]
    print("\n".join(problems))
    print(f"{len(chosen)} mutants checked; {len(per_module)} modules with logic, {len(per_module) - len(few)} with "
          f">= 3 mutants or a reason for fewer ({len(MUTANTS)} mutants in all, "
          f"{sum(m.moving for m in MUTANTS)} in modules other branches change)")
    return 1 if problems else 0


def baseline_tests(chosen: list[Mutant]) -> tuple[str, ...]:
    """The tests of the chosen mutants, once each; node ids of a file that runs whole are left out."""
    every = dict.fromkeys(t for m in chosen for t in m.tests)
    files = {t for t in every if "::" not in t}
    return tuple(t for t in every if t.split("::")[0] not in files or "::" not in t)


def table(rows: list[tuple]) -> str:
    head = "| mutant | module | bug | tests | result | first failing test | s |\n|---|---|---|---|---|---|---|\n"
    lines = []
    for m, result, caught_by, seconds in rows:
        tests = ", ".join(t.replace("tests/", "") for t in m.tests)
        lines.append(f"| {m.name} | {m.file.removeprefix('lerojd/')} | {m.why} | {tests} | {result} | {caught_by} | "
                     f"{seconds:.0f} |")
    return head + "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", action="append", metavar="NAME", help="run only this mutant (repeatable)")
    parser.add_argument("--module", action="append", metavar="PATH",
                        help="run only the mutants of this file, e.g. lerojd/data/thinout.py (repeatable)")
    parser.add_argument("--group", choices=("all", "own", "moving"), default="all",
                        help="moving: only the mutants of MOVING_MODULES; own: only the others")
    parser.add_argument("--list", action="store_true", help="list the mutants and their tests, run nothing")
    parser.add_argument("--check", action="store_true",
                        help="check that every snippet applies and every module has >= 3 mutants, run nothing")
    parser.add_argument("--whole-suite", action="store_true",
                        help="run the whole suite (tests/) for every mutant that survives its own tests")
    parser.add_argument("--jobs", type=int, default=1, help="mutants run at a time, each in its own copy")
    parser.add_argument("--markdown", type=Path, help="also write the tables to this file")
    args = parser.parse_args(argv)
    names = [m.name for m in MUTANTS]
    assert len(set(names)) == len(names), "mutant names must be unique"
    unknown = sorted(set(args.only or []) - set(names))
    if unknown:
        parser.error(f"unknown mutant(s) {', '.join(unknown)}; see --list")
    chosen = [m for m in MUTANTS if (not args.only or m.name in args.only)
              and (not args.module or m.file in args.module)
              and (args.group == "all" or m.moving == (args.group == "moving"))]
    if args.check:
        return check(chosen)
    if args.list:
        for m in chosen:
            print(f"{m.name}: {m.why}\n    {m.file}; tests: {' '.join(m.tests)}")
        return 0

    with tempfile.TemporaryDirectory(prefix="lerojd-mutations-") as tmp:
        roots = [copy_tree(Path(tmp) / str(j)) for j in range(max(1, args.jobs))]
        for root in roots:
            check_import(root)
        # every snippet must apply before anything runs (a stale mutant fails fast)
        for m in chosen:
            (roots[0] / m.file).write_text(apply(roots[0], m))
        baseline = baseline_tests(chosen)
        status, seconds, tail = run_tests(roots[0], baseline, timeout=SUITE_TIMEOUT_S)
        print(f"baseline (no mutant): {len(baseline)} test arguments: status {status} in {seconds:.0f} s", flush=True)
        if status != 0:
            print(tail)
            sys.exit("error: the tests fail without any mutant; fix them first")
        results = run_all(roots, chosen, lambda m: m.tests, TIMEOUT_S, "own tests")
        survivors = [m for m in chosen if results[m.name][0] == "SURVIVED"]
        if args.whole_suite and survivors:
            suite = run_all(roots, survivors, lambda m: WHOLE_SUITE, SUITE_TIMEOUT_S, "whole suite")
            for m in survivors:
                result, caught_by, seconds = suite[m.name]
                if result == "caught" and caught_by:
                    # the test that failed, again without the mutant: one that fails anyway (a broken scratch
                    # copy, contention, a flaky test) catches nothing
                    status, more, _ = run_tests(roots[0], (f"tests/{caught_by.split('[')[0]}",), TIMEOUT_S)
                    seconds += more
                    if status != 0:
                        result = f"error ({caught_by.split('[')[0]} fails without the mutant too)"
                result = "caught by the suite" if result == "caught" else result
                results[m.name] = (result, caught_by, results[m.name][2] + seconds)

    rows = [(m, *results[m.name]) for m in chosen]
    out = []
    for title, group in (("Mutants", [r for r in rows if not r[0].moving]),
                         ("Mutants in modules other branches change (re-anchor after a merge)",
                          [r for r in rows if r[0].moving])):
        if group:
            out.append(f"\n### {title}\n\n" + table(group))
    caught = [r for r in rows if r[1].startswith("caught")]
    by_suite = [r for r in caught if r[1] == "caught by the suite"]
    survived = [r[0].name for r in rows if r[1] == "SURVIVED"]
    errors = [r[0].name for r in rows if not r[1].startswith(("caught", "SURVIVED"))]
    groups = ", ".join(f"{name} {sum(r[1].startswith('caught') for r in group)} of {len(group)}"
                       for name, group in (("own", [r for r in rows if not r[0].moving]),
                                           ("moving", [r for r in rows if r[0].moving])) if group)
    summary = (f"\n{len(caught)} of {len(rows)} caught ({100 * len(caught) / max(len(rows), 1):.1f} %; {groups})"
               + (f", {len(by_suite)} of them by the whole suite after surviving their own tests"
                  if args.whole_suite else " by their own tests")
               + (f"; survived: {', '.join(survived)}" if survived else "")
               + (f"; errors / timeouts: {', '.join(errors)}" if errors else ""))
    out.append(summary + "\n")
    text = "".join(out)
    print(text)
    if args.markdown:
        args.markdown.write_text(text)
    return 1 if survived or errors else 0


if __name__ == "__main__":
    sys.exit(main())
