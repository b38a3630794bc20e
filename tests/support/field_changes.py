"""A config with one field changed, through the loader's own path (from_dict of to_dict): shared by the tests
that prove every field of a config type takes effect."""

from __future__ import annotations


def changed(cfg, name: str, value):
    """`cfg` with the (dotted) field `name` set to `value`, rebuilt by its type's from_dict."""
    data = cfg.to_dict()
    *parents, leaf = name.split(".")
    node = data
    for p in parents:
        node = node[p]
    node[leaf] = list(value) if isinstance(value, tuple) else value
    return type(cfg).from_dict(data)
