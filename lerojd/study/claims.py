"""The paper's findings as data (claims.yaml) and the rule that judges each on the study's confidence intervals.

A claim is a sentence of the paper (its `quote`, verbatim) that expects a `gain`, a `loss` or `no effect`,
tested as one or more parts. A part is one difference of test 3D AP in percentage points,
AP(experiment) - AP(baseline), for one detector, region and class, with its paired-bootstrap 95 % CI over
the test frames and the seeds that ran (lerojd.report.bootstrap; the same numbers as results/bootstrap.csv).

The verdict of a part (docs/protocol.md, section 9):
- gain: `reproduced` iff the CI lies above 0, `contradicted` iff it lies below 0, else `inconclusive`;
- loss: the mirror image;
- no effect: `reproduced` iff the CI lies within +-margin (the seed-noise scale, docs/protocol.md, section 7:
  2 AP points), else `contradicted` iff the CI excludes 0, else `inconclusive`. Within the margin wins: an
  effect too small to matter is no effect, even where the CI excludes 0;
- `not run` iff the study lacks the experiment or the baseline for that detector.

A claim's parts combine by its `combine` rule. `all` (the default: "consistently", "for all thin-out
methods"): contradicted if any part is; else not run if any part is not run (the claim is not tested
whole); else reproduced if every part is; else inconclusive. `any`: reproduced if any part is; else not run
if any part is not run; else contradicted if every part is; else inconclusive. A claim's own effect and CI
are those of its deciding part: the part least in the claim's favour (the lowest CI bound for a gain, the
highest for a loss, the widest for no effect), so that a reader sees which part failed.

Torch- and pandas-free: the workflow reads the claims while it plans (which comparisons to bootstrap).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import yaml

from lerojd.errors import ConfigError
from lerojd.io import safe_load_yaml

CLAIMS_FILE = Path(__file__).with_name("claims.yaml")
EXPECTS = ("gain", "loss", "no effect")
COMBINE = ("all", "any")
VERDICTS = ("reproduced", "contradicted", "inconclusive", "not run")
REGIONS = ("entire", "sr", "mr")
CLASSES = ("mAP", "Car", "Pedestrian", "Cyclist")
DETECTORS = ("pointpillars", "dsvt_p", "voxel_rcnn")


@dataclass(frozen=True)
class Part:
    experiment: str  # A of A - B
    baseline: str  # B
    detector: str
    region: str
    cls: str  # "class" in the file
    paper: float | None = None  # the paper's own difference, where its tables give both numbers

    @property
    def pair(self) -> tuple[str, str, str]:
        return self.detector, self.experiment, self.baseline


@dataclass(frozen=True)
class Claim:
    claim: str  # a short id
    section: str
    quote: str
    expects: str
    parts: tuple[Part, ...]
    combine: str = "all"
    note: str = ""


@dataclass(frozen=True)
class Effect:
    """A part's measured difference: point estimate and 95 % CI in AP points, over this many seeds."""

    diff: float
    ci_low: float
    ci_high: float
    seeds: int


@dataclass(frozen=True)
class PartResult:
    part: Part
    effect: Effect | None  # None: not run
    verdict: str


@dataclass(frozen=True)
class ClaimResult:
    claim: Claim
    parts: tuple[PartResult, ...]
    verdict: str
    deciding: PartResult | None  # the part least in the claim's favour among those that ran


def _fail(where: str, message: str):
    raise ConfigError(f"{where}: {message}")


def _part(data, where: str) -> Part:
    keys = {"experiment", "baseline", "detector", "region", "class", "paper"}
    if not isinstance(data, dict) or not {"experiment", "baseline", "detector", "region", "class"} <= set(data):
        _fail(where, "a part needs experiment, baseline, detector, region and class")
    if set(data) - keys:
        _fail(where, f"unknown key(s) {sorted(set(data) - keys)}")
    for key, allowed in (("detector", DETECTORS), ("region", REGIONS), ("class", CLASSES)):
        if data[key] not in allowed:
            _fail(where, f"{key} {data[key]!r} is not one of {', '.join(allowed)}")
    paper = data.get("paper")
    if paper is not None and not isinstance(paper, int | float):
        _fail(where, f"paper must be a number or null, got {paper!r}")
    return Part(str(data["experiment"]), str(data["baseline"]), data["detector"], data["region"], data["class"],
                None if paper is None else float(paper))


def parse_claims(doc, where: str = "claims") -> list[Claim]:
    """The claims of a parsed claims file (a list of mappings); ConfigError naming the claim and key."""
    if not isinstance(doc, list):
        _fail(where, "expected a list of claims")
    fields = {f.name for f in dataclasses.fields(Claim)}
    out, seen = [], set()
    for i, item in enumerate(doc):
        name = item.get("claim") if isinstance(item, dict) else None
        here = f"{where}: claim {name or i}"
        if not isinstance(item, dict) or not {"claim", "section", "quote", "expects", "parts"} <= set(item):
            _fail(here, "needs claim, section, quote, expects and parts")
        if set(item) - fields:
            _fail(here, f"unknown key(s) {sorted(set(item) - fields)}")
        if name in seen:
            _fail(here, "the id is used twice")
        seen.add(name)
        if item["expects"] not in EXPECTS:
            _fail(here, f"expects {item['expects']!r} is not one of {', '.join(EXPECTS)}")
        if item.get("combine", "all") not in COMBINE:
            _fail(here, f"combine {item['combine']!r} is not one of {', '.join(COMBINE)}")
        if not isinstance(item["parts"], list) or not item["parts"]:
            _fail(here, "parts must be a non-empty list")
        parts = tuple(_part(p, f"{here}, part {k + 1}") for k, p in enumerate(item["parts"]))
        out.append(Claim(str(name), str(item["section"]), str(item["quote"]).strip(), item["expects"], parts,
                         item.get("combine", "all"), str(item.get("note") or "").strip()))
    return out


def load_claims(path: str | Path = CLAIMS_FILE) -> tuple[float, list[Claim]]:
    """(no-effect margin in AP points, claims) of a claims file: {no_effect_margin: M, claims: [...]}."""
    try:
        doc = safe_load_yaml(Path(path).read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ConfigError(f"{path}: cannot read the claims: {err}") from None
    if not isinstance(doc, dict) or set(doc) != {"no_effect_margin", "claims"}:
        _fail(str(path), "expected the keys no_effect_margin and claims")
    margin = doc["no_effect_margin"]
    if not isinstance(margin, int | float) or margin <= 0:
        _fail(str(path), f"no_effect_margin must be a positive number of AP points, got {margin!r}")
    return float(margin), parse_claims(doc["claims"], str(path))


def part_verdict(expects: str, effect: Effect | None, margin: float) -> str:
    """The verdict of one part (module docstring)."""
    if effect is None:
        return "not run"
    low, high = effect.ci_low, effect.ci_high
    if expects == "no effect":
        if -margin <= low and high <= margin:
            return "reproduced"
        return "contradicted" if low > 0 or high < 0 else "inconclusive"
    above, below = low > 0, high < 0
    if expects == "loss":
        above, below = below, above
    return "reproduced" if above else "contradicted" if below else "inconclusive"


def combine(verdicts: list[str], rule: str = "all") -> str:
    """A claim's verdict from its parts' (module docstring)."""
    if not verdicts:
        raise ValueError("a claim has at least one part")
    if rule == "all":
        if "contradicted" in verdicts:
            return "contradicted"
        if "not run" in verdicts:
            return "not run"
        return "reproduced" if all(v == "reproduced" for v in verdicts) else "inconclusive"
    if rule == "any":
        if "reproduced" in verdicts:
            return "reproduced"
        if "not run" in verdicts:
            return "not run"
        return "contradicted" if all(v == "contradicted" for v in verdicts) else "inconclusive"
    raise ValueError(f"combine rule {rule!r} is not one of {', '.join(COMBINE)}")


def _unfavourable(expects: str, effect: Effect) -> float:
    """How far a part's CI lies against the claim (larger: less in its favour)."""
    if expects == "gain":
        return -effect.ci_low
    if expects == "loss":
        return effect.ci_high
    return max(abs(effect.ci_low), abs(effect.ci_high))


def judge(claims: list[Claim], effects: dict[tuple[str, str, str, str, str], Effect | None],
          margin: float) -> list[ClaimResult]:
    """Every claim's verdict. effects: (detector, experiment, baseline, region, class) -> Effect, or None
    where the study does not run the pair; a part missing from it is not run."""
    out = []
    for claim in claims:
        parts = []
        for part in claim.parts:
            effect = effects.get((*part.pair, part.region, part.cls))
            parts.append(PartResult(part, effect, part_verdict(claim.expects, effect, margin)))
        ran = [p for p in parts if p.effect is not None]
        deciding = max(ran, key=lambda p: _unfavourable(claim.expects, p.effect)) if ran else None
        out.append(ClaimResult(claim, tuple(parts), combine([p.verdict for p in parts], claim.combine), deciding))
    return out


def needed_pairs(claims: list[Claim], runs: dict[str, set[str]]) -> list[tuple[str, str, str]]:
    """(detector, experiment, baseline) of every part the study can compute: both experiments run for that
    detector (runs: detector -> its experiment ids), in claim order, each once."""
    out = []
    for claim in claims:
        for part in claim.parts:
            ids = runs.get(part.detector, set())
            if part.experiment in ids and part.baseline in ids and part.pair not in out:
                out.append(part.pair)
    return out
