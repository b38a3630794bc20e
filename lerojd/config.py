"""The one strict loader of the typed configs (train, KD, the detectors' nested parts), torch-free.

A config is a frozen dataclass; `build_dataclass` turns a parsed YAML mapping into it, recursing into
nested dataclass fields and tuples. Unknown keys, values of the wrong type and the dataclass's own checks
(ValueError in `__post_init__`) all become one `ConfigError` that names the file or block and the key.
`digest` is the content hash of a resolved config (key order does not matter).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import types
import typing
from pathlib import Path
from typing import Any, ClassVar

import yaml

from lerojd.errors import ConfigError
from lerojd.io import plain, safe_load_yaml


def _coerce(value: Any, kind: Any, key: str) -> Any:
    origin = typing.get_origin(kind)
    if dataclasses.is_dataclass(kind):
        return build_dataclass(kind, value, key)
    if origin is tuple:
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{key}: expected a list, got {value!r}")
        return tuple(_coerce(v, typing.get_args(kind)[0], key) for v in value)
    if origin in (typing.Union, types.UnionType):
        return value
    if kind is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{key}: expected true or false, got {value!r}")
        return value
    if kind in (int, float, str):
        if isinstance(value, bool) or (kind is int and isinstance(value, float) and not value.is_integer()):
            raise ConfigError(f"{key}: expected a {kind.__name__}, got {value!r}")
        try:
            return kind(value)
        except (TypeError, ValueError):
            raise ConfigError(f"{key}: expected a {kind.__name__}, got {value!r}") from None
    return value


def build_dataclass(cls, data: Any, where: str):
    """Dict -> dataclass `cls`, recursing into nested dataclass fields; unknown keys are errors."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a mapping of keys, got {data!r}")
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(data) - set(names))
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; "
                          f"known: {', '.join(names)}")
    kwargs = {k: _coerce(v, hints[k], f"{where}: key {k!r}") for k, v in data.items()}
    try:
        return cls(**kwargs)
    except ValueError as err:
        raise ConfigError(f"{where}: {err}") from None


class ConfigFile:
    """A frozen config dataclass that has a YAML file of its own (train, KD): its plain-dict form for checkpoints
    and digests (`to_dict`), the strict loader back (`from_dict`), and a file read with it (`load`). A subclass
    names itself in messages: WHERE (the default of `where`) and FILE_KIND (in "cannot read the ...")."""

    WHERE: ClassVar[str]
    FILE_KIND: ClassVar[str]

    def to_dict(self) -> dict[str, Any]:
        return plain(dataclasses.asdict(self))

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str | None = None) -> Any:
        return build_dataclass(cls, data, where or cls.WHERE)

    @classmethod
    def load(cls, path: str | Path) -> Any:
        return cls.from_dict(read_config_yaml(path, cls.FILE_KIND), where=str(path))


def read_config_yaml(path: str | Path, what: str) -> Any:
    """The parsed YAML document of a config file (a safe loader, `safe_load_yaml`); unreadable files: ConfigError."""
    try:
        return safe_load_yaml(Path(path).read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ConfigError(f"{path}: cannot read the {what}: {err}") from None


def digest(obj: Any) -> str:
    """SHA-256 of the canonical JSON of `obj` (sorted keys), e.g. the resolved run config."""
    return hashlib.sha256(json.dumps(plain(obj), sort_keys=True, separators=(",", ":")).encode()).hexdigest()
