"""`lerojd check-config`: read training, KD and model configuration files with the loaders `lerojd train`
uses, so that a bad key or value in one stops the workflow while it plans, with the message the training
would print hours later, prefixed by the workflow config key that names the file.

    lerojd check-config --scale small --train-config training.config=config/train/small.yaml \
        --model-config per_detector.dsvt_p.model_config=config/models/dsvt_p.yaml

The workflow runs the same checks (`lerojd.study.validate.check_files`) in-process while it plans, for every
file a job would read: the loaders are torch-free (lerojd.config), so this costs a few milliseconds per file.
"""

from __future__ import annotations

import argparse

from lerojd.study.validate import check_files


def keyed_path(text: str) -> tuple[str, str]:
    """'training.config=config/train/small.yaml' -> ('training.config', 'config/train/small.yaml')."""
    key, sep, path = text.partition("=")
    if not sep or not key or not path:
        raise argparse.ArgumentTypeError(f"{text!r}: expected KEY=PATH")
    return key, path


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scale", required=True, help="the model configs' scale (small, paper)")
    for kind in ("train", "kd", "model"):
        parser.add_argument(f"--{kind}-config", type=keyed_path, action="append", default=[], metavar="KEY=PATH",
                            help=f"a {kind} config file and the workflow config key that names it; repeatable")


def main(args: argparse.Namespace) -> None:
    check_files(args.scale, args.train_config, args.kd_config, args.model_config)
