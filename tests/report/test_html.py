"""An HTML table page on a hand-made table: the header groups span their columns (an unnamed group too), the
rules fall before the rows that start a group, the browser's title is plain text, and ids are escaped."""

from __future__ import annotations

import re

from lerojd.report.html import HtmlTable, code, render_page

TABLE = HtmlTable(
    title="Teachers (L<sup>SSTM</sup><sub>1</sub>)", caption="Test 3D mAP [%]; <b>best</b>.",
    columns=["model", "SR", "MR", "SR", "MR"],
    rows=[(f"row {i}", [f"{i}.{c}" for c in range(4)]) for i in range(4)],
    groups=[("", 1), ("Car", 2), ("Pedestrian", 2)], breaks=[0, 2])


def body_rows(page: str) -> list[str]:
    return re.findall(r"<tr[^>]*>.*?</tr>", page.split("<tbody>")[1])


def test_header_groups_span_their_columns():
    page = render_page(TABLE)
    head = page.split("<thead>")[1].split("</thead>")[0]
    spans = [int(s) for s in re.findall(r'colspan="(\d+)"', head)]
    assert spans == [1, 2, 2] and sum(spans) == len(TABLE.columns)
    assert '<th class="group" colspan="2">Car</th>' in head and "<th>MR</th>" in head


def test_a_rule_before_each_group_of_rows_but_the_first():
    rows = body_rows(render_page(TABLE))
    assert len(rows) == 4 and rows[0].startswith("<tr><td>row 0</td>")  # no rule above the first row
    assert [r.startswith('<tr class="break">') for r in rows] == [False, False, True, False]


def test_the_page_reads_alone_and_its_browser_title_is_plain_text():
    page = render_page(TABLE)
    assert "<title>Teachers (LSSTM1)</title>" in page
    assert "<h1>Teachers (L<sup>SSTM</sup><sub>1</sub>)</h1>" in page
    assert '<p class="caption">Test 3D mAP [%]; <b>best</b>.</p>' in page


def test_ids_in_code_are_escaped():
    assert code("kd-<RL>&f1") == "<code>kd-&lt;RL&gt;&amp;f1</code>"
