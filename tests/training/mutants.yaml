# Mutants of lerojd/training/, keyed by the module they change (benchmarks/mutations.py runs them; docs/conventions.md,
# section 11). Each is one bug a refactor could make: `old`, a snippet that occurs exactly once in the module, is
# replaced by `new`; `tests` should then fail; `breaks` names the behaviour it breaks. Adding a mutant is one entry.

lerojd/training/checkpoint.py:
- name: digest-ignores-dtype-and-shape
  breaks: a reshaped or retyped tensor keeps the checkpoint's digest
  old: "            h.update(f\"T{t.dtype}{tuple(t.shape)}\".encode())\n"
  new: ''
  tests: [tests/training/test_checkpoint.py]
- name: load-skips-the-digest
  breaks: a changed checkpoint loads without complaint
  old: 'if recorded is not None and recorded != content_digest(ckpt):'
  new: 'if recorded is None and recorded != content_digest(ckpt):'
  tests: ['tests/workflow/test_faults.py::test_a_corrupt_epoch_checkpoint_is_refused']
- name: seed-ignored-by-torch
  breaks: every seed initialises the weights alike
  old: torch.manual_seed(seed)
  new: torch.manual_seed(0)
  tests: [tests/training/test_checkpoint.py]
- name: digest-ignores-dict-keys
  breaks: two checkpoints that differ only in a key name share a digest
  old: "                h.update(repr(key).encode())\n"
  new: ''
  tests: [tests/training/test_checkpoint.py]
lerojd/training/config.py:
- name: refine-stage-gets-the-first-limit
  breaks: a first stage runs the refinement epoch limit and vice versa
  old: return self.max_epochs_first if stage == "first" else self.max_epochs_refine
  new: return self.max_epochs_refine if stage == "first" else self.max_epochs_first
  tests: [tests/training/test_config.py]
- name: first-val-epoch-rounded-down
  breaks: val_from's first validated epoch is rounded down, one epoch early for an odd epoch limit
  old: return min(max_epochs, max(1, math.ceil(self.val_from * max_epochs)))
  new: return min(max_epochs, max(1, math.floor(self.val_from * max_epochs)))
  tests: [tests/training/test_engine.py]
- name: first-val-epoch-past-the-limit
  breaks: val_from 1 validates no epoch of the stage
  old: return min(max_epochs, max(1, math.ceil(self.val_from * max_epochs)))
  new: return max(1, math.ceil(self.val_from * max_epochs) + 1)
  tests: [tests/training/test_engine.py]
lerojd/training/ema.py:
- name: ema-warmup-too-slow
  breaks: the EMA warm-up is slower
  old: (1.0 + updates) / (5.0 + updates)
  new: (1.0 + updates) / (10.0 + updates)
  tests: [tests/training/test_ema.py]
- name: ema-weights-reversed
  breaks: the average moves by d towards the model, not 1 - d
  old: torch._foreach_lerp_(avg, cur, 1.0 - d)
  new: torch._foreach_lerp_(avg, cur, d)
  tests: [tests/training/test_ema.py]
- name: ema-buffers-copied
  breaks: BatchNorm's running statistics are copied, not averaged
  old: 'if value.dtype.is_floating_point:'
  new: 'if value.requires_grad:'
  tests: [tests/training/test_ema.py]
- name: ema-counter-frozen
  breaks: the decay never leaves its first warm-up value
  old: "        self.updates += 1\n"
  new: ''
  tests: [tests/training/test_ema.py]
lerojd/training/engine.py:
- name: selection-keeps-last-epoch
  breaks: model selection always keeps the last epoch
  old: improved = score is not None and score > self.best_score
  new: improved = True
  tests: [tests/training/test_engine.py]
- name: selection-on-test-split
  breaks: model selection scores the test split instead of val
  old: val = evaluate_split(self.evaluated, self.data["val"], self.val_gt, self.device,
  new: val = evaluate_split(self.evaluated, self.data["test"], ground_truth(self.data["test"]), self.device,
  tests: [tests/training/test_engine.py]
- name: selection-ties-keep-the-later-epoch
  breaks: an epoch that only equals the best replaces it
  old: improved = score is not None and score > self.best_score
  new: improved = score is not None and score >= self.best_score
  tests: [tests/training/test_engine.py]
- name: val-from-ignored-by-the-stopping-rule
  breaks: a run may stop before its first validated epoch, with no selected model
  old: 'if epochs_done < max(cfg.min_epochs, cfg.first_val_epoch(max_epochs)):'
  new: 'if epochs_done < cfg.min_epochs:'
  tests: [tests/training/test_engine.py]
- name: resume-before-the-first-val-starts-afresh
  breaks: a run killed before its first validated epoch (no best.pt yet) restarts from epoch 0
  old: (self.best_path.is_file() or not validated_yet)
  new: self.best_path.is_file()
  tests: ['tests/workflow/test_faults.py::test_sigkill_mid_training_then_the_same_command_resumes_and_matches_an_uninterrupted_run']
- name: val-from-epoch-one-late
  breaks: the first epoch that val_from allows is not validated
  old: validated = self.epoch >= cfg.first_val_epoch(self.max_epochs)
  new: validated = self.epoch > cfg.first_val_epoch(self.max_epochs)
  tests: [tests/training/test_engine.py]
- name: test-scored-with-last-weights
  breaks: the test split is evaluated with the last epoch's weights, not the selected one's
  old: "        best = checkpoint.load(self.best_path)\n        self.evaluated.load_state_dict(best[\"model\"])\n"
  new: "        best = checkpoint.load(self.best_path)\n"
  tests: [tests/training/test_engine.py]
- name: weights-out-are-the-last-epochs
  breaks: the written weights are the last epoch's
  old: 'checkpoint.save(spec.weights_out, {k: v for k, v in best.items()'
  new: 'checkpoint.save(spec.weights_out, {k: v for k, v in self.checkpoint().items()'
  tests: [tests/training/test_engine.py]
- name: resume-forgets-the-optimiser
  breaks: a resumed run restarts Adam's moments
  old: "        self.optimizer.load_state_dict(last[\"optimizer\"])\n"
  new: ''
  tests: [tests/training/test_engine.py]
- name: resume-forgets-the-trainer-state
  breaks: a resumed run forgets its best epoch and history
  old: self.state = TrainerState.from_dict(last["trainer"])
  new: pass
  tests: [tests/training/test_engine.py]
- name: patience-off-by-one
  breaks: early stopping waits one epoch too many
  old: epochs_done - best_epoch < cfg.patience
  new: epochs_done - best_epoch <= cfg.patience
  tests: [tests/training/test_engine.py]
- name: handoff-train-keys-another-modality
  breaks: 'the training keys its predictions for a call the workflow never makes: nothing is taken over'
  old: base=spec.base, thin=spec.thin, modality=spec.modality, batch_size=None,
  new: base=spec.base, thin=spec.thin, modality=None, batch_size=None,
  tests: [tests/training/test_handoff.py]
- name: omit-resume-key-data-root
  breaks: 'key input dropped: a checkpoint of another data root is continued'
  old: '"data_root": str(Path(spec.data_root).resolve()),'
  new: ''
  tests: [tests/training/test_keys.py]
- name: omit-resume-key-kd-inputs
  breaks: 'key input dropped: a KD student continues after its teacher''s weights changed'
  old: inputs += [] if spec.kd is None else spec.kd.input_files()
  new: inputs += []
  tests: [tests/training/test_keys.py]
- name: omit-train-cache-frames
  breaks: 'key not passed on: train config cache_frames never reaches the datasets'
  old: training=training, cache=cfg.cache_frames,
  new: training=training,
  tests: [tests/training/test_config_fields.py]
- name: omit-train-beta2
  breaks: 'key not passed on: every step sets Adam''s beta2 to the default (the optimiser''s own is overwritten)'
  old: set_hyperparameters(optimizer, lr, beta1, cfg.beta2)
  new: set_hyperparameters(optimizer, lr, beta1, 0.99)
  tests: [tests/training/test_config_fields.py]
lerojd/training/handoff.py:
- name: handoff-stored-file-not-checked
  breaks: a stored metrics file changed after its key is copied
  old: '        elif sha256_file(source) != checksum:'
  new: '        elif False:'
  tests: [tests/training/test_handoff.py]
- name: handoff-folder-not-checked
  breaks: stored prediction files that fail their manifest are copied
  old: '            verify_folder_manifest(source)'
  new: '            pass'
  tests: [tests/training/test_handoff.py]
- name: handoff-clear-keeps-the-keys
  breaks: a training that fails after clearing leaves the old keys, which then vouch for other files
  old: '        _key_path(folder, name).unlink(missing_ok=True)'
  new: '        pass'
  tests: [tests/training/test_handoff.py]
- name: handoff-key-ignores-the-ground-truth
  breaks: metrics are taken over for changed ground truth
  old: '            gt.update(f"{frame} {sha256_file(Path(gt_dir) / f''{frame}.txt'')}\n".encode())'
  new: '            gt.update(frame.encode())'
  tests: [tests/training/test_handoff.py]
- name: handoff-evaluate-key-of-unchecked-files
  breaks: prediction files changed after `lerojd predict` get the metrics of the unchanged ones
  old: "        verify_folder_manifest(pred_dir)\n"
  new: ''
  tests: [tests/workflow/test_faults.py, tests/training/test_handoff.py]
- name: omit-predict-key-thin
  breaks: 'key input dropped: a hand-over of other thinned data is taken'
  old: '"thin": file_digest(thin), '
  new: ''
  tests: [tests/training/test_keys.py]
lerojd/training/inference.py:
- name: inference-device-ignores-the-request
  breaks: '--device is ignored: a run asked for on another device runs on the default one'
  old: return torch.device(name or ("cuda" if torch.cuda.is_available() else "cpu"))
  new: return torch.device("cuda" if torch.cuda.is_available() else "cpu")
  tests: [tests/training/test_predict.py]
- name: inference-lidar-without-base-accepted
  breaks: a lidar modality without the base index set reads every lidar row, with no clear error
  old: 'if use_lidar and base is None:'
  new: 'if False:'
  tests: [tests/training/test_predict.py]
- name: inference-thin-set-ignored
  breaks: predictions and the training's evaluation read the full lidar instead of the thinned set
  old: thin=load_index_set(thin), config=config)
  new: thin=None, config=config)
  tests: [tests/training/test_predict.py]
- name: inference-detections-of-the-wrong-frame
  breaks: a batch's detections are written to the frames in reverse order
  old: 'for sample, det in zip(samples, dets, strict=True):'
  new: 'for sample, det in zip(samples, dets[::-1], strict=True):'
  tests: [tests/training/test_predict.py]
lerojd/training/schedule.py:
- name: anneal-cubed
  breaks: the adapted schedule anneals with cos(pi pct^3)
  old: g = pct ** (1.0 / 3.0) if cube_root else pct
  new: g = pct ** 3.0 if cube_root else pct
  tests: [tests/training/test_schedule.py]
- name: decay-phase-from-step-0
  breaks: the decay phase measures progress from step 0
  old: pct = (step - warm) / max(total_steps - warm, 1)
  new: pct = step / max(total_steps, 1)
  tests: [tests/training/test_schedule.py]
- name: final-lr-without-div-factor
  breaks: the LR ends at lr / final_div, not lr / div_factor / final_div
  old: anneal(config.lr, low / config.final_div, pct, config.cube_root)
  new: anneal(config.lr, config.lr / config.final_div, pct, config.cube_root)
  tests: [tests/training/test_schedule.py]
- name: warm-up-momentum-rises
  breaks: beta1 rises during the warm-up instead of falling
  old: anneal(mom_hi, mom_lo, pct, config.cube_root)
  new: anneal(mom_lo, mom_hi, pct, config.cube_root)
  tests: [tests/training/test_schedule.py]
