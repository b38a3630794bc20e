"""The CLI around the stages: exit status 2 and one line for bad input; a GPU slot only for GPU stages."""

from __future__ import annotations

import pytest

from lerojd import cli, devices
from lerojd.errors import ConfigError, DataError, LerojdError


@pytest.fixture
def pinned(monkeypatch):
    calls = []
    monkeypatch.setattr(devices, "pin_gpu", lambda *a, **k: calls.append(1))
    return calls


def test_a_data_stage_claims_no_gpu_slot(tmp_path, pinned, capsys):
    missing = tmp_path / "missing"
    assert cli.main(["evaluate", "--gt-dir", str(missing), "--pred-dir", str(missing), "--out",
                     str(tmp_path / "m.json")]) == 2
    assert pinned == []
    err = capsys.readouterr().err
    assert err.startswith("lerojd evaluate: error: ") and "missing" in err and "Traceback" not in err


def test_a_gpu_stage_claims_one_slot_before_it_runs(tmp_path, pinned, capsys):
    assert cli.main(["predict", "--weights", str(tmp_path / "none.pt"), "--data-root", str(tmp_path),
                     "--split-dir", str(tmp_path), "--out-dir", str(tmp_path / "out")]) == 2
    assert pinned == [1]
    assert "none.pt: checkpoint is missing" in capsys.readouterr().err


def test_the_error_kinds_are_lerojd_errors_and_distinct():
    # the CLI turns every LerojdError into one line; files and config values are told apart
    assert issubclass(DataError, LerojdError) and issubclass(ConfigError, LerojdError)
    assert not issubclass(ConfigError, DataError) and not issubclass(DataError, ConfigError)
