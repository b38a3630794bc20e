"""Which KD terms each student variant uses (paper Sec. 3.1, Table 4) and which terms each detector offers.

Torch-free, because the workflow reads it while it plans (lerojd.study.validate refuses a study that
asks a detector for a variant it cannot train) and `lerojd.kd` checks the same table before a run.

- logit-KD compares anchor-head maps (`cls`, `box` on the same anchor grid): PointPillars' head and Voxel
  R-CNN's RPN have them; DSVT-P's CenterHead has no anchors (docs/dsvt.md, section 6).
- feature-KD needs `bev_features` over the point-cloud range: every detector.
- label-KD merges teacher detections into the ground truth of the detection loss: PointPillars and Voxel
  R-CNN, whose tests train it (docs/voxel_rcnn.md, KD section). No test trains DSVT-P with it, so it is
  not offered there (docs/dsvt.md, section 6).
"""

from __future__ import annotations

VARIANTS = ("init", "logit", "feature", "label", "joint")
VARIANT_TERMS = {  # which KD terms each variant uses; "init" is the plain fine-tuning from the teacher
    "init": frozenset(),
    "logit": frozenset({"logit"}),
    "feature": frozenset({"feature"}),
    "label": frozenset({"label"}),
    "joint": frozenset({"logit", "feature", "label"}),
}
DETECTOR_TERMS = {  # the KD terms a student of each detector (lerojd.models.registry names) can train with
    "pointpillars": frozenset({"logit", "feature", "label"}),
    "voxel_rcnn": frozenset({"logit", "feature", "label"}),
    "dsvt_p": frozenset({"feature"}),
}


def unsupported_terms(detector: str, variant: str) -> list[str]:
    """The terms of `variant` that `detector` does not offer (sorted; empty when it can train the variant)."""
    return sorted(VARIANT_TERMS[variant] - DETECTOR_TERMS.get(detector, frozenset()))


def offered_variants(detector: str) -> list[str]:
    """The variants `detector` can train, in VARIANTS order."""
    return [v for v in VARIANTS if not unsupported_terms(detector, v)]
