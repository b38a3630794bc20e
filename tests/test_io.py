"""Atomic writes and the checksums that guard outputs (docs/conventions.md, section 8)."""

from __future__ import annotations

import pytest

from lerojd.errors import DataError
from lerojd.io import (
    FOLDER_MANIFEST,
    atomic_path,
    sha256_file,
    verify_folder_manifest,
    verify_sha256,
    write_folder_manifest,
    write_text,
)


def test_a_failed_block_publishes_nothing_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "out.txt"
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half of it")
            raise RuntimeError("killed mid-write")
    assert list(tmp_path.iterdir()) == []
    write_text(target, "done\n")
    assert target.read_text() == "done\n" and list(tmp_path.iterdir()) == [target]


def test_a_failed_block_keeps_the_previous_output(tmp_path):
    target = tmp_path / "out.txt"
    write_text(target, "old\n")
    with pytest.raises(ValueError):
        with atomic_path(target) as tmp:
            tmp.write_text("new, half")
            raise ValueError
    assert target.read_text() == "old\n"


def test_sha256_check_accepts_the_file_as_written_and_refuses_a_change(tmp_path):
    path = tmp_path / "f.bin"
    path.write_bytes(b"abc")
    digest = sha256_file(path)
    assert digest == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"  # FIPS 180-2 example
    verify_sha256(path, digest, "the manifest")
    path.write_bytes(b"abd")
    with pytest.raises(DataError, match=f"{path}: corrupt or changed.*the manifest"):
        verify_sha256(path, digest, "the manifest")


def test_folder_manifest_names_a_changed_missing_or_added_file(tmp_path):
    folder = tmp_path / "preds"
    folder.mkdir()
    for name in ("00000.txt", "00001.txt"):
        (folder / name).write_text(f"{name}\n")
    (folder / ".snakemake_timestamp").write_text("")  # hidden files are not part of the output
    write_folder_manifest(folder)
    verify_folder_manifest(folder)
    (folder / ".hidden").write_text("x")
    verify_folder_manifest(folder)
    (folder / "00002.txt").write_text("late\n")
    with pytest.raises(DataError, match="00002.txt: not recorded"):
        verify_folder_manifest(folder)
    (folder / "00002.txt").unlink()
    (folder / "00001.txt").unlink()
    with pytest.raises(DataError, match="00001.txt: missing"):
        verify_folder_manifest(folder)
    (folder / "00001.txt").write_text("changed\n")
    with pytest.raises(DataError, match="00001.txt: corrupt or changed"):
        verify_folder_manifest(folder)
    (folder / FOLDER_MANIFEST).unlink()
    verify_folder_manifest(folder)  # a folder without a manifest is not checked


def test_the_yaml_loader_is_safe_and_reads_what_safe_load_reads():
    import pytest
    import yaml

    from lerojd.io import safe_load_yaml

    text = "a: [1, 2.5, null]\nb: {c: 'x'}\nd: 1e-4\n"
    assert safe_load_yaml(text) == yaml.safe_load(text)
    with pytest.raises(yaml.YAMLError):
        safe_load_yaml("!!python/object/apply:os.system ['true']")
