"""A study configuration before validation, torch-free: `--config` values typed against the schema, one line
per schema violation naming its key, and the top-level `vod_root` shortcut. The Snakefile calls
`prepare_config` before Snakemake's own `validate` (which fills in the schema's defaults).

Snakemake parses nested `--config` values with YAML's BaseLoader, so `--config seeds=[0,1,2]` or
`--config 'thinout={"seed": 1}'` arrive as strings ('0', '1'); a dotted key (`data.vod_root=...`) is
refused outright. `coerce_to_schema` converts such strings where the schema asks for an integer, a number,
a boolean or null, and leaves everything else to the validator (which then names the key). Snakemake's
`validate` prints the whole schema under the first violation (about 1000 lines for one misspelt key), so
`check_against_schema` reports each violation in one line first.
"""

from __future__ import annotations

import difflib
from pathlib import Path

import jsonschema

from lerojd.io import safe_load_yaml

_BOOLEANS = {"true": True, "false": False}
_NULLS = {"null", "~", "none", ""}


def _types(schema):
    kind = schema.get("type", [])
    return set(kind) if isinstance(kind, list) else {kind}


def _coerce_scalar(value, schema):
    """A string -> the first schema type it parses as (integer, number, boolean, null); else unchanged."""
    if not isinstance(value, str):
        return value
    types = _types(schema)
    enum = schema.get("enum")
    if enum is not None:  # an enum of numbers (e.g. denominators) takes the number the string spells
        for option in enum:
            if not isinstance(option, str) and str(option) == value:
                return option
        return value
    text = value.strip()
    if "integer" in types:
        try:
            return int(text)
        except ValueError:
            pass
    if "number" in types:
        try:
            return float(text)
        except ValueError:
            pass
    if "boolean" in types and text.lower() in _BOOLEANS:
        return _BOOLEANS[text.lower()]
    if "null" in types and text.lower() in _NULLS:
        return None
    return value


def coerce_to_schema(value, schema):
    """`value` with strings typed where `schema` (a JSON-schema node) wants numbers, booleans or null."""
    if isinstance(value, dict):
        props = schema.get("properties", {})
        extra = schema.get("additionalProperties")
        out = {}
        for key, item in value.items():
            sub = props.get(key, extra if isinstance(extra, dict) else {})
            out[key] = coerce_to_schema(item, sub)
        return out
    if isinstance(value, list):
        items = schema.get("items", {})
        return [coerce_to_schema(v, items if isinstance(items, dict) else {}) for v in value]
    return _coerce_scalar(value, schema)


def prepare_config(config, schema_path):
    """Type `--config` strings, then apply the top-level `vod_root` (the way to name a VoD root on the
    command line: `--config vod_root=/path`)."""
    schema = safe_load_yaml(Path(schema_path).read_text())
    typed = coerce_to_schema(dict(config), schema)
    config.clear()
    config.update(typed)
    check_against_schema(config, schema)
    apply_vod_root(config)


def check_against_schema(config, schema):
    """ValueError with one line per schema violation, naming its config key. (Snakemake's `validate` prints
    the whole schema under the first violation: about 1000 lines for one misspelt key.)"""
    validator = jsonschema.validators.validator_for(schema)(schema)
    errors = sorted(validator.iter_errors(config), key=lambda e: [str(p) for p in e.absolute_path])
    if errors:
        raise ValueError("\n".join(schema_error_line(e) for e in errors))


def schema_error_line(error):
    """`config <key>: <what is wrong>`; an unknown key with the keys it may have meant."""
    where = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in error.absolute_path).lstrip(".")
    if error.validator == "additionalProperties" and isinstance(error.instance, dict):
        known = list(error.schema.get("properties", {}))
        lines = []
        for key in sorted(set(error.instance) - set(known)):
            close = difflib.get_close_matches(key, known, n=2)
            hint = f"; did you mean {' or '.join(map(repr, close))}?" if close else f"; known: {', '.join(known)}"
            lines.append(f"{f'config {where}' if where else 'config'}: unknown key {key!r}{hint}")
        return "\n".join(lines)
    return f"config {where or '(top level)'}: {error.message}"


def apply_vod_root(config):
    """A top-level `vod_root` means: run on that VoD root. It sets data.vod_root and data.source: vod, also
    over config/config.yaml's `source: synth`, so that `--config vod_root=/path` never generates the
    mini-VoD instead (environment.md, "The configuration")."""
    if config.get("vod_root") is not None:
        data = config.setdefault("data", {})
        data["vod_root"], data["source"] = config["vod_root"], "vod"
