# Mutants of lerojd/evaluation/, keyed by the module they change (benchmarks/mutations.py runs them; docs/conventions.md,
# section 11). Each is one bug a refactor could make: `old`, a snippet that occurs exactly once in the module, is
# replaced by `new`; `tests` should then fail; `breaks` names the behaviour it breaks. Adding a mutant is one entry.

lerojd/evaluation/core.py:
- name: metrics-bev-and-3d-swapped
  breaks: BEV AP computed from 3D overlaps and 3D AP from BEV ones
  old: 'overlap = {"bev": pairs.bev, "3d": pairs.d3}'
  new: 'overlap = {"bev": pairs.d3, "3d": pairs.bev}'
  tests: [tests/evaluation/test_evaluator.py]
- name: frames-default-to-the-ground-truth
  breaks: evaluate scores every ground-truth frame, not the predicted ones
  old: frames = list(predictions) if frames is None else list(frames)
  new: frames = list(gt) if frames is None else list(frames)
  tests: [tests/evaluation/test_evaluator.py]
- name: taken-pairs-gt-and-dt-swapped
  breaks: a taken frame set shifts gt rows by the detections' starts
  old: take_pairs(self.pairs, self.gt, self.dt, gt, dt, picks)
  new: take_pairs(self.pairs, self.gt, self.dt, dt, gt, picks)
  tests: [tests/evaluation/test_evaluator.py]
- name: occlusion-and-height-swapped
  breaks: ground truth filtered with the height and occlusion limits swapped
  old: gt_flags = gt_ignore_flags(gt_boxes, cls, region, min_height, max_occlusion)
  new: gt_flags = gt_ignore_flags(gt_boxes, cls, region, max_occlusion, min_height)
  tests: [tests/evaluation/test_evaluator.py]
lerojd/evaluation/folder.py:
- name: evaluate-cli-frames-of-the-ground-truth
  breaks: without --frames, every ground-truth frame is scored
  old: frames = read_frame_ids(frames_file) if frames_file is not None else list(pred_files)
  new: frames = read_frame_ids(frames_file) if frames_file is not None else list(gt_files)
  tests: [tests/evaluation/test_command.py]
- name: evaluate-cli-skips-the-manifest
  breaks: a prediction folder changed after `lerojd predict` is scored
  old: '    verify_folder_manifest(pred_dir)'
  new: '    pass'
  tests: [tests/evaluation/test_command.py, tests/test_io.py]
- name: evaluate-cli-missing-gt-tolerated
  breaks: a prediction without a ground-truth file is not named
  old: "        if frame not in gt_files:\n"
  new: "        if frame not in gt_files and frame not in pred_files:\n"
  tests: [tests/evaluation/test_command.py]
lerojd/evaluation/matching.py:
- name: gt-height-limit-inclusive
  breaks: ground truth exactly 40 px high is counted
  old: (gt.height <= min_height)
  new: (gt.height < min_height)
  tests: [tests/evaluation/test_evaluator.py, tests/evaluation/test_devkit.py]
- name: overlap-threshold-inclusive
  breaks: an overlap equal to the IoU threshold matches
  old: keep = (overlap > min_overlap)
  new: keep = (overlap >= min_overlap)
  tests: [tests/evaluation/test_evaluator.py, tests/evaluation/test_devkit.py]
- name: r11-without-recall-0
  breaks: 11-point AP samples recall 0.1 .. 1.0 instead of 0 .. 1.0
  old: points, divisor = range(0, N_SAMPLE_PTS, 4), 11
  new: points, divisor = range(4, N_SAMPLE_PTS + 1, 4), 11
  tests: [tests/evaluation/test_evaluator.py]
- name: precision-prefix-max
  breaks: precision interpolated by the maximum over lower recalls, not higher ones
  old: precision = np.maximum.accumulate(precision[::-1])[::-1]
  new: precision = np.maximum.accumulate(precision)
  tests: [tests/evaluation/test_evaluator.py]
- name: threshold-step-of-41-points
  breaks: score thresholds sampled at recall steps of 1/41 instead of 1/40
  old: current += 1 / (num_sample_pts - 1.0)
  new: current += 1 / num_sample_pts
  tests: [tests/evaluation/test_evaluator.py, tests/evaluation/test_devkit.py]
- name: tp-takes-the-lowest-score
  breaks: the threshold pass matches each box to its lowest-scoring candidate
  old: pick = s.argmax(axis=1)
  new: pick = np.where(free, s, np.inf).argmin(axis=1)
  tests: [tests/evaluation/test_evaluator.py, tests/evaluation/test_devkit.py]
lerojd/evaluation/overlaps.py:
- name: rotation-offset-on-the-ground-truth
  breaks: the devkit's 0.01 rad goes on the ground truth instead of the detections
  old: gt_bev, dt_bev = _bev_rows(gt, 0.0), _bev_rows(dt, DT_ROTATION_OFFSET)
  new: gt_bev, dt_bev = _bev_rows(gt, DT_ROTATION_OFFSET), _bev_rows(dt, 0.0)
  tests: [tests/evaluation/test_devkit.py]
- name: dims-h-and-w-swapped
  breaks: label dims read as (l, w, h) where (l, h, w) is meant
  old: dims_lhw=cat("dims_hwl", (3,), np.float64)[:, [2, 0, 1]]
  new: dims_lhw=cat("dims_hwl", (3,), np.float64)[:, [2, 1, 0]]
  tests: [tests/evaluation/test_evaluator.py, tests/evaluation/test_devkit.py]
- name: height-overlap-upwards
  breaks: the ground truth's top taken at its bottom minus the detection's height
  old: iw = np.minimum(dy, gy) - np.maximum(dy - dh, gy - gh)
  new: iw = np.minimum(dy, gy) - np.maximum(dy - dh, gy - dh)
  tests: [tests/evaluation/test_evaluator.py, tests/evaluation/test_devkit.py]
- name: pairs-of-the-first-frame
  breaks: every ground-truth box is paired with the first frame's detections
  old: d = np.repeat(dt_start[gt_frame] - first_pair, per_gt) + np.arange(total)
  new: d = np.repeat(dt_start[0] - first_pair, per_gt) + np.arange(total)
  tests: [tests/evaluation/test_evaluator.py]
- name: overlaps-second-chunk-offset
  breaks: 'past the first chunk: every chunk''s BEV IoU divides the first chunk''s intersections'
  old: bev[s:s + chunk_pairs] = iou_from_intersection(gt_t[gc], dt_t[dc], inter[s:s + chunk_pairs])
  new: bev[s:s + chunk_pairs] = iou_from_intersection(gt_t[gc], dt_t[dc], inter[:len(gc)])
  tests: [tests/evaluation/test_overlaps.py]
lerojd/evaluation/protocol.py:
- name: sr-bin-closed-at-30m
  breaks: a box at exactly 30 m counted in SR too
  old: '"sr": {"z": [0.0, 30.0]},'
  new: '"sr": {"z": [0.0, 30.0], "closed": True},'
  tests: [tests/evaluation/test_evaluator.py, tests/evaluation/test_devkit.py]
- name: mr-bin-to-55m
  breaks: the mid-range bin reaches 55 m
  old: '"mr": {"z": [30.0, 50.0]},'
  new: '"mr": {"z": [30.0, 55.0]},'
  tests: ['tests/evaluation/test_evaluator.py::test_range_bins_hold_the_boxes_on_their_side_of_0_30_and_50_m', tests/evaluation/test_devkit.py]
- name: bins-exclude-lower-bound
  breaks: a box at exactly 0 m (30 m) left out of SR (MR)
  old: inside &= v >= lo
  new: inside &= v > lo
  tests: ['tests/evaluation/test_evaluator.py::test_range_bins_hold_the_boxes_on_their_side_of_0_30_and_50_m', tests/evaluation/test_devkit.py]
- name: sr-bin-closed-at-30m-vs-devkit
  breaks: a box at exactly 30 m counted in SR too
  old: '"sr": {"z": [0.0, 30.0]},'
  new: '"sr": {"z": [0.0, 30.0], "closed": True},'
  tests: [tests/evaluation/test_devkit.py]
- name: bins-exclude-lower-bound-vs-devkit
  breaks: a box at exactly 0 m (30 m) left out of SR (MR)
  old: inside &= v >= lo
  new: inside &= v > lo
  tests: [tests/evaluation/test_devkit.py]
- name: iou-threshold-one-allowed
  breaks: an IoU threshold of 1 (no box can match) is accepted
  old: not 0.0 <= value < 1.0
  new: not 0.0 <= value <= 1.0
  tests: [tests/evaluation/test_evaluator.py]
