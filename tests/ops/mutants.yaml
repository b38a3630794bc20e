# Mutants of lerojd/ops/, keyed by the module they change (benchmarks/mutations.py runs them; docs/conventions.md,
# section 11). Each is one bug a refactor could make: `old`, a snippet that occurs exactly once in the module, is
# replaced by `new`; `tests` should then fail; `breaks` names the behaviour it breaks. Adding a mutant is one entry.

lerojd/ops/rotated_iou.py:
- name: libm-fallback-silent
  breaks: float64 trig replaces libm's without a warning
  old: '    if trig == "libm":  # asked for the devkit''s trig'
  new: '    if False:  # asked for the devkit''s trig'
  tests: [tests/ops/test_rotated_iou.py]
- name: sensor-yaw-not-negated
  breaks: sensor-frame boxes enter the clockwise kernel with their counter-clockwise yaw
  old: boxes[:, 3], boxes[:, 4], -boxes[:, 6]], dim=1)
  new: boxes[:, 3], boxes[:, 4], boxes[:, 6]], dim=1)
  tests: [tests/ops/test_rotated_iou.py]
- name: iou-union-with-a-squared-length
  breaks: the second box's area is l * l
  old: union = (a[:, 2] * a[:, 3] + b[:, 2] * b[:, 3]).to(torch.float64) - inter
  new: union = (a[:, 2] * a[:, 3] + b[:, 2] * b[:, 2]).to(torch.float64) - inter
  tests: [tests/ops/test_rotated_iou.py]
- name: inside-test-strict
  breaks: a corner on the other box's edge is not inside (the devkit's test is inclusive)
  old: return (abab >= abap) & (abap >= 0) & (adad >= adap) & (adap >= 0)
  new: return (abab > abap) & (abap > 0) & (adad > adap) & (adap > 0)
  tests: [tests/ops/test_rotated_iou.py]
lerojd/ops/shapes.py:
- name: conv-output-one-short
  breaks: the output grid is one site short per axis
  old: (n + 2 * p - k) // s + 1 for n
  new: (n + 2 * p - k) // s for n
  tests: [tests/ops/test_sparse_conv.py]
- name: as-triple-reversed
  breaks: a kernel size given per axis is read x, y, z
  old: 'else tuple(v)  # type: ignore[return-value]'
  new: 'else tuple(v)[::-1]  # type: ignore[return-value]'
  tests: [tests/ops/test_sparse_conv.py]
- name: conv-output-ignores-padding
  breaks: the output grid of a padded convolution is computed without its padding
  old: (n + 2 * p - k) // s + 1 for n
  new: (n - k) // s + 1 for n
  tests: [tests/ops/test_sparse_conv.py]
lerojd/ops/sparse_conv.py:
- name: sparse-keys-x-and-y-swapped
  breaks: 'linear keys order sites (z, x, y): the rows are no longer sorted by key'
  old: return ((coords[:, 0] * z + coords[:, 1]) * y + coords[:, 2]) * x + coords[:, 3]
  new: return ((coords[:, 0] * z + coords[:, 1]) * x + coords[:, 3]) * y + coords[:, 2]
  tests: [tests/ops/test_sparse_conv.py]
- name: strided-non-integral-positions
  breaks: a strided conv also links inputs that fall between output sites
  old: per_axis.append((o, (num == o * st[a]) & (o >= 0) & (o < out_shape[a])))
  new: per_axis.append((o, (o >= 0) & (o < out_shape[a])))
  tests: [tests/ops/test_sparse_conv.py]
- name: neighbour-past-the-top-edge
  breaks: a neighbour one past the grid's far edge wraps into the next row
  old: ((coords[:, 1 + a, None] + d) < index.shape[a])
  new: ((coords[:, 1 + a, None] + d) <= index.shape[a])
  tests: [tests/ops/test_sparse_conv.py]
- name: submanifold-centre-weight-of-offset-0
  breaks: every site's self-link uses the first kernel offset's weight
  old: out = features @ weight[rules.centre]
  new: out = features @ weight[0]
  tests: [tests/ops/test_sparse_conv.py]
lerojd/ops/voxel_roi_pool.py:
- name: rotate-z-clockwise
  breaks: RoI grid points turned clockwise
  old: return torch.stack([x * c - y * s, x * s + y * c, points[..., 2]], dim=-1)
  new: return torch.stack([x * c + y * s, -x * s + y * c, points[..., 2]], dim=-1)
  tests: [tests/models/test_voxel_rcnn.py]
- name: roi-grid-points-at-the-corners
  breaks: grid points at the sub-voxels' corners, not their centres
  old: local = (idx[None] + 0.5) / grid_size * size - size / 2
  new: local = idx[None] / grid_size * size - size / 2
  tests: [tests/models/test_voxel_rcnn.py]
- name: query-offsets-prune-reachable
  breaks: offsets whose voxels a query can reach are pruned
  old: max(abs(d) - 0.5, 0.0) * s
  new: abs(d) * s
  tests: [tests/models/test_voxel_rcnn.py]
- name: voxel-centres-z-first
  breaks: voxel centres read (z, y, x) as (x, y, z)
  old: xyz = coords[:, [3, 2, 1]].to(torch.float32) + 0.5
  new: xyz = coords[:, [1, 2, 3]].to(torch.float32) + 0.5
  tests: [tests/models/test_voxel_rcnn.py]
- name: unfilled-slots-repeat-the-last
  breaks: unfilled neighbour slots repeat the last slot (0) instead of the first neighbour
  old: idx = torch.where(slot < count[:, None], idx, idx[:, :1])
  new: idx = torch.where(slot < count[:, None], idx, idx[:, -1:])
  tests: [tests/models/test_voxel_rcnn.py]
