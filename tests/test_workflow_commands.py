"""Every `snakemake` command that README.md and environment.md show, run as typed from a checkout-like
folder, none skipped: as a dry run (they would train the whole study, or need a VoD copy or a cluster),
with the VoD path pointing at a generated root in the VoD layout (a 20-frame mini-VoD); the `config.yaml`
that environment.md's SLURM test command names is that test's tiny config (tests/test_slurm.py); a
`--report` after a finished tiny run of its own, given that run's options as README.md says; the
`--dag | dot` pipeline whole where Graphviz is installed; the real-VoD link as a tiny real run.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess

import pytest
import yaml
from snakemake.cli import get_argument_parser

from tests.test_slurm import tiny_study
from tests.workflow_helpers import REPO

DOCS = ("README.md", "environment.md")
CHECKOUT = ("Snakefile", "workflow", "config", "lerojd", ".venv", "profiles")
VOD_PATHS = re.compile(r"/(?:data|path/to)/view_of_delft_PUBLIC")
DRY = re.compile(r"(^| )(-n|--dry-run|--dag)( |$)")
MANY_VALUED = {  # options that take several values, and what each of their values looks like
    "--configfile": lambda v: v.endswith((".yaml", ".yml", ".json")) and not v.startswith("results/"),  # outputs
    "--config": lambda v: "=" in v,
    "--set-threads": lambda v: "=" in v,
    "--set-resources": lambda v: "=" in v,
    "--resources": lambda v: "=" in v,
}


def documented_commands() -> list[tuple[str, str]]:
    """(document, command) of every `.venv/bin/snakemake` line of the docs' bash blocks (continuations joined)."""
    out = []
    for name in DOCS:
        for block in re.findall(r"```bash\n(.*?)```", (REPO / name).read_text(), flags=re.S):
            for command in block.replace("\\\n", " ").splitlines():
                command = command.split(" # ")[0].strip()
                if command.startswith(".venv/bin/snakemake"):
                    out.append((name, " ".join(command.split())))
    return out


def _checkout(folder):
    """A folder that looks like a fresh checkout (links to the repository's files)."""
    for name in CHECKOUT:
        (folder / name).symlink_to(REPO / name)
    tiny_study(folder)  # config.yaml and train.yaml: the SLURM test's tiny study (environment.md)
    return folder


@pytest.fixture(scope="module")
def checkout(tmp_path_factory):
    """A checkout-like folder and a VoD-like root."""
    folder = _checkout(tmp_path_factory.mktemp("checkout"))
    root = folder / "vod" / "view_of_delft_PUBLIC"  # the mini-VoD generator writes the exact VoD layout
    subprocess.run([str(REPO / ".venv/bin/lerojd"), "synth", "--out", str(root), "--frames", "20"], check=True,
                   capture_output=True)
    return folder, root


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A checkout-like folder with a finished run of a tiny config (config.yaml: the SLURM test's study,
    PointPillars only: one training, the example figures, metrics.csv), run as README.md's commands are."""
    folder = _checkout(tmp_path_factory.mktemp("finished"))
    config = yaml.safe_load((folder / "config.yaml").read_text())
    (folder / "config.yaml").write_text(yaml.safe_dump({**config, "detectors": ["pointpillars"]}))
    result = run(folder, ".venv/bin/snakemake --cores 2 --configfile config.yaml")
    assert result.returncode == 0, result.stderr[-3000:]
    return folder


def run(folder, command: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", "-c", command], cwd=folder, capture_output=True, text=True,
                          env={k: v for k, v in os.environ.items() if not k.startswith("SNAKEMAKE")})


def test_the_docs_show_the_commands_this_file_runs():
    commands = [c for _, c in documented_commands()]
    assert any("--config vod_root=" in c for c in commands) and any("--forcerun" in c for c in commands)
    assert any("--report" in c for c in commands) and any("--workflow-profile" in c for c in commands)
    assert not any("data.vod_root" in c for c in commands)  # Snakemake refuses dotted --config keys


@pytest.mark.parametrize(("document", "command"), documented_commands())
def test_documented_commands_put_their_targets_first(document, command):
    # options such as --configfile, --config, --forcerun and --set-resources take every word after them:
    # a target typed after one is read as its value (environment.md's SLURM command once lost its target so)
    words = shlex.split(command.split(" | ")[0])[1:]
    targets = get_argument_parser().parse_args(words).targets or []
    assert words[:len(targets)] == list(targets), f"{document}: {command}"
    for option, legit in MANY_VALUED.items():  # what such an option took is only its own kind of value
        for at in (i for i, w in enumerate(words) if w == option):
            after = words[at + 1:]
            values = after[:next((i for i, w in enumerate(after) if w.startswith("-")), len(after))]
            assert all(legit(v) for v in values), f"{document}: {option} took {values} in {command}"


def _plan(command: str) -> str:
    return command if DRY.search(command) else f"{command} -n"


@pytest.mark.parametrize(("document", "command"),
                         [pytest.param(d, c, marks=pytest.mark.slow) if "--report" in c else (d, c)
                          for d, c in documented_commands()])
def test_documented_command_runs_as_typed(request, checkout, document, command):
    folder, root = checkout
    if "--report" in command:
        # after a run: that run's options (README.md: "give --report the same --configfile / --config")
        folder = request.getfixturevalue("finished")
        result = run(folder, f"{command} --configfile config.yaml")
        assert result.returncode == 0, f"{document}: {command}\n{result.stderr[-3000:]}"
        html = (folder / "results/report.html").read_text(errors="replace")
        assert "example_frame.png" in html and "fig2_thinout_examples.png" in html and "metrics.csv" in html
        return
    command = VOD_PATHS.sub(str(root), command)
    command, _, pipe = command.partition(" | ")
    if pipe and shutil.which(pipe.split()[0]):  # the whole pipeline (`dot` is Graphviz's)
        result = run(folder, f"{command} | {pipe}")
        assert result.returncode == 0, f"{document}: {command} | {pipe}\n{result.stderr[-3000:]}"
        assert (folder / "dag.svg").read_text().lstrip().startswith(("<?xml", "<svg"))
        return
    result = run(folder, _plan(command))
    assert result.returncode == 0, f"{document}: {_plan(command)}\n{result.stdout[-2000:]}\n{result.stderr[-3000:]}"
    if "--dag" in command:
        assert result.stdout.lstrip().startswith("digraph")  # what `dot` reads
    else:
        assert "Job stats" in result.stdout or "Nothing to be done" in result.stdout


def test_the_real_vod_path_links_a_vod_root(checkout):
    # the documented real-VoD command, for real up to the link of the root (the rest needs a GPU and VoD)
    folder, root = checkout
    # (a target goes first: --configfile and --config take every word after them as their values)
    result = run(folder, ".venv/bin/snakemake results/data/vod --cores all --configfile config/paper.yaml "
                         f"--config vod_root={root}")
    assert result.returncode == 0, result.stderr[-3000:]
    assert (folder / "results/data/vod").resolve() == root.resolve()
