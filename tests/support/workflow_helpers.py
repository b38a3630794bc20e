"""Run the workflow from tests: a subprocess per call (the most robust way, docs/snakemake.md, section 7)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")


# A folder that looks like a fresh checkout with its .venv (links to the repository's files), for commands run
# as a user types them there. pyproject.toml is a copy with an old time stamp, so that `make` finds .venv
# installed (its stamp depends on pyproject.toml) instead of installing the package from the copy.
CHECKOUT = ("Snakefile", "workflow", "config", "lerojd", ".venv", "profiles", "Makefile")


def make_checkout(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for name in CHECKOUT:
        (folder / name).symlink_to(REPO / name)
    shutil.copyfile(REPO / "pyproject.toml", folder / "pyproject.toml")
    os.utime(folder / "pyproject.toml", (0, 0))
    return folder


def clean_env() -> dict[str, str]:
    """The environment of a user's shell: nothing from a surrounding Snakemake job."""
    return {k: v for k, v in os.environ.items() if not k.startswith("SNAKEMAKE")}


def vod_like_root(root: Path) -> Path:
    """An empty folder tree with every part of the VoD layout that planning checks (lerojd.data.vod.REQUIRED_PARTS):
    enough for a dry run on a 'real' VoD root, which has no frames to read."""
    from lerojd.data.vod import REQUIRED_PARTS

    for part in REQUIRED_PARTS:
        path = root / part
        if path.suffix == ".txt":
            path.parent.mkdir(parents=True, exist_ok=True)
            path.touch()
        else:
            path.mkdir(parents=True, exist_ok=True)
    return root


def write_config(directory: Path, config: dict) -> Path:
    path = directory / "config.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def snakemake(directory: Path, *args: str, check: bool = True, snakefile: Path = REPO / "Snakefile",
              configfile: Path | None = None) -> subprocess.CompletedProcess:
    """snakemake on the repository's Snakefile (or `snakefile`) with `directory` as working directory and its
    config.yaml (or `configfile`)."""
    env = dict(os.environ, PATH=f"{SNAKEMAKE.parent}{os.pathsep}{os.environ.get('PATH', '')}")
    cmd = [str(SNAKEMAKE), "-s", str(snakefile), "--directory", str(directory),
           "--configfile", str(configfile or directory / "config.yaml"), "--cores", "2", *args]
    result = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=directory)
    if check and result.returncode != 0:
        tail = f"{result.stdout[-4000:]}\n{result.stderr[-4000:]}"
        raise AssertionError(f"snakemake failed ({result.returncode}):\n{tail}")
    return result


def planned_jobs(directory: Path, *targets: str, **options) -> dict[str, int]:
    """Jobs per rule that a dry run would execute (options: those of snakemake())."""
    out = snakemake(directory, *targets, "--dry-run", "--quiet", "rules", **options).stdout
    counts = {}
    for line in out.splitlines():
        match = re.fullmatch(r"\s*(\w+)\s+(\d+)\s*", line)
        if match and match.group(1) != "total":
            counts[match.group(1)] = int(match.group(2))
    return counts
