"""The repository explains itself: every `docs/<page>.md, section N` it cites exists, and nothing cites
documents a clone does not have."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from lerojd import cli

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
SOURCES = ["lerojd", "workflow", "benchmarks", "tests", "config", "Snakefile", "README.md", "environment.md",
           "Makefile", "results/README.md", "docs"]
SUFFIXES = {".py", ".smk", ".yaml", ".yml", ".md", ".rst", ""}
NUMBER = r"\d+(?:\.\d+)?"
CITATION = re.compile(rf"docs/(\w+)\.md(?:,\s+sections?\s+({NUMBER}(?:(?:,\s*|\s+and\s+){NUMBER})*))?")
HEADING = re.compile(rf"^#{{2,3}} ({NUMBER})\.?\s", re.MULTILINE)
TABLE_ROW = re.compile(rf"^\| ({NUMBER}) \|", re.MULTILINE)  # numbered rows of a table (deviations.md 2.x)


def source_files() -> list[Path]:
    files = []
    for name in SOURCES:
        path = REPO / name
        candidates = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
        files += [p for p in candidates if p.suffix in SUFFIXES and "__pycache__" not in p.parts]
    return files


def text_of(path: Path) -> str:
    """The file's text with line breaks (and the comment markers after them) folded into spaces, so that a
    citation broken across lines reads as one."""
    return re.sub(r"\s*\n\s*(?:#+\s*)?", " ", path.read_text(errors="replace"))


def sections(page: Path) -> set[str]:
    text = page.read_text()
    return set(HEADING.findall(text)) | set(TABLE_ROW.findall(text))


def citations() -> list[tuple[Path, str, str]]:
    out = []
    for path in source_files():
        for match in CITATION.finditer(text_of(path)):
            page, numbers = match.group(1), match.group(2)
            for number in re.findall(NUMBER, numbers or ""):
                out.append((path, page, number))
            if not numbers:
                out.append((path, page, ""))
    return out


def test_the_code_cites_the_docs():
    pages = {page for _, page, _ in citations()}
    assert {"conventions", "pointpillars", "evaluation", "vod", "protocol", "deviations"} <= pages


@pytest.mark.parametrize("path, page, number", citations(),
                         ids=lambda v: str(v.relative_to(REPO)) if isinstance(v, Path) else str(v))
def test_every_cited_page_and_section_exists(path, page, number):
    target = DOCS / f"{page}.md"
    assert target.is_file(), f"{path.relative_to(REPO)} cites {target.relative_to(REPO)}, which does not exist"
    if number:
        assert number in sections(target), (
            f"{path.relative_to(REPO)} cites docs/{page}.md, section {number}; its sections are "
            f"{', '.join(sorted(sections(target)))}")


def test_nothing_cites_documents_outside_the_repository():
    outside = re.compile(r"DESIGN\.md|STYLE\.md|reference[/]\w+\.md|/work/shared|lerojd_release_and_vod|"
                         r"pointpillars_eval_kd|snakemake_practice")
    found = [f"{p.relative_to(REPO)}: {m.group(0)}" for p in source_files() if p != Path(__file__)
             for m in outside.finditer(p.read_text(errors="replace"))]
    assert not found, "citations of documents a clone does not have:\n" + "\n".join(found)


def test_every_docs_page_is_in_the_index():
    index = (DOCS / "README.md").read_text()
    missing = [p.name for p in sorted(DOCS.glob("*.md")) if p.name != "README.md" and f"]({p.name})" not in index]
    assert not missing, f"docs/README.md does not list {missing}"


def test_the_readme_help_command_runs_as_typed_and_lists_every_stage(tmp_path):
    """`.venv/bin/lerojd --help` exactly as README.md prints it (run from a folder whose .venv is ours)."""
    lines = (REPO / "README.md").read_text().splitlines()
    line = next((ln for ln in lines if ln.startswith(".venv/bin/lerojd --help")), None)
    assert line, "README.md shows no `.venv/bin/lerojd --help` command"
    (tmp_path / ".venv").symlink_to(Path(sys.executable).parents[1])
    result = subprocess.run(["bash", "-c", line.split("  #")[0]], cwd=tmp_path, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert all(stage in result.stdout for stage in cli.STAGES)


@pytest.mark.parametrize("stage", sorted(cli.STAGES))
def test_every_stage_has_a_help_page(stage, capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main([stage, "--help"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.startswith(f"usage: lerojd {stage}")
