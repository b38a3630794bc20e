"""The building blocks several detectors share: the pillar grid (`pillars`, `scatter`), the 2D BEV backbone, the
anchor head and its machinery (anchors, target assignment, box coding, losses, rotated-NMS post-processing),
a batch's collation, and the config readers every detector's config uses (`config_io`). PointPillars is made
of them (lerojd.models.pointpillars); DSVT-P and Voxel R-CNN reuse some (docs/dsvt.md, docs/voxel_rcnn.md)."""
