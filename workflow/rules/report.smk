# From runs to the paper: the experiment manifest, every test evaluation -> results/metrics.csv (tidy),
# paired-bootstrap CIs of the differences the tables report, then the tables and figures under
# results/paper/. Tables and figures read only the CSVs (and the manifest, for names and chains).


# The report's landing text (beside Snakemake's rule graph): the study in one line and a link to every
# result. Captions are Jinja templates over the config (workflow/report/*.rst), so they say what this
# configuration built.
report: "../report/workflow.rst"


rule experiment_manifest:
    output:
        "results/experiments.json",
    params:
        manifest=lambda wc: json.dumps(manifest()),
    threads: 1
    resources:
        mem_mb=500,
    log:
        f"{LOGS}/experiment_manifest.log",
    benchmark:
        f"{BENCH}/experiment_manifest.tsv"
    shell:
        "printf '%s\\n' {params.manifest:q} > {output} 2> {log}"


# The merged configuration, a plain value: Snakemake re-runs the rule when any key changes (lerojd.study.record).
rule study_record:
    output:
        STUDY_RECORD,
    params:
        config=lambda wc: json.dumps(config),  # a function: the JSON holds braces ("RL-{strategy}-f4")
    threads: 1
    resources:
        mem_mb=500,
    log:
        f"{LOGS}/study_record.log",
    benchmark:
        f"{BENCH}/study_record.tsv"
    shell:
        "lerojd record-study --config-json {params.config:q} --out {output} > {log} 2>&1"


rule aggregate:
    input:
        manifest="results/experiments.json",
        test=all_runs("test_metrics.json"),
        train=all_runs("metrics.json"),
        code=code("aggregate"),
    output:
        metrics=report("results/metrics.csv", category="Data", caption="../report/metrics.rst",
                       labels=report_labels("metrics")),
        runs="results/runs.csv",
    threads: 1
    resources:
        mem_mb=1000,
    log:
        f"{LOGS}/aggregate.log",
    benchmark:
        f"{BENCH}/aggregate.tsv"
    shell:
        "lerojd aggregate --experiments {input.manifest} --metrics-out {output.metrics} --runs-out {output.runs}"
        " > {log} 2>&1"


# One comparison's paired bootstrap (rules bootstrap and claim_bootstrap): A = the experiment, B = params.baseline.
BOOTSTRAP_COMMAND = (
    "lerojd bootstrap --comparison {params.comparison} --detector {wildcards.detector}"
    " --experiment {wildcards.experiment} --baseline {params.baseline}"
    " --runs {input.runs} --baseline-runs {input.baseline_runs} --gt-dir {input.root}/lidar/training/label_2"
    " --frames {input.test} --regions-file {input.regions} --recall-points {params.recall_points}"
    " --resamples {params.resamples} --seed {params.seed} --out {output} > {log} 2>&1"
)


rule bootstrap:
    input:
        runs=lambda wc: [f"{run_dir(wc.detector, wc.experiment, s)}/predictions/test" for s in SEEDS],
        baseline_runs=lambda wc: [
            f"{run_dir(wc.detector, COMPARISONS[wc.detector][wc.experiment][1], s)}/predictions/test" for s in SEEDS],
        root=f"{DATA}/vod",
        test=f"{DATA}/split/test.txt",
        regions=f"{DATA}/evaluation_regions.json",
        code=code_digest("bootstrap"),
    output:
        "results/bootstrap/{detector}/{experiment}.csv",
    params:
        comparison=lambda wc: COMPARISONS[wc.detector][wc.experiment][0],
        baseline=lambda wc: COMPARISONS[wc.detector][wc.experiment][1],
        resamples=config["report"]["bootstrap_resamples"],
        seed=config["report"]["bootstrap_seed"],
        recall_points=config["evaluation"]["recall_points"],
    threads: 1
    resources:
        mem_mb=2000,
    log:
        f"{LOGS}/bootstrap/{{detector}}_{{experiment}}.log",
    benchmark:
        f"{BENCH}/bootstrap/{{detector}}_{{experiment}}.tsv"
    shell:
        BOOTSTRAP_COMMAND


# A claim's pair that no table compares (lerojd/study/claims.yaml): the same bootstrap, under its own name.
rule claim_bootstrap:
    input:
        runs=lambda wc: [f"{run_dir(wc.detector, wc.experiment, s)}/predictions/test" for s in SEEDS],
        baseline_runs=lambda wc: [f"{run_dir(wc.detector, wc.baseline, s)}/predictions/test" for s in SEEDS],
        root=f"{DATA}/vod",
        test=f"{DATA}/split/test.txt",
        regions=f"{DATA}/evaluation_regions.json",
        code=code_digest("bootstrap"),
    output:
        "results/bootstrap/claims/{detector}/{experiment}/{baseline}.csv",
    wildcard_constraints:
        baseline=one_of(sorted(EXPERIMENTS, key=len, reverse=True)),
    params:
        comparison="claim",
        baseline=lambda wc: wc.baseline,
        resamples=config["report"]["bootstrap_resamples"],
        seed=config["report"]["bootstrap_seed"],
        recall_points=config["evaluation"]["recall_points"],
    threads: 1
    resources:
        mem_mb=2000,
    log:
        f"{LOGS}/bootstrap/claims/{{detector}}_{{experiment}}_{{baseline}}.log",
    benchmark:
        f"{BENCH}/bootstrap/claims/{{detector}}_{{experiment}}_{{baseline}}.tsv"
    shell:
        BOOTSTRAP_COMMAND


# The reproduction verdicts, first in the report (lerojd.study.claims: the rule; docs/protocol.md, section 9).
rule claims:
    input:
        manifest="results/experiments.json",
        bootstrap="results/bootstrap.csv",
        pairs=claim_bootstrap_csvs(),
        claims=CLAIMS_FILE,
        code=code("claims"),
    output:
        csv=f"{PAPER}/claims.csv",
        md=f"{PAPER}/claims.md",
        html=report(f"{PAPER}/claims.html", category="Claims", caption="../report/claims.rst",
                    labels=report_labels("claims")),
        parts=f"{PAPER}/claims_parts.csv",
    params:
        out_dir=lambda wc, output: Path(output.csv).parent,
    threads: 1
    resources:
        mem_mb=1000,
    log:
        f"{LOGS}/claims.log",
    benchmark:
        f"{BENCH}/claims.tsv"
    shell:
        "lerojd claims --experiments {input.manifest} --bootstrap {input.bootstrap} {input.pairs}"
        " --claims {input.claims} --out-dir {params.out_dir} > {log} 2>&1"


rule bootstrap_table:
    input:
        parts=[f"results/bootstrap/{d}/{e}.csv" for d in DETECTORS for e in COMPARISONS[d]],
        code=code("bootstrap"),
    output:
        "results/bootstrap.csv",
    threads: 1
    resources:
        mem_mb=500,
    log:
        f"{LOGS}/bootstrap_table.log",
    benchmark:
        f"{BENCH}/bootstrap_table.tsv"
    shell:
        "lerojd bootstrap --gather {input.parts} --out {output} > {log} 2>&1"


if paper_tables():

    rule tables:
        input:
            manifest="results/experiments.json",
            metrics="results/metrics.csv",
            bootstrap="results/bootstrap.csv",
            code=code("tables"),
        output:  # the report shows each table's HTML page (its viewer offers Markdown only as a download)
            [report(p, category="Tables", caption=f"../report/{table_caption(p)}.rst", labels=report_labels(p))
             if p.endswith(".html") else p for p in paper_tables()],
        params:
            out_dir=lambda wc, output: Path(output[0]).parent,
        threads: 1
        resources:
            mem_mb=1000,
        log:
            f"{LOGS}/tables.log",
        benchmark:
            f"{BENCH}/tables.tsv"
        shell:
            "lerojd tables --experiments {input.manifest} --metrics {input.metrics} --bootstrap {input.bootstrap}"
            " --out-dir {params.out_dir} > {log} 2>&1"


if "fig3_mstm_vs_sstm" in " ".join(result_figures()):

    rule fig_mstm_vs_sstm:
        input:
            manifest="results/experiments.json",
            metrics="results/metrics.csv",
            bootstrap="results/bootstrap.csv",
            code=code("fig_mstm"),
        output:
            png=report(f"{PAPER}/fig3_mstm_vs_sstm.png", category="Figures", caption="../report/fig3.rst",
                       labels=report_labels("fig3_mstm_vs_sstm")),
            pdf=f"{PAPER}/fig3_mstm_vs_sstm.pdf",
            diff=f"{PAPER}/fig3_mstm_vs_sstm_differences.md",
            diff_html=report(f"{PAPER}/fig3_mstm_vs_sstm_differences.html", category="Tables",
                             caption="../report/fig3_differences.rst",
                             labels=report_labels("fig3_mstm_vs_sstm_differences")),
        threads: 1
        resources:
            mem_mb=1000,
        log:
            f"{LOGS}/fig_mstm_vs_sstm.log",
        benchmark:
            f"{BENCH}/fig_mstm_vs_sstm.tsv"
        shell:
            "lerojd fig-mstm --experiments {input.manifest} --metrics {input.metrics} --bootstrap {input.bootstrap}"
            " --out-png {output.png} --out-pdf {output.pdf} --out-differences {output.diff}"
            " --out-differences-html {output.diff_html} > {log} 2>&1"


if qualitative_experiments():

    rule fig_qualitative:
        input:
            predictions=[f"{run_dir(FAMILIES_DETECTOR, e, SEEDS[0])}/predictions/test"
                         for e in qualitative_experiments()],
            manifest="results/experiments.json",
            root=f"{DATA}/vod",
            test=f"{DATA}/split/test.txt",
            code=code("fig_qualitative"),
        output:
            png=report(f"{PAPER}/qualitative_bev.png", category="Figures", caption="../report/qualitative.rst",
                       labels=report_labels("qualitative_bev")),
            pdf=f"{PAPER}/qualitative_bev.pdf",
        params:
            experiments=qualitative_experiments(),  # for the caption
            frames=lambda wc: " ".join(config["report"]["qualitative_frames"] or ["busiest"]),
            models=lambda wc, input: " ".join(f"{e}={p}" for e, p in zip(qualitative_experiments(), input.predictions)),
        threads: 1
        resources:
            mem_mb=1000,
        log:
            f"{LOGS}/fig_qualitative.log",
        benchmark:
            f"{BENCH}/fig_qualitative.tsv"
        shell:
            "lerojd fig-qualitative --data-root {input.root} --frames {input.test} --experiments {input.manifest}"
            " --models {params.models}"
            " --frame {params.frames} --out-png {output.png} --out-pdf {output.pdf} > {log} 2>&1"
