# Predictions of a trained model on the test split of its own data configuration, and their KITTI/VoD
# evaluation per region. These `test_metrics.json` files are the test AP of every table and figure (the
# training's own test evaluation in metrics.json is not used: it scores unrounded boxes, while these score
# the prediction files; both, and the training's epoch selection on val, use the same `evaluation.*`).
# Both rules take over what the training wrote into its hand-over folder when their call is the one it was
# written for (lerojd.training.handoff): the same files, without a second process that loads torch, model and frames.


rule evaluation_regions:
    output:
        f"{DATA}/evaluation_regions.json",
    params:
        regions=json.dumps(config["evaluation"]["regions"]),
    threads: 1
    resources:
        mem_mb=500,
    log:
        f"{LOGS}/evaluation_regions.log",
    benchmark:
        f"{BENCH}/evaluation_regions.tsv"
    shell:
        "printf '%s\\n' {params.regions:q} > {output} 2> {log}"


rule predict:
    input:
        unpack(train_data),
        unpack(lambda wc: split_files()),
        root=f"{DATA}/vod",
        base=f"{DATA}/base/indices.npz",
        weights=f"{RUNS}/{{detector}}/{{experiment}}/seed{{seed}}/weights.pt",
        code=code_digest("predict"),
    output:
        predictions=directory(f"{RUNS}/{{detector}}/{{experiment}}/seed{{seed}}/predictions/test"),
    params:
        dataset=dataset_args,
        handoff=lambda wc: handoff_dir(wc),
    threads: 1
    resources:
        gpu=1,
        mem_mb=4000,
    log:
        f"{RUNS}/{{detector}}/{{experiment}}/seed{{seed}}/predict.log",
    benchmark:
        f"{BENCH}/predict/{{detector}}_{{experiment}}_seed{{seed}}.tsv"
    shell:
        "OMP_NUM_THREADS={threads} lerojd predict --weights {input.weights} --data-root {input.root}"
        " --split-dir $(dirname {input.train}) --split test --base {input.base} {params.dataset}"
        " --out-dir {output.predictions} --handoff {params.handoff} > {log} 2>&1"


rule evaluate:
    input:
        predictions=f"{RUNS}/{{detector}}/{{experiment}}/seed{{seed}}/predictions/test",
        root=f"{DATA}/vod",
        regions=f"{DATA}/evaluation_regions.json",
        test=f"{DATA}/split/test.txt",
        code=code_digest("evaluate"),
    output:
        metrics=f"{RUNS}/{{detector}}/{{experiment}}/seed{{seed}}/test_metrics.json",
    params:
        recall_points=config["evaluation"]["recall_points"],
        handoff=lambda wc: handoff_dir(wc),
    threads: 1
    resources:
        mem_mb=2000,
    log:
        f"{RUNS}/{{detector}}/{{experiment}}/seed{{seed}}/evaluate.log",
    benchmark:
        f"{BENCH}/evaluate/{{detector}}_{{experiment}}_seed{{seed}}.tsv"
    shell:
        "lerojd evaluate --gt-dir {input.root}/lidar/training/label_2 --pred-dir {input.predictions}"
        " --frames {input.test} --regions-file {input.regions} --recall-points {params.recall_points}"
        " --out {output.metrics} --handoff {params.handoff} > {log} 2>&1"
