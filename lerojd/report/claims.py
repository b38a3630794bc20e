"""The reproduction verdicts: each claim of the paper (lerojd.study.claims) with our effect, its 95 % CI, the
seeds behind it and a verdict, as results/paper/claims.{csv,md,html} (one row per claim) and
claims_parts.csv (one row per part, so that a reader sees which part decided).

The effects are the paired-bootstrap rows of `lerojd bootstrap` (results/bootstrap.csv and the claims' own
comparisons): test 3D AP, experiment minus baseline.
"""

from __future__ import annotations

from html import escape

import pandas as pd

from lerojd.report.cells import REGION_NAMES
from lerojd.report.html import HtmlTable, render_page
from lerojd.study.claims import VERDICTS, ClaimResult, Effect, Part
from lerojd.study.notation import experiment_chain, notation

COLUMNS = ["claim", "section", "quote", "comparison", "expects", "paper", "ours", "ci_low", "ci_high", "seeds",
           "verdict", "parts"]
PART_COLUMNS = ["claim", "part", "comparison", "detector", "experiment", "baseline", "region", "class", "paper",
                "ours", "ci_low", "ci_high", "seeds", "verdict"]
DETECTOR_NAMES = {"pointpillars": "PointPillars", "dsvt_p": "DSVT-P", "voxel_rcnn": "Voxel R-CNN"}


def verdict_rule(margin: float) -> str:
    """The rule, in words, for the tables' notes (lerojd.study.claims states it in full)."""
    return (f"Effect: test 3D AP [points] of the experiment minus its baseline; 95 % CI: paired bootstrap over "
            f"test frames and the seeds that ran. gain / loss: reproduced iff the CI excludes 0 on the paper's "
            f"side, contradicted iff on the other side, else inconclusive. no effect: reproduced iff the CI lies "
            f"within ±{margin:g} points (the seed-noise scale), else contradicted iff it excludes 0, else "
            "inconclusive. not run: the study lacks an experiment the comparison needs. A claim with several "
            "parts is contradicted if any part is, not run if any part is not run, reproduced only if every "
            "part is ('any' claims: if one is); its effect and CI are those of its least favourable part.")


def effects_from_bootstrap(rows: pd.DataFrame) -> dict[tuple[str, str, str, str, str], Effect]:
    """(detector, experiment, baseline, region, class) -> Effect of the 3D rows of bootstrap CSVs."""
    return {(r["detector"], r["experiment"], r["baseline"], r["region"], r["class"]):
            Effect(float(r["diff"]), float(r["ci_low"]), float(r["ci_high"]), int(r["seeds"]))
            for r in rows[rows["kind"] == "3d"].to_dict("records")}


def part_name(part: Part, manifest: dict, style: str = "text") -> str:
    """'RL^MSTM_{1-1/16 / vox} -> R - R^SSTM, PointPillars, SR, mAP' in the paper's notation."""
    by_id = {e["id"]: e for e in manifest["experiments"]}

    def name(exp_id: str) -> str:
        exp = by_id.get(exp_id)  # an experiment the study does not run: its chain from the id's grammar
        return notation(*((exp["chain"], exp["method"]) if exp else experiment_chain(exp_id)), style)

    return (f"{name(part.experiment)} − {name(part.baseline)}, {DETECTOR_NAMES[part.detector]}, "
            f"{REGION_NAMES[part.region]}, {part.cls}")


def _number(value: float | None) -> str:
    """'+1.2'; a nonzero value that rounds to 0 keeps its sign with one more digit ('-0.02', not '-0.0'), since
    the side of 0 a CI bound lies on decides the verdict."""
    if value is None:
        return ""
    text = f"{value:+.1f}"
    return f"{value:+.2f}" if value != 0 and text in ("+0.0", "-0.0") else text


def claims_frame(results: list[ClaimResult], manifest: dict) -> pd.DataFrame:
    rows = []
    for r in results:
        d = r.deciding
        e = d.effect if d else None
        rows.append({"claim": r.claim.claim, "section": r.claim.section, "quote": r.claim.quote,
                     "comparison": part_name(d.part, manifest) if d else part_name(r.claim.parts[0], manifest),
                     "expects": r.claim.expects, "paper": (d or r.parts[0]).part.paper,
                     "ours": e.diff if e else None, "ci_low": e.ci_low if e else None,
                     "ci_high": e.ci_high if e else None, "seeds": e.seeds if e else None, "verdict": r.verdict,
                     "parts": len(r.parts)})
    return pd.DataFrame(rows, columns=COLUMNS)


def parts_frame(results: list[ClaimResult], manifest: dict) -> pd.DataFrame:
    rows = []
    for r in results:
        for k, p in enumerate(r.parts, start=1):
            e = p.effect
            rows.append({"claim": r.claim.claim, "part": k, "comparison": part_name(p.part, manifest),
                         "detector": p.part.detector, "experiment": p.part.experiment, "baseline": p.part.baseline,
                         "region": p.part.region, "class": p.part.cls, "paper": p.part.paper,
                         "ours": e.diff if e else None, "ci_low": e.ci_low if e else None,
                         "ci_high": e.ci_high if e else None, "seeds": e.seeds if e else None,
                         "verdict": p.verdict})
    return pd.DataFrame(rows, columns=PART_COLUMNS)


def tally(results: list[ClaimResult]) -> str:
    counts = {v: sum(r.verdict == v for r in results) for v in VERDICTS}
    return ", ".join(f"{n} {v}" for v, n in counts.items() if n)


def _ours(e: Effect | None) -> str:
    return "" if e is None else f"{_number(e.diff)} [{_number(e.ci_low)}, {_number(e.ci_high)}]"


def to_markdown(results: list[ClaimResult], manifest: dict, margin: float) -> str:
    lines = ["**Reproduction verdicts: the paper's claims on this study**", "",
             f"{tally(results)} of {len(results)} claims. {verdict_rule(margin)}", "",
             "| claim | section | expects | paper | ours [95% CI] | seeds | verdict |", "|---" * 7 + "|"]
    for r in results:
        e = r.deciding.effect if r.deciding else None
        paper = _number((r.deciding or r.parts[0]).part.paper)
        lines.append(f"| `{r.claim.claim}` | {r.claim.section} | {r.claim.expects} | {paper} | {_ours(e)} | "
                     f"{e.seeds if e else ''} | **{r.verdict}** |")
    lines += ["", "Each claim, its sentence and its parts (the deciding part marked ◀):", ""]
    for r in results:
        lines.append(f"- **`{r.claim.claim}`** ({r.claim.section}, {r.verdict}): “{r.claim.quote}”")
        for p in r.parts:
            mark = " ◀" if r.deciding is p else ""
            lines.append(f"  - {part_name(p.part, manifest)}: paper {_number(p.part.paper) or 'n/a'}, ours "
                         f"{_ours(p.effect) or 'not run'} → {p.verdict}{mark}")
    return "\n".join(lines) + "\n"


def _badge(verdict: str) -> str:
    """The verdict as a coloured label (lerojd.report.html's style: green, red, grey, plain)."""
    return f'<span class="verdict {verdict.replace(" ", "-")}">{verdict}</span>'


def to_html(results: list[ClaimResult], manifest: dict, margin: float) -> str:
    rows = []
    for r in results:
        e = r.deciding.effect if r.deciding else None
        parts = "<br>".join(f"{'◀ ' if r.deciding is p else ''}{escape(part_name(p.part, manifest))}: "
                            f"{escape(_ours(p.effect) or 'not run')} ({p.verdict})" for p in r.parts)
        rows.append((f"<b>{escape(r.claim.claim)}</b><br><small>{escape(r.claim.section)}</small>",
                     [f"<q>{escape(r.claim.quote)}</q>", escape(r.claim.expects),
                      _number((r.deciding or r.parts[0]).part.paper), f'<span class="nowrap">{escape(_ours(e))}</span>',
                      str(e.seeds) if e else "", _badge(r.verdict),
                      f"<details><summary>{len(r.parts)} part(s)</summary>{parts}</details>"]))
    table = HtmlTable("Reproduction verdicts: the paper's claims on this study",
                      escape(f"{tally(results)} of {len(results)} claims. {verdict_rule(margin)}"),
                      ["Claim", "The paper says", "Expects", "Paper", "Ours [95 % CI]", "Seeds", "Verdict",
                       "Parts"], rows, wrap=True)
    return render_page(table)
