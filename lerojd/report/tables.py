"""The paper's tables from results/metrics.csv: Table 2 (MSTM -> R), Table 3 (teachers), the supplementary
per-class KD table and lidar-SSTM tables per strategy, each with a companion beside the paper's numbers
(Table 4, KD students per teacher and variant, is lerojd.report.table_kd). These are one detector's (the
families' detector, PointPillars in the study). Another detector that runs a list of experiments fills its
own table (Table 5: DSVT-P; the supplementary Voxel R-CNN table), rows in the listed order.

Every cell is the mean over seeds of the test 3D AP (from `lerojd evaluate` on the prediction files),
with the standard deviation over seeds when there are several; the best and second best printed mean of
each column are marked (bold, underlined), as in the paper (lerojd.report.cells). Table 2 and the detector
tables add the difference of mAP to R^SSTM with its paired-bootstrap 95 % CI (lerojd.report.bootstrap).
Each table is written as Markdown, LaTeX (booktabs), CSV and a self-contained HTML page (the report's view).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from html import escape

import numpy as np
import pandas as pd

from lerojd.report.cells import REGION_NAMES, fmt, mark, ranks, seeds_of, statistic, tex_comment
from lerojd.report.html import HtmlTable, code, render_page
from lerojd.report.paper import detector_name, detector_tables, paper_label, paper_reference, paper_source, paper_table
from lerojd.study.notation import notation, parse_dataset

COLUMNS = [("mAP", "sr"), ("mAP", "mr"), ("Car", "sr"), ("Car", "mr"), ("Pedestrian", "sr"),
           ("Pedestrian", "mr"), ("Cyclist", "sr"), ("Cyclist", "mr")]
CLASSES = ("mAP", "Car", "Pedestrian", "Cyclist")
STRATEGY_ORDER = ("random", "knn", "voxel")
KD_SOURCE_ORDER = ("init", "feature", "logit", "label", "joint")  # the supplementary's per-teacher row order


@dataclass(frozen=True)
class Table:
    name: str
    title: str
    rows: list[str]  # experiment ids, in order
    group_breaks: list[int]  # row indices before which a rule is drawn
    baseline: str | None = None  # experiment the differences are taken against
    detector: str = "pointpillars"  # whose runs fill the cells
    title_lists_rows: bool = False  # the title ends with the rows' names (a detector table's rows are configured)


def _strategy_key(exp: dict) -> int:
    return STRATEGY_ORDER.index(exp["strategy"]) if exp["strategy"] in STRATEGY_ORDER else len(STRATEGY_ORDER)


def detector_view(manifest: dict, detector: str) -> dict:
    """The manifest restricted to the experiments `detector` trains (a record without `detectors`: all)."""
    every = manifest.get("detectors", [detector])
    return {**manifest, "experiments": [e for e in manifest["experiments"] if detector in e.get("detectors", every)]}


def runs_every_family(manifest: dict, detector: str) -> bool:
    """Whether `detector` runs every experiment of the families (not a list of its own)."""
    return (manifest.get("detector_experiments") or {}).get(detector) is None


def _method_group(exp: dict) -> int:
    return {"sstm": 0, "mstm": 1}.get(exp["method"], 2)  # 2: a KD student


def detector_table_specs(manifest: dict) -> list[Table]:
    """The table of each detector that runs a list of experiments and has a paper table (Table 5, the
    supplementary Voxel R-CNN table): its listed experiments, a rule between SSTM, MSTM and KD rows, the
    differences against R^SSTM when it is a row. The title names the rows, which the config chooses (the
    chain's last fraction, the teacher), so it never says more than the table holds."""
    by_id = {e["id"]: e for e in manifest["experiments"]}
    out = []
    for detector, name in detector_tables().items():
        rows = (manifest.get("detector_experiments") or {}).get(detector)
        if detector not in manifest.get("detectors", []) or not rows:
            continue
        groups = [_method_group(by_id[e]) for e in rows]
        breaks = [i for i in range(1, len(rows)) if groups[i] != groups[i - 1]]
        out.append(Table(name, f"{detector_name(name)} on radar ({paper_reference(name)})", list(rows), breaks,
                         baseline="sstm-R" if "sstm-R" in rows else None, detector=detector,
                         title_lists_rows=True))
    return out


def table_specs(manifest: dict, detector: str = "pointpillars") -> list[Table]:
    """The tables the manifest's families provide for `detector` (rows in the paper's order), when it runs
    every family, then the other detectors' own tables."""
    if not runs_every_family(manifest, detector):
        return detector_table_specs(manifest)
    exps = detector_view(manifest, detector)["experiments"]
    ids = {e["id"] for e in exps}
    out = []
    finals = [e for e in exps if "mstm_to_radar" in e["families"] and e["modality"] == "R" and e["method"] == "mstm"]
    if finals and "sstm-R" in ids:
        lidar = sorted((e for e in finals if parse_dataset(e["chain"][0]).modality == "L"), key=_strategy_key)
        mixed = sorted((e for e in finals if parse_dataset(e["chain"][0]).modality == "RL"), key=_strategy_key)
        rows = ["sstm-R"] + [e["id"] for e in lidar + mixed]
        name = "table2_mstm_to_radar"
        out.append(Table(name, f"MSTM with a last radar-only step ({paper_reference(name)})", rows,
                         [1, 1 + len(lidar)], baseline="sstm-R"))
    teachers = [e["id"] for e in exps if "teachers" in e["families"]]
    if teachers:
        name = "table3_teachers"
        out.append(Table(name, f"Teachers, each on the test set of its own data ({paper_reference(name)})",
                         teachers, []))
    students = [e for e in exps if "kd" in e["families"] and e["method"] in KD_SOURCE_ORDER]
    if students:  # teacher by teacher, variants in the supplementary's order
        teachers = list(dict.fromkeys(e["init"] for e in students))
        rows = [e["id"] for t in teachers for v in KD_SOURCE_ORDER for e in students
                if e["init"] == t and e["method"] == v]
        per_teacher = len(rows) // len(teachers)
        name = "tableS_kd_per_class"
        out.append(Table(name, f"Every KD student on radar, per class ({paper_reference(name)})", rows,
                         list(range(per_teacher, len(rows), per_teacher))))
    strategies = sorted({e["strategy"] for e in exps if e["strategy"]},
                        key=lambda s: STRATEGY_ORDER.index(s) if s in STRATEGY_ORDER else 99)
    for strategy in strategies:
        steps = sorted((e for e in exps if "sstm" in e["families"] and e["method"] == "sstm"
                        and e["modality"] == "L" and e["strategy"] == strategy), key=lambda e: e["fraction"])
        rows = (["sstm-L-f1"] if "sstm-L-f1" in ids else []) + [e["id"] for e in steps]
        if steps:
            name = f"tableS_lidar_sstm_{strategy}"
            out.append(Table(name, f"Lidar-only SSTM at every thin-out step of {strategy} ({paper_reference(name)})",
                             rows, [1] if rows[0] == "sstm-L-f1" else []))
    return [replace(t, detector=detector) for t in out] + detector_table_specs(manifest)


def cell_stats(metrics: pd.DataFrame, detector: str, rows: list[str]) -> pd.DataFrame:
    """Mean, std (ddof 1; NaN for one seed) and seed count of test 3D AP per (experiment, class, region)."""
    sel = metrics[(metrics["split"] == "test") & (metrics["kind"] == "3d") & (metrics["detector"] == detector)
                  & metrics["experiment"].isin(rows)]
    grouped = sel.groupby(["experiment", "class", "region"])["AP"]
    return pd.DataFrame({"mean": grouped.mean(), "std": grouped.std(ddof=1), "seeds": grouped.count()})


def build(table: Table, manifest: dict, metrics: pd.DataFrame, bootstrap: pd.DataFrame | None,
          detector: str | None = None) -> dict:
    """Cells of a table: {"rows": [...], "cells": {(exp, col): (mean, std)}, "deltas": {...}, "paper": {...}},
    from the runs of `detector` (default: the table's)."""
    detector = detector or table.detector
    by_id = {e["id"]: e for e in manifest["experiments"]}
    stats = cell_stats(metrics, detector, table.rows)
    cells = {}
    for exp in table.rows:
        for col in COLUMNS:
            key = (exp, col[0], col[1])
            row = stats.loc[key] if key in stats.index else None
            cells[(exp, col)] = (float(row["mean"]), float(row["std"])) if row is not None else (np.nan, np.nan)
    deltas = {}
    if table.baseline and bootstrap is not None and len(bootstrap):
        sel = bootstrap[(bootstrap["baseline"] == table.baseline) & (bootstrap["kind"] == "3d")
                        & (bootstrap["class"] == "mAP") & (bootstrap["detector"] == detector)]
        for _, r in sel.iterrows():
            deltas[(r["experiment"], r["region"])] = (float(r["diff"]), float(r["ci_low"]), float(r["ci_high"]))
    def names(style):
        return {e: notation(by_id[e]["chain"], by_id[e]["method"], style) for e in table.rows}

    return {"table": table, "notation": names("text"), "tex_notation": names("tex"), "html_notation": names("md"),
            "cells": cells, "deltas": deltas, "seeds": seeds_of(stats["seeds"]), "paper": paper_table(table.name),
            "label": paper_label(table.name)}


# ---- rendering -------------------------------------------------------------------------------------

def title(built: dict, html: bool = False) -> str:
    """The table's title; a detector table's ends with its rows' names (as text, or typeset in HTML)."""
    table = built["table"]
    if not table.title_lists_rows:
        return table.title
    names = built["html_notation" if html else "notation"]
    return f"{table.title}: " + ", ".join(names[e] for e in table.rows)


def _marked(built: dict, style: str) -> dict:
    """{(exp, col): text} with best / second best of each column marked in `style` (md, html or tex)."""
    table, cells = built["table"], built["cells"]
    out = {}
    for col in COLUMNS:
        means = [cells[(e, col)][0] for e in table.rows]
        for exp, rank in zip(table.rows, ranks(means), strict=True):
            text = fmt(*cells[(exp, col)])
            out[(exp, col)] = mark(text.replace("±", r"$\pm$") if style == "tex" else text, rank, style)
    return out


def _delta_text(delta, style: str) -> str:
    if delta is None:
        return ""
    diff, lo, hi = delta
    text = f"{diff:+.1f} [{lo:+.1f}, {hi:+.1f}]"
    return text.replace("+", r"$+$").replace("-", r"$-$") if style == "tex" else text


def _deltas(built: dict, exp: str, style: str) -> list[str]:
    if exp == built["table"].baseline:
        return ["baseline" if style != "tex" else "--"] * 2
    return [_delta_text(built["deltas"].get((exp, r)), style) for r in ("sr", "mr")]


def _note(built: dict, names: str = "notation") -> str:
    """What the cells are and what the marks mean (the .md line under the title, the HTML caption), the
    experiments named by built[names]."""
    note = f"Test 3D AP [%], {statistic(built['seeds'])}; per column the best bold, the second best underlined"
    if built["table"].baseline:
        note += (f"; Δ mAP: each row minus {built[names][built['table'].baseline]}, paired bootstrap over "
                 "test frames (and seeds), 95 % CI")
    return note + "."


def _header(built: dict) -> list[str]:
    header = [f"{cls} {REGION_NAMES[r]}" for cls, r in COLUMNS]
    if built["table"].baseline:
        header += [f"Δ mAP {REGION_NAMES[r]} vs {built['notation'][built['table'].baseline]} [95% CI]"
                   for r in ("sr", "mr")]
    return header


def to_markdown(built: dict) -> str:
    table, marked = built["table"], _marked(built, "md")
    lines = ["| training | " + " | ".join(_header(built)) + " |", "|---" * (1 + len(_header(built))) + "|"]
    for exp in table.rows:
        cells = [marked[(exp, col)] for col in COLUMNS] + (_deltas(built, exp, "md") if table.baseline else [])
        lines.append(f"| {built['notation'][exp]} (`{exp}`) | " + " | ".join(cells) + " |")
    return f"**{title(built)}**\n\n{_note(built)}\n\n" + "\n".join(lines) + "\n"


def to_html(built: dict) -> str:
    table, marked = built["table"], _marked(built, "html")
    groups = [("", 1)] + [(c, 2) for c in CLASSES]
    columns = ["Training"] + ["SR", "MR"] * len(CLASSES)
    if table.baseline:
        groups.append((f"Δ mAP vs {built['html_notation'][table.baseline]} [95 % CI]", 2))
        columns += ["SR", "MR"]
    rows = [(f"{built['html_notation'][exp]} {code(exp)}",
             [marked[(exp, col)] for col in COLUMNS] + (_deltas(built, exp, "html") if table.baseline else []))
            for exp in table.rows]
    return render_page(HtmlTable(title(built, html=True), _note(built, "html_notation"), columns, rows, groups,
                                 table.group_breaks))


def to_latex(built: dict) -> str:
    table, marked = built["table"], _marked(built, "tex")
    n_delta = 2 if table.baseline else 0
    spec = "l" + "rr" * 4 + ("rr" if n_delta else "")
    head1 = " & " + " & ".join(rf"\multicolumn{{2}}{{c}}{{{c}}}" for c in CLASSES)
    rules = " ".join(rf"\cmidrule(lr){{{2 + 2 * i}-{3 + 2 * i}}}" for i in range(4))
    if n_delta:
        head1 += r" & \multicolumn{2}{c}{$\Delta$ mAP [95\,\% CI]}"
        rules += r" \cmidrule(lr){10-11}"
    head2 = "Training method & " + " & ".join(["SR & MR"] * (4 + (1 if n_delta else 0)))
    lines = [rf"\begin{{tabular}}{{{spec}}}", r"\toprule", head1 + r" \\", rules, head2 + r" \\", r"\midrule"]
    for i, exp in enumerate(table.rows):
        if i in table.group_breaks and i > 0:
            lines.append(r"\midrule")
        cells = [marked[(exp, col)] for col in COLUMNS] + (_deltas(built, exp, "tex") if n_delta else [])
        lines.append(built["tex_notation"][exp] + " & " + " & ".join(cells) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}"]
    return tex_comment(f"{title(built)}. {_note(built)}", "\n".join(lines) + "\n")


def to_csv_frame(built: dict) -> pd.DataFrame:
    records = []
    for exp in built["table"].rows:
        rec = {"experiment": exp, "notation": built["notation"][exp]}
        for col in COLUMNS:
            mean, std = built["cells"][(exp, col)]
            rec[f"{col[0]}_{col[1]}_mean"], rec[f"{col[0]}_{col[1]}_std"] = mean, std
        for r in ("sr", "mr"):
            delta = built["deltas"].get((exp, r))
            if built["table"].baseline:
                rec[f"delta_mAP_{r}"], rec[f"delta_mAP_{r}_ci_low"], rec[f"delta_mAP_{r}_ci_high"] = (
                    delta if delta else (np.nan, np.nan, np.nan))
        records.append(rec)
    return pd.DataFrame(records)


# ---- the companion beside the paper ------------------------------------------------------------------

OURS_PAPER = "ours (paper)"  # a companion's cell: our number, the paper's in parentheses


def vs_paper_frame(built: dict) -> pd.DataFrame:
    """One row per (experiment, class, region): ours (mean, std, seeds) and the paper's number."""
    records = []
    for exp in built["table"].rows:
        paper = built["paper"].get(exp, {})
        for col in COLUMNS:
            mean, std = built["cells"][(exp, col)]
            published = paper.get(col, np.nan)
            records.append({"experiment": exp, "notation": built["notation"][exp], "class": col[0],
                            "region": col[1], "ours_mean": mean, "ours_std": std, "paper": published,
                            "ours_minus_paper": mean - published, "paper_label": built["label"] or ""})
    return pd.DataFrame(records)


def vs_paper_note(seeds: int, name: str) -> str:
    """What a companion's cell is and where the paper's number comes from."""
    source = paper_source(name)
    where = f"paper numbers from {source}" if source else "the paper publishes no such table"
    return (f"Each cell: ours, test 3D AP [%] ({statistic(seeds)}), and in parentheses the paper's published "
            f"number ('-' where it has none); {where}.")


def _pairs(built: dict, exp: str) -> list[tuple[str, str]]:
    """(ours, paper) texts of a row's cells."""
    paper = built["paper"].get(exp, {})
    return [(fmt(*built["cells"][(exp, col)]), "-" if not np.isfinite(paper.get(col, np.nan)) else
             f"{paper[col]:.1f}") for col in COLUMNS]


def vs_paper_markdown(built: dict) -> str:
    lines = ["| training | " + " | ".join(f"{c} {REGION_NAMES[r]} {OURS_PAPER}" for c, r in COLUMNS) + " |",
             "|---" * (1 + len(COLUMNS)) + "|"]
    for exp in built["table"].rows:
        lines.append(f"| {built['notation'][exp]} | " + " | ".join(f"{o} ({p})" for o, p in _pairs(built, exp)) + " |")
    return (f"**{title(built)}: {OURS_PAPER}**\n\n{vs_paper_note(built['seeds'], built['table'].name)}\n\n"
            + "\n".join(lines) + "\n")


def vs_paper_html(built: dict) -> str:
    table = built["table"]
    groups = [("", 1)] + [(f"{c}: {OURS_PAPER}", 2) for c in CLASSES]  # the header says what a cell holds
    columns = ["Training"] + [REGION_NAMES[r] for _, r in COLUMNS]
    rows = [(f"{built['html_notation'][exp]} {code(exp)}", [f"{o} ({p})" for o, p in _pairs(built, exp)])
            for exp in table.rows]
    return render_page(HtmlTable(f"{title(built, html=True)}: {OURS_PAPER}",
                                 escape(vs_paper_note(built["seeds"], table.name)), columns, rows, groups,
                                 table.group_breaks))


def vs_paper_latex(built: dict) -> str:
    lines = [r"\begin{tabular}{l" + "rr" * len(COLUMNS) + "}", r"\toprule",
             " & " + " & ".join(rf"\multicolumn{{2}}{{c}}{{{c} {REGION_NAMES[r]}}}" for c, r in COLUMNS) + r" \\",
             "Training method & " + " & ".join(["ours & paper"] * len(COLUMNS)) + r" \\", r"\midrule"]
    for exp in built["table"].rows:
        cells = [c for o, p in _pairs(built, exp) for c in (o.replace("±", r"$\pm$"), "--" if p == "-" else p)]
        lines.append(built["tex_notation"][exp] + " & " + " & ".join(cells) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}"]
    return tex_comment(f"{title(built)}: {OURS_PAPER}. {vs_paper_note(built['seeds'], built['table'].name)}",
                       "\n".join(lines) + "\n")
