"""The code a command runs: the package files in the import closure of its module, read from the source (no
module is imported, so this is torch-free and takes milliseconds).

One notion of code identity for the workflow: each rule declares as inputs the closure of the `lerojd`
command it runs (workflow/rules/common.smk), so that a change to any module the command can reach re-runs
the rule's jobs, and nothing else does. An import counts wherever it stands (module top or inside a function:
a lazy import runs too), and so does a string that names a package module exactly, as the lazy re-exports
(`lerojd.lazy_exports`) and the detector registry load modules by name. Every package a module sits in counts
as well: Python runs its `__init__` first. tests/workflow/test_dag.py checks the closure against the modules a
command really imports.
"""

from __future__ import annotations

import hashlib
import re
from functools import cache
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]  # lerojd/
ROOT = PACKAGE.parent


def module_file(name: str) -> Path | None:
    """The source file of package module `name` (a package's __init__.py), or None if it is none."""
    if name != "lerojd" and not name.startswith("lerojd."):
        return None
    base = ROOT / name.replace(".", "/")
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


# Read with patterns, not ast.parse: parsing every module took most of a second of each planning. A line that
# only looks like an import (in a docstring) can add a module, never lose one; the closure is checked against
# the modules a command really imports (tests/workflow/test_dag.py).
IMPORT = re.compile(r"^[ \t]*import[ \t]+([\w.]+(?:[ \t]+as[ \t]+\w+)?(?:[ \t]*,[ \t]*[\w.]+(?:[ \t]+as[ \t]+\w+)?)*)",
                    re.M)
FROM_IMPORT = re.compile(r"^[ \t]*from[ \t]+(lerojd[\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n#]+)", re.M)
MODULE_STRING = re.compile(r"[\"'](lerojd(?:\.\w+)+)[\"']")


def _names(imported: str) -> list[str]:
    """'a, b as c' or '(a,\n b)' -> ['a', 'b']."""
    return [part.split()[0] for part in imported.strip("() \t\n\\").replace("\n", " ").split(",") if part.split()]


@cache
def direct_imports(name: str) -> frozenset[str]:
    """The package modules module `name` names: its imports and the strings that are exactly a module name."""
    text = module_file(name).read_text()
    out = {m for match in IMPORT.finditer(text) for m in _names(match.group(1))}
    for match in FROM_IMPORT.finditer(text):
        out.add(match.group(1))
        out |= {f"{match.group(1)}.{n}" for n in _names(match.group(2))}  # `from pkg import module`
    out |= set(MODULE_STRING.findall(text))
    return frozenset(m for m in out if module_file(m) is not None)


def _with_packages(name: str) -> set[str]:
    parts = name.split(".")
    return {".".join(parts[:i]) for i in range(1, len(parts) + 1)}


def import_closure(*modules: str) -> list[Path]:
    """Sorted source files of `modules` and of every package module they reach."""
    seen: set[str] = set()
    todo = [p for m in modules for p in _with_packages(m)]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        for other in direct_imports(name):
            todo += [p for p in _with_packages(other) if p not in seen]
    return sorted(module_file(m) for m in seen)


def files_digest(files, root: Path = ROOT) -> str:
    """SHA-256 over the path (relative to `root`) and bytes of every file: the identity of that code."""
    h = hashlib.sha256()
    for path in sorted(Path(f) for f in files):
        h.update(path.relative_to(root).as_posix().encode() + b"\0")
        h.update(path.read_bytes() + b"\0")
    return h.hexdigest()


def command_code(command: str) -> list[str]:
    """The files a `lerojd <command>` call runs: the CLI's own and the closure of lerojd.commands.<command>."""
    module = f"lerojd.commands.{command.replace('-', '_')}"
    if module_file(module) is None:
        raise ValueError(f"no command module {module}")
    return [str(p) for p in import_closure("lerojd.cli", module)]
