# Mutants of lerojd/data/, keyed by the module they change (benchmarks/mutations.py runs them; docs/conventions.md,
# section 11). Each is one bug a refactor could make: `old`, a snippet that occurs exactly once in the module, is
# replaced by `new`; `tests` should then fail; `breaks` names the behaviour it breaks. Adding a mutant is one entry.

lerojd/data/augment.py:
- name: flip-keeps-the-yaw
  breaks: a flipped box keeps its heading
  old: "        out[:, 1] = -out[:, 1]\n        out[:, 6] = -out[:, 6]\n"
  new: "        out[:, 1] = -out[:, 1]\n"
  tests: [tests/data/test_datasets.py]
- name: scale-leaves-z
  breaks: global scaling leaves the points' z unscaled
  old: out[:, :3] *= np.float32(params.scale)
  new: out[:, :2] *= np.float32(params.scale)
  tests: [tests/data/test_datasets.py]
- name: flip-decision-inverted
  breaks: flips with probability 1 - flip_prob
  old: flip = bool(rng.random() < config.flip_prob)
  new: flip = bool(rng.random() > config.flip_prob)
  tests: [tests/data/test_datasets.py]
- name: scale-includes-the-yaw
  breaks: global scaling also scales the box yaw
  old: out[:, :6] *= np.float32(params.scale)
  new: out[:, :7] *= np.float32(params.scale)
  tests: [tests/data/test_datasets.py]
lerojd/data/boxes.py:
- name: ry-sign-flipped
  breaks: labels -> sensor boxes with the sign of ry flipped
  old: yaw_lidar = -(np.asarray(ry, dtype=np.float64).reshape(-1) + np.pi / 2)
  new: yaw_lidar = np.asarray(ry, dtype=np.float64).reshape(-1) - np.pi / 2
  tests: [tests/models/test_overfit.py]
- name: sensor-yaw-ignored
  breaks: labels -> sensor boxes keep the lidar-frame yaw, ignoring the sensor's yaw against the lidar
  old: yaw = np.arctan2(heading[:, 1], heading[:, 0])
  new: yaw = -ry - np.pi / 2
  tests: [tests/models/test_overfit.py]
- name: sensor-yaw-ignored-on-output
  breaks: sensor boxes -> camera labels ignoring the sensor's yaw against the lidar
  old: return loc, np.column_stack([h, w, l]), _wrap(-yaw_lidar - np.pi / 2)
  new: return loc, np.column_stack([h, w, l]), _wrap(-yaw - np.pi / 2)
  tests: [tests/models/test_overfit.py]
- name: points-in-boxes-height-of-the-length
  breaks: points inside a box are tested against half its length vertically
  old: '& (np.abs(d[..., 2]) <= boxes[:, 5] / 2)'
  new: '& (np.abs(d[..., 2]) <= boxes[:, 3] / 2)'
  tests: [tests/data/test_io.py, tests/data/test_datasets.py]
lerojd/data/calib.py:
- name: calib-rectification-before-the-transform
  breaks: R0_rect is applied before Tr_velo_to_cam
  old: return R0 @ self.Tr_velo_to_cam
  new: return self.Tr_velo_to_cam @ R0
  tests: [tests/data/test_io.py, tests/data/test_calib.py]
- name: calib-lidar-radar-composed-backwards
  breaks: lidar -> radar composed in the wrong order
  old: return self.T_radar_cam @ self.T_cam_lidar
  new: return self.T_cam_lidar @ self.T_radar_cam
  tests: [tests/data/test_io.py]
- name: fov-width-against-the-height
  breaks: the image's right edge taken at 1216 px (its height)
  old: (uv[:, 0] < width)
  new: (uv[:, 0] < height)
  tests: [tests/data/test_io.py, tests/data/test_calib.py]
- name: projection-drops-p2-translation
  breaks: P2's fourth column (the baseline term) is dropped
  old: uvw = xyz_cam @ P2[:3, :3].T + P2[:3, 3]
  new: uvw = xyz_cam @ P2[:3, :3].T
  tests: [tests/data/test_io.py, tests/data/test_calib.py]
- name: transform-without-transpose
  breaks: points are rotated by the transpose of the rotation
  old: out = xyz.astype(np.float64) @ T[:3, :3].T + T[:3, 3]
  new: out = xyz.astype(np.float64) @ T[:3, :3] + T[:3, 3]
  tests: [tests/data/test_io.py]
lerojd/data/dataset.py:
- name: augmentation-draw-ignores-the-epoch
  breaks: a sample gets the same flip, scale and shuffle every epoch
  old: np.random.default_rng([seed, epoch, index])
  new: np.random.default_rng([seed, index])
  tests: [tests/data/test_datasets.py]
- name: epoch-order-ignores-the-epoch
  breaks: every epoch visits the frames in the same order
  old: np.random.default_rng([seed, epoch, 2**31 - 1])
  new: np.random.default_rng([seed, 2**31 - 1])
  tests: [tests/data/test_datasets.py]
- name: lidar-rows-before-radar
  breaks: RL clouds stack lidar first
  old: cloud = np.concatenate(parts, axis=0)
  new: cloud = np.concatenate(parts[::-1], axis=0)
  tests: [tests/data/test_datasets.py]
- name: fov-through-the-lidar-calibration
  breaks: radar-frame points are tested for the field of view with the lidar's calibration
  old: fov_mask(cloud[:, :3], calib.T_cam_radar, calib.P2)
  new: fov_mask(cloud[:, :3], calib.T_cam_lidar, calib.P2)
  tests: [tests/data/test_datasets.py]
- name: thin-indices-taken-as-raw-rows
  breaks: a thinned set's indices are read as raw rows, not base rows
  old: rows = rows[keep]
  new: rows = keep
  tests: [tests/data/test_datasets.py]
- name: point-range-y-max-on-x
  breaks: the point-range mask tests y_max on x (drops points beyond x = 25.6 m)
  old: (points[:, 1] >= y0) & (points[:, 1] <= y1)
  new: (points[:, 1] >= y0) & (points[:, 0] <= y1)
  tests: [tests/data/test_datasets.py]
- name: box-range-needs-every-corner
  breaks: training drops boxes with a corner outside the range, not only those with none inside
  old: .all(axis=2).any(axis=1)
  new: .all(axis=2).all(axis=1)
  tests: [tests/data/test_datasets.py]
- name: drop-last-drops-a-full-batch
  breaks: drop_last also drops a last batch that is full
  old: len(batches[-1]) < batch_size
  new: len(batches[-1]) <= batch_size
  tests: [tests/data/test_datasets.py]
lerojd/data/dedup.py:
- name: crop-keeps-the-far-edge
  breaks: a point at exactly x_max (51.2 m) is kept by the open crop
  old: (xyz[:, 0] < x_max)
  new: (xyz[:, 0] <= x_max)
  tests: [tests/data/test_split_dedup.py, tests/data/test_crop_and_split.py]
- name: crop-y-max-on-x
  breaks: the crop's upper y bound is tested on x
  old: (xyz[:, 1] < y_max)
  new: (xyz[:, 0] < y_max)
  tests: [tests/data/test_split_dedup.py]
- name: base-rows-of-the-cropped-cloud
  breaks: base indices point into the cropped rows, not the raw file's
  old: kept = inside[unique_rows(points[inside])]
  new: kept = unique_rows(points[inside])
  tests: [tests/data/test_split_dedup.py]
- name: crop-in-the-wrong-frame
  breaks: the crop box is applied through the inverse transform (radar -> lidar)
  old: else transform_points(T_crop_lidar, points[:, :3])
  new: else transform_points(np.linalg.inv(T_crop_lidar), points[:, :3])
  tests: [tests/data/test_split_dedup.py]
- name: dedup-sorted-by-value
  breaks: de-duplicated rows come sorted by value, not in file order
  old: return np.sort(first).astype(np.int64)
  new: return first.astype(np.int64)
  tests: [tests/data/test_split_dedup.py]
lerojd/data/features.py:
- name: lidar-reflectance-in-rcs
  breaks: lidar reflectance lands in the radar RCS column
  old: out[:, COLUMN["intensity"]] = intensity
  new: out[:, COLUMN["rcs"]] = intensity
  tests: [tests/data/test_datasets.py, tests/data/test_features.py]
- name: radar-flag-in-intensity
  breaks: radar points get intensity 1 instead of the is_radar flag
  old: out[:, COLUMN["is_radar"]] = 1.0
  new: out[:, COLUMN["intensity"]] = 1.0
  tests: [tests/data/test_datasets.py, tests/data/test_features.py]
- name: velocity-columns-swapped
  breaks: the column named v_r_comp holds the uncompensated velocity
  old: '"v_r", "v_r_comp",'
  new: '"v_r_comp", "v_r",'
  tests: [tests/data/test_features.py, tests/data/test_datasets.py]
lerojd/data/indexsets.py:
- name: indexset-rows-off-by-one
  breaks: a freshly built index set answers each frame with the next frame's indices
  old: 'self._row = {f: i for i, f in enumerate(self.frames)}'
  new: 'self._row = {f: i for i, f in enumerate(self.frames, 1)}'
  tests: [tests/data/test_indexsets.py, tests/data/test_materialise.py]
- name: indexset-frame-ids-truncated
  breaks: saved frame ids are cut to 4 characters
  old: frames = np.array(self.frames, dtype="U16")
  new: frames = np.array(self.frames, dtype="U4")
  tests: [tests/data/test_io.py]
- name: indexset-load-skips-the-manifest
  breaks: a changed index set loads without a check
  old: "        verify_against_manifest(path)\n        try:"
  new: '        try:'
  tests: [tests/data/test_indexsets.py]
- name: indexset-offsets-not-checked
  breaks: an index set with more indices than its offsets cover loads
  old: offsets[-1] != len(indices)
  new: offsets[-1] > len(indices)
  tests: [tests/data/test_indexsets.py]
lerojd/data/predictions.py:
- name: predict-writes-no-detections
  breaks: '`lerojd predict` writes empty prediction files'
  old: write_prediction_file(tmp / f"{frame}.txt", labels[frame])
  new: write_prediction_file(tmp / f"{frame}.txt", labels[frame].select(labels[frame].score > 1.0))
  tests: [tests/training/test_engine.py]
- name: alpha-with-swapped-atan2
  breaks: alpha = ry - atan2(z, x) instead of atan2(x, z)
  old: alpha = ry - np.arctan2(loc[:, 0], loc[:, 2])
  new: alpha = ry - np.arctan2(loc[:, 2], loc[:, 0])
  tests: [tests/data/test_predictions.py]
- name: image-box-clipped-at-the-size
  breaks: 2D boxes clipped at 1936 x 1216 instead of 1935 x 1215
  old: limit = np.array([width - 1, height - 1], dtype=np.float64)
  new: limit = np.array([width, height], dtype=np.float64)
  tests: [tests/data/test_predictions.py]
- name: predictions-through-the-lidar-calibration
  breaks: radar-frame detections converted with the lidar's calibration
  old: loc, dims_hwl, ry = radar_boxes_to_camera(boxes, calib)
  new: loc, dims_hwl, ry = radar_boxes_to_camera(boxes, FrameCalib(calib.lidar, calib.lidar))
  tests: [tests/data/test_predictions.py]
- name: corners-behind-the-camera-kept
  breaks: corners behind the camera enter the 2D box
  old: uv, front = uv.reshape(-1, 8, 2), (depth > 0).reshape(-1, 8)
  new: uv, front = uv.reshape(-1, 8, 2), (depth > -np.inf).reshape(-1, 8)
  tests: [tests/data/test_predictions.py]
lerojd/data/split.py:
- name: sequence-break-one-frame-late
  breaks: a sequence ends one frame after the gap
  old: breaks = np.nonzero((np.diff(ids) != 1) | (steps > max_step))[0] + 1
  new: breaks = np.nonzero((np.diff(ids) != 1) | (steps > max_step))[0] + 2
  tests: ['tests/data/test_split_dedup.py::test_sequences_break_on_gaps_and_jumps']
- name: split-may-take-every-sequence
  breaks: a large val fraction can draw every sequence into val, leaving train empty
  old: 'for i in order[:-1]:'
  new: 'for i in order:'
  tests: [tests/data/test_split_dedup.py, tests/data/test_crop_and_split.py]
- name: split-seed-ignored
  breaks: the split's seed is not used
  old: np.random.default_rng(seed).permutation(len(sequences))
  new: np.random.default_rng(0).permutation(len(sequences))
  tests: ['tests/data/test_split_dedup.py::test_split_whole_sequences_near_target_and_seeded']
- name: ranges-exclude-the-last-frame
  breaks: an id range [first, last] leaves out `last`
  old: lo <= int(f) <= hi
  new: lo <= int(f) < hi
  tests: ['tests/data/test_split_dedup.py::test_ranges']
lerojd/data/synth/__init__.py:
- name: synth-overwrites-an-existing-tree
  breaks: generate replaces an existing tree without --force
  old: 'if out_root.exists() and not overwrite:'
  new: 'if out_root.exists() and overwrite:'
  tests: ['tests/data/test_synth.py::test_existing_tree_is_not_overwritten']
- name: sequence-lengths-one-short
  breaks: sequences can have no frame
  old: lengths = 1 + np.floor(raw).astype(int)
  new: lengths = np.floor(raw).astype(int)
  tests: ['tests/data/test_synth.py::test_plan_keeps_whole_sequences_and_two_training_sequences']
- name: plan-leaves-one-training-sequence
  breaks: the official val set may leave a single training sequence (the split stage needs two)
  old: 'if n_seq - len(val) <= 2:'
  new: 'if n_seq - len(val) <= 1:'
  tests: ['tests/data/test_synth.py::test_plan_keeps_whole_sequences_and_two_training_sequences', tests/data/test_synth_units.py]
lerojd/data/synth/actors.py:
- name: sizes-l-and-w-swapped
  breaks: label sizes come out (w, l, h)
  old: return np.clip(rng.normal(mean, std), low, high)
  new: return np.clip(rng.normal(mean, std), low, high)[[1, 0, 2]]
  tests: ['tests/data/test_synth.py::test_labels_are_vod_like', tests/data/test_synth_actors.py]
- name: car-body-to-the-length
  breaks: a car's body reaches 0.62 of its length up, out of its label box
  old: body_top = 0.62 * h
  new: body_top = 0.62 * l
  tests: [tests/data/test_synth_actors.py]
- name: car-cabin-behind-the-car
  breaks: a car's cabin sits behind the car, outside its label box
  old: (*_box(-0.08 * l, 0.0, body_top, h, 0.55 * l, 0.92 * w), 0.6 * refl)]
  new: (*_box(-0.8 * l, 0.0, body_top, h, 0.55 * l, 0.92 * w), 0.6 * refl)]
  tests: [tests/data/test_synth_actors.py]
lerojd/data/synth/frame.py:
- name: lidar-written-once
  breaks: the lidar files hold every point once, not twice as VoD's
  old: write_points(layout.lidar_bin(frame), np.repeat(data.lidar, 2, axis=0))
  new: write_points(layout.lidar_bin(frame), data.lidar)
  tests: ['tests/data/test_synth.py::test_every_lidar_point_is_written_twice']
- name: single-scan-holds-every-scan
  breaks: radar/ holds all five scans
  old: data.radar[data.radar[:, 6] == 0]
  new: data.radar[data.radar[:, 6] <= 0]
  tests: ['tests/data/test_synth.py::test_radar_time_columns']
- name: pose-files-hold-world-to-camera
  breaks: pose files hold world -> camera, the inverse of the camera's pose that VoD's odomToCamera is
  old: return Frame(sweep.points, radar, labels, T_world_ego @ rig.T_ego_cam)
  new: return Frame(sweep.points, radar, labels, rig.T_cam_ego @ np.linalg.inv(T_world_ego))
  tests: ['tests/data/test_synth.py::test_poses_follow_ego_motion_and_separate_sequences', tests/data/test_synth_units.py]
lerojd/data/synth/labels.py:
- name: label-corners-below-the-ground
  breaks: 2D boxes from 3D boxes centred on the label's bottom centre (half of each below the ground)
  old: image_boxes(camera_to_sensor(loc, dims, ry, T_cam_lidar), T_cam_lidar, P2)
  new: image_boxes(np.column_stack([transform_points(np.linalg.inv(T_cam_lidar), loc), dims[:, ::-1], -(ry + np.pi / 2)]),
    T_cam_lidar, P2)
  tests: ['tests/data/test_synth.py::test_2d_boxes_are_projected_3d_corners']
- name: label-corners-l-and-w-swapped
  breaks: 2D boxes from corners spanning the width along the heading
  old: image_boxes(camera_to_sensor(loc, dims, ry, T_cam_lidar), T_cam_lidar, P2)
  new: image_boxes(camera_to_sensor(loc, dims[:, [0, 2, 1]], ry, T_cam_lidar), T_cam_lidar, P2)
  tests: ['tests/data/test_synth.py::test_2d_boxes_are_projected_3d_corners']
- name: label-range-along-x-only
  breaks: objects up to 50 m ahead are labelled however far to the side
  old: (np.hypot(centre_lidar[:, 0], centre_lidar[:, 1]) <= MAX_LABEL_RANGE)
  new: (centre_lidar[:, 0] <= MAX_LABEL_RANGE)
  tests: ['tests/data/test_synth.py::test_labels_are_vod_like', tests/data/test_synth_units.py]
lerojd/data/synth/lidar.py:
- name: lidar-farther-hit-wins
  breaks: 'the depth buffer keeps the farthest hit: no occlusion'
  old: better = t < sub
  new: better = t > sub
  tests: ['tests/data/test_synth.py::test_lidar_occlusion_by_hand']
- name: lidar-return-law-base-e
  breaks: a reference surface at the reference range returns 63 % of its beams, not 50 %
  old: return (1.0 - np.exp2(-power)) * (1.0 - spec.dropout)
  new: return (1.0 - np.exp(-power)) * (1.0 - spec.dropout)
  tests: ['tests/data/test_synth_physics.py::test_lidar_returns_thin_out_with_range_and_darkness']
- name: lidar-hits-behind-the-origin
  breaks: boxes behind the lidar block its rays
  old: hit = (t_far >= t_near) & (t_near > 0)
  new: hit = t_far >= t_near
  tests: ['tests/data/test_synth.py::test_lidar_occlusion_by_hand', tests/data/test_synth_units.py]
lerojd/data/synth/radar.py:
- name: compensation-subtracts-the-ego
  breaks: ego-motion compensation has the wrong sign
  old: v_comp = v_r + ego_radial
  new: v_comp = v_r - ego_radial
  tests: ['tests/data/test_synth.py::test_compensated_velocity_matches_ego_speed_from_poses']
- name: older-scans-in-the-future
  breaks: older scans get time +k instead of -k
  old: np.full(len(r), float(-k))
  new: np.full(len(r), float(k))
  tests: ['tests/data/test_synth.py::test_radar_time_columns']
- name: merge-keeps-the-weakest
  breaks: a resolution cell keeps its weakest detection
  old: order = np.lexsort((-snr, *cell.T[::-1]))
  new: order = np.lexsort((snr, *cell.T[::-1]))
  tests: ['tests/data/test_synth_physics.py::test_detections_of_one_actor_in_one_resolution_cell_merge_into_the_strongest']
- name: radar-range-law-squared
  breaks: the SNR falls with r^2, not r^4
  old: '- 40.0 * np.log10(np.maximum(r, spec.min_range) / 10.0)'
  new: '- 20.0 * np.log10(np.maximum(r, spec.min_range) / 10.0)'
  tests: ['tests/data/test_synth_physics.py::test_detection_probability_falls_with_range_and_rises_with_rcs']
lerojd/data/synth/scene.py:
- name: ego-speed-doubled
  breaks: the radar's own velocity is twice the ego's
  old: return ((self.pose(t + h) @ p) - (self.pose(t - h) @ p))[:3] / (2 * h)
  new: return ((self.pose(t + h) @ p) - (self.pose(t - h) @ p))[:3] / h
  tests: ['tests/data/test_synth.py::test_compensated_velocity_matches_ego_speed_from_poses']
- name: ego-turned-backwards
  breaks: the ego faces the mirror of its heading
  old: T[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
  new: T[:2, :2] = [[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]]
  tests: ['tests/data/test_synth.py::test_compensated_velocity_matches_ego_speed_from_poses']
- name: actor-parts-turned-backwards
  breaks: a turned actor's parts are placed by the inverse rotation
  old: offset = np.column_stack([c * x - s * y, s * x + c * y, self.part_centre[:, 2]])
  new: offset = np.column_stack([c * x + s * y, -s * x + c * y, self.part_centre[:, 2]])
  tests: [tests/data/test_synth_actors.py]
lerojd/data/synth/sensors.py:
- name: rig-calib-composed-backwards
  breaks: the calib files compose the sensor and camera poses in the wrong order
  old: Tr_velo_to_cam=self.T_cam_ego @ T_ego_sensor
  new: Tr_velo_to_cam=T_ego_sensor @ self.T_cam_ego
  tests: ['tests/data/test_synth.py::test_layout_reads_back']
- name: principal-point-swapped
  breaks: P2 holds the principal point (cy, cx)
  old: return np.array([[FX, 0.0, CX, 0.0], [0.0, FY, CY, 0.0], [0.0, 0.0, 1.0, 0.0]])
  new: return np.array([[FX, 0.0, CY, 0.0], [0.0, FY, CX, 0.0], [0.0, 0.0, 1.0, 0.0]])
  tests: ['tests/data/test_synth.py::test_layout_reads_back']
- name: camera-axes-not-transposed
  breaks: the camera is mounted with the inverse axis rotation (it looks backwards and sideways)
  old: T[:3, :3] = rotation(yaw, pitch, roll) @ SENSOR_TO_CAMERA_AXES.T
  new: T[:3, :3] = rotation(yaw, pitch, roll) @ SENSOR_TO_CAMERA_AXES
  tests: ['tests/data/test_synth.py::test_layout_reads_back', 'tests/data/test_synth.py::test_labels_are_vod_like']
lerojd/data/thinned.py:
- name: thinned-seed-without-the-frame
  breaks: every frame of a thinned set draws from the same seed
  old: seed=(p.seed, int(frame))
  new: seed=p.seed
  tests: [tests/data/test_materialise.py]
- name: thinned-knn-radar-in-the-radar-frame
  breaks: knn matches lidar to radar moved by the inverse transform
  old: layout.calib(frame).T_lidar_radar
  new: layout.calib(frame).T_radar_lidar
  tests: [tests/data/test_materialise.py]
- name: thinned-indices-into-the-parent
  breaks: a thinned set's indices point into its parent's rows, not the base rows
  old: return parent_rows[kept], radar_xyz
  new: return kept, radar_xyz
  tests: [tests/data/test_materialise.py]
- name: thinned-cloud-from-raw-rows
  breaks: the halving sees raw .bin rows instead of the base cloud's
  old: '[base_rows[parent_rows], :3]'
  new: '[parent_rows, :3]'
  tests: [tests/data/test_materialise.py]
- name: dedup-radar-crop-in-the-lidar-frame
  breaks: the default radar-frame crop is applied to lidar-frame points
  old: crop is not None and crop_frame == "radar" else None
  new: crop is not None and crop_frame == "lidar" else None
  tests: ['tests/data/test_split_dedup.py::test_dedup_command_crops_in_the_radar_frame_and_keeps_the_release_crop_as_an_option']
lerojd/data/thinout.py:
- name: thin-step-not-in-the-seed
  breaks: every halving step draws the same stream
  old: np.random.SeedSequence([*entropy, int(step)])
  new: np.random.SeedSequence(entropy)
  tests: ['tests/data/test_thinout.py::test_steps_draw_from_different_streams']
- name: thin-frame-not-in-the-seed
  breaks: 'a tuple seed keeps only its first part: every frame draws alike'
  old: entropy = [int(v) for v in seed] if isinstance(seed, tuple) else [int(seed)]
  new: entropy = [int(seed[0])] if isinstance(seed, tuple) else [int(seed)]
  tests: ['tests/data/test_thinout.py::test_tuple_seed_per_frame']
- name: knn-keeps-the-farthest
  breaks: knn keeps the points farthest from the radar
  old: np.argsort(distance, kind="stable")
  new: np.argsort(-distance, kind="stable")
  tests: ['tests/data/test_thinout.py::test_knn_keeps_the_points_nearest_the_radar']
- name: voxel-pool-skips-rank-p-min
  breaks: each voxel keeps p_min + 1 points, not p_min
  old: pool = grouped[rank_in_voxel >= p_min]
  new: pool = grouped[rank_in_voxel > p_min]
  tests: ['tests/data/test_thinout.py::test_voxel_halve_matches_loop_reference']
- name: voxel-p-min-share-strict
  breaks: p_min needs more than 75 % of the points in dense voxels (the release's >, not the paper's >=)
  old: ok = (share.denominator * dense_points >= share.numerator * n)
  new: ok = (share.denominator * dense_points > share.numerator * n)
  tests: ['tests/data/test_thinout.py::test_voxel_p_min_hand_cases', 'tests/data/test_thinout.py::test_voxel_p_min_matches_brute_force_on_random_counts']
- name: fraction-1-256-refused
  breaks: the fraction 1/256 is refused
  old: 'if d == 1 << k and k <= MAX_EXPONENT:'
  new: 'if d == 1 << k and k < MAX_EXPONENT:'
  tests: ['tests/data/test_thinout.py::test_fraction_spellings']
- name: voxel-keys-collide
  breaks: 'the voxel key''s strides are one short: voxels merge'
  old: dims = ijk.max(axis=0) + 1
  new: dims = ijk.max(axis=0)
  tests: ['tests/data/test_thinout.py::test_voxel_halve_matches_loop_reference']
lerojd/data/vod.py:
- name: radar-folders-swapped
  breaks: radar_scans 1 reads the 5-scan folder and 5 the single scan
  old: 'RADAR_DIRS = {1: "radar", 5: "radar_5frames"}'
  new: 'RADAR_DIRS = {1: "radar_5frames", 5: "radar"}'
  tests: ['tests/data/test_datasets.py::test_single_scan_radar_is_configurable', tests/data/test_vod_layout.py]
- name: label-location-off-by-one
  breaks: a label's location is read from the length and the first two coordinates
  old: loc=values[:, 10:13], ry=values[:, 13],
  new: loc=values[:, 9:12], ry=values[:, 13],
  tests: [tests/data/test_io.py]
- name: frame-ids-of-any-length
  breaks: an image set with 4- or 6-digit ids is accepted
  old: 'if not (token.isdigit() and len(token) == 5):'
  new: 'if not token.isdigit():'
  tests: [tests/data/test_vod_layout.py]
- name: infinite-points-accepted
  breaks: a point cloud with inf coordinates is read without complaint
  old: bad = ~np.isfinite(points)
  new: bad = np.isnan(points)
  tests: [tests/data/test_vod_layout.py]
