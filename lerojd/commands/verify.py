"""`lerojd verify`: check every digest the results tree records (lerojd.verify); print each file that fails and
the one `snakemake --forcerun` that rebuilds them and everything made from them; `--rebuild` runs it.

    lerojd verify                                        # in the workflow directory: exit 1 if any file fails
    lerojd verify --rebuild                              # and rebuild them (snakemake --cores all --forcerun ...)
    lerojd verify --rebuild -- --configfile my.yaml -j 8  # the options of the run that built the tree

Run it where Snakemake runs (the folder holding `results/`), with the options that built the tree after `--`.
"""

from __future__ import annotations

import argparse
import os
import shlex
import subprocess
import sys
from pathlib import Path

from lerojd.verify import Report, verify

CORES_OPTIONS = ("--cores", "-c", "--jobs", "-j")


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--results", type=Path, default=Path("results"), help="the results tree (default results)")
    parser.add_argument("--rebuild", action="store_true",
                        help="remove failing epoch checkpoints and run the printed snakemake command")
    parser.add_argument("--snakemake", default=None,
                        help="the snakemake program (default: the one installed beside this Python)")
    parser.add_argument("snakemake_args", nargs=argparse.REMAINDER,
                        help="after --: options for snakemake (e.g. --configfile, --directory, -s)")


def snakemake_program(given: str | None) -> str:
    """The snakemake beside this Python (.venv/bin), as the README types it when it lies below this folder."""
    if given:
        return given
    program = Path(sys.executable).with_name("snakemake")
    relative = os.path.relpath(program)
    return relative if not relative.startswith("..") else str(program)


def rebuild_command(report: Report, program: str, extra: list[str]) -> list[str]:
    cores = [] if any(a.split("=")[0] in CORES_OPTIONS for a in extra) else ["--cores", "all"]
    return [program, *cores, *extra, "--forcerun", *map(str, report.forcerun)]


def describe(report: Report, command: list[str]) -> str:
    checked = ", ".join(f"{n} {kind}" for kind, n in report.checked.items())
    if not report.findings:
        return f"verify: every recorded digest matches ({checked} checked)"
    lines = [f.problem for f in report.findings]
    lines.append(f"verify: {len(report.findings)} file(s) fail their check ({checked} checked)")
    if report.removals:
        lines.append("remove these epoch checkpoints (no outputs: their trainings then start their stage afresh):")
        lines += [f"  rm {shlex.quote(str(p))}" for p in report.removals]
    if report.forcerun:
        lines.append("rebuild the outputs and everything made from them (a run without targets also builds "
                     "whatever else of the study is missing; name your targets before --forcerun to build less):")
        lines.append(f"  {shlex.join(command)}")
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    extra = args.snakemake_args[1:] if args.snakemake_args[:1] == ["--"] else args.snakemake_args
    report = verify(args.results)
    command = rebuild_command(report, snakemake_program(args.snakemake), extra)
    print(describe(report, command))
    if not report.findings:
        return 0
    if not args.rebuild:
        return 1
    for path in report.removals:
        path.unlink(missing_ok=True)
    if report.forcerun:
        print(f"verify: running {shlex.join(command)}", flush=True)
        done = subprocess.run(command, check=False)
        if done.returncode != 0:
            return done.returncode
    after = verify(args.results)
    print(describe(after, rebuild_command(after, command[0], extra)))
    return 1 if after.findings else 0
