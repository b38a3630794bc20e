"""The paper's published numbers: lerojd/report/paper_numbers.yaml against the paper's LaTeX source.

tests/support/data/lerojd_paper_excerpt.tex holds the source's Fig. 3 and tables verbatim; tests/support/paper_tex.py
parses them independently of the data file. With LEROJD_PAPER_TEX naming the whole paper source, the
excerpt is also checked to be a verbatim part of it.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from lerojd.report.paper import detector_tables, paper_curves, paper_numbers, paper_table
from tests.support.paper_tex import _environment, figure_curves, table_rows

EXCERPT = Path(__file__).resolve().parents[1] / "support" / "data" / "lerojd_paper_excerpt.tex"
TABLES = ["table2_mstm_to_radar", "table3_teachers", "table4_kd", "tableS_kd_per_class", "tableS_lidar_sstm_knn",
          "tableS_lidar_sstm_random", "table5_dsvt_p", "tableS_voxel_rcnn"]


@pytest.fixture(scope="module")
def tex() -> str:
    return EXCERPT.read_text()


@pytest.mark.parametrize("name", TABLES)
def test_table_numbers_are_the_sources(tex, name):
    block = paper_numbers()["tables"][name]
    rows = table_rows(tex, block["label"], block.get("source_caption"))
    assert [list(v) for v in block["rows"].values()] == rows  # every row, in the source's order, exactly


@pytest.mark.parametrize("name", TABLES)
def test_each_table_is_named_by_the_first_sentence_of_its_source_caption(tex, name):
    # what the `*_vs_paper` companions print so that a reader finds the table in the paper
    block = paper_numbers()["tables"][name]
    table = " ".join(_environment(tex, block["label"], "\\begin{table", "\\end{table",
                                  block.get("source_caption")).split())
    assert f"\\caption{{{block['paper_caption']}." in table
    assert block["paper_table"] in ("Table 2", "Table 3", "Table 4", "Table 5", "supplementary table")


def test_the_two_detector_tables_share_a_label_and_are_told_apart(tex):
    # the source labels Table 5 (DSVT-P) and the supplementary Voxel R-CNN table both tab:VoxelRCNN
    with pytest.raises(ValueError, match="2 environments hold"):
        table_rows(tex, "tab:VoxelRCNN")
    assert detector_tables() == {"dsvt_p": "table5_dsvt_p", "voxel_rcnn": "tableS_voxel_rcnn"}
    dsvt, voxel_rcnn = paper_table("table5_dsvt_p"), paper_table("tableS_voxel_rcnn")
    assert list(dsvt) == list(voxel_rcnn) == ["sstm-R", "mstm-RL-voxel-f16-R", "kd-RL-voxel-f4-init",
                                              "kd-RL-voxel-f4-feature"]
    assert dsvt["mstm-RL-voxel-f16-R"][("mAP", "sr")] == 41.5  # DSVT-P's best, MSTM -> R
    assert voxel_rcnn["kd-RL-voxel-f4-feature"][("mAP", "sr")] == 39.0  # Voxel R-CNN's best, feature-KD


def test_kd_tables_name_students_and_teachers():
    from lerojd.report.table_kd import paper_kd_cells

    table4 = paper_kd_cells()
    assert table4[("sstm-RL-voxel-f4", "feature", "mr")] == 15.8  # the paper's best MR student
    assert table4[("sstm-R", "init", "sr")] == 36.7 and ("sstm-R", "logit", "sr") not in table4  # '-' in the source
    per_class = paper_table("tableS_kd_per_class")
    assert len(per_class) == 25 and per_class["kd-RL-f1-logit"][("Cyclist", "sr")] == 53.9


def test_the_voxel_table_is_absent_from_the_source_but_for_its_shared_l1_row(tex):
    from lerojd.report.tables import vs_paper_note

    assert paper_numbers()["tables"]["tableS_lidar_sstm_voxel"]["label"] is None and "tab:MSTM2" not in tex
    knn, rand = (table_rows(tex, paper_numbers()["tables"][n]["label"]) for n in ("tableS_lidar_sstm_knn",
                                                                                   "tableS_lidar_sstm_random"))
    assert knn[0] == rand[0]  # L_1 heads both published tables with the same numbers
    voxel = paper_table("tableS_lidar_sstm_voxel")
    assert list(voxel) == ["sstm-L-f1"] and list(voxel["sstm-L-f1"].values()) == knn[0]
    note = vs_paper_note(1, "tableS_lidar_sstm_voxel")
    assert "paper numbers from the L_1 row of the paper's supplementary knn and random tables" in note
    assert vs_paper_note(1, "no_such_table").endswith("the paper publishes no such table.")


def test_fig3_curves_are_the_sources(tex):
    fig = paper_curves()
    panels = figure_curves(tex, "fig:MultistageLidarRadar")
    assert [list(c.values()) for c in fig["curves"].values()] == panels
    assert list(fig["curves"]) == ["knn", "random", "voxel"] and len(fig["fractions"]) == 9


def test_table_rows_name_lerojd_experiments():
    table2 = paper_table("table2_mstm_to_radar")
    assert table2["mstm-RL-voxel-f16-R"][("mAP", "sr")] == 39.7  # the paper's headline result
    assert table2["sstm-R"][("mAP", "mr")] == 11.9


@pytest.mark.skipif(not os.environ.get("LEROJD_PAPER_TEX"), reason="LEROJD_PAPER_TEX (the whole paper source) "
                    "is not set; the excerpt in tests/support/data is checked on its own")
def test_excerpt_is_verbatim_from_the_paper(tex):
    paper = Path(os.environ["LEROJD_PAPER_TEX"]).read_text()
    body = [line for line in tex.splitlines() if not line.startswith("% ")]
    for line in body:
        assert line in paper
