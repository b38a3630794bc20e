# The package code of the per-run rules (train, predict, evaluate, bootstrap), one digest per rule: each of
# their hundreds of jobs then has one code input instead of dozens (which keeps planning the paper study
# under 10 s), and a change to any of the files re-runs the digest and, through it, every job of that rule.
# RUN_CODE and code_digest() are in common.smk.

rule code_digest:
    input:
        lambda wc: RUN_CODE[wc.name],
    output:
        "results/code/{name}.sha256",
    wildcard_constraints:
        name=one_of(RUN_CODE),
    threads: 1
    resources:
        mem_mb=100,
    log:
        f"{LOGS}/code_digest/{{name}}.log",
    benchmark:
        f"{BENCH}/code_digest/{{name}}.tsv"
    shell:
        # content hashes only (not the paths), so that a checkout elsewhere has the same digest
        "sha256sum {input} 2> {log} | cut -d ' ' -f 1 > {output}"
