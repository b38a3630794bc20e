"""Every digest a results tree records, checked at once, and what rebuilds each file that fails.

The stages record what they wrote (README, "When something goes wrong"): an index set's SHA-256 in the
`manifest.json` beside it, a checkpoint's content digest inside it, a prediction folder's file digests in its
SHA256SUMS.json. Each consumer refuses a file that no longer matches; this module finds all of them without
running anything, and says per file what rebuilds it:

- an output of a stage (an index set, a training's `weights.pt`, a prediction folder) is rebuilt by
  `snakemake --forcerun <that output>`, which re-runs its job and every job downstream of it. Deleting it is
  not enough: Snakemake sees the outputs made from it and plans nothing;
- an epoch checkpoint (`checkpoints/last.pt`, `best.pt`) is no output, only what a killed training resumes
  from (a finished run keeps none): it is removed, and the rebuild runs that training again, from the start
  of its stage (its `weights.pt` is a target of the rebuild);
- a run folder that a running command holds (lerojd.runtime.runlock) is not read: its files are being written. It is
  named, with the holder, and counted as not checked; temporary files (`.<name>.tmp*`) are never read.
- a run's hand-over folder (`handoff/`, lerojd.training.handoff) is not checked: the commands that use it check it and
  compute afresh from a corrupt one.

Also found: an output that is missing while what its job wrote beside it remains (a `weights.pt` deleted by
hand beside its `metrics.json`, an index set beside its manifest), which Snakemake would likewise never rebuild.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from lerojd.data.indexsets import IndexSet
from lerojd.errors import DataError
from lerojd.io import FOLDER_MANIFEST, REBUILD_HINT, verify_folder_manifest
from lerojd.runtime import runlock
from lerojd.training import checkpoint

INDEX_SET, INDEX_MANIFEST = "indices.npz", "manifest.json"  # lerojd dedup / thin: results/data/{base,thin/..}/
WEIGHTS, TRAIN_METRICS, CHECKPOINTS = "weights.pt", "metrics.json", "checkpoints"  # a run folder, results/runs/
# A run's hand-over folder (lerojd.training.handoff, workflow/rules/common.smk) is no output and is checked where it is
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
    busy: dict[Path, str] = field(default_factory=dict)  # run folder held by a running command -> its holder

    @property
    def forcerun(self) -> list[Path]:
        return sorted({f.rebuild for f in self.findings if f.rebuild is not None})

    @property
    def removals(self) -> list[Path]:
        return sorted({f.path for f in self.findings if f.rebuild is None})

    @property
    def retrain(self) -> list[Path]:
        """The weights of the trainings whose epoch checkpoints are removed: what rebuilds those runs."""
        return sorted({p.parent.parent / WEIGHTS for p in self.removals if is_epoch_checkpoint(p)})


def files(results: Path, pattern: str, busy: dict[Path, str]) -> list[Path]:
    """The files of `results` matching `pattern`, without temporary files and folders (a stage writes
    `.<name>.*` and renames it) and without the run folders in `busy`."""
    return [p for p in sorted(results.rglob(pattern))
            if not any(part.startswith(".") for part in p.relative_to(results).parts)
            and not any(p.is_relative_to(folder) for folder in busy)]


def busy_folders(results: Path) -> dict[Path, str]:
    """Folders whose lock (lerojd.runtime.runlock) a running command holds -> the holder."""
    out = {}
    for lock in sorted(results.rglob(runlock.LOCK_FILE)):
        who = runlock.holder(lock.parent)
        if who is not None:
            out[lock.parent] = who
    return out


def problem_of(err: DataError) -> str:
    """The refusal's text without its advice (the report gives the command itself)."""
    return str(err).removesuffix(f"; {REBUILD_HINT}")


def check_index_sets(results: Path, busy: dict[Path, str]) -> Iterator[Finding | None]:
    for manifest in files(results, INDEX_MANIFEST, busy):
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


def check_checkpoints(results: Path, busy: dict[Path, str]) -> Iterator[Finding | None]:
    for path in files(results, "*.pt", busy):
        try:
            checkpoint.load(path)
        except DataError as err:
            yield Finding(path, problem_of(err), None if is_epoch_checkpoint(path) else path)
        else:
            yield None
    for metrics in files(results, TRAIN_METRICS, busy):
        weights = metrics.with_name(WEIGHTS)
        if (metrics.parent / "train.log").exists() and not weights.exists():  # a training's run folder
            yield Finding(weights, f"{weights}: missing (its {metrics.name} and what was made from it remain)",
                          weights)


def check_prediction_folders(results: Path, busy: dict[Path, str]) -> Iterator[Finding | None]:
    for sums in files(results, FOLDER_MANIFEST, busy):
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
    findings, checked, busy = [], {}, busy_folders(results)
    for kind, check in CHECKS.items():
        outcomes = list(check(results, busy))
        checked[kind] = sum(1 for o in outcomes if o is None or o.path.exists())  # files read, not missing ones
        findings += [f for f in outcomes if f is not None]
    return Report(findings, checked, busy)
