"""The paper's published numbers (`paper_numbers.yaml`, transcribed once from its LaTeX source)."""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

from lerojd.io import safe_load_yaml

PAPER_NUMBERS = Path(__file__).with_name("paper_numbers.yaml")


@cache
def paper_numbers(path: str | Path = PAPER_NUMBERS) -> dict:
    return safe_load_yaml(Path(path).read_text())


def paper_table(name: str) -> dict[str, dict[tuple[str, str], float]]:
    """{experiment id: {(class, region): AP}} of a paper table ({} where the paper has none)."""
    numbers = paper_numbers()
    columns = [tuple(c) for c in numbers["columns"]]
    rows = numbers["tables"].get(name, {}).get("rows") or {}
    return {exp: dict(zip(columns, values, strict=True)) for exp, values in rows.items()}


def paper_label(name: str) -> str | None:
    return paper_numbers()["tables"].get(name, {}).get("label")


def paper_source(name: str) -> str | None:
    """Where a reader finds the paper's numbers of a table: its number and the first sentence of its
    caption ('the paper's Table 2 ("3D object detection results ...")'; the supplementary tables have no
    number); for a table the paper lacks, where its rows come from (`rows_from`), else None."""
    block = paper_numbers()["tables"].get(name, {})
    if not block.get("label"):
        return block.get("rows_from")
    return f'the paper\'s {block["paper_table"]} ("{plain_tex(block["paper_caption"])}")'


def paper_reference(name: str) -> str:
    """A table's place in the paper, for its title: 'paper Table 2', 'paper, supplementary', 'not in the paper'."""
    block = paper_numbers()["tables"].get(name, {})
    if not block.get("label"):
        return "not in the paper"
    return f"paper {block['paper_table']}" if block["paper_table"].startswith("Table") else "paper, supplementary"


def plain_tex(text: str) -> str:
    r"""The paper's inline maths as plain text: '$\text{L}^{\text{SSTM}}_{\text{knn}}$' -> 'L^SSTM_knn'."""
    text = re.sub(r"\\text\{([^}]*)\}", r"\1", text)
    return re.sub(r"[${}]", "", text)


def detector_name(name: str) -> str:
    """The display name of the detector whose runs fill table `name` (DSVT-P, Voxel R-CNN)."""
    return paper_numbers()["tables"][name]["detector_name"]


def detector_tables() -> dict[str, str]:
    """{detector: table name} of the paper's tables of one other detector's rows (a block with `detector`)."""
    return {block["detector"]: name for name, block in paper_numbers()["tables"].items() if "detector" in block}


def paper_curves() -> dict:
    """Fig. 3: {"region", "fractions", "curves": {strategy: {"L-mstm": [...], ...}}}."""
    return paper_numbers()["figures"]["fig3_mstm_vs_sstm"]
