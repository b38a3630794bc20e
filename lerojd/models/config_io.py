"""What every detector config shares: its plain-dict form for checkpoints and metrics JSON, and back.

A detector's frozen config dataclass inherits `DetectorConfigIO`, sets the class attribute DETECTOR (its name
in lerojd.models.registry) and defines `from_yaml(merged, where)`, its validating constructor from YAML
values. The point layout (`feature_columns`) is fixed by the package, so it is not written.
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

from lerojd.errors import ConfigError
from lerojd.io import plain


class DetectorConfigIO:
    DETECTOR: ClassVar[str]

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (lists, floats) with "detector": DETECTOR; `from_dict` inverts it."""
        d = dataclasses.asdict(self)  # type: ignore[call-overload]
        d.pop("feature_columns", None)
        return {"detector": self.DETECTOR, **plain(d)}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Any:
        """`to_dict`'s output (a dict without "detector" is taken as this detector's) -> the config."""
        d = dict(d)
        name = d.pop("detector", cls.DETECTOR)
        if name != cls.DETECTOR:
            raise ConfigError(f"model config: detector {name!r} is not {cls.DETECTOR!r}")
        return cls.from_yaml(d, where="model config")  # type: ignore[attr-defined]  (each detector's own)
