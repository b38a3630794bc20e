"""What the workflow plans, job by job, without running anything: for many configurations in one process.

`plans(workdir, configfile, overrides_list)` runs this file in a fresh interpreter, which builds Snakemake's DAG of
every job (as `--forceall --dry-run` would) once per entry of `overrides_list` (a `--config` mapping each, on
top of `configfile`) and returns, per entry, {job key: {"rule", "shell", "params", "input"}} (the job key: its
outputs, or its rule's name for a job without outputs). One interpreter for all: the imports and the first
planning take about 10 s, each further planning about 1-2 s. Reads Snakemake's DAG objects (pinned
snakemake 9.27.1, pyproject.toml).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def plans(workdir: Path, configfile: Path, overrides_list: list[dict]) -> list[dict | str]:
    """Per entry the planned jobs, or the planning's error message (a str)."""
    request = json.dumps({"workdir": str(workdir), "configfile": str(configfile), "cases": overrides_list})
    done = subprocess.run([sys.executable, __file__], input=request, capture_output=True, text=True)
    if done.returncode != 0:
        raise AssertionError(f"planning failed:\n{done.stderr[-4000:]}")
    return json.loads(done.stdout.splitlines()[-1])


def _plan(api_module, settings, workdir: Path, configfile: Path, overrides: dict) -> dict:
    with api_module.SnakemakeApi(settings.OutputSettings(quiet={settings.Quietness.ALL})) as api:
        workflow_api = api.workflow(resource_settings=settings.ResourceSettings(cores=2),
                                    config_settings=settings.ConfigSettings(configfiles=[configfile],
                                                                            config=overrides),
                                    snakefile=REPO / "Snakefile", workdir=workdir)
        workflow_api.dag(settings.DAGSettings(forceall=True))
        workflow = workflow_api._workflow
        workflow._prepare_dag(forceall=True, ignore_incomplete=True, lock_warn_only=True, nolock=True)
        workflow._build_dag()
        return {" ".join(map(str, job.output)) or job.rule.name: {
            "rule": job.rule.name, "shell": job.shellcmd, "params": {k: str(v) for k, v in job.params.items()},
            "input": sorted(map(str, job.input))} for job in workflow.dag.jobs}


def _main() -> None:
    import snakemake.api as api_module
    import snakemake.settings.types as settings

    request = json.loads(sys.stdin.read())
    workdir, configfile = Path(request["workdir"]), Path(request["configfile"])
    workdir.mkdir(parents=True, exist_ok=True)
    out = []
    for overrides in request["cases"]:
        try:
            out.append(_plan(api_module, settings, workdir, configfile, overrides))
        except Exception as err:  # a refused configuration: its message
            out.append(f"{type(err).__name__}: {err}")
    print(json.dumps(out))


if __name__ == "__main__":
    _main()
