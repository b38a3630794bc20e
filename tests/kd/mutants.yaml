# Mutants of lerojd/kd/, keyed by the module they change (benchmarks/mutations.py runs them; docs/conventions.md,
# section 11). Each is one bug a refactor could make: `old`, a snippet that occurs exactly once in the module, is
# replaced by `new`; `tests` should then fail; `breaks` names the behaviour it breaks. Adding a mutant is one entry.

lerojd/kd/config.py:
- name: student-epochs-to-the-refine-limit
  breaks: the student's epoch limit lands on the refinement stage it never runs
  old: return dataclasses.replace(train, max_epochs_first=kd.epochs,
  new: return dataclasses.replace(train, max_epochs_refine=kd.epochs,
  tests: [tests/kd/test_losses.py]
- name: student-keeps-the-train-lr
  breaks: the student trains at the train config's peak LR, not the KD config's
  old: schedule=dataclasses.replace(train.schedule, lr=kd.lr))
  new: schedule=train.schedule)
  tests: [tests/kd/test_losses.py, tests/kd/test_units.py]
- name: kd-tau-range-unchecked
  breaks: a label-KD threshold above 1 is accepted
  old: 'if not self.tau or not all(0.0 <= t <= 1.0 for t in self.tau):'
  new: 'if not self.tau:'
  tests: [tests/kd/test_losses.py]
lerojd/kd/distill.py:
- name: kd-logit-weights-swapped
  breaks: logit-KD classification weighed by lambda_l-reg
  old: out["l_cls"] = w.l_cls * logit_cls_loss
  new: out["l_cls"] = w.l_reg * logit_cls_loss
  tests: [tests/kd/test_losses.py]
- name: kd-label-gt-unused
  breaks: label-KD's merged boxes never reach the detection loss
  old: "        total, parts = model.weighted_loss(preds, gt, w.cls, w.reg)\n        kd = kd_losses("
  new: "        total, parts = model.weighted_loss(preds, batch[\"gt_boxes\"], w.cls, w.reg)\n        kd = kd_losses("
  tests: [tests/kd/test_distill.py]
- name: kd-adapter-always-training
  breaks: the feature adapter's BatchNorm stays in training mode while the student evaluates
  old: self.adapter.train(model.training)
  new: self.adapter.train(True)
  tests: [tests/kd/test_distill.py]
lerojd/kd/engine.py:
- name: teacher-on-the-run-base
  breaks: the teacher's own base index set is ignored
  old: base = kd.teacher_base if kd.teacher_base is not None else run_base
  new: base = run_base
  tests: [tests/kd/test_engine.py]
- name: teacher-thin-dropped
  breaks: the teacher sees its full lidar instead of its thinned set
  old: thin=load_index_set(kd.teacher_thin), config=data)
  new: thin=None, config=data)
  tests: [tests/kd/test_engine.py]
- name: resume-key-without-the-teacher
  breaks: a student resumes a checkpoint made against another teacher
  old: return [self.teacher_weights, self.teacher_thin, self.teacher_base]
  new: return [self.teacher_thin, self.teacher_base]
  tests: [tests/kd/test_engine.py]
- name: omit-distiller-teacher-bn-mode
  breaks: 'factory drops a mode: build_distiller ignores teacher_bn_eval'
  old: bn_eval=kd.config.teacher_bn_eval,
  new: ''
  tests: [tests/kd/test_config_fields.py]
lerojd/kd/losses.py:
- name: kd-confident-threshold-strict
  breaks: an anchor whose teacher probability equals the threshold is not distilled
  old: .max(dim=-1).values >= score_thresh
  new: .max(dim=-1).values > score_thresh
  tests: [tests/kd/test_losses.py, tests/kd/test_units.py]
- name: kd-logit-reg-normalised-over-the-batch
  breaks: logit-KD regression normalised by the batch's distilled anchors, not each sample's
  old: 'normaliser = anchors.sum(dim=1).clamp(min=1).to(student_box.dtype)  # (B,)'
  new: 'normaliser = anchors.sum().clamp(min=1).to(student_box.dtype).expand(b)  # (B,)'
  tests: [tests/kd/test_losses.py]
- name: kd-logit-cls-on-teacher-logits
  breaks: student probabilities compared with teacher logits
  old: squared = (p_s - torch.sigmoid(teacher_cls).to(p_s.dtype)) ** 2
  new: squared = (p_s - teacher_cls.to(p_s.dtype)) ** 2
  tests: [tests/kd/test_losses.py]
- name: kd-logit-cls-mean-over-every-channel
  breaks: logit-KD classification averaged over every anchor-class channel too, not summed over them per location (an A*K-th
    of the release's term)
  old: return squared.sum(dim=-1).mean()
  new: return squared.mean()
  tests: [tests/kd/test_losses.py]
- name: kd-positive-anchors-include-background
  breaks: logit-KD regression on the student's positive set regresses its background anchors too
  old: "    return labels > 0\n"
  new: "    return labels >= 0\n"
  tests: [tests/kd/test_losses.py, tests/kd/test_units.py]
- name: kd-label-duplicates-kept
  breaks: a teacher box duplicating one GT box is kept when another GT box is far
  old: keep &= (iou <= duplicate_iou).all(dim=1)
  new: keep &= (iou <= duplicate_iou).any(dim=1)
  tests: [tests/kd/test_losses.py]
- name: kd-label-tau-inclusive
  breaks: a teacher box scoring exactly tau is added
  old: keep = det["scores"] > tau[labels]
  new: keep = det["scores"] >= tau[labels]
  tests: [tests/kd/test_losses.py]
- name: label-kd-tau-of-the-next-class
  breaks: 'per class: label-KD thresholds a class''s teacher boxes by the next class''s tau'
  old: keep = det["scores"] > tau[labels]
  new: keep = det["scores"] > tau[(labels + 1) % len(tau)]
  tests: [tests/kd/test_config_fields.py]
lerojd/kd/roi_align.py:
- name: roi-samples-across-the-length
  breaks: samples across a box span its length
  old: across = steps.view(1, grid, 1) * boxes[:, 4].view(-1, 1, 1)
  new: across = steps.view(1, grid, 1) * boxes[:, 3].view(-1, 1, 1)
  tests: [tests/kd/test_roi_align.py]
- name: roi-y-normalised-by-the-x-range
  breaks: sample y normalised by the x extent of the range
  old: 2 * (pts[..., 1] - ymin) / (ymax - ymin) - 1
  new: 2 * (pts[..., 1] - ymin) / (xmax - xmin) - 1
  tests: [tests/kd/test_roi_align.py, tests/kd/test_units.py]
- name: roi-align-corners
  breaks: 'grid_sample with align_corners: samples half a cell off'
  old: "padding_mode=\"zeros\",\n                               align_corners=False)"
  new: "padding_mode=\"zeros\",\n                               align_corners=True)"
  tests: [tests/kd/test_roi_align.py]
- name: roi-turned-clockwise
  breaks: a turned box's samples run along the mirrored heading
  old: y = boxes[:, 1].view(-1, 1, 1) + s * along + c * across
  new: y = boxes[:, 1].view(-1, 1, 1) - s * along + c * across
  tests: [tests/kd/test_roi_align.py]
lerojd/kd/teacher.py:
- name: teacher-tracks-running-stats
  breaks: a train-mode teacher updates its BatchNorm running statistics
  old: "                    module.track_running_stats = False  # batch statistics, buffers left as they are\n"
  new: ''
  tests: ['tests/kd/test_distill.py::test_teacher_in_train_bn_mode_uses_batch_statistics_but_never_updates']
- name: teacher-sees-the-student-cloud
  breaks: collate_with_teacher puts the student's points in the teacher's batch
  old: '"points": s["teacher_points"]}'
  new: '"points": s["points"]}'
  tests: [tests/kd/test_distill.py]
- name: teacher-modality-unchecked
  breaks: a teacher trained on another modality than --teacher-modality is accepted
  old: 'if modality is not None and trained_on is not None and trained_on != modality:'
  new: 'if modality is not None and trained_on is None and trained_on != modality:'
  tests: [tests/kd/test_distill.py]
- name: omit-teacher-factory-bn-mode
  breaks: 'factory drops a mode: a teacher loaded from its checkpoint always normalises in eval mode'
  old: return cls(model.to(device), bn_eval=bn_eval)
  new: return cls(model.to(device))
  tests: [tests/kd/test_config_fields.py]
lerojd/kd/terms.py:
- name: unsupported-terms-reversed
  breaks: the terms a detector offers beyond the variant are reported as missing
  old: return sorted(VARIANT_TERMS[variant] - DETECTOR_TERMS.get(detector, frozenset()))
  new: return sorted(DETECTOR_TERMS.get(detector, frozenset()) - VARIANT_TERMS[variant])
  tests: ['tests/kd/test_distill.py::test_a_variant_the_detector_does_not_offer_is_refused']
- name: dsvt-offers-label-kd
  breaks: DSVT-P is offered label-KD, which no test trains
  old: '"dsvt_p": frozenset({"feature"}),'
  new: '"dsvt_p": frozenset({"feature", "label"}),'
  tests: ['tests/kd/test_distill.py::test_a_variant_the_detector_does_not_offer_is_refused', tests/kd/test_terms.py]
- name: offered-variants-inverted
  breaks: offered_variants lists the variants a detector cannot train
  old: return [v for v in VARIANTS if not unsupported_terms(detector, v)]
  new: return [v for v in VARIANTS if unsupported_terms(detector, v)]
  tests: ['tests/kd/test_distill.py::test_a_variant_the_detector_does_not_offer_is_refused', tests/kd/test_terms.py]
