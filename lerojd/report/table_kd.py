"""Table 4 of the paper from results/metrics.csv: the radar-only KD students' test mAP, one row per teacher,
one SR / MR column pair per KD variant (Init only, Logit, Feature, Label, Joint), with a companion beside
the paper's numbers.

A cell is the mean over seeds (± std with several seeds) of the test 3D mAP of the student
`kd-<teacher dataset>-<variant>`. As in the paper, the best and second best of each column are bold and
underlined (ranked over the teachers only, on the printed values: lerojd.report.cells), and the best
variant of each teacher is marked per region (tex: cyan for SR, magenta for MR as the paper; md and html:
† SR, ‡ MR). Reference rows (R^SSTM and, when the study has it, RL^MSTM_{1-1/D / vox} -> R) fill the Init
column only and are not ranked.
"""

from __future__ import annotations

from dataclasses import dataclass
from html import escape

import numpy as np
import pandas as pd

from lerojd.kd.terms import VARIANTS  # the paper's column order
from lerojd.report.cells import REGION_NAMES, fmt, mark, ranks, seeds_of, statistic, tex_comment
from lerojd.report.html import HtmlTable, code, render_page
from lerojd.report.paper import paper_label, paper_numbers, paper_reference
from lerojd.report.tables import OURS_PAPER, cell_stats, vs_paper_note
from lerojd.study.notation import notation

NAME = "table4_kd"
VARIANT_NAMES = {"init": "Init only", "logit": "Logit-KD", "feature": "Feature-KD", "label": "Label-KD",
                 "joint": "Joint-KD"}
REGIONS = ("sr", "mr")
TEACHER_MARK = {"md": {"sr": "†", "mr": "‡"}, "html": {"sr": "†", "mr": "‡"}, "tex": {"sr": "cyan", "mr": "magenta"}}


@dataclass(frozen=True)
class KDTable:
    teachers: list[str]  # teacher experiment ids (sstm-<dataset>), in the study's order
    variants: list[str]  # the configured variants, in the paper's order
    references: list[str]  # rows without a teacher: their own run in the Init column
    students: dict[tuple[str, str], str]  # (teacher, variant) -> student experiment id

    @property
    def rows(self) -> list[str]:
        return self.references[:1] + self.teachers + self.references[1:]


def kd_table_spec(manifest: dict) -> KDTable | None:
    """Table 4's layout from the manifest's KD students (None without any)."""
    exps = manifest["experiments"]
    students = [e for e in exps if "kd" in e["families"] and e["method"] in VARIANTS]
    if not students:
        return None
    teachers = list(dict.fromkeys(e["init"] for e in students))
    variants = [v for v in VARIANTS if any(e["method"] == v for e in students)]
    mstm_vox = [e["id"] for e in exps if e["method"] == "mstm" and e["modality"] == "R"
                and e["chain"][0] == "RL-f1" and e["strategy"] == "voxel"]
    references = [e for e in ["sstm-R", *mstm_vox] if any(x["id"] == e for x in exps)]
    return KDTable(teachers, variants, references, {(e["init"], e["method"]): e["id"] for e in students})


def _run_of(spec: KDTable, row: str, variant: str) -> str | None:
    """The experiment behind a cell: the student, or a reference row's own run in the Init column."""
    if row in spec.references:
        return row if variant == "init" else None
    return spec.students.get((row, variant))


def paper_kd_cells() -> dict[tuple[str, str, str], float]:
    """The paper's Table 4: {(row id, variant, region): mAP} of its numeric cells."""
    block = paper_numbers()["tables"][NAME]
    columns = [tuple(c) for c in block["columns"]]
    return {(row, variant, region): value for row, values in block["rows"].items()
            for (variant, region), value in zip(columns, values, strict=True) if value is not None}


def build_kd(spec: KDTable, manifest: dict, metrics: pd.DataFrame, detector: str = "pointpillars") -> dict:
    """Cells {(row, variant, region): (mean, std)} (NaN where the study has no run) and the paper's."""
    by_id = {e["id"]: e for e in manifest["experiments"]}
    runs = [r for r in (_run_of(spec, row, v) for row in spec.rows for v in spec.variants) if r]
    stats = cell_stats(metrics, detector, runs)
    cells = {}
    for row in spec.rows:
        for variant in spec.variants:
            for region in REGIONS:
                run = _run_of(spec, row, variant)
                key = (run, "mAP", region)
                found = run is not None and key in stats.index
                cells[(row, variant, region)] = ((float(stats.loc[key, "mean"]), float(stats.loc[key, "std"]))
                                                 if found else (np.nan, np.nan))
    def names(style):
        return {row: notation(by_id[row]["chain"], by_id[row]["method"], style) for row in spec.rows}

    return {"spec": spec, "cells": cells, "notation": names("text"), "tex_notation": names("tex"),
            "html_notation": names("md"), "seeds": seeds_of(stats["seeds"]), "paper": paper_kd_cells(),
            "label": paper_label(NAME)}


def _marked(built: dict, style: str) -> dict:
    """{(row, variant, region): text}: column best bold / second underlined; each teacher's best marked."""
    spec, cells = built["spec"], built["cells"]
    rank = {}
    for variant in spec.variants:
        for region in REGIONS:
            means = [cells[(t, variant, region)][0] for t in spec.teachers]
            rank.update({(t, variant, region): r for t, r in zip(spec.teachers, ranks(means), strict=True)})
    teacher_best = set()
    for teacher in spec.teachers:
        for region in REGIONS:
            means = [cells[(teacher, v, region)][0] for v in spec.variants]
            teacher_best |= {(teacher, v, region) for v, r in zip(spec.variants, ranks(means), strict=True)
                             if r == 0}
    out = {}
    for key, (mean, std) in cells.items():
        text = fmt(mean, std)
        if style == "tex":
            text = text.replace("±", r"$\pm$")
        text = mark(text, rank.get(key, 2), style)
        if key in teacher_best:
            colour = TEACHER_MARK[style][key[2]]
            text = rf"\textcolor{{{colour}}}{{{text}}}" if style == "tex" else f"{text}{colour}"
        out[key] = text
    return out


def _title() -> str:
    return f"KD students on radar per teacher ({paper_reference(NAME)})"


def _note(built: dict) -> str:
    return (f"Test 3D mAP [%], {statistic(built['seeds'])}; best and second best of each column (over the "
            "teachers) bold and underlined, each teacher's best variant marked † (SR) and ‡ (MR); reference "
            "rows in the Init column.")


def to_markdown_kd(built: dict) -> str:
    spec, marked = built["spec"], _marked(built, "md")
    header = [f"{VARIANT_NAMES[v]} {REGION_NAMES[r]}" for v in spec.variants for r in REGIONS]
    lines = ["| teacher | " + " | ".join(header) + " |", "|---" * (1 + len(header)) + "|"]
    for row in spec.rows:
        cells = [marked[(row, v, r)] for v in spec.variants for r in REGIONS]
        lines.append(f"| {built['notation'][row]} (`{row}`) | " + " | ".join(cells) + " |")
    return f"**{_title()}**\n\n{_note(built)}\n\n" + "\n".join(lines) + "\n"


def _html(built: dict, title: str, caption: str, cell, group: str = "{}") -> str:
    spec = built["spec"]
    groups = [("", 1)] + [(group.format(VARIANT_NAMES[v]), 2) for v in spec.variants]
    columns = ["Teacher"] + [REGION_NAMES[r] for _ in spec.variants for r in REGIONS]
    rows = [(f"{built['html_notation'][row]} {code(row)}", [cell(row, v, r) for v in spec.variants for r in REGIONS])
            for row in spec.rows]
    breaks = [i for i, row in enumerate(spec.rows) if i > 0 and (row in spec.references
                                                                  or spec.rows[i - 1] in spec.references)]
    return render_page(HtmlTable(title, caption, columns, rows, groups, breaks))


def to_html_kd(built: dict) -> str:
    marked = _marked(built, "html")
    return _html(built, _title(), _note(built), lambda row, v, r: marked[(row, v, r)])


def to_latex_kd(built: dict) -> str:
    spec, marked = built["spec"], _marked(built, "tex")
    n = len(spec.variants)
    head1 = " & " + " & ".join(rf"\multicolumn{{2}}{{c}}{{{VARIANT_NAMES[v]}}}" for v in spec.variants)
    rules = " ".join(rf"\cmidrule(lr){{{2 + 2 * i}-{3 + 2 * i}}}" for i in range(n))
    lines = [r"\begin{tabular}{l" + "rr" * n + "}", r"\toprule", head1 + r" \\", rules,
             "Teacher data & " + " & ".join(["SR & MR"] * n) + r" \\", r"\midrule"]
    for i, row in enumerate(spec.rows):
        if i > 0 and (row in spec.references or spec.rows[i - 1] in spec.references):
            lines.append(r"\midrule")
        cells = [marked[(row, v, r)] for v in spec.variants for r in REGIONS]
        lines.append(built["tex_notation"][row] + " & " + " & ".join(cells) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}"]
    note = _note(built).replace("† (SR) and ‡ (MR)", "cyan (SR) and magenta (MR)")
    return tex_comment(f"{_title()}. {note}", "\n".join(lines) + "\n")


def to_csv_frame_kd(built: dict) -> pd.DataFrame:
    """One row per table row: `<variant>_mAP_<region>_mean` / `_std` and the student behind each cell."""
    spec, records = built["spec"], []
    for row in spec.rows:
        rec = {"experiment": row, "notation": built["notation"][row]}
        for variant in spec.variants:
            rec[f"{variant}_experiment"] = _run_of(spec, row, variant) or ""
            for region in REGIONS:
                rec[f"{variant}_mAP_{region}_mean"], rec[f"{variant}_mAP_{region}_std"] = (
                    built["cells"][(row, variant, region)])
        records.append(rec)
    return pd.DataFrame(records)


def vs_paper_frame_kd(built: dict) -> pd.DataFrame:
    """One row per (row, variant, region): the run, ours (mean, std) and the paper's mAP."""
    spec, records = built["spec"], []
    for row in spec.rows:
        for variant in spec.variants:
            for region in REGIONS:
                mean, std = built["cells"][(row, variant, region)]
                published = built["paper"].get((row, variant, region), np.nan)
                records.append({"row": row, "notation": built["notation"][row], "variant": variant,
                                "region": region, "experiment": _run_of(spec, row, variant) or "",
                                "ours_mean": mean, "ours_std": std, "paper": published,
                                "ours_minus_paper": mean - published, "paper_label": built["label"] or ""})
    return pd.DataFrame(records)


def _pair(built: dict, row: str, variant: str, region: str) -> tuple[str, str]:
    """(ours, paper) texts of a cell."""
    paper = built["paper"].get((row, variant, region), np.nan)
    return fmt(*built["cells"][(row, variant, region)]), "-" if not np.isfinite(paper) else f"{paper:.1f}"


def vs_paper_markdown_kd(built: dict) -> str:
    spec = built["spec"]
    header = [f"{VARIANT_NAMES[v]} {REGION_NAMES[r]} {OURS_PAPER}" for v in spec.variants for r in REGIONS]
    lines = ["| teacher | " + " | ".join(header) + " |", "|---" * (1 + len(header)) + "|"]
    for row in spec.rows:
        cells = ["{} ({})".format(*_pair(built, row, v, r)) for v in spec.variants for r in REGIONS]
        lines.append(f"| {built['notation'][row]} | " + " | ".join(cells) + " |")
    return (f"**{_title()}: {OURS_PAPER}**\n\n{vs_paper_note(built['seeds'], NAME)}\n\n" + "\n".join(lines) + "\n")


def vs_paper_html_kd(built: dict) -> str:
    return _html(built, f"{_title()}: {OURS_PAPER}", escape(vs_paper_note(built["seeds"], NAME)),
                 lambda row, v, r: "{} ({})".format(*_pair(built, row, v, r)), group=f"{{}}: {OURS_PAPER}")


def vs_paper_latex_kd(built: dict) -> str:
    spec = built["spec"]
    n = len(spec.variants)
    lines = [r"\begin{tabular}{l" + "rr" * n + "}", r"\toprule",
             " & " + " & ".join(rf"\multicolumn{{2}}{{c}}{{{VARIANT_NAMES[v]}}}" for v in spec.variants) + r" \\",
             "Teacher data & " + " & ".join(["SR & MR"] * n) + r" \\", r"\midrule"]
    for row in spec.rows:
        cells = ["{} ({})".format(*_pair(built, row, v, r)).replace("±", r"$\pm$")
                 for v in spec.variants for r in REGIONS]
        lines.append(built["tex_notation"][row] + " & " + " & ".join(cells) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}"]
    return tex_comment(f"{_title()}: {OURS_PAPER}. {vs_paper_note(built['seeds'], NAME)}", "\n".join(lines) + "\n")
