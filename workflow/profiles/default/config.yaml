# Local runs (picked up automatically). `gpu` is only a counter for Snakemake: one training at a time
# per GPU; on a machine with N GPUs pass --resources gpu=N (Snakemake does not assign device ids).
resources:
  gpu: 1
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
