# SLURM through snakemake-executor-plugin-slurm:
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/paper.yaml
# Adjust partitions/accounts to your cluster (slurm_account: ..., slurm_partition: ...).
executor: slurm
jobs: 100
latency-wait: 60
retries: 1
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
  train_sstm: 8
  predict_sstm: 8
set-resources:
  thin:
    mem_mb: 16000
    runtime: 240
  train_sstm:
    gpu: 1
    cpus_per_gpu: 8
    mem_mb: 32000
    runtime: 2880
    slurm_partition: gpu
  predict_sstm:
    gpu: 1
    cpus_per_gpu: 8
    mem_mb: 16000
    runtime: 60
    slurm_partition: gpu
