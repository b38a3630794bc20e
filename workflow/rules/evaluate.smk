# Predictions of a trained model on the test split, and their KITTI/VoD evaluation per region.


rule evaluation_regions:
    output:
        f"{DATA}/evaluation_regions.json",
    params:
        regions=json.dumps(config["evaluation"]["regions"]),
    log:
        f"{LOGS}/evaluation_regions.log",
    shell:
        "printf '%s\\n' {params.regions:q} > {output} 2> {log}"


rule predict_sstm:
    input:
        unpack(dataset_thin),
        unpack(lambda wc: split_files()),
        root=f"{DATA}/vod",
        base=f"{DATA}/base/indices.npz",
        weights=f"{RUNS}/sstm/{{dataset}}/seed{{seed}}/weights.pt",
        code=READER_CODE + MODEL_CODE + code("lerojd/predictions.py", "lerojd/datasets.py"),
    output:
        predictions=directory(f"{RUNS}/sstm/{{dataset}}/seed{{seed}}/predictions/test"),
    params:
        dataset=dataset_args,
    threads: 1
    log:
        f"{RUNS}/sstm/{{dataset}}/seed{{seed}}/predict.log",
    shell:
        "OMP_NUM_THREADS={threads} lerojd predict --weights {input.weights} --data-root {input.root}"
        " --split-dir $(dirname {input.train}) --split test --base {input.base} {params.dataset}"
        " --out-dir {output.predictions} > {log} 2>&1"


rule evaluate_sstm:
    input:
        predictions=f"{RUNS}/sstm/{{dataset}}/seed{{seed}}/predictions/test",
        root=f"{DATA}/vod",
        regions=f"{DATA}/evaluation_regions.json",
        code=EVAL_CODE + code("lerojd/data/vod.py"),
    output:
        metrics=f"{RUNS}/sstm/{{dataset}}/seed{{seed}}/test_metrics.json",
    params:
        recall_points=config["evaluation"]["recall_points"],
    log:
        f"{RUNS}/sstm/{{dataset}}/seed{{seed}}/evaluate.log",
    shell:
        "lerojd evaluate --gt-dir {input.root}/lidar/training/label_2 --pred-dir {input.predictions}"
        " --regions-file {input.regions} --recall-points {params.recall_points} --out {output.metrics} > {log} 2>&1"
