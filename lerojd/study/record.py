"""The study of record: the configuration that made a results tree, kept inside the tree.

A results tree records the merged configuration of the run that built it (the config files and `--config`
overrides, with the schema's defaults: what the Snakefile validated) as `results/study.yaml`. Rule
`study_record` writes it, whenever the whole study or one of its stage targets is built; a run of a single
file does not rewrite it. Passed back as `--configfile results/study.yaml`, it plans exactly that study again,
so `lerojd verify` can print (and run) a rebuild that re-makes only what is damaged. A run whose
configuration differs from the record says so as it starts: the keys that differ (this module) and how many
outputs it re-makes (the workflow, once its plan is known). README, "When something goes wrong".

Pure functions on plain config dicts; no Snakemake, no torch.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from lerojd.errors import DataError
from lerojd.io import safe_load_yaml, write_text

RECORD = "study.yaml"  # inside the results folder: results/study.yaml

HEADER = """\
# The study of record: the configuration that made this results tree (the config files and --config
# overrides of its run, merged, with the schema's defaults), written by rule study_record. Plan exactly this
# study again (from the folder that holds results/):
#   .venv/bin/snakemake --cores all --configfile results/study.yaml
"""


def record_text(config: dict) -> str:
    """The record file's text: a comment on what it is, then the config as YAML (keys in their order)."""
    return HEADER + yaml.safe_dump(config, sort_keys=False, default_flow_style=False)


def write_record(path: str | Path, config: dict) -> None:
    write_text(path, record_text(config))


def read_record(path: str | Path) -> dict | None:
    """The recorded config, or None where the tree has no record; DataError for a file that is not one."""
    path = Path(path)
    if not path.is_file():
        return None
    try:
        config = safe_load_yaml(path.read_text())
    except (OSError, yaml.YAMLError) as err:
        raise DataError(f"{path}: not a study record ({err})") from None
    if not isinstance(config, dict):
        raise DataError(f"{path}: not a study record (a mapping of config keys)")
    return config


def flatten(config: dict, prefix: str = "") -> dict[str, object]:
    """Dotted key -> value of every leaf (a list is one value): {"a": {"b": 1}} -> {"a.b": 1}."""
    out = {}
    for key, value in config.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict) and value:
            out.update(flatten(value, f"{name}."))
        else:
            out[name] = value
    return out


MISSING = "(absent)"


def differences(recorded: dict, current: dict) -> list[tuple[str, object, object]]:
    """(dotted key, recorded value, current value) of every key whose value differs, in key order."""
    before, after = flatten(recorded), flatten(current)
    keys = sorted(set(before) | set(after))
    return [(k, before.get(k, MISSING), after.get(k, MISSING)) for k in keys
            if before.get(k, MISSING) != after.get(k, MISSING)]


def describe_differences(record_path: str | Path, diffs: list[tuple[str, object, object]], shown: int = 8) -> str:
    """One paragraph: which keys differ from the record and how to plan the recorded study instead."""
    lines = [f"  {key}: {_short(old)} -> {_short(new)}" for key, old, new in diffs[:shown]]
    if len(diffs) > shown:
        lines.append(f"  ... and {len(diffs) - shown} more")
    return (f"lerojd: this run's configuration differs from the study of record {record_path} in "
            f"{len(diffs)} key(s):\n" + "\n".join(lines) + "\n"
            f"  (outputs that depend on them are re-made; --configfile {record_path} plans the recorded study)")


def report_mismatch(record_path: str | Path, diffs: list[tuple[str, object, object]], shown: int = 4) -> str:
    """One line for `snakemake --report` under another configuration than the record's: a report of this one
    would list outputs the tree does not hold (Snakemake warns once per file), so say what to pass instead."""
    keys = ", ".join(key for key, _, _ in diffs[:shown]) + (f" and {len(diffs) - shown} more" if len(diffs) > shown
                                                            else "")
    return (f"lerojd: the results were made by another configuration ({keys} differ from the study of record "
            f"{record_path}); make their report with --configfile {record_path}")


def _short(value: object, width: int = 60) -> str:
    text = repr(value) if isinstance(value, str) else yaml.safe_dump(value, default_flow_style=True).strip()
    text = text.removesuffix("\n...").removesuffix(" ...")
    return text if len(text) <= width else text[:width - 3] + "..."
