"""Every `snakemake` command that README.md and environment.md show, run as typed from a checkout-like
folder: as a dry run (they would train the whole study, or need a VoD copy or a cluster), with the VoD
path pointing at a generated root in the VoD layout (a 20-frame mini-VoD); the real-VoD link as a tiny real run.

(`snakemake --report` needs a finished run: tests/test_workflow_run.py runs it on its tiny study.)
"""

from __future__ import annotations

import os
import re
import subprocess

import pytest

from tests.workflow_helpers import REPO

DOCS = ("README.md", "environment.md")
CHECKOUT = ("Snakefile", "workflow", "config", "lerojd", ".venv", "profiles")
VOD_PATHS = re.compile(r"/(?:data|path/to)/view_of_delft_PUBLIC")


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
    """A folder that looks like a fresh checkout (links to the repository's files) and a VoD-like root."""
    folder = tmp_path_factory.mktemp("checkout")
    for name in CHECKOUT:
        (folder / name).symlink_to(REPO / name)
    root = folder / "vod" / "view_of_delft_PUBLIC"  # the mini-VoD generator writes the exact VoD layout
    subprocess.run([str(REPO / ".venv/bin/lerojd"), "synth", "--out", str(root), "--frames", "20"], check=True,
                   capture_output=True)
    return folder, root


def run(folder, command: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", "-c", command], cwd=folder, capture_output=True, text=True,
                          env={k: v for k, v in os.environ.items() if not k.startswith("SNAKEMAKE")})


def test_the_docs_show_the_commands_this_file_runs():
    commands = [c for _, c in documented_commands()]
    assert any("--config vod_root=" in c for c in commands) and any("--forcerun" in c for c in commands)
    assert not any("data.vod_root" in c for c in commands)  # Snakemake refuses dotted --config keys


@pytest.mark.parametrize(("document", "command"), documented_commands())
def test_documented_command_plans_without_error(checkout, document, command):
    folder, root = checkout
    if "--report" in command:
        pytest.skip("needs a finished run: tests/test_workflow_run.py::test_report_gathers_figures_and_tables runs it")
    configfile = re.search(r"--configfile (\S+)", command)
    if configfile and not (REPO / configfile.group(1)).exists():
        pytest.skip(f"runs on a config of its own test ({configfile.group(1)}), e.g. tests/test_slurm.py")
    command = VOD_PATHS.sub(str(root), command.split(" | ")[0])
    dry = command if re.search(r"(^| )(-n|--dry-run|--dag)( |$)", command) else f"{command} -n"
    result = run(folder, dry)
    assert result.returncode == 0, f"{document}: {dry}\n{result.stdout[-2000:]}\n{result.stderr[-3000:]}"
    if "--dag" not in command:
        assert "Job stats" in result.stdout or "Nothing to be done" in result.stdout


def test_the_real_vod_path_links_a_vod_root(checkout):
    # the documented real-VoD command, for real up to the link of the root (the rest needs a GPU and VoD)
    folder, root = checkout
    # (a target goes before --config, which takes every word after it as a key=value pair)
    result = run(folder, ".venv/bin/snakemake --cores all results/data/vod --configfile config/paper.yaml "
                         f"--config vod_root={root}")
    assert result.returncode == 0, result.stderr[-3000:]
    assert (folder / "results/data/vod").resolve() == root.resolve()
