"""The package's layers (docs/architecture.md): every import of a lerojd module, at the top of a file or inside a
function, goes to its own layer or one below; two rooms of one layer never import each other; the package
top holds at most five modules; the configs load without torch."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "lerojd"

# Lowest first. A room is a module or a package; a module is in the layer of its longest listed prefix.
LAYERS = [
    ("lerojd", "lerojd.errors", "lerojd.io", "lerojd.config"),  # the package's own plumbing
    ("lerojd.runtime",),  # threads, devices, precision, process pools, the run-folder lock
    ("lerojd.data",),  # VoD layout, frames, thin-out, boxes, assembly, predictions, the mini-VoD
    ("lerojd.ops",),  # tensor kernels
    ("lerojd.evaluation",),  # KITTI / VoD AP
    ("lerojd.models",),  # the detectors
    ("lerojd.training.config", "lerojd.training.schedule", "lerojd.training.ema", "lerojd.training.checkpoint"),
    ("lerojd.kd",),  # distillation: a student's objective, its teacher
    ("lerojd.training",),  # the engine, the inference it shares with predict, the hand-over of its test results
    ("lerojd.study",),  # the study's ids and notation, the paper's claims, the study of record, verify
    ("lerojd.report",),  # tables, figures, the bootstrap
    ("lerojd.commands",),  # one module per `lerojd <stage>`
    ("lerojd.cli",),
]
TOP_MODULES_MAX = 5


def module_name(path: Path) -> str:
    parts = path.relative_to(REPO).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def room(name: str) -> tuple[int, str]:
    """(layer index, room) of a module: the longest prefix listed in LAYERS."""
    best = None
    for i, layer in enumerate(LAYERS):
        for prefix in layer:
            if (name == prefix or name.startswith(prefix + ".")) and (best is None or len(prefix) > len(best[1])):
                best = (i, prefix)
    assert best is not None, f"{name} is in no layer of LAYERS (docs/architecture.md)"
    return best


def imports_of(path: Path) -> set[str]:
    """The lerojd modules a file imports (anywhere in it), as dotted names."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("lerojd")}
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("lerojd") and not node.level:
            for alias in node.names:  # `from lerojd.data import thinout` imports the module lerojd.data.thinout
                sub = f"{node.module}.{alias.name}"
                out.add(sub if (PACKAGE.parent / (sub.replace(".", "/") + ".py")).exists()
                        or (PACKAGE.parent / sub.replace(".", "/")).is_dir() else node.module)
    return out


GRAPH = {module_name(p): imports_of(p) for p in sorted(PACKAGE.rglob("*.py"))}


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_a_module_imports_only_its_layer_or_below(module):
    layer, _ = room(module)
    above = sorted(m for m in GRAPH[module] if room(m)[0] > layer)
    assert not above, f"{module} (layer {LAYERS[layer]}) imports a layer above it: {above}"


def test_no_two_rooms_of_a_layer_import_each_other():
    edges = {(room(a)[1], room(b)[1]) for a, targets in GRAPH.items() for b in targets if room(a)[1] != room(b)[1]}
    assert not sorted((a, b) for a, b in edges if (b, a) in edges and room(a)[0] == room(b)[0])


def test_every_layer_names_rooms_that_exist():
    for layer in LAYERS:
        for prefix in layer:
            assert any(m == prefix or m.startswith(prefix + ".") for m in GRAPH), prefix


def test_the_package_top_holds_few_modules():
    top = sorted(p.name for p in PACKAGE.glob("*.py") if p.name != "__init__.py")
    assert len(top) <= TOP_MODULES_MAX, top


@pytest.mark.parametrize("module", ["lerojd.training.config", "lerojd.kd.config", "lerojd.kd.terms",
                                    "lerojd.models.registry", "lerojd.commands.check_config",
                                    "lerojd.study.record", "lerojd.study.claims", "lerojd.study.notation",
                                    "lerojd.study.grid", "lerojd.study.plan", "lerojd.study.layout",
                                    "lerojd.study.schema", "lerojd.study.validate"])
def test_configs_and_the_planning_checks_load_without_torch(module):
    code = (f"import sys, {module}; from lerojd.models.registry import load_model_config; "
            "[load_model_config(f'config/models/{d}.yaml', 'small') "
            "for d in ('pointpillars', 'dsvt_p', 'voxel_rcnn')]; "
            "sys.exit(3 if 'torch' in sys.modules else 0)")
    assert subprocess.run([sys.executable, "-c", code], cwd=REPO).returncode == 0, f"{module} loads torch"
