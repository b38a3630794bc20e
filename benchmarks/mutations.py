"""Mutation testing: apply small deliberate bugs to a scratch copy of the repository, one at a time, and
report which of them the test suite catches. The mutants are data: tests/<room>/mutants.yaml (tests/mutants.yaml
for the package top and the commands), keyed by the module each changes (docs/conventions.md, section 11).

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

import yaml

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


# The mutants are data beside the tests (tests/**/mutants.yaml), keyed by the module they change.
MUTANT_FILES = sorted((REPO / "tests").rglob("mutants.yaml"))
MUTANT_KEYS = {"name", "breaks", "old", "new", "tests"}


class _UniqueKeys(yaml.SafeLoader):
    """A module listed twice in one file would silently replace the first list (YAML keeps the last)."""

    def construct_mapping(self, node, deep=False):
        keys = [self.construct_object(k, deep=deep) for k, _ in node.value]
        twice = sorted({k for k in keys if keys.count(k) > 1})
        if twice:
            raise yaml.constructor.ConstructorError(None, None, f"key(s) listed twice: {', '.join(twice)}",
                                                    node.start_mark)
        return super().construct_mapping(node, deep=deep)


def load_mutants(paths: list[Path] = MUTANT_FILES) -> tuple[Mutant, ...]:
    """Every mutant of the files, in file and module order; a malformed entry is one error naming its file."""
    out, names = [], set()
    for path in paths:
        where = path.relative_to(REPO)
        try:
            doc = yaml.load(path.read_text(), Loader=_UniqueKeys) or {}  # noqa: S506 (a SafeLoader subclass)
        except yaml.YAMLError as err:
            raise SystemExit(f"{where}: {err}") from None
        if not isinstance(doc, dict):
            raise SystemExit(f"{where}: expected a mapping of module paths to lists of mutants")
        for module, entries in doc.items():
            for i, entry in enumerate(entries or []):
                if not isinstance(entry, dict) or set(entry) != MUTANT_KEYS:
                    raise SystemExit(f"{where}: {module} entry {i + 1}: expected exactly the keys "
                                     f"{', '.join(sorted(MUTANT_KEYS))}")
                if entry["name"] in names:
                    raise SystemExit(f"{where}: mutant {entry['name']!r} is named twice")
                names.add(entry["name"])
                out.append(Mutant(entry["name"], module, entry["old"], entry["new"], tuple(entry["tests"]),
                                  entry["breaks"]))
    return tuple(out)


MUTANTS = load_mutants()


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
