"""The workflow on a real SLURM cluster (tests/support/slurm_cluster.py) through
`--workflow-profile workflow/profiles/slurm`: its results equal a local run's, and the profile maps every rule to
the right kind of job."""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
import yaml

from tests.support.slurm_cluster import GPU_PARTITION, listening_addresses, slurm_cluster  # noqa: F401 (the fixture)
from tests.support.workflow_helpers import REPO, clean_env, make_checkout, snakemake, write_config

PROFILE = REPO / "workflow/profiles/slurm"
RUN = "results/runs/pointpillars/sstm-R/seed0"
TARGET = f"{RUN}/test_metrics.json"

# The test node has two CPUs and one stand-in GPU (tests/support/slurm_cluster.py): trainings and predictions keep the
# profile's GPU request (--gpus=1 on partition gpu) and are scheduled on it; only their CPUs per GPU, memory and
# time limit shrink to the node, and the 8-thread jobs run on its two CPUs (a command-line value replaces the
# profile's whole list of that key, so every entry kept is repeated); `--cores 2` caps a group job's threads at the
# node's two (the set-up group would ask for five CPUs and wait forever). One thread per training, as locally, so
# that both runs compute bit for bit the same. The first status check comes after 2 s instead of 40 s.
ON_THE_TEST_NODE = (
    "--cores", "2",  # a group job claims the threads of the jobs it can run at once: at most the node's two
    "--set-threads", "dedup=2", "thin=2", "train=1", "predict=1",
    "--set-resources", "train:gpu=1", "train:slurm_partition=gpu", "train:cpus_per_gpu=1", "train:mem_mb=4000",
    "train:runtime=20", "predict:gpu=1", "predict:slurm_partition=gpu", "predict:cpus_per_gpu=1",
    "predict:mem_mb=4000", "predict:runtime=20", "evaluate:slurm_partition=gpu",
    "--slurm-init-seconds-before-status-checks", "2",
)


# environment.md's command, as typed in a checkout: the quick study's R^SSTM (config/quick.yaml)
COMMAND = " ".join([".venv/bin/snakemake", TARGET, "--workflow-profile", "workflow/profiles/slurm",
                    "--configfile", "config/quick.yaml", *ON_THE_TEST_NODE])


def test_environment_md_shows_the_command_this_test_runs():
    blocks = re.findall(r"```bash\n(.*?)```", (REPO / "environment.md").read_text(), flags=re.S)
    shown = [" ".join(b.replace("\\\n", " ").split()) for b in blocks if "--set-threads" in b]
    # targets first: --configfile takes every word after it (README, "Running parts of it")
    assert shown == [COMMAND]


def quick_config(directory: Path, **changes) -> None:
    """config/quick.yaml with `changes` of its top-level keys, as the directory's config.yaml."""
    config = yaml.safe_load((REPO / "config/quick.yaml").read_text())
    for key in ("training",):
        config[key]["config"] = str(REPO / config[key]["config"])
    config["experiments"]["kd"]["config"] = str(REPO / config["experiments"]["kd"]["config"])
    write_config(directory, {**config, **changes})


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
def test_the_quick_studys_training_on_slurm_equals_the_local_run(slurm_cluster, quick_study, tmp_path):  # noqa: F811
    """environment.md's command as typed in a fresh checkout; the local run is `make quick`'s (tests/conftest.py)."""
    cluster = make_checkout(tmp_path / "cluster")
    out = subprocess.run(["bash", "-c", COMMAND], cwd=cluster, capture_output=True, text=True,
                         env={**clean_env(), **slurm_cluster.env})  # SLURM_CONF: the tools talk to the test cluster
    log = out.stdout + out.stderr
    assert out.returncode == 0, log[-4000:]
    run_id = re.search(r"SLURM run ID: (\S+)", log).group(1)

    # every job went through the scheduler and its accounting: one SLURM job per group or rule job. sacct's
    # window starts at today's midnight unless told: a run across midnight would list nothing
    accounted = slurm_cluster.run("sacct", "-X", "--parsable2", "--noheader", "--format=JobID,JobName,State,Partition,"
                                  "AllocTRES", "--starttime", "now-1days", "--name", run_id).stdout.split()
    assert accounted and all(line.split("|")[1:3] == [run_id, "COMPLETED"] for line in accounted)
    submitted = dict(re.findall(r"submitted with SLURM jobid (\d+) \(log: \S+/slurm_logs/(\w+)/", log))
    assert len(submitted) == len(accounted)
    # the set-up is one job (group prep), dedup and train one each, predict + evaluate one (group score)
    names = sorted(submitted.values())
    assert [name for name in names if not name.startswith("group_prep_")] == [
        "group_score_evaluate_predict", "rule_dedup", "rule_train"], names
    assert len([name for name in names if name.startswith("group_prep_")]) == 1
    # the GPU jobs got the node's GPU, the others none
    allocated = {submitted[line.split("|")[0]]: line.split("|")[3:] for line in accounted}
    for name, (partition, tres) in allocated.items():
        gpu_job = name in ("rule_train", "group_score_evaluate_predict")
        assert (partition == GPU_PARTITION, "gres/gpu=1" in tres) == (gpu_job, gpu_job), (name, partition, tres)
    # ... and the training saw its allocation (its log records the variables SLURM set for its job step)
    assert "GPUs given to this process: CUDA_VISIBLE_DEVICES=0, SLURM_STEP_GPUS=0" in (
        cluster / RUN / "train.log").read_text()
    assert run_outputs(cluster) == run_outputs(quick_study)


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
    quick_config(tmp_path)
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


@pytest.mark.slurm
@pytest.mark.slow
def test_the_daemons_listen_on_loopback_only(slurm_cluster):  # noqa: F811
    listening = {name: listening_addresses(proc.pid) for name, proc in slurm_cluster.daemons}
    for name in ("mariadbd", "slurmdbd", "slurmctld", "slurmd"):
        assert listening[name], f"{name} listens on no TCP port"
    assert {address for found in listening.values() for address, _ in found} == {"127.0.0.1"}, listening
    assert not listening["munged"]  # its socket is a file


# A test that holds the cluster: it records the daemons and the folder, then waits in a child process, as the
# SLURM test waits in Snakemake.
HOLDER = """
import json, os, subprocess
from pathlib import Path
from tests.support.slurm_cluster import slurm_cluster  # noqa: F401

def test_hold(slurm_cluster):
    record = Path(os.environ["HOLDER_RECORD"])
    pids = [proc.pid for _, proc in slurm_cluster.daemons]
    record.write_text(json.dumps({"root": str(slurm_cluster.root), "pids": pids}))
    subprocess.run(["sh", "-c", f"echo $$ > {record}.child; exec sleep 600"])
"""


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"  # a zombie has ended; only its parent has not collected it


def wait_for_file(path: Path, proc: subprocess.Popen, timeout_s: float = 180) -> None:
    deadline = time.monotonic() + timeout_s
    while not path.exists():
        assert proc.poll() is None, proc.communicate()[0][-3000:]
        assert time.monotonic() < deadline, f"no {path.name} within {timeout_s} s"
        time.sleep(0.2)


@pytest.mark.slurm
@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP, signal.SIGKILL], ids=lambda s: s.name)
def test_a_killed_test_leaves_no_daemon_running(tmp_path, signum):
    (tmp_path / "test_holder.py").write_text(HOLDER)
    record = tmp_path / "record.json"
    env = dict(os.environ, HOLDER_RECORD=str(record), PYTHONPATH=os.pathsep.join([str(REPO), os.environ.get(
        "PYTHONPATH", "")]))
    proc = subprocess.Popen([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(tmp_path)],
                            cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wait_for_file(Path(f"{record}.child"), proc)
    held = json.loads(record.read_text())
    child = int(Path(f"{record}.child").read_text())
    assert all(alive(pid) for pid in held["pids"]) and alive(child)
    proc.send_signal(signum)  # as a CI timeout (SIGTERM), a closed terminal (SIGHUP) or `kill -9` does
    out = proc.communicate(timeout=120)[0]
    deadline = time.monotonic() + 30
    while any(alive(pid) for pid in held["pids"]) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not [pid for pid in held["pids"] if alive(pid)], out[-3000:]
    if signum == signal.SIGKILL:  # no code runs in a killed process: the kernel ended the daemons (PDEATHSIG)
        os.kill(child, signal.SIGKILL)  # what remains of it: the process it waited in, the folder
        shutil.rmtree(held["root"], ignore_errors=True)
        return
    assert not alive(child)  # the process the test was waiting in
    assert not Path(held["root"]).exists()  # keys, sockets, database: removed
    assert "KeyboardInterrupt" in out and f"signal {signum.name}" in out
