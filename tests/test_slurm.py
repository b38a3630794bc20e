"""The workflow on a real SLURM cluster (tests/slurm_cluster.py) through `--workflow-profile workflow/profiles/slurm`:
its results equal a local run's, and the profile maps every rule to the right kind of job."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import torch
import yaml

from tests.slurm_cluster import slurm_cluster  # noqa: F401 (the fixture)
from tests.workflow_helpers import REPO, snakemake, write_config

PROFILE = REPO / "workflow/profiles/slurm"
RUN = "results/runs/pointpillars/sstm-R/seed0"
TARGET = f"{RUN}/test_metrics.json"

# The test cluster has no GPU and two CPUs: the profile's GPU requests and its 8-thread jobs would never be
# scheduled there, so they are replaced (command-line values replace the profile's whole list). One thread
# per training, as locally, so that both runs compute bit for bit the same. The first status check comes
# after 2 s instead of 40 s.
GPU_LESS = (
    "--set-threads", "dedup=2", "thin=2", "train=1", "predict=1",
    "--set-resources", "train:gpu=0", "train:slurm_partition=cpu", "train:mem_mb=4000", "train:runtime=20",
    "predict:gpu=0", "predict:slurm_partition=cpu", "predict:mem_mb=4000", "predict:runtime=20",
    "--slurm-init-seconds-before-status-checks", "2",
)


def tiny_study(directory: Path) -> None:
    train = yaml.safe_load((REPO / "config/train/small.yaml").read_text())
    train.update(max_epochs_first=2, min_epochs=1, patience=1)
    (directory / "train.yaml").write_text(yaml.safe_dump(train))
    write_config(directory, {
        "data": {"synth": {"frames": 24, "seed": 1}},
        "thinout": {"strategies": ["voxel"], "denominators": [1, 2]},
        "figures": {"thinout_denominators": [1, 2]},
        "experiments": {"families": ["sstm"], "sstm": {"modalities": []}},
        "training": {"config": str(directory / "train.yaml")},
    })


def run_outputs(directory: Path) -> dict:
    """What a run computed: metrics without wall times and devices, final weights, prediction files."""
    run = directory / RUN
    metrics = json.loads((run / "metrics.json").read_text())
    for key in ("wall_time_s", "device", "code_version"):
        metrics.pop(key)
    weights = torch.load(run / "weights.pt", weights_only=True)["model"]
    return {
        "metrics": metrics,
        "test_metrics": json.loads((run / "test_metrics.json").read_text()),
        "weights": {k: v.tolist() for k, v in weights.items()},
        "predictions": {p.name: p.read_text() for p in sorted((run / "predictions/test").iterdir())},
    }


@pytest.mark.slurm
@pytest.mark.slow
def test_tiny_study_on_slurm_equals_a_local_run(slurm_cluster, tmp_path, monkeypatch):  # noqa: F811
    local, cluster = tmp_path / "local", tmp_path / "cluster"
    for directory in (local, cluster):
        directory.mkdir()
        tiny_study(directory)
    snakemake(local, TARGET)

    for name, value in slurm_cluster.env.items():
        monkeypatch.setenv(name, value)  # SLURM_CONF: the client tools talk to the test cluster
    out = snakemake(cluster, TARGET, "--workflow-profile", str(PROFILE), *GPU_LESS)
    log = out.stdout + out.stderr
    run_id = re.search(r"SLURM run ID: (\S+)", log).group(1)

    # every job went through the scheduler and its accounting: one SLURM job per group or rule job
    accounted = slurm_cluster.run("sacct", "-X", "--parsable2", "--noheader", "--format=JobName,State",
                                  "--name", run_id).stdout.split()
    assert accounted and all(line == f"{run_id}|COMPLETED" for line in accounted)
    submitted = re.findall(r"submitted with SLURM jobid \d+ \(log: \S+/slurm_logs/(\w+)/", log)
    assert len(submitted) == len(accounted)
    # the set-up is one job (group prep), dedup and train one each, predict + evaluate one (group score)
    assert sorted(name for name in submitted if not name.startswith("group_prep_")) == [
        "group_score_evaluate_predict", "rule_dedup", "rule_train"], submitted
    assert len([name for name in submitted if name.startswith("group_prep_")]) == 1
    assert run_outputs(cluster) == run_outputs(local)


def dry_run_jobs(directory: Path) -> tuple[dict[str, dict[str, str]], dict[str, set[str]]]:
    """rule -> its resources, and group -> its rules, as a dry run with the SLURM profile prints them."""
    out = snakemake(directory, "--workflow-profile", str(PROFILE), "--dry-run").stdout
    resources, groups, group = {}, {}, None
    for line in out.splitlines():
        if match := re.match(r".*\] Group job (\w+)", line):
            group = match.group(1)
        elif match := re.match(r"(\s*)rule (\w+):$", line):
            rule = match.group(2)
            if match.group(1):  # indented: a member of the group job above
                groups.setdefault(group, set()).add(rule)
        elif match := re.match(r"\s+resources: (.*)$", line):
            resources[rule] = dict(item.split("=", 1) for item in match.group(1).split(", "))
    return resources, groups


@pytest.mark.slow
def test_slurm_profile_gives_trainings_gpus_and_data_rules_cpu_jobs(tmp_path):
    tiny_study(tmp_path)
    config = yaml.safe_load((tmp_path / "config.yaml").read_text())
    config["experiments"]["sstm"]["modalities"] = ["RL"]
    write_config(tmp_path, config)
    jobs, groups = dry_run_jobs(tmp_path)
    assert {"train", "predict", "dedup", "thin", "synth", "evaluate"} <= set(jobs)
    for rule in ("train", "predict"):
        assert jobs[rule]["gpu"] == "1" and jobs[rule]["slurm_partition"] == "gpu"
        assert int(jobs[rule]["cpus_per_gpu"]) > 1 and "mem_mb" in jobs[rule] and "runtime" in jobs[rule]
    assert int(jobs["train"]["runtime"]) >= 24 * 60  # a paper-scale training runs for a day or more
    assert "gpu" not in jobs["evaluate"]  # it rides in its prediction's GPU job (group `score`)
    assert {"synth", "split", "evaluation_regions"} <= groups["prep"] and groups["score"] == {"predict", "evaluate"}
    for rule in set(jobs) - {"train", "predict", "evaluate"}:
        assert "gpu" not in jobs[rule] and jobs[rule]["slurm_partition"] == "cpu", rule
