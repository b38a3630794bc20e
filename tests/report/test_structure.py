"""The tables a reader sees, read back as structure: the default study's manifest (as the workflow plans it),
metrics that differ in every cell, then each table's Markdown, LaTeX and HTML parsed into rows, group rules
and cells, and compared with what the paper's tables hold (their rows in the paper's order, a rule between
groups) and with the metrics (each cell the mean of its own experiment, class and region, so that a row or
column one off is visible)."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from pathlib import Path

import pandas as pd
import pytest

from lerojd.report.table_kd import build_kd, kd_table_spec, to_markdown_kd
from lerojd.report.tables import COLUMNS, build, table_specs, to_html, to_latex, to_markdown
from tests.support.planning import plans

REPO = Path(__file__).resolve().parents[2]
STRATEGIES = ("random", "knn", "voxel")  # the paper's order of thin-out methods in its tables


@pytest.fixture(scope="module")
def manifest(tmp_path_factory) -> dict:
    (planned,) = plans(tmp_path_factory.mktemp("plan"), REPO / "config/config.yaml", [{}])
    return json.loads(planned["results/experiments.json"]["params"]["manifest"])


def distinct_metrics(manifest: dict) -> pd.DataFrame:
    """Test 3D AP of two seeds for every experiment, class and region (each detector alike), each cell's mean
    its own value."""
    rows, classes = [], sorted({c for c, _ in COLUMNS})
    for i, exp in enumerate(e["id"] for e in manifest["experiments"]):
        for j, cls in enumerate(classes):
            for k, region in enumerate(("sr", "mr", "entire")):
                mean = 1.0 + i + 0.3 * j + 0.1 * k  # distinct per row, column and region
                rows += [{"experiment": exp, "detector": detector, "seed": s, "split": "test", "region": region,
                          "class": cls, "kind": "3d", "AP": mean + d} for s, d in enumerate((-0.5, 0.5))
                         for detector in manifest["detectors"]]
    return pd.DataFrame(rows)


def expected_cell(manifest: dict, exp: str, col: tuple[str, str]) -> str:
    ids = [e["id"] for e in manifest["experiments"]]
    classes = sorted({c for c, _ in COLUMNS})
    mean = 1.0 + ids.index(exp) + 0.3 * classes.index(col[0]) + 0.1 * ("sr", "mr", "entire").index(col[1])
    return f"{mean:.1f} ± 0.7"  # std of mean -+ 0.5 over two seeds: 0.707


def markdown_rows(md: str) -> list[list[str]]:
    lines = [line for line in md.splitlines() if line.startswith("| ")][1:]  # the header row left out
    return [[cell.strip() for cell in line.strip("|").split("|")] for line in lines]


def unmarked(cell: str) -> str:
    return re.sub(r"\*\*|</?u>|</?b>|\\textbf\{|\\underline\{|\}|\$", "", cell).replace(r"\pm", "±").strip()


class TableParser(HTMLParser):
    """The body rows of an HTML table: (css class, [cell texts])."""

    def __init__(self):
        super().__init__()
        self.rows, self._in_body, self._cell = [], False, None

    def handle_starttag(self, tag, attrs):
        if tag == "tbody":
            self._in_body = True
        elif tag == "tr" and self._in_body:
            self.rows.append((dict(attrs).get("class", ""), []))
        elif tag == "td" and self._in_body:
            self._cell = ""

    def handle_endtag(self, tag):
        if tag == "td" and self._cell is not None:
            self.rows[-1][1].append(self._cell.strip())
            self._cell = None
        elif tag == "tbody":
            self._in_body = False

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


def test_table2_holds_the_papers_rows_in_its_order_with_a_rule_between_groups(manifest):
    (table,) = [t for t in table_specs(manifest) if t.name == "table2_mstm_to_radar"]
    lidar = [r for r in table.rows if r.startswith("mstm-L-")]
    mixed = [r for r in table.rows if r.startswith("mstm-RL-")]
    assert table.rows == ["sstm-R", *lidar, *mixed]  # R^SSTM, then L^MSTM -> R, then RL^MSTM -> R
    assert [next(s for s in STRATEGIES if f"-{s}-" in r) for r in lidar] == list(STRATEGIES)
    assert [next(s for s in STRATEGIES if f"-{s}-" in r) for r in mixed] == list(STRATEGIES)
    built = build(table, manifest, distinct_metrics(manifest), None)

    md = markdown_rows(to_markdown(built))
    assert [re.search(r"`([^`]+)`", row[0]).group(1) for row in md] == table.rows
    for exp, row in zip(table.rows, md, strict=True):
        assert [unmarked(c) for c in row[1:1 + len(COLUMNS)]] == [expected_cell(manifest, exp, c) for c in COLUMNS]

    tex = to_latex(built)
    body = tex.split(r"\midrule", 1)[1].split(r"\bottomrule")[0].strip().splitlines()
    rules = [i for i, line in enumerate(body) if line.strip() == r"\midrule"]
    assert [i - n for n, i in enumerate(rules)] == [1, 1 + len(lidar)]  # a rule before each group
    data = [line for line in body if line.strip() != r"\midrule"]
    assert len(data) == len(table.rows)
    for exp, line in zip(table.rows, data, strict=True):
        cells = [unmarked(c) for c in line.removesuffix(r"\\").strip().removesuffix(r"\\").split(" & ")[1:]]
        assert cells[:len(COLUMNS)] == [expected_cell(manifest, exp, c) for c in COLUMNS]

    parser = TableParser()
    parser.feed(to_html(built))
    assert [css for css, _ in parser.rows] == ["break" if i in (1, 1 + len(lidar)) else ""
                                              for i in range(len(table.rows))]
    for exp, (_, cells) in zip(table.rows, parser.rows, strict=True):
        assert exp in cells[0]
        assert cells[1:1 + len(COLUMNS)] == [expected_cell(manifest, exp, c) for c in COLUMNS]


def test_each_column_marks_its_own_best_and_second(manifest):
    # the last row has the largest value of every column, the one before it the second
    for table in table_specs(manifest):
        built = build(table, manifest, distinct_metrics(manifest), None)
        order = sorted(table.rows, key=lambda e: [x["id"] for x in manifest["experiments"]].index(e))
        best, second = order[-1], order[-2]
        rows = dict(zip(table.rows, markdown_rows(to_markdown(built)), strict=True))
        for k in range(len(COLUMNS)):
            assert rows[best][1 + k].startswith("**"), (table.name, k)
            assert rows[second][1 + k].startswith("<u>"), (table.name, k)
            assert sum(row[1 + k].startswith("**") for row in rows.values()) == 1, (table.name, k)


def test_the_teachers_and_lidar_tables_have_their_groups(manifest):
    specs = {t.name: t for t in table_specs(manifest)}
    for strategy in STRATEGIES:
        table = specs[f"tableS_lidar_sstm_{strategy}"]
        fractions = [int(r.rsplit("-f", 1)[1]) for r in table.rows[1:]]
        assert table.rows[0] == "sstm-L-f1" and fractions == sorted(fractions) and table.group_breaks == [1]
        assert all(f"-{strategy}-" in r for r in table.rows[1:])
    per_class = specs["tableS_kd_per_class"]
    teachers = list(dict.fromkeys(e["init"] for e in manifest["experiments"] if e["id"] in per_class.rows))
    size = len(per_class.rows) // len(teachers)
    assert per_class.group_breaks == list(range(size, len(per_class.rows), size))
    for g, teacher in enumerate(teachers):
        group = per_class.rows[g * size:(g + 1) * size]
        assert all(next(e for e in manifest["experiments"] if e["id"] == r)["init"] == teacher for r in group)


def test_table4_holds_each_students_own_cell_under_its_teacher_and_variant(manifest):
    spec = kd_table_spec(manifest)
    assert spec.rows[0] == "sstm-R" and spec.variants == ["init", "logit", "feature", "label", "joint"]
    md = markdown_rows(to_markdown_kd(build_kd(spec, manifest, distinct_metrics(manifest))))
    assert [re.search(r"`([^`]+)`", row[0]).group(1) for row in md] == spec.rows
    by_id = {e["id"]: e for e in manifest["experiments"]}
    for row, cells in zip(spec.rows, md, strict=True):
        k = 1
        for variant in spec.variants:
            for region in ("sr", "mr"):
                run = row if row in spec.references and variant == "init" else spec.students.get((row, variant))
                expected = "-" if run is None else expected_cell(manifest, run, ("mAP", region))
                assert unmarked(cells[k]).rstrip("†‡") == expected, (row, variant, region)
                if run is not None and row not in spec.references:
                    assert by_id[run]["init"] == row and by_id[run]["method"] == variant
                k += 1
