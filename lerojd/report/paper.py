"""The paper's published numbers (`paper_numbers.yaml`, transcribed once from its LaTeX source)."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import yaml

PAPER_NUMBERS = Path(__file__).with_name("paper_numbers.yaml")


@cache
def paper_numbers(path: str | Path = PAPER_NUMBERS) -> dict:
    return yaml.safe_load(Path(path).read_text())


def paper_table(name: str) -> dict[str, dict[tuple[str, str], float]]:
    """{experiment id: {(class, region): AP}} of a paper table ({} where the paper has none)."""
    numbers = paper_numbers()
    columns = [tuple(c) for c in numbers["columns"]]
    rows = numbers["tables"].get(name, {}).get("rows") or {}
    return {exp: dict(zip(columns, values, strict=True)) for exp, values in rows.items()}


def paper_label(name: str) -> str | None:
    return paper_numbers()["tables"].get(name, {}).get("label")


def paper_caption_phrase(name: str) -> str | None:
    """A phrase of the source table's caption, for labels the source gives twice (tab:VoxelRCNN)."""
    return paper_numbers()["tables"].get(name, {}).get("source_caption")


def detector_tables() -> dict[str, str]:
    """{detector: table name} of the paper's tables of one other detector's rows (a block with `detector`)."""
    return {block["detector"]: name for name, block in paper_numbers()["tables"].items() if "detector" in block}


def paper_curves() -> dict:
    """Fig. 3: {"region", "fractions", "curves": {strategy: {"L-mstm": [...], ...}}}."""
    return paper_numbers()["figures"]["fig3_mstm_vs_sstm"]
