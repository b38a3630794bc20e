"""Every `snakemake` command that README.md and environment.md show, run as typed from a checkout-like
folder, none skipped: as a dry run (they would train the whole study, or need a VoD copy or a cluster),
with the VoD path pointing at a generated root in the VoD layout (a 20-frame mini-VoD); a `--report` after
the quick study that `make quick` ran (tests/conftest.py), given that run's options as README.md says; the
`--dag | dot` pipeline whole where Graphviz is installed; the real-VoD link as a tiny real run.
"""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess

import pytest
from snakemake.cli import get_argument_parser

from tests.support.workflow_helpers import REPO, clean_env, make_checkout

DOCS = ("README.md", "environment.md")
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


@pytest.fixture(scope="module")
def checkout(tmp_path_factory):
    """A checkout-like folder and a VoD-like root."""
    folder = make_checkout(tmp_path_factory.mktemp("checkout"))
    root = folder / "vod" / "view_of_delft_PUBLIC"  # the mini-VoD generator writes the exact VoD layout
    subprocess.run([str(REPO / ".venv/bin/lerojd"), "synth", "--out", str(root), "--frames", "20"], check=True,
                   capture_output=True)
    return folder, root


def run(folder, command: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", "-c", command], cwd=folder, capture_output=True, text=True, env=clean_env())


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
        # after a run: that run's options (README.md: "give --report the same --configfile / --config"), here
        # those of `make quick` (Makefile)
        study = request.getfixturevalue("quick_study")
        result = run(study.parent, f"{command} --directory quick --configfile config/quick.yaml")
        assert result.returncode == 0, f"{document}: {command}\n{result.stderr[-3000:]}"
        html = (study / "results/report.html").read_text(errors="replace")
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
