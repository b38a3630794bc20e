"""`lerojd verify`: check every digest the results tree records (lerojd.study.verify); print each file that fails and
the one `snakemake` command that rebuilds them and everything made from them; `--rebuild` runs it.

    lerojd verify                                        # in the workflow directory: exit 1 if any file fails
    lerojd verify --rebuild                              # and rebuild them (snakemake --cores all ...)
    lerojd verify --rebuild -- --configfile my.yaml -j 8  # other options for snakemake than the record's

Run it where Snakemake runs (the folder holding `results/`). The command plans the study of record
(`--configfile results/study.yaml`, lerojd.study.record), the configuration that made the tree, so it re-makes
the damaged files and what depends on them, nothing else; options after `--` replace the record's.
"""

from __future__ import annotations

import argparse
import os
import shlex
import subprocess
import sys
from pathlib import Path

from lerojd.runtime import runlock
from lerojd.study.record import RECORD
from lerojd.study.verify import Report, verify

CORES_OPTIONS = ("--cores", "-c", "--jobs", "-j")
CONFIG_OPTIONS = ("--configfile", "--configfiles")


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.usage = "%(prog)s [-h] [--results RESULTS] [--rebuild] [--snakemake SNAKEMAKE] [-- SNAKEMAKE_OPTION ...]"
    parser.add_argument("--results", type=Path, default=Path("results"), help="the results tree")
    parser.add_argument("--rebuild", action="store_true",
                        help="remove failing epoch checkpoints and run the printed snakemake command")
    parser.add_argument("--snakemake", default=None,
                        help="the snakemake program (default: the one installed beside this Python)")
    parser.add_argument("snakemake_args", nargs=argparse.REMAINDER, metavar="-- SNAKEMAKE_OPTION",
                        help="after --: options for snakemake (e.g. -j 8, or --configfile F instead of the record)")


def snakemake_program(given: str | None) -> str:
    """The snakemake beside this Python (.venv/bin), as the README types it when it lies below this folder."""
    if given:
        return given
    program = Path(sys.executable).with_name("snakemake")
    relative = os.path.relpath(program)
    return relative if not relative.startswith("..") else str(program)


def rebuild_command(report: Report, program: str, extra: list[str], record: Path | None) -> list[str]:
    """`snakemake [targets] --cores all [--configfile <record>] <extra> [--forcerun <outputs>]`.

    With outputs to force, no targets (rule all: they and everything made from them, and whatever else of the
    study is missing, such as the trainings whose epoch checkpoints were removed); with removed checkpoints
    only, those trainings' weights as targets."""
    cores = [] if any(a.split("=")[0] in CORES_OPTIONS for a in extra) else ["--cores", "all"]
    given = any(a.split("=")[0] in CONFIG_OPTIONS for a in extra)
    config = ["--configfile", str(record)] if record is not None and not given else []
    targets = [] if report.forcerun else list(map(str, report.retrain))
    force = ["--forcerun", *map(str, report.forcerun)] if report.forcerun else []
    return [program, *targets, *cores, *config, *extra, *force]


def describe(report: Report, command: list[str], record: Path | None, extra: list[str]) -> str:
    checked = ", ".join(f"{n} {kind}" for kind, n in report.checked.items())
    lines = [f"verify: {folder}: not checked, a running command writes into it ({who})"
             for folder, who in report.busy.items()]
    if not report.findings:
        return "\n".join([*lines, f"verify: every recorded digest matches ({checked} checked)"])
    lines += [f.problem for f in report.findings]
    lines.append(f"verify: {len(report.findings)} file(s) fail their check ({checked} checked)")
    if report.removals:
        lines.append("remove these epoch checkpoints (no outputs: their trainings then start their stage afresh):")
        lines += [f"  rm {shlex.quote(str(p))}" for p in report.removals]
    if record is None and not any(a.split("=")[0] in CONFIG_OPTIONS for a in extra):
        lines.append(f"note: the tree has no study of record ({RECORD}: rule study_record writes it when the study "
                     "or a stage target is built), so the command plans the default configuration; give the "
                     "options of the run that built the tree after --")
    lines.append("rebuild them and everything made from them (a run without targets also builds whatever else of "
                 "the study is missing; name your targets first to build less):")
    lines.append(f"  {shlex.join(command)}")
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    extra = args.snakemake_args[1:] if args.snakemake_args[:1] == ["--"] else args.snakemake_args
    record = args.results / RECORD
    record = record if record.is_file() else None
    program = snakemake_program(args.snakemake)
    report = verify(args.results)
    command = rebuild_command(report, program, extra, record)
    print(describe(report, command, record, extra))
    if not report.findings:
        return 0
    if not args.rebuild:
        return 1
    for path in report.removals:
        with runlock.hold(path.parent.parent, "lerojd verify --rebuild"):  # not under a training writing it
            path.unlink(missing_ok=True)
    print(f"verify: running {shlex.join(command)}", flush=True)
    done = subprocess.run(command, check=False)
    if done.returncode != 0:
        return done.returncode
    after = verify(args.results)
    print(describe(after, rebuild_command(after, program, extra, record), record, extra))
    return 1 if after.findings else 0
