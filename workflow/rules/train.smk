# Trainings: one rule instance per (detector, experiment, seed). A first stage (SSTM, a chain's stage 1)
# starts from scratch; every later stage of a chain (MSTM) is initialised from the previous stage's weights,
# which are its input, so `snakemake <stage>` builds only what that stage lacks and `--forcerun` of a stage
# re-runs it and the stages after it. A KD student (family kd) is one radar training whose inputs are its
# frozen teacher's weights and the teacher's thinned set; it starts from the teacher's weights. Only the
# final weights and metrics are declared outputs: epoch checkpoints live in a sibling folder passed through
# params, so a killed job resumes instead of starting over (Snakemake deletes declared outputs before a rerun).
# Likewise the run's test predictions and their evaluation (`--handoff`, lerojd.training.handoff): rules predict and
# evaluate copy them when their own call is the one they were made for, and compute afresh otherwise.
# Each detector trains with its own model, training and KD configuration files (`per_detector`, common.smk).


if MEASURED_DETECTORS:

    # One per detector with anchors (DSVT-P's centre head has none: its model config is used as it is).
    rule anchor_heights:
        input:
            root=f"{DATA}/vod",
            train=f"{DATA}/split/train.txt",
            model_config=lambda wc: repo_path(detector_setting(wc.detector).model_config),
            code=code("anchor_heights"),
        output:
            measured_model_config("{detector}"),
        wildcard_constraints:
            detector=one_of(MEASURED_DETECTORS),
        threads: 1
        resources:
            mem_mb=1000,
        log:
            f"{LOGS}/anchor_heights/{{detector}}.log",
        benchmark:
            f"{BENCH}/anchor_heights/{{detector}}.tsv"
        shell:
            "lerojd anchor-heights --data-root {input.root} --frames {input.train}"
            " --model-config {input.model_config} --out {output} > {log} 2>&1"


rule train:
    input:
        unpack(train_data),
        unpack(kd_inputs),
        unpack(lambda wc: split_files()),
        root=f"{DATA}/vod",
        base=f"{DATA}/base/indices.npz",
        model_config=model_config,
        train_config=train_config,
        regions=f"{DATA}/evaluation_regions.json",  # val / test evaluation as in rule evaluate
        code=code_digest("train"),
    output:
        weights=f"{RUNS}/{{detector}}/{{experiment}}/seed{{seed}}/weights.pt",
        metrics=f"{RUNS}/{{detector}}/{{experiment}}/seed{{seed}}/metrics.json",
    params:
        dataset=dataset_args,
        init=init_args,
        scale=config["model"]["scale"],
        recall_points=config["evaluation"]["recall_points"],
        checkpoints=lambda wc: f"{run_dir(wc.detector, wc.experiment, wc.seed)}/checkpoints",
        handoff=lambda wc: handoff_dir(wc),
    # The slowest detectors' trainings first (Voxel R-CNN's chain is the study's longest path): started last,
    # they would leave a core idle at the end while the other finishes them (docs/protocol.md, section 8.5).
    priority: lambda wc: TRAIN_PRIORITY.get(wc.detector, 0)
    # One torch thread per training, trainings in parallel: measured faster on a 2-core CPU than two
    # threads per training (benchmarks/model_step.py). SLURM runs set more (workflow/profiles/slurm).
    threads: 1
    resources:
        gpu=1,
        mem_mb=4000,
    # The command's own output first: Snakemake shows a failed job's logs in this order and stops at the first
    # missing one (the per-epoch log does not exist when the training stops before it starts, e.g. refused
    # by its run folder's lock, lerojd.runtime.runlock).
    log:
        progress=f"{RUNS}/{{detector}}/{{experiment}}/seed{{seed}}/train.progress.log",  # progress, warnings
        train=f"{RUNS}/{{detector}}/{{experiment}}/seed{{seed}}/train.log",  # per-epoch log of lerojd train
    benchmark:
        f"{BENCH}/train/{{detector}}_{{experiment}}_seed{{seed}}.tsv"
    shell:
        "OMP_NUM_THREADS={threads} lerojd train --data-root {input.root} --split-dir $(dirname {input.train})"
        " --base {input.base} {params.dataset} {params.init}"
        " --model-config {input.model_config} --scale {params.scale} --train-config {input.train_config}"
        " --seed {wildcards.seed} --no-progress"
        " --regions-file {input.regions} --recall-points {params.recall_points}"
        " --weights-out {output.weights} --metrics-out {output.metrics} --log {log.train}"
        " --checkpoint-dir {params.checkpoints} --handoff {params.handoff} > {log.progress} 2>&1"
