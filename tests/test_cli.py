"""The CLI around the stages: exit status 2 and one line for bad input; a GPU slot only for GPU stages."""

from __future__ import annotations

import argparse
import importlib
import re

import pytest

from lerojd import cli
from lerojd.errors import ConfigError, DataError, LerojdError
from lerojd.runtime import devices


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


STAGE_HELP = {stage: " ".join(text.split()) for stage, (_, text) in cli.STAGES.items()}


# --- help, defaults, names ------------------------------------------------------------------------------------
def stage_parser(stage: str) -> argparse.ArgumentParser:
    module = importlib.import_module(f"lerojd.commands.{cli.STAGES[stage][0]}")
    parser = argparse.ArgumentParser(prog=f"lerojd {stage}", formatter_class=cli.HelpFormatter)
    module.add_args(parser)
    return parser


def options(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in parser._actions if not isinstance(a, argparse._HelpAction)]


@pytest.mark.parametrize("stage", sorted(cli.STAGES))
def test_every_option_has_a_help_text_and_shows_its_default(stage, capsys):
    parser = stage_parser(stage)
    with pytest.raises(SystemExit):
        cli.main([stage, "--help"])
    shown = " ".join(capsys.readouterr().out.split())
    for action in options(parser):
        assert action.help and len(action.help) > 8, f"lerojd {stage} {action.option_strings}: no help text"
        default = action.default
        if action.option_strings and default not in (None, [], argparse.SUPPRESS) and default is not False:
            # shown by the formatter, or said in the option's own words
            assert "default" in " ".join(cli.HelpFormatter("x")._get_help_string(action).split()), (stage, action)
    usage = shown.split(STAGE_HELP[stage])[0]
    assert not re.search(r"(^|\s)\.\.\.(\s|$)", usage), usage  # no bare "..." in the usage (verify's once)


# one concept, one name: the option each concept has across all commands (old spellings: hidden aliases)
CONCEPTS = {"data_root": "--data-root", "experiments": "--experiments", "out_png": "--out-png", "out_pdf": "--out-pdf"}
OLD_SPELLINGS = {"--root": "--data-root", "--manifest": "--experiments", "--test": "--frames", "--pdf": "--out-pdf",
                 "--out": "--out-png"}


@pytest.mark.parametrize("stage", sorted(cli.STAGES))
def test_one_name_per_concept_and_old_spellings_are_hidden_aliases(stage, capsys):
    parser = stage_parser(stage)
    for action in options(parser):
        if action.dest in CONCEPTS:
            assert action.option_strings[0] == CONCEPTS[action.dest], (stage, action.option_strings)
        for old in action.option_strings[1:]:
            assert OLD_SPELLINGS.get(old) == action.option_strings[0], (stage, old)
    with pytest.raises(SystemExit):
        cli.main([stage, "--help"])
    shown = capsys.readouterr().out
    for old in OLD_SPELLINGS:
        if old not in {a.option_strings[0] for a in options(parser) if a.option_strings}:  # e.g. thin's own --manifest
            assert f"{old} " not in shown and f"{old}\n" not in shown, (stage, old)


def test_an_old_spelling_still_works(tmp_path, capsys):
    out = str(tmp_path / "f.png")
    assert cli.main(["fig-frame", "--root", str(tmp_path / "none"), "--frame", "00000", "--out", out]) == 2
    assert "none" in capsys.readouterr().err  # parsed as --data-root, then refused as no VoD root


def test_version(capsys):
    with pytest.raises(SystemExit) as stop:
        cli.main(["--version"])
    assert stop.value.code == 0
    assert re.fullmatch(r"lerojd \d+\.\d+\.\d+\n", capsys.readouterr().out)
