# Trainings. Only the final weights and metrics are declared outputs: epoch checkpoints live in a
# sibling folder passed through params, so a killed job resumes instead of starting over (Snakemake
# deletes declared outputs before a rerun).

rule train_sstm:
    input:
        unpack(dataset_thin),
        unpack(lambda wc: split_files()),
        root=f"{DATA}/vod",
        base=f"{DATA}/base/indices.npz",
        model_config=repo_path(config["model"]["config"]),
        train_config=repo_path(config["training"]["config"]),
        code=TRAIN_CODE,
    output:
        weights=f"{RUNS}/sstm/{{dataset}}/seed{{seed}}/weights.pt",
        metrics=f"{RUNS}/sstm/{{dataset}}/seed{{seed}}/metrics.json",
    params:
        dataset=dataset_args,
        scale=config["model"]["scale"],
        checkpoints=lambda wc: f"{RUNS}/sstm/{wc.dataset}/seed{wc.seed}/checkpoints",
    # One torch thread per training, trainings in parallel: measured faster on a 2-core CPU than two
    # threads per training (benchmarks/model_step.py). SLURM runs set more (workflow/profiles/slurm).
    threads: 1
    resources:
        gpu=1,
    log:
        train=f"{RUNS}/sstm/{{dataset}}/seed{{seed}}/train.log",  # per-epoch log written by lerojd train
        progress=f"{RUNS}/sstm/{{dataset}}/seed{{seed}}/train.progress.log",  # progress bars, warnings
    benchmark:
        f"{BENCH}/train/sstm_{{dataset}}_seed{{seed}}.tsv"
    shell:
        "OMP_NUM_THREADS={threads} lerojd train --data-root {input.root} --split-dir $(dirname {input.train})"
        " --base {input.base} {params.dataset}"
        " --model-config {input.model_config} --scale {params.scale} --train-config {input.train_config}"
        " --stage first --seed {wildcards.seed}"
        " --weights-out {output.weights} --metrics-out {output.metrics} --log {log.train}"
        " --checkpoint-dir {params.checkpoints} > {log.progress} 2>&1"
