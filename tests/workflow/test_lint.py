"""`snakemake --lint` finds nothing but the per-rule conda/container advice.

That advice is declined on purpose: every rule calls the one pinned `lerojd` package from `.venv/`
(pyproject.toml), so one environment serves all rules (environment.md says how to run it elsewhere).
"""

from __future__ import annotations

import re

from tests.support.workflow_helpers import snakemake, write_config

ACCEPTED = {"Specify a conda environment or container for each rule."}


def test_lint_clean(tmp_path):
    write_config(tmp_path, {})
    result = snakemake(tmp_path, "--lint", check=False)
    text = result.stdout + result.stderr
    lints = set(re.findall(r"^\s+\* (.+?):$", text, flags=re.MULTILINE))
    assert lints, "the linter printed no lint at all: did it run?\n" + text[-2000:]
    assert lints <= ACCEPTED, text[-4000:]
