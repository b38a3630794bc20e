# Mutants of lerojd/study/, keyed by the module they change (benchmarks/mutations.py runs them; docs/conventions.md,
# section 11). Each is one bug a refactor could make: `old`, a snippet that occurs exactly once in the module, is
# replaced by `new`; `tests` should then fail; `breaks` names the behaviour it breaks. Adding a mutant is one entry.

lerojd/study/claims.py:
- name: claims-no-effect-ignores-the-margin
  breaks: 'a no-effect claim is never reproduced: an effect inside the margin counts as excluding 0 or not'
  old: 'if -margin <= low and high <= margin:'
  new: 'if low > 0 or high < 0:'
  tests: [tests/study/test_claims.py]
- name: claims-gain-touching-zero-excludes-it
  breaks: a CI that touches 0 is taken to exclude it
  old: above, below = low > 0, high < 0
  new: above, below = low >= 0, high <= 0
  tests: [tests/study/test_claims.py]
- name: claims-all-ignores-not-run
  breaks: a claim tested only in part is judged on the parts that ran
  old: "        if \"not run\" in verdicts:\n            return \"not run\"\n        return \"reproduced\" if all("
  new: '        return "reproduced" if all('
  tests: [tests/study/test_claims.py]
- name: claims-deciding-part-most-favourable
  breaks: the row shows the part most in the claim's favour, hiding the one that failed
  old: 'deciding = max(ran, key=lambda p: _unfavourable(claim.expects, p.effect)) if ran else None'
  new: 'deciding = min(ran, key=lambda p: _unfavourable(claim.expects, p.effect)) if ran else None'
  tests: [tests/study/test_claims.py]
- name: claims-needed-pairs-one-experiment-enough
  breaks: a pair whose baseline the study does not run is bootstrapped (and its claim never not run)
  old: 'if part.experiment in ids and part.baseline in ids and part.pair not in out:'
  new: 'if part.experiment in ids and part.pair not in out:'
  tests: [tests/study/test_claims.py]
lerojd/study/grid.py:
- name: grid-mstm-chain-stops-one-halving-short
  breaks: an MSTM chain stops one fraction before the one it names
  old: return [2**k for k in range(last.bit_length()) if 2**k <= last]
  new: return [2**k for k in range(last.bit_length() - 1)]
  tests: [tests/study/test_grid.py]
- name: grid-shared-stage-keeps-one-family
  breaks: a stage several families share lists only the first that added it
  old: 'if family not in self.families.setdefault(exp.id, []):'
  new: 'if not self.families.setdefault(exp.id, []):'
  tests: [tests/study/test_grid.py]
- name: grid-lidar-to-radar-skips-the-mixed-step
  breaks: L^MSTM -> R goes from lidar straight to radar, without the RL_{1/D} step
  old: exp = grid.step(exp, dataset_id("RL", strategy, last), "mstm_to_radar")
  new: pass
  tests: [tests/study/test_grid.py]
- name: grid-fraction-one-teacher-per-strategy
  breaks: a fraction-1 teacher template is trained once per strategy
  old: "            if dataset not in out:\n                out.append(dataset)"
  new: '            out.append(dataset)'
  tests: [tests/study/test_grid.py]
- name: grid-needed-stages-last-to-first
  breaks: a listed experiment's stages are planned before the stages they start from
  old: return (needed_stages(grid, init) if init is not None else []) + [exp_id]
  new: return [exp_id] + (needed_stages(grid, init) if init is not None else [])
  tests: [tests/study/test_grid.py]
lerojd/study/layout.py:
- name: layout-run-folder-without-seed-prefix
  breaks: run folders are named by the bare seed number
  old: return f"{RUNS}/{detector}/{experiment}/seed{seed}"
  new: return f"{RUNS}/{detector}/{experiment}/{seed}"
  tests: [tests/study/test_grid.py]
- name: layout-tables-without-their-html-view
  breaks: the tables' HTML views are no target (the report shows none)
  old: for ext in ("md", "tex", "csv", "html")]
  new: for ext in ("md", "tex", "csv")]
  tests: [tests/study/test_grid.py]
- name: layout-claims-without-their-parts
  breaks: the claims' per-part table is no target
  old: ' + [f"{PAPER}/claims_parts.csv"]'
  new: ''
  tests: [tests/study/test_grid.py]
lerojd/study/notation.py:
- name: experiment-chain-skips-the-full-cloud
  breaks: an MSTM id read back as a chain without its first, full-cloud stage
  old: for k in range(first.den.bit_length())]
  new: for k in range(1, first.den.bit_length())]
  tests: ['tests/workflow/test_dag.py::test_every_planned_experiment_id_reads_back_as_its_chain_and_method']
- name: notation-mstm-share-of-the-first-stage
  breaks: an MSTM chain is named by its first lidar fraction, not its last
  old: share = f"1-{_fraction(max(lidar_dens), style)}"
  new: share = f"1-{_fraction(min(lidar_dens), style)}"
  tests: [tests/report/test_reporting.py]
- name: notation-knn-abbreviated
  breaks: knn is written kNN, not as the paper's knn
  old: 'SHORT = {"random": "rand", "knn": "knn", "voxel": "vox"}'
  new: 'SHORT = {"random": "rand", "knn": "kNN", "voxel": "vox"}'
  tests: [tests/report/test_reporting.py]
- name: notation-dataset-needs-no-f
  breaks: a dataset id with x16 for f16 is accepted
  old: parts[2].startswith("f") and parts[2][1:].isdigit()
  new: parts[2][1:].isdigit()
  tests: [tests/report/test_reporting.py, tests/report/test_units.py]
lerojd/study/plan.py:
- name: plan-listed-detector-drops-needed-stages
  breaks: a detector with a list trains its ids without the earlier stages and teachers they start from
  old: out += [e for e in needed_stages(grid, exp_id) if e not in out]
  new: out += [exp_id] if exp_id not in out else []
  tests: [tests/study/test_grid.py]
- name: plan-file-setting-always-shared-key
  breaks: a bad per-detector file is reported under the shared key
  old: return f"per_detector.{detector}.{name}" if name in self.explicit else SHARED_FILE_KEYS[name]
  new: return SHARED_FILE_KEYS[name]
  tests: [tests/study/test_grid.py]
- name: plan-fig3-against-the-radar-baseline
  breaks: Fig. 3's MSTM stages are compared with R^SSTM instead of the SSTM on the same data
  old: out[exp.id] = ("fig3", f"sstm-{exp.dataset}")
  new: out[exp.id] = ("fig3", "sstm-R")
  tests: [tests/study/test_grid.py]
- name: plan-claim-pairs-keep-table-pairs
  breaks: claim pairs the tables already bootstrap get a second bootstrap job
  old: if self.comparisons[d].get(e, (None, None))[1] != b]
  new: ']'
  tests: [tests/study/test_grid.py]
- name: plan-manifest-lists-every-run-as-all
  breaks: the manifest forgets which experiments a listing detector's table has
  old: '"detector_experiments": {d: None if self.settings[d].runs_all else self.listed(d)'
  new: '"detector_experiments": {d: None'
  tests: [tests/study/test_grid.py]
lerojd/study/record.py:
- name: record-diff-misses-removed-keys
  breaks: a key the record has and the run lacks is not named
  old: keys = sorted(set(before) | set(after))
  new: keys = sorted(set(after))
  tests: [tests/study/test_record.py]
- name: record-flatten-empty-mapping-dropped
  breaks: an empty mapping vanishes from the flattened keys (a key set to {} is never a difference)
  old: 'if isinstance(value, dict) and value:'
  new: 'if isinstance(value, dict):'
  tests: [tests/study/test_record.py]
- name: record-list-truncation-off-by-one
  breaks: one key past the shown ones is neither shown nor counted
  old: 'if len(diffs) > shown:'
  new: 'if len(diffs) > shown + 1:'
  tests: [tests/study/test_record.py]
lerojd/study/schema.py:
- name: schema-enum-number-stays-a-string
  breaks: '`--config ''thinout={"denominators": [4]}''` keeps ''4'' a string, which the enum of numbers refuses'
  old: 'if not isinstance(option, str) and str(option) == value:'
  new: 'if False:'
  tests: [tests/study/test_schema.py]
- name: schema-integer-before-number-dropped
  breaks: an integer key typed on the command line stays a string
  old: "    if \"integer\" in types:\n        try:\n            return int(text)"
  new: "    if False:\n        try:\n            return int(text)"
  tests: [tests/study/test_schema.py]
- name: schema-unknown-key-without-suggestion
  breaks: a misspelt key is named without the keys it may have meant
  old: close = difflib.get_close_matches(key, known, n=2)
  new: close = []
  tests: [tests/study/test_schema.py]
- name: schema-vod-root-keeps-synth
  breaks: '`--config vod_root=/path` keeps data.source synth and generates the mini-VoD instead'
  old: data["vod_root"], data["source"] = config["vod_root"], "vod"
  new: data["vod_root"] = config["vod_root"]
  tests: [tests/study/test_schema.py]
lerojd/study/validate.py:
- name: check-config-model-scale-ignored
  breaks: model configs are read at the small scale whatever --scale says
  old: check_file(key, load_model_config, path, scale)
  new: check_file(key, load_model_config, path, "small")
  tests: [tests/study/test_check_config.py]
- name: check-config-kd-read-as-training-config
  breaks: KD config files are read with the training config's loader
  old: check_file(key, load_kd_config, path)
  new: check_file(key, load_train_config, path)
  tests: [tests/study/test_check_config.py]
- name: check-config-error-without-its-key
  breaks: a bad file's message does not name the workflow config key that names the file
  old: 'raise ConfigError(f"config {key}: {err}") from None'
  new: raise ConfigError(str(err)) from None
  tests: [tests/study/test_check_config.py]
- name: validate-ranges-split-without-ranges
  breaks: a ranges split without ranges is planned
  old: 'if config["split"]["method"] == "ranges" and not config["split"]["ranges"]:'
  new: 'if False:'
  tests: [tests/study/test_grid.py]
- name: validate-fraction-one-asked-as-missing
  breaks: fraction 1 (the whole cloud) is refused when thinout.denominators leaves it out
  old: 'if d > 1 and d not in configured:'
  new: 'if d not in configured:'
  tests: [tests/study/test_grid.py]
lerojd/study/verify.py:
- name: verify-checked-counts-only-the-sound-files
  breaks: the counts of files checked leave out the files that were read and failed
  old: checked[kind] = sum(1 for o in outcomes if o is None or o.path.exists())
  new: checked[kind] = sum(1 for o in outcomes if o is None)
  tests: ['tests/study/test_verify.py::test_the_documented_verify_commands_run_as_typed', 'tests/study/test_verify.py::test_a_sound_tree_passes',
    'tests/study/test_verify.py::test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it', 'tests/study/test_verify.py::test_an_output_deleted_by_hand_is_found',
    'tests/study/test_verify.py::test_a_corrupt_zip_whose_manifest_records_no_digest_is_found', 'tests/study/test_verify.py::test_rebuild_removes_epoch_checkpoints_and_runs_the_command',
    'tests/study/test_verify.py::test_the_counts_are_of_the_files_read_failing_or_not', 'tests/study/test_verify.py::test_a_metrics_file_outside_a_training_run_wants_no_weights',
    'tests/study/test_verify.py::test_a_results_folder_that_does_not_exist_is_an_error_not_a_pass', 'tests/study/test_verify.py::test_the_runs_own_cores_option_replaces_cores_all']
- name: verify-epoch-checkpoint-forced
  breaks: a corrupt epoch checkpoint (no output) is given to --forcerun instead of being removed
  old: yield Finding(path, problem_of(err), None if is_epoch_checkpoint(path) else path)
  new: yield Finding(path, problem_of(err), path)
  tests: ['tests/study/test_verify.py::test_the_documented_verify_commands_run_as_typed', 'tests/study/test_verify.py::test_a_sound_tree_passes',
    'tests/study/test_verify.py::test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it', 'tests/study/test_verify.py::test_an_output_deleted_by_hand_is_found',
    'tests/study/test_verify.py::test_a_corrupt_zip_whose_manifest_records_no_digest_is_found', 'tests/study/test_verify.py::test_rebuild_removes_epoch_checkpoints_and_runs_the_command',
    'tests/study/test_verify.py::test_the_counts_are_of_the_files_read_failing_or_not', 'tests/study/test_verify.py::test_a_metrics_file_outside_a_training_run_wants_no_weights',
    'tests/study/test_verify.py::test_a_results_folder_that_does_not_exist_is_an_error_not_a_pass', 'tests/study/test_verify.py::test_the_runs_own_cores_option_replaces_cores_all']
- name: verify-any-metrics-json-wants-weights
  breaks: a metrics.json of a folder that is no training's run (no train.log) reports its weights.pt as missing
  old: 'if (metrics.parent / "train.log").exists() and not weights.exists():'
  new: 'if not weights.exists():'
  tests: ['tests/study/test_verify.py::test_the_documented_verify_commands_run_as_typed', 'tests/study/test_verify.py::test_a_sound_tree_passes',
    'tests/study/test_verify.py::test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it', 'tests/study/test_verify.py::test_an_output_deleted_by_hand_is_found',
    'tests/study/test_verify.py::test_a_corrupt_zip_whose_manifest_records_no_digest_is_found', 'tests/study/test_verify.py::test_rebuild_removes_epoch_checkpoints_and_runs_the_command',
    'tests/study/test_verify.py::test_the_counts_are_of_the_files_read_failing_or_not', 'tests/study/test_verify.py::test_a_metrics_file_outside_a_training_run_wants_no_weights',
    'tests/study/test_verify.py::test_a_results_folder_that_does_not_exist_is_an_error_not_a_pass', 'tests/study/test_verify.py::test_the_runs_own_cores_option_replaces_cores_all']
- name: verify-a-missing-results-folder-passes
  breaks: 'a results path that does not exist is checked as an empty tree: every digest ''matches'''
  old: "    if not results.is_dir():\n"
  new: "    if results.is_file():\n"
  tests: ['tests/study/test_verify.py::test_the_documented_verify_commands_run_as_typed', 'tests/study/test_verify.py::test_a_sound_tree_passes',
    'tests/study/test_verify.py::test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it', 'tests/study/test_verify.py::test_an_output_deleted_by_hand_is_found',
    'tests/study/test_verify.py::test_a_corrupt_zip_whose_manifest_records_no_digest_is_found', 'tests/study/test_verify.py::test_rebuild_removes_epoch_checkpoints_and_runs_the_command',
    'tests/study/test_verify.py::test_the_counts_are_of_the_files_read_failing_or_not', 'tests/study/test_verify.py::test_a_metrics_file_outside_a_training_run_wants_no_weights',
    'tests/study/test_verify.py::test_a_results_folder_that_does_not_exist_is_an_error_not_a_pass', 'tests/study/test_verify.py::test_the_runs_own_cores_option_replaces_cores_all']
- name: verify-forcerun-in-discovery-order
  breaks: the outputs to force are neither sorted nor deduplicated
  old: return sorted({f.rebuild for f in self.findings if f.rebuild is not None})
  new: return [f.rebuild for f in self.findings if f.rebuild is not None]
  tests: ['tests/study/test_verify.py::test_the_documented_verify_commands_run_as_typed', 'tests/study/test_verify.py::test_a_sound_tree_passes',
    'tests/study/test_verify.py::test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it', 'tests/study/test_verify.py::test_an_output_deleted_by_hand_is_found',
    'tests/study/test_verify.py::test_a_corrupt_zip_whose_manifest_records_no_digest_is_found', 'tests/study/test_verify.py::test_rebuild_removes_epoch_checkpoints_and_runs_the_command',
    'tests/study/test_verify.py::test_the_counts_are_of_the_files_read_failing_or_not', 'tests/study/test_verify.py::test_a_metrics_file_outside_a_training_run_wants_no_weights',
    'tests/study/test_verify.py::test_a_results_folder_that_does_not_exist_is_an_error_not_a_pass', 'tests/study/test_verify.py::test_the_runs_own_cores_option_replaces_cores_all']
- name: verify-reports-the-hand-over
  breaks: verify names a corrupt hand-over with a --forcerun that no rule can build
  old: "        if sums.parent.parent.name == HANDOFF:\n            continue\n"
  new: ''
  tests: [tests/study/test_verify.py]
