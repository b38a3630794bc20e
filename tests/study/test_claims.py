"""The reproduction verdicts (lerojd.study.claims): every verdict of a part and every combination rule on
synthetic effects whose verdict is known, the claims file's strict loader, and the package's claims against
the paper's text and the study's experiment grammar."""

import re
from pathlib import Path

import pytest
import yaml

from lerojd.errors import ConfigError
from lerojd.study.claims import (
    CLAIMS_FILE,
    Claim,
    Effect,
    Part,
    combine,
    judge,
    load_claims,
    needed_pairs,
    parse_claims,
    part_verdict,
)

MARGIN = 2.0


def effect(low, high, diff=None):
    return Effect((low + high) / 2 if diff is None else diff, low, high, 3)


@pytest.mark.parametrize(("expects", "low", "high", "verdict"), [
    ("gain", 0.1, 5.0, "reproduced"),
    ("gain", -5.0, -0.1, "contradicted"),
    ("gain", -1.0, 3.0, "inconclusive"),
    ("gain", 0.0, 3.0, "inconclusive"),  # a CI touching 0 does not exclude it
    ("loss", -5.0, -0.1, "reproduced"),
    ("loss", 0.1, 5.0, "contradicted"),
    ("loss", -3.0, 1.0, "inconclusive"),
    ("no effect", -1.9, 1.9, "reproduced"),
    ("no effect", -2.0, 2.0, "reproduced"),  # the margin's bounds are within it
    ("no effect", 0.5, 1.5, "reproduced"),  # excludes 0 but too small to matter: within the margin wins
    ("no effect", 0.5, 4.0, "contradicted"),
    ("no effect", -6.0, -2.5, "contradicted"),
    ("no effect", -3.0, 1.0, "inconclusive"),
    ("no effect", -0.5, 2.1, "inconclusive"),
])
def test_part_verdict(expects, low, high, verdict):
    assert part_verdict(expects, effect(low, high), MARGIN) == verdict


def test_part_verdict_uses_the_margin_it_is_given():
    assert part_verdict("no effect", effect(-2.5, 2.5), 3.0) == "reproduced"
    assert part_verdict("no effect", effect(-2.5, 2.5), 2.0) == "inconclusive"


@pytest.mark.parametrize("expects", ["gain", "loss", "no effect"])
def test_a_part_without_effect_is_not_run(expects):
    assert part_verdict(expects, None, MARGIN) == "not run"


@pytest.mark.parametrize(("verdicts", "all_rule", "any_rule"), [
    (["reproduced"], "reproduced", "reproduced"),
    (["reproduced", "reproduced"], "reproduced", "reproduced"),
    (["reproduced", "inconclusive"], "inconclusive", "reproduced"),
    (["reproduced", "contradicted"], "contradicted", "reproduced"),
    (["reproduced", "not run"], "not run", "reproduced"),
    (["contradicted", "not run"], "contradicted", "not run"),
    (["inconclusive", "not run"], "not run", "not run"),
    (["contradicted", "contradicted"], "contradicted", "contradicted"),
    (["contradicted", "inconclusive"], "contradicted", "inconclusive"),
    (["inconclusive", "inconclusive"], "inconclusive", "inconclusive"),
    (["not run", "not run"], "not run", "not run"),
])
def test_combine(verdicts, all_rule, any_rule):
    assert combine(verdicts, "all") == all_rule
    assert combine(verdicts, "any") == any_rule
    assert combine(list(reversed(verdicts)), "all") == all_rule  # order does not matter


def test_combine_refuses_no_parts_and_unknown_rules():
    with pytest.raises(ValueError, match="at least one part"):
        combine([], "all")
    with pytest.raises(ValueError, match="'most'"):
        combine(["reproduced"], "most")


def _claim(expects, n_parts, rule="all"):
    parts = tuple(Part(f"exp{k}", "base", "pointpillars", "sr", "mAP") for k in range(n_parts))
    return Claim("c", "Sec. 4", "a sentence", expects, parts, rule)


def _effects(claim, cis):
    """The parts' effects from CIs; a part beyond the list (or a None) has none."""
    return {(*p.pair, p.region, p.cls): effect(*ci) for p, ci in zip(claim.parts, cis, strict=False) if ci is not None}


def test_judge_names_the_least_favourable_part_of_a_gain():
    claim = _claim("gain", 3)
    (result,) = judge([claim], _effects(claim, [(1.0, 4.0), (-0.5, 3.0), (2.0, 6.0)]), MARGIN)
    assert [p.verdict for p in result.parts] == ["reproduced", "inconclusive", "reproduced"]
    assert result.verdict == "inconclusive"
    assert result.deciding.part.experiment == "exp1"  # the lowest lower bound


def test_judge_names_the_least_favourable_part_of_a_loss_and_of_no_effect():
    loss = _claim("loss", 2)
    (result,) = judge([loss], _effects(loss, [(-5.0, -1.0), (-4.0, -0.5)]), MARGIN)
    assert result.verdict == "reproduced" and result.deciding.part.experiment == "exp1"  # the highest upper bound
    none = _claim("no effect", 3)
    (result,) = judge([none], _effects(none, [(-1.0, 1.0), (-1.5, 0.5), (0.0, 1.8)]), MARGIN)
    assert result.verdict == "reproduced" and result.deciding.part.experiment == "exp2"  # the farthest bound


def test_judge_a_part_missing_from_the_effects_is_not_run_and_never_decides():
    claim = _claim("gain", 2)
    (result,) = judge([claim], _effects(claim, [(1.0, 2.0)]), MARGIN)  # the second part has no effect
    assert [p.verdict for p in result.parts] == ["reproduced", "not run"]
    assert result.verdict == "not run" and result.deciding.part.experiment == "exp0"
    (result,) = judge([claim], {}, MARGIN)
    assert result.verdict == "not run" and result.deciding is None


def test_judge_reads_each_part_by_detector_region_and_class():
    parts = (Part("a", "b", "pointpillars", "sr", "mAP"), Part("a", "b", "dsvt_p", "mr", "Car"))
    claim = Claim("c", "s", "q", "gain", parts)
    effects = {("pointpillars", "a", "b", "sr", "mAP"): effect(1, 2), ("dsvt_p", "a", "b", "mr", "Car"): effect(-2, -1),
               ("dsvt_p", "a", "b", "sr", "Car"): effect(1, 2)}
    (result,) = judge([claim], effects, MARGIN)
    assert [p.verdict for p in result.parts] == ["reproduced", "contradicted"]


def test_needed_pairs_are_those_both_of_whose_experiments_ran_for_the_detector():
    parts = (Part("a", "b", "pointpillars", "sr", "mAP"), Part("a", "b", "pointpillars", "mr", "mAP"),
             Part("c", "b", "pointpillars", "sr", "mAP"), Part("a", "b", "dsvt_p", "sr", "mAP"))
    claims = [Claim("c", "s", "q", "gain", parts)]
    assert needed_pairs(claims, {"pointpillars": {"a", "b"}, "dsvt_p": {"a"}}) == [("pointpillars", "a", "b")]
    assert needed_pairs(claims, {"pointpillars": {"a", "b", "c"}, "dsvt_p": {"a", "b"}}) == [
        ("pointpillars", "a", "b"), ("pointpillars", "c", "b"), ("dsvt_p", "a", "b")]


GOOD = {"claim": "x", "section": "Sec. 4", "quote": "q", "expects": "gain",
        "parts": [{"experiment": "a", "baseline": "b", "detector": "pointpillars", "region": "sr", "class": "mAP"}]}


@pytest.mark.parametrize(("change", "message"), [
    ({"expects": "win"}, "claim x: expects 'win' is not one of gain, loss, no effect"),
    ({"combine": "most"}, "claim x: combine 'most' is not one of all, any"),
    ({"parts": []}, "claim x: parts must be a non-empty list"),
    ({"colour": "red"}, "claim x: unknown key(s) ['colour']"),
    ({"parts": [{**GOOD["parts"][0], "region": "far"}]}, "claim x, part 1: region 'far' is not one of entire, sr, mr"),
    ({"parts": [{**GOOD["parts"][0], "class": "Truck"}]}, "claim x, part 1: class 'Truck' is not one of"),
    ({"parts": [{**GOOD["parts"][0], "detector": "yolo"}]}, "claim x, part 1: detector 'yolo' is not one of"),
    ({"parts": [{**GOOD["parts"][0], "paper": "big"}]}, "claim x, part 1: paper must be a number or null"),
    ({"parts": [{"experiment": "a"}]}, "claim x, part 1: a part needs experiment, baseline, detector"),
])
def test_parse_claims_names_the_claim_and_key(change, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        parse_claims([{**GOOD, **change}], "f.yaml")


def test_parse_claims_refuses_a_twice_used_id_and_a_missing_key():
    with pytest.raises(ConfigError, match="claim x: the id is used twice"):
        parse_claims([GOOD, GOOD])
    with pytest.raises(ConfigError, match="claim x: needs claim, section, quote, expects and parts"):
        parse_claims([{k: v for k, v in GOOD.items() if k != "quote"}])


def test_load_claims_checks_the_file(tmp_path):
    path = tmp_path / "claims.yaml"
    path.write_text(yaml.safe_dump({"no_effect_margin": 1.5, "claims": [GOOD]}))
    margin, claims = load_claims(path)
    assert margin == 1.5 and claims[0].parts[0] == Part("a", "b", "pointpillars", "sr", "mAP")
    path.write_text(yaml.safe_dump({"no_effect_margin": -1, "claims": [GOOD]}))
    with pytest.raises(ConfigError, match=f"{re.escape(str(path))}: no_effect_margin must be a positive number"):
        load_claims(path)
    path.write_text(yaml.safe_dump({"claims": [GOOD]}))
    with pytest.raises(ConfigError, match="expected the keys no_effect_margin and claims"):
        load_claims(path)
    with pytest.raises(ConfigError, match="cannot read the claims"):
        load_claims(tmp_path / "none.yaml")


def test_the_package_claims_load_and_cover_the_paper():
    margin, claims = load_claims(CLAIMS_FILE)
    assert margin == 2.0  # docs/protocol.md, section 9
    assert 15 <= len(claims) <= 30
    assert {"Abstract", "Sec. 4.2", "Sec. 4.3", "Sec. 4.4", "Sec. 4.5", "Supp. D"} <= {c.section for c in claims}
    assert {p.detector for c in claims for p in c.parts} == {"pointpillars", "dsvt_p", "voxel_rcnn"}
    for claim in claims:
        assert all(p.experiment != p.baseline for p in claim.parts), claim.claim


EXCERPT = Path(__file__).resolve().parents[1] / "support" / "data" / "lerojd_paper_claims_excerpt.tex"
# The paper's notation, which a quote writes as text (RL^MSTM_{1-1/16 / vox} -> R) and the source as LaTeX.
NOTATION = re.compile(r"[A-Z]+\^[A-Za-z]+(?:_\{[^}]*\}|_\S+)?(?: -> R)?")


def test_every_quote_is_the_paper_verbatim_outside_its_notation():
    source = re.sub(r"\s+", " ", EXCERPT.read_text())
    _, claims = load_claims(CLAIMS_FILE)
    for claim in claims:
        pieces = [p.strip(" ,.") for p in NOTATION.split(claim.quote)]
        assert pieces[0], claim.claim
        for piece in pieces:
            if len(piece) > 15:
                assert piece in source, f"{claim.claim}: {piece!r}"


def _command(args):
    from lerojd.cli import main

    return main(["claims", *map(str, args)])


def _claims_file(tmp_path):
    path = tmp_path / "claims.yaml"
    parts = [{"experiment": "mstm-RL-voxel-f16-R", "baseline": "sstm-R", "detector": "pointpillars",
              "region": r, "class": "mAP", "paper": p} for r, p in (("sr", 3.5), ("mr", 1.0))]
    path.write_text(yaml.safe_dump({"no_effect_margin": 2.0, "claims": [
        {"claim": "mstm-gain", "section": "Sec. 4.3", "quote": "MSTM helps.", "expects": "gain", "parts": parts},
        {"claim": "dsvt", "section": "Sec. 4.5", "quote": "So does DSVT-P.", "expects": "gain",
         "parts": [{**parts[0], "detector": "dsvt_p"}]}]}, sort_keys=False))
    return path


def _manifest(tmp_path, ids):
    path = tmp_path / "experiments.json"
    chains = {"sstm-R": (["R"], "sstm"), "mstm-RL-voxel-f16-R": (
        ["RL-f1", "RL-voxel-f2", "RL-voxel-f4", "RL-voxel-f8", "RL-voxel-f16", "R"], "mstm")}
    path.write_text(__import__("json").dumps({"runs_dir": "results/runs", "detectors": ["pointpillars"], "seeds": [0],
                                              "experiments": [{"id": i, "chain": chains[i][0], "method": chains[i][1],
                                                               "detectors": ["pointpillars"]} for i in ids]}))
    return path


def _bootstrap(tmp_path, rows):
    import pandas as pd

    path = tmp_path / "bootstrap.csv"
    pd.DataFrame([{"comparison": "table2", "detector": "pointpillars", "experiment": "mstm-RL-voxel-f16-R",
                   "baseline": "sstm-R", "region": r, "class": "mAP", "kind": k, "diff": d, "ci_low": lo,
                   "ci_high": hi, "resamples": 100, "seeds": 1} for r, k, d, lo, hi in rows]).to_csv(path, index=False)
    return path


def test_the_command_writes_every_verdict_table(tmp_path):
    import pandas as pd

    boot = _bootstrap(tmp_path, [("sr", "3d", 4.0, 1.0, 7.0), ("mr", "3d", 1.0, -2.0, 4.0),
                                 ("mr", "bev", 9.0, 8.0, 10.0)])  # BEV rows are not what claims rest on
    out = tmp_path / "paper"
    assert _command(["--experiments", _manifest(tmp_path, ["sstm-R", "mstm-RL-voxel-f16-R"]), "--bootstrap", boot,
                     "--claims", _claims_file(tmp_path), "--out-dir", out]) == 0
    table = pd.read_csv(out / "claims.csv")
    assert list(table["claim"]) == ["mstm-gain", "dsvt"]
    assert list(table["verdict"]) == ["inconclusive", "not run"]
    first = table.iloc[0]
    assert (first["ours"], first["ci_low"], first["ci_high"], first["paper"]) == (1.0, -2.0, 4.0, 1.0)  # the MR part
    assert first["comparison"] == "RL^MSTM_{1-1/16 / vox} -> R − R^SSTM, PointPillars, MR, mAP"
    parts = pd.read_csv(out / "claims_parts.csv")
    assert list(parts["verdict"]) == ["reproduced", "inconclusive", "not run"]
    md = (out / "claims.md").read_text()
    assert "1 inconclusive, 1 not run of 2 claims" in md and "within ±2 points" in md
    assert "+1.0 [-2.0, +4.0]" in md and "→ inconclusive ◀" in md
    assert "<q>MSTM helps.</q>" in (out / "claims.html").read_text()


def test_the_command_refuses_a_pair_that_ran_without_bootstrap_rows(tmp_path, capsys):
    boot = _bootstrap(tmp_path, [("sr", "bev", 4.0, 1.0, 7.0)])
    out = tmp_path / "paper"
    assert _command(["--experiments", _manifest(tmp_path, ["sstm-R", "mstm-RL-voxel-f16-R"]), "--bootstrap", boot,
                     "--claims", _claims_file(tmp_path), "--out-dir", out]) == 2
    assert "no bootstrap rows for mstm-RL-voxel-f16-R - sstm-R (pointpillars), which the study ran" in (
        capsys.readouterr().err)
    assert not out.exists()
    # a study without the MSTM chain: the claim is not run, no bootstrap needed
    assert _command(["--experiments", _manifest(tmp_path, ["sstm-R"]), "--bootstrap", boot,
                     "--claims", _claims_file(tmp_path), "--out-dir", out]) == 0
    assert set(__import__("pandas").read_csv(out / "claims.csv")["verdict"]) == {"not run"}


def test_a_bound_that_rounds_to_zero_keeps_its_side():
    from lerojd.report.claims import _ours

    assert _ours(Effect(-4.6, -7.04, -0.02, 1)) == "-4.6 [-7.0, -0.02]"
    assert _ours(Effect(0.0, -1.0, 0.04, 1)) == "+0.0 [-1.0, +0.04]"


def test_every_detector_of_an_experiment_counts_as_having_run_it(tmp_path, capsys):
    import json

    manifest = _manifest(tmp_path, ["sstm-R", "mstm-RL-voxel-f16-R"])
    data = json.loads(manifest.read_text())
    data["detectors"] = ["pointpillars", "dsvt_p"]
    for exp in data["experiments"]:
        exp["detectors"] = ["pointpillars", "dsvt_p"]
    manifest.write_text(json.dumps(data))
    boot = _bootstrap(tmp_path, [("sr", "3d", 4.0, 1.0, 7.0), ("mr", "3d", 1.0, -2.0, 4.0)])  # PointPillars' only
    assert _command(["--experiments", manifest, "--bootstrap", boot, "--claims", _claims_file(tmp_path),
                     "--out-dir", tmp_path / "paper"]) == 2
    assert "no bootstrap rows for mstm-RL-voxel-f16-R - sstm-R (dsvt_p)" in capsys.readouterr().err


def test_a_study_without_comparisons_gathers_an_empty_table_that_the_claims_read(tmp_path):
    import pandas as pd

    from lerojd.cli import main

    empty = tmp_path / "bootstrap.csv"
    assert main(["bootstrap", "--gather", "--out", str(empty)]) == 0  # no comparison CSVs at all
    assert list(pd.read_csv(empty).columns)[:3] == ["comparison", "detector", "experiment"] and not len(
        pd.read_csv(empty))
    assert _command(["--experiments", _manifest(tmp_path, ["sstm-R"]), "--bootstrap", empty,
                     "--claims", _claims_file(tmp_path), "--out-dir", tmp_path / "paper"]) == 0
    assert set(pd.read_csv(tmp_path / "paper/claims.csv")["verdict"]) == {"not run"}


def test_a_part_the_study_does_not_run_is_named_in_the_papers_notation_too():
    from lerojd.report.claims import part_name

    part = Part("mstm-L-random-f8-RL-f16-R", "sstm-R", "pointpillars", "mr", "mAP")
    ran = {"experiments": [{"id": "sstm-R", "chain": ["R"], "method": "sstm"}]}
    assert part_name(part, ran) == "L^MSTM_{1-1/16 / rand} -> R − R^SSTM, PointPillars, MR, mAP"


def test_every_part_of_the_package_claims_names_an_experiment_of_the_grammar():
    from lerojd.study.notation import experiment_chain

    _, claims = load_claims(CLAIMS_FILE)
    for claim in claims:
        for part in claim.parts:
            for exp_id in (part.experiment, part.baseline):
                experiment_chain(exp_id)  # raises for an id no study can run
