"""lerojd: lidar at training time for radar-only 3D object detection (LEROjD), reproduced.

The package knows nothing of Snakemake: every pipeline stage is a pure core function plus a
`lerojd <stage>` subcommand (see `lerojd.cli`), and the workflow's rules only call those. The rooms and
their layers: docs/architecture.md.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"


def lazy_exports(package: str, exports: dict[str, str]):
    """`__getattr__` and `__dir__` for a package whose names load on first use: {name: module}. A package that
    re-exports its torch modules this way stays importable without torch, so that its torch-free modules
    (configs, the KD variant table) serve the workflow's planning without loading torch."""

    def __getattr__(name: str):  # noqa: N807 (the module protocol's name)
        if name not in exports:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(exports[name]), name)

    def __dir__() -> list[str]:  # noqa: N807
        return sorted(exports)

    return __getattr__, __dir__
