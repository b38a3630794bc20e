"""Run the workflow from tests: a subprocess per call (the most robust way, docs/snakemake.md, section 7)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")


def write_config(directory: Path, config: dict) -> Path:
    path = directory / "config.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def snakemake(directory: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    """snakemake on the repository's Snakefile with `directory` as working directory and its config.yaml."""
    env = dict(os.environ, PATH=f"{SNAKEMAKE.parent}{os.pathsep}{os.environ.get('PATH', '')}")
    cmd = [str(SNAKEMAKE), "-s", str(REPO / "Snakefile"), "--directory", str(directory),
           "--configfile", str(directory / "config.yaml"), "--cores", "2", *args]
    result = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=directory)
    if check and result.returncode != 0:
        tail = f"{result.stdout[-4000:]}\n{result.stderr[-4000:]}"
        raise AssertionError(f"snakemake failed ({result.returncode}):\n{tail}")
    return result


def planned_jobs(directory: Path, *targets: str) -> dict[str, int]:
    """Jobs per rule that a dry run would execute."""
    out = snakemake(directory, *targets, "--dry-run", "--quiet", "rules").stdout
    counts = {}
    for line in out.splitlines():
        match = re.fullmatch(r"\s*(\w+)\s+(\d+)\s*", line)
        if match and match.group(1) != "total":
            counts[match.group(1)] = int(match.group(2))
    return counts
