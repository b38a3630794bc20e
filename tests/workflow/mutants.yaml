# Mutants of the workflow's rule files, keyed by the module they change (benchmarks/mutations.py runs them; docs/conventions.md,
# section 11). Each is one bug a refactor could make: `old`, a snippet that occurs exactly once in the module, is
# replaced by `new`; `tests` should then fail; `breaks` names the behaviour it breaks. Adding a mutant is one entry.

workflow/rules/report.smk:
- name: omit-bootstrap-rule-resamples
  breaks: 'key not passed on: report.bootstrap_resamples never reaches lerojd bootstrap'
  old: '" --resamples {params.resamples} --seed {params.seed} --out {output} > {log} 2>&1"'
  new: '" --seed {params.seed} --out {output} > {log} 2>&1"'
  tests: [tests/workflow/test_config_keys.py]
- name: claims-rule-drops-the-claim-pairs
  breaks: the claims' own bootstrap CSVs never reach lerojd claims
  old: '"lerojd claims --experiments {input.manifest} --bootstrap {input.bootstrap} {input.pairs}"'
  new: '"lerojd claims --experiments {input.manifest} --bootstrap {input.bootstrap}"'
  tests: [tests/workflow/test_dag.py]
workflow/rules/train.smk:
- name: omit-train-rule-recall-points
  breaks: 'key not passed on: the training rule drops evaluation.recall_points (its val / test use 11)'
  old: '" --regions-file {input.regions} --recall-points {params.recall_points}"'
  new: '" --regions-file {input.regions}"'
  tests: [tests/workflow/test_config_keys.py]
