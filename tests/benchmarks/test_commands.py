"""Every benchmark command the docs show is accepted by its script, as typed: a dry run.

A benchmark takes minutes and times things, so the suite does not run it; it runs the script up to its
argument parser with the documented arguments. The script's imports load, its parser accepts every
documented option (a renamed or dropped flag fails here), and nothing after the parser runs.
"""

from __future__ import annotations

import argparse
import re
import runpy
import shlex
import sys

import pytest

from tests.support.workflow_helpers import REPO

SOURCES = ["README.md", "environment.md", *(f"docs/{p.name}" for p in sorted((REPO / "docs").glob("*.md"))),
           *(f"benchmarks/{p.name}" for p in sorted((REPO / "benchmarks").glob("*.py")))]
COMMAND = re.compile(r"(?:PYTHONPATH=\. )?\.venv/bin/python (benchmarks/\w+\.py)((?: +[^\s`|#\[][^\s`]*)*)")


def documented_commands() -> list[tuple[str, str, list[str]]]:
    """(source, script, arguments) of every `.venv/bin/python benchmarks/...` command in the sources."""
    found = {}
    for source in SOURCES:
        text = (REPO / source).read_text().replace("\\\n", " ")
        for match in COMMAND.finditer(text):
            found.setdefault((match.group(1), match.group(2).strip()), source)
    return [(source, script, shlex.split(args)) for (script, args), source in sorted(found.items())]


class Parsed(Exception):
    """Raised by the patched parser once the arguments are parsed."""


def test_the_docs_show_benchmark_commands():
    scripts = {script for _, script, _ in documented_commands()}
    assert {"benchmarks/train.py", "benchmarks/baselines.py", "benchmarks/study_time.py"} <= scripts


@pytest.mark.parametrize(("source", "script", "args"), documented_commands(),
                         ids=lambda v: " ".join(v) if isinstance(v, list) else str(v))
def test_documented_benchmark_command_parses(monkeypatch, source, script, args):
    parse = argparse.ArgumentParser.parse_args

    def parse_then_stop(self, args=None, namespace=None):
        raise Parsed(parse(self, args, namespace))

    monkeypatch.setattr(argparse.ArgumentParser, "parse_args", parse_then_stop)
    monkeypatch.setattr(sys, "argv", [script, *args])
    monkeypatch.syspath_prepend(str(REPO))
    with pytest.raises(Parsed):
        runpy.run_path(str(REPO / script), run_name="__main__")


def test_profile_train_names_the_config_it_cannot_profile(monkeypatch, tmp_path):
    """profile_train.py times PointPillars' own stages; another detector's config is one clear error."""
    config = REPO / "config/models/voxel_rcnn.yaml"
    monkeypatch.setattr(sys, "argv", ["profile_train.py", "--data-root", str(tmp_path), "--split-dir", str(tmp_path),
                                      "--base", str(tmp_path / "indices.npz"), "--model-config", str(config)])
    monkeypatch.syspath_prepend(str(REPO))
    with pytest.raises(SystemExit, match=r"voxel_rcnn\.yaml: profile_train\.py times PointPillars' stages only"):
        runpy.run_path(str(REPO / "benchmarks/profile_train.py"), run_name="__main__")


def test_every_mutant_still_applies_to_the_code_it_names():
    """benchmarks/mutations.py --check: each mutant's snippet occurs exactly once in its file, and every module
    with logic has its mutants (a move or an edit that leaves a mutant stale fails here, not in a benchmark run)."""
    import subprocess

    done = subprocess.run([sys.executable, str(REPO / "benchmarks/mutations.py"), "--check"], capture_output=True,
                          text=True, cwd=REPO)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]


def test_a_malformed_mutant_is_one_error_naming_its_file(tmp_path, monkeypatch):
    """The mutants are data (tests/**/mutants.yaml): an entry without its keys, or a name used twice, stops the
    runner with one line naming the file."""
    monkeypatch.syspath_prepend(str(REPO / "benchmarks"))
    import mutations

    monkeypatch.setattr(mutations, "REPO", tmp_path)
    bad = tmp_path / "mutants.yaml"
    bad.write_text("lerojd/io.py:\n- {name: a, old: x, new: y, tests: [tests/test_io.py]}\n")
    with pytest.raises(SystemExit, match=r"^mutants.yaml: lerojd/io.py entry 1: expected exactly the keys breaks, "):
        mutations.load_mutants([bad])
    entry = "- {name: a, breaks: b, old: x, new: y, tests: [tests/test_io.py]}\n"
    bad.write_text(f"lerojd/io.py:\n{entry}{entry}")
    with pytest.raises(SystemExit, match=r"^mutants.yaml: mutant 'a' is named twice$"):
        mutations.load_mutants([bad])
    bad.write_text(f"lerojd/io.py:\n{entry}lerojd/cli.py: []\nlerojd/io.py: []\n")
    with pytest.raises(SystemExit, match=r"^mutants.yaml: .*key\(s\) listed twice: lerojd/io.py"):
        mutations.load_mutants([bad])
    bad.write_text(f"lerojd/io.py:\n{entry}")
    expected = mutations.Mutant("a", "lerojd/io.py", "x", "y", ("tests/test_io.py",), "b")
    assert mutations.load_mutants([bad]) == (expected,)
