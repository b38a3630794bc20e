"""`lerojd record-study`: write the study of record, the merged configuration of a results tree
(lerojd.study.record); rule study_record passes the configuration the Snakefile validated, as JSON."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from lerojd.errors import ConfigError
from lerojd.study.record import write_record


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config-json", required=True,
                        help="the merged workflow configuration as one JSON object (rule study_record passes it)")
    parser.add_argument("--out", type=Path, required=True, help="the record to write, e.g. results/study.yaml")


def main(args: argparse.Namespace) -> None:
    try:
        config = json.loads(args.config_json)
    except ValueError as err:
        raise ConfigError(f"--config-json: not JSON ({err})") from None
    if not isinstance(config, dict):
        raise ConfigError("--config-json: a JSON object of config keys is needed")
    write_record(args.out, config)
    print(f"record-study: {len(config)} top-level keys -> {args.out}")
