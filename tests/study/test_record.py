"""The study of record (lerojd.study.record): the merged configuration of a results tree, read back exactly, and
the keys in which another configuration differs from it."""

from __future__ import annotations

import pytest
import yaml

from lerojd.errors import DataError
from lerojd.study import record

CONFIG = {"data": {"source": "synth", "synth": {"frames": 400, "seed": 0}}, "seeds": [0],
          "experiments": {"kd": {"teachers": ["RL-{strategy}-f4"]}}, "vod_root": None}


def test_the_record_reads_back_as_the_config_it_was_written_from(tmp_path):
    path = tmp_path / "results" / record.RECORD
    record.write_record(path, CONFIG)
    text = path.read_text()
    assert text.startswith("# The study of record") and "--configfile results/study.yaml" in text
    assert record.read_record(path) == CONFIG == yaml.safe_load(text)
    assert list(record.read_record(path)) == list(CONFIG)  # keys in their order, as the config file has them


def test_a_tree_without_record_has_none_and_a_broken_one_is_named(tmp_path):
    assert record.read_record(tmp_path / "study.yaml") is None
    (tmp_path / "study.yaml").write_text("[1, 2]\n")
    with pytest.raises(DataError, match="study.yaml: not a study record"):
        record.read_record(tmp_path / "study.yaml")
    (tmp_path / "study.yaml").write_text("a: [\n")
    with pytest.raises(DataError, match="study.yaml: not a study record"):
        record.read_record(tmp_path / "study.yaml")


def test_flatten_names_every_leaf_by_its_dotted_key():
    assert record.flatten(CONFIG) == {"data.source": "synth", "data.synth.frames": 400, "data.synth.seed": 0,
                                      "seeds": [0], "experiments.kd.teachers": ["RL-{strategy}-f4"],
                                      "vod_root": None}
    assert record.flatten({"a": {}}) == {"a": {}}  # an empty mapping is a value of its own


def test_differences_name_each_changed_added_and_removed_key():
    current = {**CONFIG, "data": {"source": "synth", "synth": {"frames": 24, "seed": 0}}, "seeds": [0, 1, 2],
               "detectors": ["pointpillars"]}
    del current["vod_root"]
    assert record.differences(CONFIG, current) == [
        ("data.synth.frames", 400, 24), ("detectors", record.MISSING, ["pointpillars"]),
        ("seeds", [0], [0, 1, 2]), ("vod_root", None, record.MISSING)]
    assert record.differences(CONFIG, CONFIG) == []


def test_the_description_lists_keys_with_both_values_and_how_to_plan_the_record():
    diffs = [(f"k{i}", i, i + 1) for i in range(10)]
    text = record.describe_differences("results/study.yaml", diffs, shown=3)
    lines = text.splitlines()
    assert lines[0] == ("lerojd: this run's configuration differs from the study of record results/study.yaml in "
                        "10 key(s):")
    assert lines[1:4] == ["  k0: 0 -> 1", "  k1: 1 -> 2", "  k2: 2 -> 3"] and lines[4] == "  ... and 7 more"
    assert "--configfile results/study.yaml plans the recorded study" in lines[5]
    assert "seeds: [0] -> [0, 1, 2]" in record.describe_differences("r", [("seeds", [0], [0, 1, 2])])
    assert "data.source: 'synth' -> 'vod'" in record.describe_differences("r", [("data.source", "synth", "vod")])


@pytest.mark.parametrize(("count", "more"), [(3, None), (4, "  ... and 1 more")])
def test_the_description_names_every_key_past_the_shown_ones(count, more):
    lines = record.describe_differences("r", [(f"k{i}", i, i + 1) for i in range(count)], shown=3).splitlines()
    assert lines[1:4] == ["  k0: 0 -> 1", "  k1: 1 -> 2", "  k2: 2 -> 3"]
    assert (lines[4] if more else lines[4].startswith("  (outputs")) == (more or True)


def test_a_report_under_another_configuration_gets_one_line_naming_the_keys():
    from lerojd.study.record import report_mismatch

    diffs = [(f"k{i}", 0, 1) for i in range(6)]
    line = report_mismatch("results/study.yaml", diffs)
    assert "\n" not in line
    assert "(k0, k1, k2, k3 and 2 more differ from the study of record results/study.yaml)" in line
    assert line.endswith("make their report with --configfile results/study.yaml")
    assert "(k0 differ" in report_mismatch("r.yaml", diffs[:1])
