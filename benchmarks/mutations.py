"""Mutation testing: apply small deliberate bugs to a scratch copy of the repository, one at a time, and
report which of them the test suite catches.

    .venv/bin/python benchmarks/mutations.py             # every mutant (CPU-heavy: ~15 min on 2 cores)
    .venv/bin/python benchmarks/mutations.py --list      # the mutants and the tests each one runs
    .venv/bin/python benchmarks/mutations.py --only selection-keeps-last-epoch --only anchor-z-offset

The working tree (not the last commit: uncommitted work is what is being checked) is copied with
`shutil.copytree` into a temporary folder, leaving out .venv, results, .git and caches. First the
tests of every chosen mutant run there unchanged and must pass; then, for each mutant, one snippet of
one file is replaced (it must occur exactly once), that mutant's test files run with this repository's
.venv python (stopping at the first failure), and the file is restored. A mutant is caught when pytest
fails; it survives when every test passes. The scratch copy comes first on PYTHONPATH, and the runner
checks that `lerojd` is imported from it. Prints a Markdown table: mutant, tests run, result, the
first failing test, seconds.
"""

from __future__ import annotations

import argparse
import os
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
TIMEOUT_S = 900  # per pytest run


@dataclass(frozen=True)
class Mutant:
    name: str
    file: str  # path relative to the repository root
    old: str  # snippet that must occur exactly once in `file`
    new: str  # its replacement: the bug
    tests: tuple[str, ...]  # pytest arguments (files or node ids) that should catch it
    why: str  # the bug, in words


TRAIN_TESTS = ("tests/test_train.py",)
OVERFIT = "tests/test_models_overfit.py"

MUTANTS = (
    # --- the bugs of issue 7 ------------------------------------------------------------------------
    Mutant("predict-writes-no-detections", "lerojd/commands/predict.py",
           'write_prediction_file(tmp / f"{frame}.txt", labels[frame])',
           'write_prediction_file(tmp / f"{frame}.txt", labels[frame].select(labels[frame].score > 1.0))',
           TRAIN_TESTS, "`lerojd predict` writes empty prediction files"),
    Mutant("selection-keeps-last-epoch", "lerojd/train.py",
           'improved = score > state["best_score"]', "improved = True",
           TRAIN_TESTS, "model selection always keeps the last epoch"),
    Mutant("selection-on-test-split", "lerojd/train.py",
           'val = evaluate_split(model, data["val"], val_gt, device, cfg.eval_batch_size)',
           'val = evaluate_split(model, data["test"], ground_truth(data["test"]), device, cfg.eval_batch_size)',
           TRAIN_TESTS, "model selection scores the test split instead of val"),
    Mutant("direction-bin-flipped", "lerojd/models/postprocess.py",
           "+ dir_offset + period * dir_labels", "+ dir_offset + period * (1 - dir_labels)",
           (OVERFIT,), "decoding takes the other direction bin: every heading off by pi"),
    Mutant("ry-sign-flipped", "lerojd/boxes.py",
           "heading_cam = np.stack([np.cos(ry), np.zeros_like(ry), -np.sin(ry)], axis=1)",
           "heading_cam = np.stack([np.cos(ry), np.zeros_like(ry), np.sin(ry)], axis=1)",
           (OVERFIT,), "labels -> sensor boxes with the sign of ry flipped"),
    Mutant("sensor-yaw-ignored", "lerojd/boxes.py",
           "yaw = np.arctan2(heading[:, 1], heading[:, 0])", "yaw = -ry - np.pi / 2",
           (OVERFIT,), "labels -> sensor boxes by the axis permutation alone, ignoring the sensor's yaw"),
    Mutant("anchor-z-offset", "lerojd/models/anchors.py",
           "out[..., 2] = (bottom_heights + sizes[:, 2] / 2).view(1, 1, k, 1).float()",
           "out[..., 2] = bottom_heights.view(1, 1, k, 1).float()",
           (OVERFIT,), "anchor centres at the anchor bottom instead of half a height above it"),
    Mutant("code-weights-after-smooth-l1", "lerojd/models/losses.py",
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
    Mutant("selection-ties-keep-the-later-epoch", "lerojd/train.py",
           'improved = score > state["best_score"]', 'improved = score >= state["best_score"]',
           TRAIN_TESTS, "an epoch that only equals the best replaces it"),
    Mutant("test-scored-with-last-weights", "lerojd/train.py",
           '    best = checkpoint.load(best_path)\n    model.load_state_dict(best["model"])\n',
           "    best = checkpoint.load(best_path)\n",
           TRAIN_TESTS, "the test split is evaluated with the last epoch's weights, not the selected one's"),
    Mutant("weights-out-are-the-last-epochs", "lerojd/train.py",
           "checkpoint.save(spec.weights_out, {k: v for k, v in best.items()",
           "checkpoint.save(spec.weights_out, {k: v for k, v in make_checkpoint(epoch).items()",
           TRAIN_TESTS, "the written weights are the last epoch's"),
    Mutant("resume-forgets-the-optimiser", "lerojd/train.py",
           '            optimizer.load_state_dict(last["optimizer"])\n', "",
           TRAIN_TESTS, "a resumed run restarts Adam's moments"),
    Mutant("resume-forgets-the-trainer-state", "lerojd/train.py",
           'epoch, max_epochs, state = last["epoch"], last["max_epochs"], last["trainer"]',
           'epoch, max_epochs = last["epoch"], last["max_epochs"]',
           TRAIN_TESTS, "a resumed run forgets its best epoch and history"),
    Mutant("patience-off-by-one", "lerojd/train.py",
           "epochs_done - best_epoch < cfg.patience", "epochs_done - best_epoch <= cfg.patience",
           TRAIN_TESTS, "early stopping waits one epoch too many"),
    Mutant("direction-target-offset-sign", "lerojd/models/losses.py",
           "offset_rot = limit_period(yaw - dir_offset, 0.0, 2 * math.pi)",
           "offset_rot = limit_period(yaw + dir_offset, 0.0, 2 * math.pi)",
           ("tests/test_models_losses.py", OVERFIT), "direction targets binned about the wrong offset"),
    Mutant("sensor-yaw-ignored-on-output", "lerojd/boxes.py",
           "ry = np.arctan2(-heading[:, 2], heading[:, 0])", "ry = -yaw - np.pi / 2",
           (OVERFIT,), "sensor boxes -> camera labels ignoring the sensor's yaw"),
)


def copy_tree(dst: Path) -> Path:
    root = dst / "repo"
    shutil.copytree(REPO, root, ignore=IGNORE, symlinks=True)
    return root


def env_for(root: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(root), "PYTHONDONTWRITEBYTECODE": "1"}


def check_import(root: Path) -> None:
    out = subprocess.run([str(PYTHON), "-c", "import lerojd; print(lerojd.__file__)"], cwd=root,
                         env=env_for(root), capture_output=True, text=True, check=True)
    if not Path(out.stdout.strip()).resolve().is_relative_to(root.resolve()):
        sys.exit(f"error: lerojd is imported from {out.stdout.strip()}, not from the scratch copy {root}")


def run_tests(root: Path, tests: tuple[str, ...]) -> tuple[int, float, str]:
    """(pytest exit status, seconds, the first failed test or else the last lines of the output);
    status -1 on a timeout."""
    cmd = [str(PYTHON), "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=root, env=env_for(root), capture_output=True, text=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return -1, time.perf_counter() - t0, "timeout"
    lines = (proc.stdout + proc.stderr).strip().splitlines()
    failed = [line.split()[1] for line in lines if line.startswith(("FAILED ", "ERROR "))]
    return proc.returncode, time.perf_counter() - t0, failed[0] if failed else "\n".join(lines[-3:])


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
    return "timeout" if status == -1 else f"caught (pytest status {status})"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", action="append", metavar="NAME", help="run only this mutant (repeatable)")
    parser.add_argument("--list", action="store_true", help="list the mutants and their tests, run nothing")
    args = parser.parse_args(argv)
    names = [m.name for m in MUTANTS]
    assert len(set(names)) == len(names), "mutant names must be unique"
    chosen = [m for m in MUTANTS if not args.only or m.name in args.only]
    unknown = sorted(set(args.only or []) - set(names))
    if unknown:
        parser.error(f"unknown mutant(s) {', '.join(unknown)}; see --list")
    if args.list:
        for m in chosen:
            print(f"{m.name}: {m.why}\n    {m.file}; tests: {' '.join(m.tests)}")
        return 0

    with tempfile.TemporaryDirectory(prefix="lerojd-mutations-") as tmp:
        root = copy_tree(Path(tmp))
        check_import(root)
        baseline = tuple(dict.fromkeys(t for m in chosen for t in m.tests))
        # every snippet must apply before anything runs (a stale mutant fails fast)
        for m in chosen:
            (root / m.file).write_text(apply(root, m))
        status, seconds, tail = run_tests(root, baseline)
        print(f"baseline (no mutant): {' '.join(baseline)}: status {status} in {seconds:.0f} s", flush=True)
        if status != 0:
            print(tail)
            sys.exit("error: the tests fail without any mutant; fix them first")
        rows = []
        for m in chosen:
            original = apply(root, m)
            try:
                status, seconds, tail = run_tests(root, m.tests)
            finally:
                (root / m.file).write_text(original)
            caught_by = tail.replace("tests/", "") if status > 0 and "::" in tail else ""
            rows.append((m, outcome(status), caught_by, seconds))
            print(f"{m.name}: {outcome(status)} {caught_by} ({seconds:.0f} s)", flush=True)

    print("\n| mutant | bug | tests run | result | first failing test | s |\n| --- | --- | --- | --- | --- | --- |")
    for m, result, caught_by, seconds in rows:
        print(f"| {m.name} | {m.why} | {', '.join(t.replace('tests/', '') for t in m.tests)} | {result} | "
              f"{caught_by} | {seconds:.0f} |")
    survived = [m.name for m, result, _, _ in rows if result == "SURVIVED"]
    print(f"\n{len(rows) - len(survived)} of {len(rows)} caught" + (f"; survived: {', '.join(survived)}"
                                                                   if survived else ""))
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
