"""The code a command runs (lerojd.runtime.code): the import closure of its module read from the source."""

from __future__ import annotations

from pathlib import Path

from lerojd.runtime.code import command_code, import_closure

REPO = Path(__file__).resolve().parents[2]


def rel(files) -> set[str]:
    return {Path(f).relative_to(REPO).as_posix() for f in files}


def test_an_import_inside_a_function_counts():
    # lerojd.commands.predict imports torch and the shared inference inside predict(), so that a hand-over needs
    # neither
    assert "lerojd/training/inference.py" in rel(command_code("predict"))


def test_a_module_named_by_a_string_counts():
    # the registry loads the detectors by name; the lazy re-exports of lerojd.kd likewise
    closure = rel(import_closure("lerojd.models.registry"))
    assert {"lerojd/models/dsvt/detector.py", "lerojd/models/voxel_rcnn/roi_head.py"} <= closure
    assert "lerojd/kd/distill.py" in rel(import_closure("lerojd.kd"))


def test_every_enclosing_package_counts_and_nothing_unreached():
    closure = rel(import_closure("lerojd.data.thinout"))
    assert {"lerojd/__init__.py", "lerojd/data/__init__.py", "lerojd/data/thinout.py"} <= closure
    assert not any(f.startswith(("lerojd/models/", "lerojd/training/")) for f in closure)


def test_each_command_has_its_own_code():
    evaluate, train = rel(command_code("evaluate")), rel(command_code("train"))
    assert evaluate - train == {"lerojd/commands/evaluate.py"} and len(train) > 2 * len(evaluate)
    assert "lerojd/commands/split.py" not in rel(command_code("train"))
