"""What a distilled student's run takes from its KDSpec: the teacher's own base and thinned lidar, and the
teacher's files in the resume key (lerojd/kd/engine.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lerojd.data.dataset import AssemblyConfig
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import VodLayout
from lerojd.errors import ConfigError
from lerojd.kd import KDConfig, KDSpec, teacher_assembler


@pytest.fixture
def sets(tmp_path):
    paths = {}
    for name, rows in (("run_base", [np.arange(10)]), ("teacher_base", [np.arange(0, 20, 2)]),
                       ("teacher_thin", [np.array([1, 3])])):
        paths[name] = tmp_path / f"{name}.npz"
        IndexSet(["00000"], rows).save(paths[name])
    return paths


def spec(**kw) -> KDSpec:
    return KDSpec(config=KDConfig(variant="feature"), teacher_weights=Path("teacher.pt"), teacher_modality="L", **kw)


def test_the_teacher_reads_its_own_base_and_thinned_sets(tmp_path, sets):
    kd = spec(teacher_thin=sets["teacher_thin"], teacher_base=sets["teacher_base"])
    assembler = teacher_assembler(kd, VodLayout(tmp_path), AssemblyConfig(), sets["run_base"])
    np.testing.assert_array_equal(assembler.base["00000"], np.arange(0, 20, 2))
    np.testing.assert_array_equal(assembler.thin["00000"], [1, 3])
    assert assembler.modality == "L"
    fallback = teacher_assembler(spec(), VodLayout(tmp_path), AssemblyConfig(), sets["run_base"])
    np.testing.assert_array_equal(fallback.base["00000"], np.arange(10))  # no base of its own: the run's
    assert fallback.thin is None
    with pytest.raises(ConfigError, match="needs the base"):
        teacher_assembler(spec(), VodLayout(tmp_path), AssemblyConfig(), None)


def test_the_teachers_files_decide_the_resume_key(sets):
    kd = spec(teacher_thin=sets["teacher_thin"], teacher_base=sets["teacher_base"])
    assert kd.input_files() == [Path("teacher.pt"), sets["teacher_thin"], sets["teacher_base"]]


def test_the_plain_fine_tuning_needs_no_teacher_cloud(tmp_path, sets):
    init = KDSpec(config=KDConfig(variant="init"), teacher_weights=Path("teacher.pt"), teacher_modality="L")
    assert teacher_assembler(init, VodLayout(tmp_path), AssemblyConfig(), sets["run_base"]) is None
    assert teacher_assembler(None, VodLayout(tmp_path), AssemblyConfig(), sets["run_base"]) is None
