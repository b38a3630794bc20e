# Mutants of the package top (cli, io, errors, config) and lerojd/commands/, keyed by the module they change (benchmarks/mutations.py runs them; docs/conventions.md,
# section 11). Each is one bug a refactor could make: `old`, a snippet that occurs exactly once in the module, is
# replaced by `new`; `tests` should then fail; `breaks` names the behaviour it breaks. Adding a mutant is one entry.

lerojd/cli.py:
- name: cli-error-status-1
  breaks: a LerojdError exits with status 1 instead of 2
  old: "        return 2\n    return status or 0"
  new: "        return 1\n    return status or 0"
  tests: ['tests/training/test_engine.py::test_cli_reports_a_bad_key_without_a_traceback']
- name: cli-pins-gpus-for-cpu-stages
  breaks: the data stages claim a GPU slot and train / predict do not
  old: 'if known.stage in GPU_STAGES:'
  new: 'if known.stage not in GPU_STAGES:'
  tests: [tests/test_cli.py]
- name: cli-error-as-a-traceback
  breaks: a bad input ends in a traceback
  old: "    except LerojdError as err:\n"
  new: "    except NotImplementedError as err:\n"
  tests: ['tests/training/test_engine.py::test_cli_reports_a_bad_key_without_a_traceback']
- name: cli-drops-the-commands-exit-status
  breaks: 'a command''s own exit status (lerojd verify: 1 = files fail) is lost: the CLI exits 0'
  old: "        return 2\n    return status or 0"
  new: "        return 2\n    return 0"
  tests: ['tests/study/test_verify.py::test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it']
lerojd/commands/anchor_heights.py:
- name: anchor-heights-in-the-lidar-frame
  breaks: bottom heights measured on lidar-frame boxes (camera_to_sensor without the lidar -> radar transform)
  old: boxes.append(label_boxes_in_radar(gt.select(keep), layout.calib(frame)))
  new: "from lerojd.data.boxes import camera_to_sensor\n            boxes.append(camera_to_sensor(gt.loc[keep], gt.dims_hwl[keep],\
    \ gt.ry[keep],\n                                          layout.calib(frame).T_cam_lidar))"
  tests: ['tests/report/test_reporting.py::test_anchor_heights_are_measured_in_the_radar_frame', tests/models/test_anchor_heights.py]
- name: anchor-heights-rounding-step
  breaks: heights rounded to 0.1 m instead of 0.05 m
  old: anchor["bottom_height"] = round(round(float(height) / STEP) * STEP, 2)
  new: anchor["bottom_height"] = round(float(height), 1)
  tests: ['tests/report/test_reporting.py::test_anchor_heights_are_measured_in_the_radar_frame', tests/models/test_anchor_heights.py]
- name: anchor-heights-of-the-base-block-only
  breaks: a scale's own anchors keep their configured heights
  old: blocks = [anchors] + [s["anchors"] for s in (doc.get("scales") or {}).values() if s and "anchors" in s]
  new: blocks = [anchors]
  tests: ['tests/report/test_reporting.py::test_anchor_heights_are_measured_in_the_radar_frame', tests/models/test_anchor_heights.py]
lerojd/commands/check_config.py:
- name: check-config-path-split-at-the-last-equals
  breaks: 'KEY=PATH is split at the last ''='': a path that holds one is cut'
  old: key, sep, path = text.partition("=")
  new: key, sep, path = text.rpartition("=")
  tests: [tests/study/test_check_config.py]
- name: check-config-empty-key-or-path-accepted
  breaks: '''=PATH'' and ''KEY='' are accepted'
  old: 'if not sep or not key or not path:'
  new: 'if not sep:'
  tests: [tests/study/test_check_config.py]
lerojd/commands/claims.py:
- name: claims-command-skips-the-lacking-pair-check
  breaks: a pair the study ran without bootstrap rows is judged not run instead of refused
  old: "    if lacking:\n"
  new: "    if False:\n"
  tests: [tests/study/test_claims.py]
- name: claims-command-reads-the-first-detector-only
  breaks: the other detectors' runs never reach the claims (their parts stay not run)
  old: '        for detector in exp.get("detectors", []):'
  new: '        for detector in exp.get("detectors", [])[:1]:'
  tests: [tests/study/test_claims.py]
- name: claims-command-writes-the-parts-as-claims
  breaks: claims.csv holds one row per part instead of one per claim
  old: for name, frame in (("claims.csv", claims_frame(results, manifest)),
  new: for name, frame in (("claims.csv", parts_frame(results, manifest)),
  tests: [tests/study/test_claims.py]
lerojd/commands/evaluate.py:
- name: handoff-evaluate-key-ignores-the-recall-points
  breaks: a 40-point evaluation takes the stored 11-point metrics over
  old: "regions_file=args.regions_file, recall_points=args.recall_points, iou=args.iou)\n        why_not"
  new: "regions_file=args.regions_file, recall_points=11, iou=args.iou)\n        why_not"
  tests: [tests/training/test_handoff.py]
- name: handoff-evaluate-key-of-the-stored-files
  breaks: other prediction files get the metrics of the handed-over ones
  old: key = handoff.evaluate_key(pred_dir=args.pred_dir,
  new: key = handoff.evaluate_key(pred_dir=args.handoff / handoff.PREDICTIONS,
  tests: [tests/training/test_handoff.py]
- name: handoff-evaluate-ignores-the-answer
  breaks: a call that was not taken over writes no metrics
  old: "        if why_not is None:\n            print(f\"evaluate:"
  new: "        if True:\n            print(f\"evaluate:"
  tests: [tests/training/test_handoff.py]
lerojd/commands/export.py:
- name: export-edges-of-the-first-box
  breaks: every box's edges join the first box's corners
  old: edges = (BOX_EDGES[None] + 8 * np.arange(len(boxes))[:, None, None]).reshape(-1, 2)
  new: edges = np.tile(BOX_EDGES, (len(boxes), 1))
  tests: [tests/data/test_export.py]
- name: export-boxes-in-the-lidar-frame
  breaks: exported boxes are in the lidar frame, the clouds in the radar frame
  old: boxes = label_boxes_in_radar(labels, layout.calib(frame))
  new: "from lerojd.data.boxes import camera_to_sensor\n    boxes = camera_to_sensor(labels.loc, labels.dims_hwl, labels.ry,\
    \ layout.calib(frame).T_cam_lidar)"
  tests: [tests/data/test_export.py]
- name: export-thin-without-the-base
  breaks: thinned clouds index the raw rows instead of the base rows
  old: assembler = FrameAssembler(layout, "L", base=base_set, thin=_load_for(spec.path, frame), config=config)
  new: assembler = FrameAssembler(layout, "L", base=None, thin=_load_for(spec.path, frame), config=config)
  tests: [tests/data/test_export.py]
lerojd/commands/fig_qualitative.py:
- name: busiest-frame-ties-to-the-later
  breaks: ties between frames go to the later one
  old: 'key=lambda i: (counts[i], -i)'
  new: 'key=lambda i: (counts[i], i)'
  tests: [tests/report/test_fig_qualitative.py]
- name: busiest-frame-counts-every-class
  breaks: the busiest frame counts the classes the evaluation ignores too
  old: counts = [int(np.isin(read_labels(layout.label(f)).name, DETECTION_CLASSES).sum()) for f in frames]
  new: counts = [len(read_labels(layout.label(f))) for f in frames]
  tests: [tests/report/test_fig_qualitative.py]
- name: qualitative-score-threshold-strict
  breaks: a detection scoring exactly the threshold is not drawn
  old: det.select(np.asarray(det.score) >= args.score_threshold)
  new: det.select(np.asarray(det.score) > args.score_threshold)
  tests: [tests/report/test_fig_qualitative.py]
lerojd/commands/fig_thinout.py:
- name: fig-thinout-radar-in-the-radar-frame
  breaks: the figure's radar points are moved by the inverse transform
  old: transform_points(layout.calib(frame).T_lidar_radar,
  new: transform_points(layout.calib(frame).T_radar_lidar,
  tests: [tests/report/test_fig_thinout_command.py]
- name: fig-thinout-frame-of-the-last
  breaks: without --frame, the last frame is drawn instead of the first
  old: frame = chosen_frame(args.frame, args.frames) if given or args.frames else base.frames[0]
  new: frame = chosen_frame(args.frame, args.frames) if given or args.frames else base.frames[-1]
  tests: [tests/report/test_fig_thinout_command.py]
- name: fig-thinout-thin-arg-split-at-every-colon
  breaks: a --thin path that holds a colon is refused
  old: parts = text.split(":", 2)
  new: parts = text.split(":")
  tests: [tests/report/test_fig_thinout_command.py]
lerojd/commands/predict.py:
- name: handoff-predict-key-ignores-the-batch
  breaks: a call with another batch size takes the stored predictions over
  old: modality=args.modality, batch_size=args.batch_size, device=args.device)
  new: modality=args.modality, batch_size=None, device=args.device)
  tests: [tests/training/test_handoff.py]
- name: predict-modality-of-the-checkpoint-always
  breaks: --modality is ignored
  old: frame_assembler(data_root, modality or ckpt["run"]["modality"],
  new: frame_assembler(data_root, ckpt["run"]["modality"],
  tests: [tests/training/test_predict.py]
- name: predict-split-ignored
  breaks: '--split is ignored: the test split is always predicted'
  old: frames = read_frame_ids(Path(split_dir) / f"{split}.txt")
  new: frames = read_frame_ids(Path(split_dir) / "test.txt")
  tests: [tests/training/test_predict.py]
- name: predict-in-fp32-always
  breaks: a bf16 training is predicted in fp32
  old: model.precision = ckpt["run"].get("precision") or resolve_precision(train_cfg.precision, dev)
  new: model.precision = "fp32"
  tests: [tests/training/test_predict.py]
- name: omit-predict-assembly-config
  breaks: 'factory drops a mode: lerojd predict assembles frames with the default radar scans and FOV filter'
  old: base, thin, train_cfg.data)
  new: base, thin, type(train_cfg.data)())
  tests: [tests/training/test_config_fields.py]
lerojd/commands/split.py:
- name: split-test-is-the-official-train
  breaks: the test split is VoD's official training set
  old: test = sorted(read_frame_ids(layout.image_set("val")))
  new: test = sorted(read_frame_ids(layout.image_set("train")))
  tests: [tests/data/test_split_command.py]
- name: split-ego-position-inverted
  breaks: sequences are cut on the odometry origin seen from the camera (odomToCamera read as odometry -> camera), not on
    the camera's position
  old: positions = [camera_position(read_pose(layout.pose(f)), layout.pose(f)) for f in frames]
  new: positions = [np.linalg.inv(read_pose(layout.pose(f))["odomToCamera"])[:3, 3] for f in frames]
  tests: [tests/data/test_split_command.py]
- name: split-ranges-overlap-allowed
  breaks: overlapping train and val ranges are accepted
  old: 'if set(train) & set(val):'
  new: 'if set(train) & set(val) and not val:'
  tests: [tests/data/test_split_command.py]
lerojd/commands/thin.py:
- name: thin-parent-check-inverted
  breaks: thin refuses 1/2 without a parent and 1/4 with one
  old: 'if (step == 1) != (args.parent is None):'
  new: 'if (step == 1) == (args.parent is None):'
  tests: [tests/data/test_materialise.py]
- name: thin-step-of-the-denominator
  breaks: the halving step is D / 2 instead of log2 D
  old: step = thinout.fraction_exponent(f"1/{args.denominator}")
  new: step = args.denominator // 2
  tests: [tests/data/test_materialise.py]
- name: thin-manifest-parent-is-base
  breaks: every manifest says it was built from the base set
  old: manifest["parent"] = str(args.parent) if args.parent else "base"
  new: manifest["parent"] = "base"
  tests: [tests/data/test_materialise.py]
lerojd/commands/train.py:
- name: omit-train-command-recall-points
  breaks: 'option dropped: lerojd train parses --recall-points and evaluates with 11'
  old: recall_points=args.recall_points, regions_file=args.regions_file,
  new: regions_file=args.regions_file,
  tests: [tests/training/test_engine.py, tests/evaluation/test_command.py]
lerojd/commands/verify.py:
- name: verify-cores-option-with-a-value-missed
  breaks: after `-- --jobs=8` (or --cores=4) the command adds --cores all as well
  old: cores = [] if any(a.split("=")[0] in CORES_OPTIONS for a in extra) else ["--cores", "all"]
  new: cores = [] if any(a in CORES_OPTIONS for a in extra) else ["--cores", "all"]
  tests: ['tests/study/test_verify.py::test_the_documented_verify_commands_run_as_typed', 'tests/study/test_verify.py::test_a_sound_tree_passes',
    'tests/study/test_verify.py::test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it', 'tests/study/test_verify.py::test_an_output_deleted_by_hand_is_found',
    'tests/study/test_verify.py::test_a_corrupt_zip_whose_manifest_records_no_digest_is_found', 'tests/study/test_verify.py::test_rebuild_removes_epoch_checkpoints_and_runs_the_command',
    'tests/study/test_verify.py::test_the_counts_are_of_the_files_read_failing_or_not', 'tests/study/test_verify.py::test_a_metrics_file_outside_a_training_run_wants_no_weights',
    'tests/study/test_verify.py::test_a_results_folder_that_does_not_exist_is_an_error_not_a_pass', 'tests/study/test_verify.py::test_the_runs_own_cores_option_replaces_cores_all']
- name: verify-passes-the-double-dash-on
  breaks: the `--` before snakemake's options goes into the printed command
  old: extra = args.snakemake_args[1:] if args.snakemake_args[:1] == ["--"] else args.snakemake_args
  new: extra = args.snakemake_args
  tests: ['tests/study/test_verify.py::test_the_documented_verify_commands_run_as_typed', 'tests/study/test_verify.py::test_a_sound_tree_passes',
    'tests/study/test_verify.py::test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it', 'tests/study/test_verify.py::test_an_output_deleted_by_hand_is_found',
    'tests/study/test_verify.py::test_a_corrupt_zip_whose_manifest_records_no_digest_is_found', 'tests/study/test_verify.py::test_rebuild_removes_epoch_checkpoints_and_runs_the_command',
    'tests/study/test_verify.py::test_the_counts_are_of_the_files_read_failing_or_not', 'tests/study/test_verify.py::test_a_metrics_file_outside_a_training_run_wants_no_weights',
    'tests/study/test_verify.py::test_a_results_folder_that_does_not_exist_is_an_error_not_a_pass', 'tests/study/test_verify.py::test_the_runs_own_cores_option_replaces_cores_all']
- name: verify-failures-exit-0
  breaks: lerojd verify exits 0 although files fail their check
  old: "    if not args.rebuild:\n        return 1\n"
  new: "    if not args.rebuild:\n        return 0\n"
  tests: ['tests/study/test_verify.py::test_the_documented_verify_commands_run_as_typed', 'tests/study/test_verify.py::test_a_sound_tree_passes',
    'tests/study/test_verify.py::test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it', 'tests/study/test_verify.py::test_an_output_deleted_by_hand_is_found',
    'tests/study/test_verify.py::test_a_corrupt_zip_whose_manifest_records_no_digest_is_found', 'tests/study/test_verify.py::test_rebuild_removes_epoch_checkpoints_and_runs_the_command',
    'tests/study/test_verify.py::test_the_counts_are_of_the_files_read_failing_or_not', 'tests/study/test_verify.py::test_a_metrics_file_outside_a_training_run_wants_no_weights',
    'tests/study/test_verify.py::test_a_results_folder_that_does_not_exist_is_an_error_not_a_pass', 'tests/study/test_verify.py::test_the_runs_own_cores_option_replaces_cores_all']
- name: verify-rebuild-deletes-the-outputs
  breaks: --rebuild deletes the outputs to force and keeps the corrupt epoch checkpoints
  old: "    for path in report.removals:\n"
  new: "    for path in report.forcerun:\n"
  tests: ['tests/study/test_verify.py::test_the_documented_verify_commands_run_as_typed', 'tests/study/test_verify.py::test_a_sound_tree_passes',
    'tests/study/test_verify.py::test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it', 'tests/study/test_verify.py::test_an_output_deleted_by_hand_is_found',
    'tests/study/test_verify.py::test_a_corrupt_zip_whose_manifest_records_no_digest_is_found', 'tests/study/test_verify.py::test_rebuild_removes_epoch_checkpoints_and_runs_the_command',
    'tests/study/test_verify.py::test_the_counts_are_of_the_files_read_failing_or_not', 'tests/study/test_verify.py::test_a_metrics_file_outside_a_training_run_wants_no_weights',
    'tests/study/test_verify.py::test_a_results_folder_that_does_not_exist_is_an_error_not_a_pass', 'tests/study/test_verify.py::test_the_runs_own_cores_option_replaces_cores_all']
- name: verify-program-path-relative-from-anywhere
  breaks: the printed snakemake is a ../../ path outside the folder when .venv does not lie below it
  old: return relative if not relative.startswith("..") else str(program)
  new: return relative
  tests: ['tests/study/test_verify.py::test_the_documented_verify_commands_run_as_typed', 'tests/study/test_verify.py::test_a_sound_tree_passes',
    'tests/study/test_verify.py::test_every_corrupt_file_is_named_with_the_command_that_rebuilds_it', 'tests/study/test_verify.py::test_an_output_deleted_by_hand_is_found',
    'tests/study/test_verify.py::test_a_corrupt_zip_whose_manifest_records_no_digest_is_found', 'tests/study/test_verify.py::test_rebuild_removes_epoch_checkpoints_and_runs_the_command',
    'tests/study/test_verify.py::test_the_counts_are_of_the_files_read_failing_or_not', 'tests/study/test_verify.py::test_a_metrics_file_outside_a_training_run_wants_no_weights',
    'tests/study/test_verify.py::test_a_results_folder_that_does_not_exist_is_an_error_not_a_pass', 'tests/study/test_verify.py::test_the_runs_own_cores_option_replaces_cores_all']
lerojd/config.py:
- name: digest-depends-on-key-order
  breaks: the config digest changes with the order of the keys
  old: json.dumps(plain(obj), sort_keys=True, separators=(",", ":"))
  new: json.dumps(plain(obj), separators=(",", ":"))
  tests: [tests/training/test_config.py]
- name: unknown-keys-reversed
  breaks: unknown keys pass, and a config missing keys is refused
  old: unknown = sorted(set(data) - set(names))
  new: unknown = sorted(set(names) - set(data))
  tests: ['tests/training/test_engine.py::test_bad_config_keys_are_errors']
- name: config-floats-truncated-to-int
  breaks: 'batch_size: 2.5 is read as 2'
  old: 'if isinstance(value, bool) or (kind is int and isinstance(value, float) and not value.is_integer()):'
  new: 'if isinstance(value, bool):'
  tests: [tests/training/test_config.py]
lerojd/errors.py:
- name: data-error-not-a-lerojd-error
  breaks: a malformed file escapes the CLI's error handling
  old: 'class DataError(LerojdError):'
  new: 'class DataError(Exception):'
  tests: ['tests/data/test_thinout.py::test_errors_are_lerojd_errors']
- name: config-error-not-a-lerojd-error
  breaks: a bad config value escapes the CLI's error handling
  old: 'class ConfigError(LerojdError):'
  new: 'class ConfigError(Exception):'
  tests: ['tests/data/test_thinout.py::test_errors_are_lerojd_errors']
- name: config-error-is-a-data-error
  breaks: a bad config value is reported as a data (file) error
  old: 'class ConfigError(LerojdError):'
  new: 'class ConfigError(DataError):'
  tests: [tests/test_cli.py]
lerojd/io.py:
- name: plain-keeps-tuples
  breaks: 'config tuples survive plain(): a JSON round trip no longer gives back the same dict'
  old: 'if isinstance(value, list | tuple):'
  new: 'if isinstance(value, list):'
  tests: [tests/models/test_config.py]
- name: folder-manifest-ignores-added-files
  breaks: a file added to a checked folder goes unnoticed
  old: "    present = {p.name for p in folder.iterdir() if p.is_file() and p.name != FOLDER_MANIFEST\n               and\
    \ not p.name.startswith(\".\")}\n"
  new: "    present = set(sums)\n"
  tests: [tests/test_io.py]
- name: atomic-write-publishes-a-failed-block
  breaks: a block that fails half-way still publishes its partial output
  old: "        yield tmp_path\n        os.replace(tmp_path, path)\n"
  new: "        try:\n            yield tmp_path\n        finally:\n            os.replace(tmp_path, path)\n"
  tests: [tests/test_io.py]
- name: sha-check-inverted
  breaks: intact files are refused and changed ones accepted
  old: 'if sha256_file(path) != expected:'
  new: 'if sha256_file(path) == expected:'
  tests: [tests/test_io.py]
