"""Every digest a results tree records, checked at once, and what rebuilds each file that fails.

The stages record what they wrote (README, "When something goes wrong"): an index set's SHA-256 in the
`manifest.json` beside it, a checkpoint's content digest inside it, a prediction folder's file digests in its
SHA256SUMS.json. Each consumer refuses a file that no longer matches; this module finds all of them without
running anything, and says per file what rebuilds it:

- an output of a stage (an index set, a training's `weights.pt`, a prediction folder) is rebuilt by
  `snakemake --forcerun <that output>`, which re-runs its job and every job downstream of it. Deleting it is
  not enough: Snakemake sees the outputs made from it and plans nothing;
- an epoch checkpoint (`checkpoints/last.pt`, `best.pt`) is no output, only what a killed training resumes
  from: it is removed, and the training then starts its stage afresh;
- a run's hand-over folder (`handoff/`, lerojd.handoff) is not checked: the commands that use it check it and
  compute afresh from a corrupt one.

Also found: an output that is missing while what its job wrote beside it remains (a `weights.pt` deleted by
hand beside its `metrics.json`, an index set beside its manifest), which Snakemake would likewise never rebuild.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from lerojd import checkpoint
from lerojd.data.indexsets import IndexSet
from lerojd.errors import DataError
from lerojd.io import FOLDER_MANIFEST, REBUILD_HINT, verify_folder_manifest

INDEX_SET, INDEX_MANIFEST = "indices.npz", "manifest.json"  # lerojd dedup / thin: results/data/{base,thin/..}/
WEIGHTS, TRAIN_METRICS, CHECKPOINTS = "weights.pt", "metrics.json", "checkpoints"  # a run folder, results/runs/
# A run's hand-over folder (lerojd.handoff, workflow/rules/common.smk) is no output and is checked where it is
# used: `lerojd predict` / `evaluate` compute afresh from a corrupt one. So it is not checked here.
HANDOFF = "handoff"


@dataclass(frozen=True)
class Finding:
    """One file that fails its check: `problem` says why; `rebuild` is the output to force (a file or a folder
    output), or None for a file that is no output and is removed instead."""

    path: Path
    problem: str
    rebuild: Path | None


@dataclass
class Report:
    findings: list[Finding]
    checked: dict[str, int]  # kind -> how many were checked

    @property
    def forcerun(self) -> list[Path]:
        return sorted({f.rebuild for f in self.findings if f.rebuild is not None})

    @property
    def removals(self) -> list[Path]:
        return sorted({f.path for f in self.findings if f.rebuild is None})


def problem_of(err: DataError) -> str:
    """The refusal's text without its advice (the report gives the command itself)."""
    return str(err).removesuffix(f"; {REBUILD_HINT}")


def check_index_sets(results: Path) -> Iterator[Finding | None]:
    for manifest in sorted(results.rglob(INDEX_MANIFEST)):
        path = manifest.with_name(INDEX_SET)
        if not path.exists():
            yield Finding(path, f"{path}: missing (its {manifest.name} remains)", path)
            continue
        try:
            json.loads(manifest.read_text())
            IndexSet.load(path)  # checks the bytes against the manifest, then the format
        except ValueError as err:
            yield Finding(path, f"{manifest}: not a manifest ({err})", path)
        except DataError as err:
            yield Finding(path, problem_of(err), path)
        else:
            yield None


def is_epoch_checkpoint(path: Path) -> bool:
    return path.parent.name == CHECKPOINTS


def check_checkpoints(results: Path) -> Iterator[Finding | None]:
    for path in sorted(results.rglob("*.pt")):
        try:
            checkpoint.load(path)
        except DataError as err:
            yield Finding(path, problem_of(err), None if is_epoch_checkpoint(path) else path)
        else:
            yield None
    for metrics in sorted(results.rglob(TRAIN_METRICS)):
        weights = metrics.with_name(WEIGHTS)
        if (metrics.parent / "train.log").exists() and not weights.exists():  # a training's run folder
            yield Finding(weights, f"{weights}: missing (its {metrics.name} and what was made from it remain)",
                          weights)


def check_prediction_folders(results: Path) -> Iterator[Finding | None]:
    for sums in sorted(results.rglob(FOLDER_MANIFEST)):
        if sums.parent.parent.name == HANDOFF:
            continue
        try:
            verify_folder_manifest(sums.parent)
        except DataError as err:
            yield Finding(sums.parent, problem_of(err), sums.parent)
        else:
            yield None


CHECKS = {"index sets": check_index_sets, "checkpoints": check_checkpoints,
          "prediction folders": check_prediction_folders}


def verify(results: str | Path) -> Report:
    """Check every recorded digest under `results`; paths in the report are `results`-relative as given."""
    results = Path(results)
    if not results.is_dir():
        raise DataError(f"{results}: no such folder (the results tree of a workflow directory)")
    findings, checked = [], {}
    for kind, check in CHECKS.items():
        outcomes = list(check(results))
        checked[kind] = sum(1 for o in outcomes if o is None or o.path.exists())  # files read, not missing ones
        findings += [f for f in outcomes if f is not None]
    return Report(findings, checked)
