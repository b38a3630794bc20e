# Local runs (picked up automatically). Trainings declare `gpu: 1`, which Snakemake only counts: on a
# CPU-only machine it is not capped, so trainings run in parallel, one core each; on a machine with N GPUs
# pass --resources gpu=N so that at most N trainings share them (Snakemake does not assign device ids).
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
