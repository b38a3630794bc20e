# SLURM through snakemake-executor-plugin-slurm (pinned in pyproject.toml), from the login node:
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/paper.yaml --config vod_root=/data/vod
# Trainings and predictions are GPU jobs (partition `gpu`), everything else CPU jobs (partition `cpu`);
# rename the partitions and add `slurm_account` for your cluster (environment.md, "Running on SLURM").
# tests/workflow/test_slurm.py runs this profile on a real single-node cluster.
executor: slurm
jobs: 100
latency-wait: 60
retries: 1  # a training killed at its time limit resumes from its last epoch checkpoint on the retry
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
default-resources:
  mem_mb: 8000
  runtime: 60
  slurm_partition: cpu
set-threads:
  dedup: 8
  thin: 8
  train: 8
  predict: 8
  bootstrap: 8
set-resources:
  thin:
    mem_mb: 16000
    runtime: 240
  train:
    gpu: 1
    cpus_per_gpu: 8
    mem_mb: 32000
    runtime: 2880
    slurm_partition: gpu
  predict:
    gpu: 1
    cpus_per_gpu: 8
    mem_mb: 16000
    runtime: 60
    slurm_partition: gpu
  evaluate:
    slurm_partition: gpu  # runs inside its prediction's job (group `score`): seconds of CPU, no GPU of its own
# Tiny jobs ride along instead of flooding the scheduler: the set-up (link or generate the data, split it,
# the evaluation regions, the code digests, the anchor heights, the experiment manifest) is one job, and each
# evaluation runs in its prediction's GPU job.
groups:
  synth: prep
  link_vod: prep
  split: prep
  evaluation_regions: prep
  code_digest: prep
  anchor_heights: prep
  experiment_manifest: prep
  predict: score
  evaluate: score
group-components:
  prep: 12
