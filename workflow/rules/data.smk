# Obtain the data (generate the mini-VoD, or link a real VoD root), split it, de-duplicate the lidar,
# then one thinned dataset per (strategy, fraction): fraction 1/D is built from 2/D, so the DAG is a chain.

if config["data"]["source"] == "synth":

    rule synth:
        input:
            code=code("synth"),
        output:
            root=directory(f"{DATA}/vod"),
            summary=f"{DATA}/vod.json",
        params:
            frames=config["data"]["synth"]["frames"],
            seed=config["data"]["synth"]["seed"],
        threads: 1
        resources:
            mem_mb=4000,
        log:
            f"{LOGS}/synth.log",
        benchmark:
            f"{BENCH}/synth.tsv"
        shell:
            "lerojd synth --out {output.root} --frames {params.frames} --seed {params.seed}"
            " --summary {output.summary} > {log} 2>&1"

else:

    rule link_vod:
        input:
            code=code("link_vod"),
        output:
            root=directory(f"{DATA}/vod"),
        params:
            vod_root=config["data"]["vod_root"],
        threads: 1
        resources:
            mem_mb=500,
        log:
            f"{LOGS}/link_vod.log",
        benchmark:
            f"{BENCH}/link_vod.tsv"
        shell:
            "lerojd link-vod --vod-root {params.vod_root:q} --out {output.root} > {log} 2>&1"


rule split:
    input:
        root=f"{DATA}/vod",
        code=code("split"),
    output:
        **split_files(),
        record=f"{DATA}/split/split.json",
    params:
        args=lambda wc: (
            f"--method ranges --train-ranges {','.join(f'{a}-{b}' for a, b in config['split']['ranges']['train'])}"
            f" --val-ranges {','.join(f'{a}-{b}' for a, b in config['split']['ranges']['val'])}"
            if config["split"]["method"] == "ranges"
            else f"--method sequences --val-fraction {config['split']['val_fraction']}"
            f" --seed {config['split']['seed']} --max-step {config['split']['max_step']}"
        ),
    threads: 1
    resources:
        mem_mb=1000,
    log:
        f"{LOGS}/split.log",
    benchmark:
        f"{BENCH}/split.tsv"
    shell:
        "lerojd split --data-root {input.root} {params.args} --out-dir $(dirname {output.record}) > {log} 2>&1"


rule dedup:
    input:
        unpack(lambda wc: split_files()),
        root=f"{DATA}/vod",
        code=code("dedup"),
    output:
        base=f"{DATA}/base/indices.npz",
        manifest=f"{DATA}/base/manifest.json",
    params:
        crop=lambda wc: (
            "--no-crop" if config["dedup"]["crop"] is None else "--crop " + " ".join(map(str, config["dedup"]["crop"]))
        ),
        crop_frame=config["dedup"]["crop_frame"],
    threads: 2
    resources:
        mem_mb=8000,
    log:
        f"{LOGS}/dedup.log",
    benchmark:
        f"{BENCH}/dedup.tsv"
    shell:
        "lerojd dedup --data-root {input.root} --split-dir $(dirname {input.train}) {params.crop}"
        " --crop-frame {params.crop_frame} --workers {threads} --out {output.base} --manifest {output.manifest}"
        " > {log} 2>&1"


rule thin:
    input:
        unpack(thin_parent),
        root=f"{DATA}/vod",
        base=f"{DATA}/base/indices.npz",
        code=code("thin"),
        plugins=PLUGINS,
    output:
        indices=thin_path("{strategy}", "{den}"),
        manifest=thin_path("{strategy}", "{den}", "manifest.json"),
    params:
        strategy_args=thin_params,
        parent=thin_parent_arg,
    # One thread locally: a thin-out takes seconds, and with 2 it waited for two free cores while one-core
    # trainings kept starting (the Voxel R-CNN rows ran with one core idle for minutes). SLURM sets 8.
    threads: 1
    resources:
        mem_mb=8000,
    log:
        f"{LOGS}/thin/{{strategy}}_f{{den}}.log",
    benchmark:
        f"{BENCH}/thin/{{strategy}}_f{{den}}.tsv"
    shell:
        "lerojd thin --data-root {input.root} --base {input.base} {params.parent}"
        " --strategy {wildcards.strategy} --denominator {wildcards.den} {params.strategy_args} --plugin {input.plugins}"
        " --workers {threads} --out {output.indices} --manifest {output.manifest} > {log} 2>&1"


rule fig_thinout:
    input:
        thin=fig2_inputs,
        root=f"{DATA}/vod",
        base=f"{DATA}/base/indices.npz",
        test=f"{DATA}/split/test.txt",
        code=code("fig_thinout"),
        plugins=PLUGINS,
    output:
        png=report(f"{PAPER}/fig2_thinout_examples.png", category="Figures", caption="../report/fig2.rst",
                   labels=report_labels("fig2_thinout_examples")),
        pdf=f"{PAPER}/fig2_thinout_examples.pdf",
    params:
        thin=lambda wc, input: " ".join(
            f"--thin {Path(p).parts[-3]}:{Path(p).parts[-2][1:]}:{p}" for p in input.thin
        ),
        strategies=" ".join(config["thinout"]["strategies"]),
        frame=example_frame(),
    threads: 1
    resources:
        mem_mb=2000,
    log:
        f"{LOGS}/fig_thinout.log",
    benchmark:
        f"{BENCH}/fig_thinout.tsv"
    shell:
        "lerojd fig-thinout --data-root {input.root} --base {input.base} {params.thin} --frame {params.frame}"
        " --frames {input.test} --strategies {params.strategies} --plugin {input.plugins}"
        " --out-png {output.png} --out-pdf {output.pdf}"
        " > {log} 2>&1"


rule fig_frame:
    input:
        root=f"{DATA}/vod",
        test=f"{DATA}/split/test.txt",
        code=code("fig_frame"),
    output:
        png=report(f"{PAPER}/example_frame.png", category="Figures", caption="../report/example_frame.rst",
                   labels=report_labels("example_frame")),
        pdf=f"{PAPER}/example_frame.pdf",
    params:
        frame=example_frame(),
    threads: 1
    resources:
        mem_mb=2000,
    log:
        f"{LOGS}/fig_frame.log",
    benchmark:
        f"{BENCH}/fig_frame.tsv"
    shell:
        "lerojd fig-frame --data-root {input.root} --frame {params.frame} --frames {input.test} --out-png {output.png}"
        " --out-pdf {output.pdf}"
        " > {log} 2>&1"
