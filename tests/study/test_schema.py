"""A configuration before validation (lerojd.study.schema): `--config` strings typed where the schema asks for a
number, a boolean or null; one line per schema violation, naming its key; the top-level vod_root shortcut."""

from __future__ import annotations

from pathlib import Path

import pytest

from lerojd.io import safe_load_yaml
from lerojd.study.schema import apply_vod_root, check_against_schema, coerce_to_schema, prepare_config

SCHEMA_FILE = Path(__file__).resolve().parents[2] / "workflow/schemas/config.schema.yaml"
SCHEMA = safe_load_yaml(SCHEMA_FILE.read_text())


def test_command_line_strings_take_the_schemas_types():
    typed = coerce_to_schema({"seeds": ["0", "1"], "thinout": {"seed": "3", "voxel_size": "0.5", "denominators": ["4"]},
                              "data": {"vod_root": "null"}, "experiments": {"mstm": {"continue_schedule": "True"}}},
                             SCHEMA)
    assert typed == {"seeds": [0, 1], "thinout": {"seed": 3, "voxel_size": 0.5, "denominators": [4]},
                     "data": {"vod_root": None}, "experiments": {"mstm": {"continue_schedule": True}}}


def test_a_string_that_is_no_number_is_left_to_the_validator():
    assert coerce_to_schema({"thinout": {"seed": "three"}}, SCHEMA) == {"thinout": {"seed": "three"}}
    with pytest.raises(ValueError, match=r"^config thinout\.seed: 'three' is not of type 'integer'$"):
        check_against_schema({"thinout": {"seed": "three"}}, SCHEMA)


def test_each_violation_is_one_line_naming_its_key():
    with pytest.raises(ValueError) as err:
        check_against_schema({"detector": ["dsvt_p"], "seeds": [-1]}, SCHEMA)
    lines = str(err.value).splitlines()
    assert "config: unknown key 'detector'; did you mean 'detectors' or 'per_detector'?" in lines
    assert any(line.startswith("config seeds[0]: ") for line in lines) and len(lines) == 2


def test_the_top_level_vod_root_runs_on_vod():
    config = {"vod_root": "/data/vod", "data": {"source": "synth"}}
    apply_vod_root(config)
    assert config["data"] == {"source": "vod", "vod_root": "/data/vod"}
    unset = {"vod_root": None, "data": {"source": "synth"}}
    apply_vod_root(unset)
    assert unset["data"] == {"source": "synth"}


def test_prepare_config_types_checks_and_applies_in_place():
    config = {"seeds": ["2"], "vod_root": None}
    prepare_config(config, SCHEMA_FILE)
    assert config == {"seeds": [2], "vod_root": None}
