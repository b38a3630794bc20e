"""Which KD variants each detector trains (lerojd/kd/terms.py; docs/dsvt.md, section 6)."""

from __future__ import annotations

from lerojd.kd.terms import VARIANTS, offered_variants, unsupported_terms


def test_anchor_head_detectors_train_every_variant():
    for detector in ("pointpillars", "voxel_rcnn"):
        assert offered_variants(detector) == list(VARIANTS)
        assert all(unsupported_terms(detector, v) == [] for v in VARIANTS)


def test_dsvt_p_has_feature_kd_only():
    # its CenterHead has no anchor maps (no logit-KD), and no test trains it with label-KD
    assert offered_variants("dsvt_p") == ["init", "feature"]
    assert unsupported_terms("dsvt_p", "joint") == ["label", "logit"]
    assert unsupported_terms("dsvt_p", "label") == ["label"]
    assert unsupported_terms("dsvt_p", "init") == []


def test_an_unknown_detector_offers_only_the_plain_fine_tuning():
    assert offered_variants("second") == ["init"]


def test_the_schemas_variants_are_the_packages_in_its_order():
    from pathlib import Path

    import yaml

    schema = yaml.safe_load((Path(__file__).resolve().parents[2] / "workflow/schemas/config.schema.yaml").read_text())
    enum = schema["properties"]["experiments"]["properties"]["kd"]["properties"]["variants"]["items"]["enum"]
    assert tuple(enum) == VARIANTS
