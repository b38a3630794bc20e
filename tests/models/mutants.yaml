# Mutants of lerojd/models/, keyed by the module they change (benchmarks/mutations.py runs them; docs/conventions.md,
# section 11). Each is one bug a refactor could make: `old`, a snippet that occurs exactly once in the module, is
# replaced by `new`; `tests` should then fail; `breaks` names the behaviour it breaks. Adding a mutant is one entry.

lerojd/models/dsvt/attention.py:
- name: dsvt-position-from-the-window-corner
  breaks: in-window positions measured from the corner, not the window centre
  old: pos = local.to(torch.float32) - half
  new: pos = local.to(torch.float32)
  tests: [tests/models/test_dsvt.py]
- name: attention-scaled-by-the-model-width
  breaks: scores scaled by 1/sqrt(d_model) instead of 1/sqrt(head width)
  old: '* (c // h) ** -0.5'
  new: '* c ** -0.5'
  tests: [tests/models/test_dsvt.py]
- name: attention-masks-padded-queries
  breaks: padding masked as queries, so padded slots still serve as keys
  old: padding[:, None, None, :]
  new: padding[:, None, :, None]
  tests: [tests/models/test_dsvt.py]
- name: attention-position-in-the-values
  breaks: the position embedding is added to the values too
  old: "v = self.v(x)\n"
  new: "v = self.v(x + pos)\n"
  tests: [tests/models/test_dsvt.py]
- name: encoder-drops-the-outer-residual
  breaks: the encoder layer loses its outer residual add
  old: return self.norm_out(y + x)
  new: return self.norm_out(y)
  tests: [tests/models/test_dsvt.py]
lerojd/models/dsvt/bev_backbone.py:
- name: resblock-no-final-relu
  breaks: a residual block returns negative values (no ReLU after the add)
  old: return torch.relu(self.body(x) + self.shortcut(x))
  new: return self.body(x) + self.shortcut(x)
  tests: [tests/models/test_dsvt.py]
- name: resblock-one-short
  breaks: every level has one plain residual block fewer than layer_nums says
  old: for _ in range(layer_num)]
  new: for _ in range(layer_num - 1)]
  tests: [tests/models/test_dsvt.py]
- name: resblock-shortcut-unprojected
  breaks: a level's first block projects its shortcut only when the width changes (not for the stride)
  old: blocks = [BasicBlock(c_in, c_out, stride, True, eps, momentum)]
  new: blocks = [BasicBlock(c_in, c_out, stride, c_in != c_out, eps, momentum)]
  tests: [tests/models/test_dsvt.py]
lerojd/models/dsvt/center_head.py:
- name: center-focal-squared-penalty
  breaks: the penalty reduction is (1 - t)^2, not ^4
  old: '* (1 - target) ** 4'
  new: '* (1 - target) ** 2'
  tests: [tests/models/test_dsvt.py]
- name: center-decode-yaw-swapped
  breaks: the yaw is decoded as atan2(cos, sin)
  old: yaw = torch.atan2(codes[..., 7], codes[..., 6])
  new: yaw = torch.atan2(codes[..., 6], codes[..., 7])
  tests: [tests/models/test_dsvt.py]
- name: center-decode-cell-x-and-y-swapped
  breaks: a cell's column taken from its row
  old: x = (index % width).to(codes.dtype) + codes[..., 0]
  new: x = torch.div(index, width, rounding_mode="floor").to(codes.dtype) + codes[..., 0]
  tests: [tests/models/test_dsvt.py]
- name: center-rectifier-exponents-swapped
  breaks: IoU rectification weighs the score by r and the IoU by 1 - r
  old: scores = scores.pow(1 - r) * iou.pow(r)
  new: scores = scores.pow(r) * iou.pow(1 - r)
  tests: [tests/models/test_dsvt.py]
- name: center-labels-from-the-wrong-division
  breaks: a candidate's class taken from its rank within the class, not its class block
  old: labels = torch.div(which, top, rounding_mode="floor")
  new: labels = which % k
  tests: [tests/models/test_dsvt.py]
lerojd/models/dsvt/center_targets.py:
- name: center-sigma-too-wide
  breaks: gaussians twice as wide
  old: sigma = (2 * r + 1).double() / 6
  new: sigma = (2 * r + 1).double() / 3
  tests: [tests/models/test_dsvt.py]
- name: center-heatmap-transposed
  breaks: heatmap peaks drawn at (x, y) transposed
  old: flat = (bi * num_classes + cls)[:, None, None] * (h * w) + y * w + x
  new: flat = (bi * num_classes + cls)[:, None, None] * (h * w) + x * h + y
  tests: [tests/models/test_dsvt.py]
- name: center-codes-offsets-swapped
  breaks: the sub-cell offsets are coded (y, x)
  old: codes = torch.stack([cx - ix, cy - iy,
  new: codes = torch.stack([cy - iy, cx - ix,
  tests: [tests/models/test_dsvt.py]
- name: center-keeps-one-object-too-many
  breaks: num_max_objs + 1 objects kept per frame
  old: real &= rank < num_max_objs
  new: real &= rank <= num_max_objs
  tests: [tests/models/test_dsvt.py]
lerojd/models/dsvt/config.py:
- name: dsvt-feature-map-transposed
  breaks: 'the head''s map size is (W, H): targets and maps disagree on a non-square range'
  old: return ny // self.feature_stride, nx // self.feature_stride
  new: return nx // self.feature_stride, ny // self.feature_stride
  tests: [tests/models/test_dsvt.py]
- name: dsvt-feature-stride-inverted
  breaks: the head's stride is upsample / layer stride
  old: return self.bev_stride * self.layer_strides[0] // self.upsample_strides[0]
  new: return self.bev_stride * self.upsample_strides[0] // self.layer_strides[0]
  tests: [tests/models/test_dsvt.py]
- name: dsvt-heads-need-not-divide
  breaks: a head count that does not divide d_model is accepted
  old: 'if any(cfg.d_model % h for h in cfg.num_heads) or min(cfg.num_heads) < 1:'
  new: 'if min(cfg.num_heads) < 1:'
  tests: [tests/models/test_dsvt.py]
lerojd/models/dsvt/detector.py:
- name: dsvt-loss-lambdas-swapped
  breaks: KD's lambda_cls scales the regression terms, lambda_reg the heatmap
  old: lambda_cls if k == "hm" else lambda_reg
  new: lambda_reg if k == "hm" else lambda_cls
  tests: [tests/models/test_dsvt.py]
- name: dsvt-canvas-of-the-first-stage
  breaks: the BEV canvas has the first stage's size after downsampling
  old: nx, ny = cfg.stage_shapes[-1]
  new: nx, ny = cfg.stage_shapes[0]
  tests: [tests/models/test_dsvt.py]
- name: dsvt-rectification-always-off
  breaks: scores are never rectified by the IoU map
  old: iou_rectifier=self.iou_rectifier if c.use_iou_to_rectify_score else None
  new: iou_rectifier=None
  tests: [tests/models/test_dsvt.py]
lerojd/models/dsvt/sets.py:
- name: dsvt-windows-mix-samples
  breaks: pillars of different frames share a window (the sample is dropped from the window key)
  old: window_id = (coords[:, 0] * per_x + x // wx) * per_y + y // wy
  new: window_id = (x // wx) * per_y + y // wy
  tests: [tests/models/test_dsvt.py]
- name: dsvt-local-y-modulo-wx
  breaks: in-window y taken modulo the window's width
  old: local=torch.stack([x % wx, y % wy], dim=1)
  new: local=torch.stack([x % wx, y % wx], dim=1)
  tests: [tests/models/test_dsvt.py]
- name: dsvt-set-rank-rounded-up
  breaks: 'slot j takes the pillar of rank ceil(j n / k), not floor: Eq. 3 off by one'
  old: torch.div(slot * n_w, k_w, rounding_mode="floor")
  new: torch.div(slot * n_w + k_w - 1, k_w, rounding_mode="floor")
  tests: [tests/models/test_dsvt.py]
- name: dsvt-padding-marks-the-first-slot
  breaks: the first of two repeated slots is marked padding, not the repeat
  old: padding[..., 1:] = indices[..., 1:] == indices[..., :-1]
  new: padding[..., :-1] = indices[..., 1:] == indices[..., :-1]
  tests: [tests/models/test_dsvt.py]
- name: dsvt-pool-position-y-major
  breaks: a fine pillar's cell in its coarse pillar counted y-major
  old: position = (coords[:, 2] % sx) * sy + coords[:, 1] % sy
  new: position = (coords[:, 1] % sy) * sx + coords[:, 2] % sx
  tests: [tests/models/test_dsvt.py]
lerojd/models/dsvt/transformer.py:
- name: dsvt-blocks-all-on-partition-0
  breaks: the shifted hybrid partition is never used
  old: positions, sets = parts[b % 2]
  new: positions, sets = parts[0]
  tests: [tests/models/test_dsvt.py]
- name: dsvt-block-residual-dropped
  breaks: a DSVT block loses its residual add
  old: return self.norm(y + x)
  new: return self.norm(y)
  tests: [tests/models/test_dsvt.py]
- name: dsvt-hybrid-window-not-scaled-in-y
  breaks: the hybrid windows grow along x only
  old: return (wx, wy), (wx * hx, wy * hy)
  new: return (wx, wy), (wx * hx, wy)
  tests: [tests/models/test_dsvt.py]
lerojd/models/dsvt/vfe.py:
- name: dsvt-vfe-centre-x-from-the-row
  breaks: the dynamic VFE's pillar centre x is taken from the row
  old: centre = torch.stack([c[:, 2].to(xyz.dtype) * dx
  new: centre = torch.stack([c[:, 1].to(xyz.dtype) * dx
  tests: [tests/models/test_dsvt.py]
- name: dsvt-vfe-no-radar-priority
  breaks: the point cap keeps the first points in input order, not radar first
  old: max_pillars=everything, radar_priority=True)
  new: max_pillars=everything, radar_priority=False)
  tests: [tests/models/test_dsvt.py]
- name: dsvt-vfe-pillar-max-not-repeated
  breaks: each point is concatenated with another pillar's max
  old: torch.repeat_interleave(pillar_max, counts, dim=0)
  new: pillar_max[torch.repeat_interleave(torch.arange(counts.numel(), device=counts.device), counts).flip(0)]
  tests: [tests/models/test_dsvt.py]
- name: dsvt-vfe-mean-is-a-max
  breaks: the cluster offset is taken from the pillar's max, not its mean
  old: mean = torch.segment_reduce(xyz, "mean", lengths=pillars.counts, unsafe=True)
  new: mean = torch.segment_reduce(xyz, "max", lengths=pillars.counts, unsafe=True)
  tests: [tests/models/test_dsvt.py]
lerojd/models/parts/anchors.py:
- name: anchor-z-offset
  breaks: anchor centres at the anchor bottom instead of half a height above it
  old: out[..., 2] = (bottom_heights + sizes[:, 2] / 2).view(1, 1, k, 1).float()
  new: out[..., 2] = bottom_heights.view(1, 1, k, 1).float()
  tests: [tests/models/test_overfit.py]
- name: anchor-classes-rotation-major
  breaks: anchor class ids in (rotation, class) order, not the anchors' (class, rotation)
  old: return ids.expand(h * w, num_classes, num_rotations).reshape(-1)
  new: return ids.expand(h * w, num_classes, num_rotations).transpose(1, 2).reshape(-1)
  tests: ['tests/models/test_anchors.py::test_layout_positions_and_heights', 'tests/models/test_anchors.py::test_detector_anchors_match_the_head_layout']
- name: anchor-bottom-from-the-length
  breaks: a box's bottom is its z minus half its length
  old: bottom = boxes[:, 2] - boxes[:, 5] / 2
  new: bottom = boxes[:, 2] - boxes[:, 3] / 2
  tests: ['tests/models/test_anchors.py::test_bottom_heights_are_per_class_medians']
- name: anchor-bottom-mean
  breaks: anchor heights are per-class means, not medians
  old: np.median(bottom[labels == c])
  new: np.mean(bottom[labels == c])
  tests: ['tests/models/test_anchors.py::test_bottom_heights_are_per_class_medians']
- name: anchor-y-over-the-x-range
  breaks: anchor rows spread over the x range
  old: ys = torch.linspace(point_cloud_range[1], point_cloud_range[4], h,
  new: ys = torch.linspace(point_cloud_range[0], point_cloud_range[3], h,
  tests: ['tests/models/test_anchors.py::test_layout_positions_and_heights']
lerojd/models/parts/backbone.py:
- name: backbone-one-conv-short
  breaks: every block has one 3x3 conv fewer than layer_nums says
  old: "        for _ in range(layer_num):\n            layers +="
  new: "        for _ in range(layer_num - 1):\n            layers +="
  tests: [tests/models/test_detector.py]
- name: backbone-strides-ignored
  breaks: the blocks' first convs do not downsample
  old: layers = _conv_bn_relu(c_in, c_out, stride, eps, momentum)
  new: layers = _conv_bn_relu(c_in, c_out, 1, eps, momentum)
  tests: [tests/models/test_detector.py]
- name: backbone-input-channels-of-the-upsampled-map
  breaks: each block reads as many channels as the previous block's upsampled map
  old: "            c_in = c\n"
  new: "            c_in = c_up\n"
  tests: [tests/models/test_detector.py]
lerojd/models/parts/batch.py:
- name: collate-class-ids-not-shifted
  breaks: class 0 (Car) looks like padding
  old: (lab + 1).astype(np.float32)
  new: lab.astype(np.float32)
  tests: ['tests/models/test_detector.py::test_collate_pads_boxes_and_prefixes_the_sample_index']
- name: collate-sample-index-zero
  breaks: every point is tagged as sample 0
  old: np.full((len(p), 1), i, dtype=np.float32)
  new: np.full((len(p), 1), 0, dtype=np.float32)
  tests: ['tests/models/test_detector.py::test_collate_pads_boxes_and_prefixes_the_sample_index']
- name: collate-padding-first
  breaks: ground-truth padding rows come first
  old: 'gt[i, : len(b)] = b'
  new: gt[i, g_max - len(b):] = b
  tests: ['tests/models/test_detector.py::test_collate_pads_boxes_and_prefixes_the_sample_index']
lerojd/models/parts/box_coder.py:
- name: coder-z-over-the-diagonal
  breaks: the z residual is normalised by the BEV diagonal
  old: (zg - za) / ha,
  new: (zg - za) / diag,
  tests: [tests/models/test_box_coder.py]
- name: coder-decodes-l-and-w-swapped
  breaks: decoding scales l by the anchor's w and w by its l
  old: torch.exp(dl) * la, torch.exp(dw) * wa
  new: torch.exp(dl) * wa, torch.exp(dw) * la
  tests: [tests/models/test_box_coder.py]
- name: coder-yaw-residual-reversed
  breaks: the yaw residual is anchor minus ground truth
  old: rg - ra], dim=-1)
  new: ra - rg], dim=-1)
  tests: [tests/models/test_box_coder.py]
lerojd/models/parts/config_io.py:
- name: grid-size-truncated
  breaks: 51.2 / 0.16 = 319.99... gives 319 cells
  old: int(round((r[i + 3] - r[i]) / s[i]))
  new: int((r[i + 3] - r[i]) / s[i])
  tests: [tests/models/test_config.py]
- name: anchors-per-location-summed
  breaks: classes + rotations anchors per location
  old: return len(self.anchors) * len(self.anchor_rotations)
  new: return len(self.anchors) + len(self.anchor_rotations)
  tests: [tests/models/test_anchors.py]
- name: config-dict-keeps-the-layout
  breaks: to_dict writes the fixed point layout, which from_dict refuses
  old: "        d.pop(\"feature_columns\", None)\n"
  new: ''
  tests: [tests/models/test_config.py]
- name: anchor-thresholds-checked-the-wrong-way
  breaks: the shipped anchors (matched 0.6 > unmatched 0.45) are refused
  old: 'if not 0.0 < a.unmatched_threshold <= a.matched_threshold <= 1.0:'
  new: 'if not 0.0 < a.matched_threshold <= a.unmatched_threshold <= 1.0:'
  tests: [tests/models/test_config.py]
- name: config-integers-truncated
  breaks: a non-integer count (layer_nums 2.5) is truncated to 2 silently
  old: 'if kind is int and (isinstance(value, bool) or float(value) != int(float(value))):'
  new: 'if kind is int and isinstance(value, bool):'
  tests: [tests/models/test_config.py]
lerojd/models/parts/head.py:
- name: head-prior-sign-flipped
  breaks: the initial class probability is 1 - cls_prior (0.99), not cls_prior
  old: -math.log((1 - cls_prior) / cls_prior)
  new: math.log((1 - cls_prior) / cls_prior)
  tests: [tests/models/test_detector.py]
- name: head-transposes-the-map
  breaks: 'head maps come out (B, W, H, C): anchors read the transposed location'
  old: out = F.linear(x.permute(0, 2, 3, 1), weight, bias)
  new: out = F.linear(x.permute(0, 3, 2, 1), weight, bias)
  tests: [tests/models/test_detector.py]
- name: head-biases-misassigned
  breaks: the three convs' biases are concatenated in reverse order
  old: bias = torch.cat([c.bias for c in convs])
  new: bias = torch.cat([c.bias for c in reversed(convs)])
  tests: [tests/models/test_detector.py]
lerojd/models/parts/losses.py:
- name: code-weights-after-smooth-l1
  breaks: box-regression code weights applied after the smooth-L1
  old: loc = smooth_l1((pred_s - tgt_s) * code_weights, smooth_l1_beta)
  new: loc = smooth_l1(pred_s - tgt_s, smooth_l1_beta) * code_weights
  tests: [tests/models/test_losses.py]
- name: direction-target-offset-sign
  breaks: direction targets binned about the wrong offset
  old: offset_rot = limit_period(yaw - dir_offset, 0.0, 2 * math.pi)
  new: offset_rot = limit_period(yaw + dir_offset, 0.0, 2 * math.pi)
  tests: [tests/models/test_losses.py, tests/models/test_overfit.py]
- name: focal-alpha-on-the-negatives
  breaks: focal alpha weighs the negatives, 1 - alpha the positives
  old: alpha_t = (1 - alpha) + targets * (2 * alpha - 1)
  new: alpha_t = alpha + targets * (1 - 2 * alpha)
  tests: [tests/models/test_losses.py]
- name: loss-normalised-by-cared-anchors
  breaks: losses divided by the non-ignored anchors instead of the positives
  old: normaliser = positives.sum(dim=1, keepdim=True).clamp(min=1)
  new: normaliser = cared.sum(dim=1, keepdim=True).clamp(min=1)
  tests: [tests/models/test_losses.py]
- name: sin-difference-cancels
  breaks: 'both angle slots hold sin(p)cos(t): no angle loss'
  old: target = torch.cat([target[..., :6], torch.cos(p) * torch.sin(t)], dim=-1)
  new: target = torch.cat([target[..., :6], torch.sin(p) * torch.cos(t)], dim=-1)
  tests: [tests/models/test_losses.py]
- name: ignored-anchors-weighed
  breaks: ignored anchors (-1) count in the classification loss
  old: cls_w = cared.to(cls_preds.dtype) / normaliser
  new: cls_w = torch.ones_like(labels, dtype=cls_preds.dtype) / normaliser
  tests: [tests/models/test_losses.py]
- name: direction-loss-scaled-by-lambda-cls
  breaks: KD's lambda_cls scales the direction loss, not lambda_reg
  old: dir_weight=c.dir_weight * lambda_reg)
  new: dir_weight=c.dir_weight * lambda_cls)
  tests: ['tests/kd/test_losses.py::test_weighted_loss_scales_the_parts_of_the_plain_detection_loss']
lerojd/models/parts/pillars.py:
- name: pillar-top-edge-inside
  breaks: points on the grid's top edge are kept
  old: inside = ((cell >= 0) & (cell < torch.tensor(grid, device=device))).all(dim=1)
  new: inside = ((cell >= 0) & (cell <= torch.tensor(grid, device=device))).all(dim=1)
  tests: [tests/models/test_pillars.py]
- name: pillar-lidar-before-radar
  breaks: lidar points fill a pillar before radar points
  old: (feats[:, COLUMN["is_radar"]] < 0.5).long()
  new: (feats[:, COLUMN["is_radar"]] > 0.5).long()
  tests: [tests/models/test_pillars.py]
- name: pillar-limit-one-too-many
  breaks: max_pillars + 1 pillars kept per sample
  old: keep_pillar[by_first] = rank_sorted < max_pillars
  new: keep_pillar[by_first] = rank_sorted <= max_pillars
  tests: [tests/models/test_pillars.py]
- name: pillar-coords-x-and-y-swapped
  breaks: pillar coords come out (sample, ix, iy)
  old: (kept_key // nx) % ny, kept_key % nx], dim=1)
  new: kept_key % nx, (kept_key // nx) % ny], dim=1)
  tests: [tests/models/test_pillars.py]
- name: pillar-capacity-one-too-many
  breaks: a pillar keeps max_points + 1 points
  old: keep = keep_pillar[pid] & (slot < max_points)
  new: keep = keep_pillar[pid] & (slot <= max_points)
  tests: [tests/models/test_pillars.py]
lerojd/models/parts/postprocess.py:
- name: direction-bin-flipped
  breaks: 'decoding takes the other direction bin: every heading off by pi'
  old: + dir_offset + period * dir_labels
  new: + dir_offset + period * (1 - dir_labels)
  tests: [tests/models/test_overfit.py]
- name: score-threshold-strict
  breaks: a detection scoring exactly score_thresh is dropped
  old: mask = scores >= score_thresh
  new: mask = scores > score_thresh
  tests: [tests/models/test_nms.py]
- name: nms-keeps-one-too-many
  breaks: NMS keeps max_keep + 1 boxes
  old: 'if len(keep) >= max_keep:'
  new: 'if len(keep) > max_keep:'
  tests: [tests/models/test_nms.py]
- name: nms-lowest-score-first
  breaks: NMS walks the boxes lowest score first
  old: order = torch.sort(scores, descending=True, stable=True).indices
  new: order = torch.sort(scores, descending=False, stable=True).indices
  tests: [tests/models/test_nms.py]
- name: direction-period-halved
  breaks: decoding folds the yaw into a quarter-turn
  old: period = 2 * math.pi / num_dir_bins
  new: period = math.pi / num_dir_bins
  tests: [tests/models/test_nms.py]
lerojd/models/parts/scatter.py:
- name: scatter-column-major
  breaks: pillars scattered column-major (transposed canvas)
  old: canvas[coords[:, 0], coords[:, 1] * self.nx + coords[:, 2]] = features.to(dtype)
  new: canvas[coords[:, 0], coords[:, 2] * self.ny + coords[:, 1]] = features.to(dtype)
  tests: ['tests/models/test_vfe.py::test_scatter_places_pillars_at_row_y_column_x']
- name: scatter-grid-axes-swapped
  breaks: the canvas is (nx, ny) instead of (ny, nx)
  old: self.nx, self.ny = grid_size[0], grid_size[1]
  new: self.ny, self.nx = grid_size[0], grid_size[1]
  tests: ['tests/models/test_vfe.py::test_scatter_places_pillars_at_row_y_column_x']
- name: scatter-into-the-first-frame
  breaks: every frame's pillars land on frame 0's canvas
  old: canvas[coords[:, 0], coords[:, 1] * self.nx + coords[:, 2]] = features.to(dtype)
  new: canvas[torch.zeros_like(coords[:, 0]), coords[:, 1] * self.nx + coords[:, 2]] = features.to(dtype)
  tests: ['tests/models/test_vfe.py::test_scatter_places_pillars_at_row_y_column_x']
lerojd/models/parts/targets.py:
- name: nearest-bev-swaps-at-a-right-angle
  breaks: nearest-BEV boxes swap l and w only at 90 degrees
  old: swap = (yaw >= math.pi / 4)[:, None]
  new: swap = (yaw >= math.pi / 2)[:, None]
  tests: [tests/models/test_targets.py]
- name: targets-no-ignore-band
  breaks: 'batched assignment: anchors between the thresholds become background, not ignored'
  old: neg = anchor_max < unmatched[cand_cls]
  new: neg = anchor_max < matched[cand_cls]
  tests: [tests/models/test_targets.py]
- name: targets-unmatched-gt-forces-anchors
  breaks: 'batched assignment: a GT box that overlaps nothing forces every zero-IoU candidate positive'
  old: "\"amax\")\n    gt_max = torch.where(gt_max > 0,"
  new: "\"amax\")\n    gt_max = torch.where(gt_max >= 0,"
  tests: [tests/models/test_targets.py]
- name: targets-class-ids-not-shifted
  breaks: 'batched assignment reads class id + 1 as the class: cars match pedestrian anchors'
  old: classes = gt_boxes[..., :7], (gt_boxes[..., 7].long() - 1).clamp(min=0)
  new: classes = gt_boxes[..., :7], gt_boxes[..., 7].long().clamp(min=0)
  tests: [tests/models/test_targets.py]
- name: targets-candidate-reach-too-short
  breaks: candidate anchors searched within the smallest half-extent of the class's anchors
  old: reach = torch.stack([half[slot_class == c].max() for c in range(k)]) + 1e-3
  new: reach = torch.stack([half[slot_class == c].min() for c in range(k)]) + 1e-3
  tests: [tests/models/test_targets.py]
lerojd/models/pointpillars/config.py:
- name: feature-map-width-and-height-swapped
  breaks: 'the head''s map is (W, H): anchors and maps disagree on a non-square range'
  old: return ny // self.feature_stride, nx // self.feature_stride
  new: return nx // self.feature_stride, ny // self.feature_stride
  tests: [tests/models/test_config.py, tests/models/test_detector.py]
- name: config-unknown-vfe-column-accepted
  breaks: a vfe_features column the point layout lacks is accepted (and fails deep inside the model)
  old: 'bad = [f for f in cfg.vfe_features if f not in FEATURES]'
  new: 'bad = []'
  tests: [tests/models/test_config.py]
- name: config-pillar-size-divisibility-unchecked
  breaks: a pillar size that does not divide the range is accepted (the grid drops a remainder)
  old: 'if abs(n - round(n)) > 1e-4:'
  new: 'if abs(n - round(n)) > 1.0:'
  tests: [tests/models/test_config.py]
- name: config-z-pillar-check-off
  breaks: a pillar size that cuts z into several layers is accepted
  old: 'if cfg.grid_size[2] != 1:'
  new: 'if cfg.grid_size[2] < 1:'
  tests: [tests/models/test_config.py]
lerojd/models/pointpillars/detector.py:
- name: decode-every-frame-with-frame-0
  breaks: every frame of a batch is scored with frame 0's class map
  old: select_detections(boxes[i], cls_preds[i].float(),
  new: select_detections(boxes[i], cls_preds[0].float(),
  tests: [tests/models/test_detector.py]
- name: pillar-limits-swapped
  breaks: training uses the eval pillar limit and evaluation the training one
  old: cfg.max_pillars_train, cfg.max_pillars_eval, cfg.radar_priority)
  new: cfg.max_pillars_eval, cfg.max_pillars_train, cfg.radar_priority)
  tests: [tests/models/test_detector.py]
- name: detector-loss-weights-swapped
  breaks: KD's lambda_cls and lambda_reg swapped
  old: return anchor_head_loss(self, preds, gt_boxes, lambda_cls, lambda_reg)
  new: return anchor_head_loss(self, preds, gt_boxes, lambda_reg, lambda_cls)
  tests: ['tests/kd/test_losses.py::test_weighted_loss_scales_the_parts_of_the_plain_detection_loss']
lerojd/models/pointpillars/vfe.py:
- name: vfe-centre-x-from-the-row
  breaks: the pillar centre's x is taken from the pillar's row
  old: c[:, 2].to(xyz.dtype) * dx
  new: c[:, 1].to(xyz.dtype) * dx
  tests: [tests/models/test_vfe.py]
- name: vfe-mean-over-the-capacity
  breaks: the cluster mean divides by the pillar capacity, not the point count
  old: padded.sum(dim=1) / pillars.num_points.clamp(min=1).to(xyz.dtype)[:, None]
  new: padded.sum(dim=1) / float(pillars.max_points)
  tests: [tests/models/test_vfe.py]
- name: vfe-variance-without-padding
  breaks: BatchNorm's batch variance leaves out the padded slots
  old: var = (((y - mean) ** 2).sum(dim=0) + (n_rows - y.shape[0]) * mean ** 2) / n_rows
  new: var = ((y - mean) ** 2).sum(dim=0) / n_rows
  tests: [tests/models/test_vfe.py]
- name: vfe-running-variance-biased
  breaks: the running variance is updated with the biased variance
  old: mom * var * n_rows / max(n_rows - 1, 1)
  new: mom * var
  tests: [tests/models/test_vfe.py]
- name: vfe-full-pillars-get-the-pad-value
  breaks: full pillars also take ReLU(BN(0)) into their max
  old: not_full = (pillars.num_points < p)[:, None]
  new: not_full = (pillars.num_points <= p)[:, None]
  tests: [tests/models/test_vfe.py]
lerojd/models/registry.py:
- name: scale-overridden-by-base
  breaks: the base block overrides the scale's keys
  old: merged = {**(doc["base"] or {}), **(scales[scale] or {})}
  new: merged = {**(scales[scale] or {}), **(doc["base"] or {})}
  tests: [tests/models/test_config.py]
- name: registry-default-detector-for-all
  breaks: a checkpoint's model config is always read as PointPillars'
  old: name = str(d.get("detector", DEFAULT_DETECTOR))
  new: name = DEFAULT_DETECTOR
  tests: ['tests/models/test_dsvt.py::test_config_round_trips_and_bad_keys_name_themselves']
- name: registry-scale-check-inverted
  breaks: every known scale is refused
  old: 'if scale not in scales:'
  new: 'if scale in scales:'
  tests: [tests/models/test_config.py]
lerojd/models/voxel_rcnn/backbone3d.py:
- name: voxel-z-from-y
  breaks: a voxel's z layer computed from its first point's y
  old: z = torch.floor((vox.features[first, 2] - lo) / dz).long()
  new: z = torch.floor((vox.features[first, 1] - lo) / dz).long()
  tests: [tests/models/test_voxel_rcnn.py]
- name: voxel-coords-x-and-y-swapped
  breaks: voxel coords come out (sample, z, x, y)
  old: coords = torch.stack([vox.coords[:, 0], z, vox.coords[:, 1], vox.coords[:, 2]], dim=1)
  new: coords = torch.stack([vox.coords[:, 0], z, vox.coords[:, 2], vox.coords[:, 1]], dim=1)
  tests: [tests/models/test_voxel_rcnn.py]
- name: height-compression-z-major
  breaks: BEV channels stacked z * C + c, not c * D + z
  old: canvas[k[:, 0], k[:, 2] * w + k[:, 3], :, k[:, 1]] = feats.to(dtype)
  new: canvas.view(volume.batch_size, h * w, d, c)[k[:, 0], k[:, 2] * w + k[:, 3], k[:, 1]] = feats.to(dtype)
  tests: [tests/models/test_voxel_rcnn.py]
- name: mean-vfe-voxel-limits-swapped
  breaks: training uses the eval voxel limit and evaluation the training one
  old: limit = self.max_voxels_train if self.training else self.max_voxels_eval
  new: limit = self.max_voxels_eval if self.training else self.max_voxels_train
  tests: [tests/models/test_voxel_rcnn.py]
lerojd/models/voxel_rcnn/config.py:
- name: sparse-shape-without-the-extra-layer
  breaks: the backbone grid lacks OpenPCDet's extra z layer
  old: return nz + 1, ny, nx
  new: return nz, ny, nx
  tests: [tests/models/test_voxel_rcnn.py]
- name: rcnn-feature-map-transposed
  breaks: the RPN map size is (W, H)
  old: "        _, h, w = self.level_shapes[5]\n        return h, w"
  new: "        _, h, w = self.level_shapes[5]\n        return w, h"
  tests: [tests/models/test_voxel_rcnn.py]
- name: rcnn-threshold-order-unchecked
  breaks: a score-target band with cls_bg_thresh >= cls_fg_thresh is accepted
  old: 0.0 <= cfg.cls_bg_thresh_lo <= cfg.cls_bg_thresh < cfg.cls_fg_thresh <= 1.0
  new: 0.0 <= cfg.cls_bg_thresh_lo <= cfg.cls_fg_thresh <= 1.0
  tests: [tests/models/test_voxel_rcnn.py]
lerojd/models/voxel_rcnn/detector.py:
- name: rcnn-decode-every-frame-from-frame-0
  breaks: every frame of a batch gets frame 0's refined boxes
  old: m = (preds["roi_batch"] == i) & (scores >= c.score_thresh)
  new: m = (preds["roi_batch"] == 0) & (scores >= c.score_thresh)
  tests: [tests/models/test_voxel_rcnn.py]
- name: rcnn-eval-proposals-of-training
  breaks: evaluation keeps the training proposal counts (9000 / 512 instead of 2048 / 100)
  old: c.proposal_pre_eval, c.proposal_post_eval,
  new: c.proposal_pre_train, c.proposal_post_train,
  tests: [tests/models/test_voxel_rcnn.py]
- name: rcnn-corner-loss-scaled-by-lambda-cls
  breaks: KD's lambda_cls scales the corner loss, not lambda_reg
  old: '"rcnn_corner": rcnn["rcnn_corner"] * lambda_reg}'
  new: '"rcnn_corner": rcnn["rcnn_corner"] * lambda_cls}'
  tests: [tests/models/test_voxel_rcnn.py]
lerojd/models/voxel_rcnn/proposals.py:
- name: nms-bound-extents-swapped
  breaks: the overlap bound's rectangle is turned 90 degrees
  old: half = torch.stack([boxes[:, 3] * c + boxes[:, 4] * s, boxes[:, 3] * s + boxes[:, 4] * c], dim=1) / 2
  new: half = torch.stack([boxes[:, 3] * s + boxes[:, 4] * c, boxes[:, 3] * c + boxes[:, 4] * s], dim=1) / 2
  tests: [tests/models/test_voxel_rcnn.py]
- name: foreground-above-the-larger-threshold
  breaks: foreground RoIs need IoU >= 0.75 instead of 0.55
  old: fg = (max_iou >= min(reg_fg_thresh, cls_fg_thresh))
  new: fg = (max_iou >= max(reg_fg_thresh, cls_fg_thresh))
  tests: [tests/models/test_voxel_rcnn.py]
- name: hard-background-share-of-the-easy
  breaks: hard background drawn at 1 - hard_bg_ratio
  old: n_hard = min(int(n_bg_take * hard_bg_ratio), hard.numel())
  new: n_hard = min(int(n_bg_take * (1 - hard_bg_ratio)), hard.numel())
  tests: [tests/models/test_voxel_rcnn.py]
- name: roi-score-target-inverted
  breaks: the IoU-guided score target falls with the IoU
  old: cls = ((iou - cls_bg_thresh) / (cls_fg_thresh - cls_bg_thresh)).clamp(0.0, 1.0)
  new: cls = ((cls_fg_thresh - iou) / (cls_fg_thresh - cls_bg_thresh)).clamp(0.0, 1.0)
  tests: [tests/models/test_voxel_rcnn.py]
- name: canonical-frame-turned-backwards
  breaks: GT centres turned by +yaw into the RoI's frame
  old: centre = rotate_z((gt[:, None, 0:3] - rois[:, None, 0:3]), -yaw_roi)[:, 0]
  new: centre = rotate_z((gt[:, None, 0:3] - rois[:, None, 0:3]), yaw_roi)[:, 0]
  tests: [tests/models/test_voxel_rcnn.py]
- name: corner-loss-takes-the-worse-heading
  breaks: the corner loss takes the flipped box when it is worse
  old: dist = torch.minimum(
  new: dist = torch.maximum(
  tests: [tests/models/test_voxel_rcnn.py]
- name: iou3d-height-overlap-from-the-bottoms
  breaks: box tops at z + h instead of z + h / 2 (z taken as the bottom)
  old: top = torch.minimum((a[:, 2] + a[:, 5] / 2)[:, None], (b[:, 2] + b[:, 5] / 2)[None, :])
  new: top = torch.minimum((a[:, 2] + a[:, 5])[:, None], (b[:, 2] + b[:, 5])[None, :])
  tests: [tests/models/test_voxel_rcnn.py]
lerojd/models/voxel_rcnn/roi_head.py:
- name: refined-centre-turned-backwards
  breaks: refined boxes turn the canonical residual by -yaw back into the radar frame
  old: centre = rotate_z(local[:, None, 0:3], rois[:, 6])[:, 0] + rois[:, 0:3]
  new: centre = rotate_z(local[:, None, 0:3], -rois[:, 6])[:, 0] + rois[:, 0:3]
  tests: [tests/models/test_voxel_rcnn.py]
- name: refined-yaw-not-added
  breaks: a refined box's yaw is the residual alone, without the RoI's yaw
  old: local[:, 6:7] + rois[:, 6:7]], dim=1)
  new: local[:, 6:7]], dim=1)
  tests: [tests/models/test_voxel_rcnn.py]
- name: rcnn-regression-over-all-rois
  breaks: the RoI regression loss is divided by every RoI, not the regressed ones
  old: .sum() / n_fg * cfg.rcnn_reg_weight
  new: .sum() / max(fg.numel(), 1) * cfg.rcnn_reg_weight
  tests: [tests/models/test_voxel_rcnn.py]
- name: local-anchors-keep-the-yaw
  breaks: the canonical reference keeps the RoI's yaw
  old: return torch.cat([torch.zeros_like(rois[:, :3]), rois[:, 3:6], torch.zeros_like(rois[:, 6:])], dim=1)
  new: return torch.cat([torch.zeros_like(rois[:, :3]), rois[:, 3:6], rois[:, 6:]], dim=1)
  tests: [tests/models/test_voxel_rcnn.py]
