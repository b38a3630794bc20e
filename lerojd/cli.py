"""`lerojd <stage> ...`: one subcommand per pipeline stage; the workflow's rules call these.

Each stage lives in `lerojd.commands.<module>` and exposes `add_args(parser)` and `main(args)`;
modules are imported only when their subcommand runs, so `lerojd --help` stays fast.
"""

from __future__ import annotations

import argparse
import copy
import importlib
import importlib.metadata
import sys

from lerojd.errors import LerojdError

# subcommand -> (module under lerojd.commands, one-line help)
STAGES: dict[str, tuple[str, str]] = {
    "synth": ("synth", "generate the embedded mini-VoD in the real VoD layout"),
    "link-vod": ("link_vod", "check a real VoD root and link it into the results tree"),
    "split": ("split", "re-split the official training frames into train/val by sequence"),
    "dedup": ("dedup", "remove VoD's duplicated lidar points (writes kept indices)"),
    "thin": ("thin", "materialise one thinned-lidar dataset (strategy, fraction)"),
    "fig-thinout": ("fig_thinout", "render the thin-out examples figure (paper Fig. 2)"),
    "fig-frame": ("fig_frame", "render one frame in BEV: lidar, radar and boxes"),
    "export": ("export", "write one frame's clouds (thinned or not) and boxes as PLY/PCD for a 3D viewer"),
    "train": ("train", "train one model (one stage of an MSTM chain, an SSTM, a teacher)"),
    "predict": ("predict", "write KITTI prediction files of a trained model for a split"),
    "evaluate": ("evaluate", "KITTI/VoD 3D and BEV AP per region (entire, corridor, sr, mr)"),
    "anchor-heights": ("anchor_heights", "a model config with anchor heights measured on the training ground truth"),
    "aggregate": ("aggregate", "every run's metrics JSONs -> results/metrics.csv (tidy) and runs.csv"),
    "bootstrap": ("bootstrap", "paired-bootstrap 95 per cent CIs of AP differences to a baseline"),
    "tables": ("tables", "the paper's tables (md, tex, csv) and their _vs_paper companions"),
    "claims": ("claims", "the reproduction verdicts: each claim of the paper judged on the study's CIs"),
    "fig-mstm": ("fig_mstm", "paper Fig. 3: MSTM vs SSTM over the lidar fractions"),
    "fig-qualitative": ("fig_qualitative", "ground truth and radar-only detections in BEV for test frames"),
    "check-config": ("check_config", "read training, KD and model config files as a training would (planning)"),
    "verify": ("verify", "check every recorded digest of a results tree; print (or run) what rebuilds a failing file"),
    "record-study": ("record_study", "write the study of record: the merged configuration that made a results tree"),
}


GPU_STAGES = ("train", "predict")  # stages that put their work on a GPU when there is one


class HelpFormatter(argparse.HelpFormatter):
    """Every option under its first long name (and its short one), with its default.

    Later long names of an option are old spellings kept as aliases (one name per concept across the commands,
    e.g. --data-root): accepted, not shown. A default that says something (not None, False or empty) is
    appended as "(default: ...)"; a help text that explains its own default says "default" itself."""

    def _format_action_invocation(self, action: argparse.Action) -> str:
        if len(action.option_strings) > 1:
            long = [o for o in action.option_strings if o.startswith("--")]
            action = copy.copy(action)
            action.option_strings = [o for o in action.option_strings if not o.startswith("--")] + long[:1]
        return super()._format_action_invocation(action)

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        says_nothing = default is None or default is False or default == [] or default == argparse.SUPPRESS
        if says_nothing or "default" in text or not action.option_strings:
            return text
        shown = " ".join(map(str, default)) if isinstance(default, list | tuple) else str(default)
        return f"{text} (default: {shown.replace('%', '%%')})"


def package_version() -> str:
    try:
        return importlib.metadata.version("lerojd")
    except importlib.metadata.PackageNotFoundError:  # run from a source tree that is not installed
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="lerojd", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"lerojd {package_version()}")
    sub = parser.add_subparsers(dest="stage", metavar="<stage>", required=True)
    for name, (module, help_text) in STAGES.items():
        stage_parser = sub.add_parser(name, help=help_text, description=help_text)
        stage_parser.set_defaults(_module=module)
        # Arguments are added lazily (see main) so that one broken stage cannot break the others' --help.
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser()
    # First pass: find the stage; second pass: parse that stage's own arguments.
    known, _ = parser.parse_known_args(argv[:1] if argv and not argv[0].startswith("-") else argv)
    module = importlib.import_module(f"lerojd.commands.{known._module}")
    stage_parser = argparse.ArgumentParser(prog=f"lerojd {known.stage}", description=STAGES[known.stage][1],
                                           formatter_class=HelpFormatter)
    module.add_args(stage_parser)
    args = stage_parser.parse_args(argv[1:])
    if known.stage in GPU_STAGES:
        from lerojd.runtime.devices import pin_gpu

        pin_gpu()  # with several GPUs, one per process (lerojd.runtime.devices); before anything initialises CUDA
    try:
        status = module.main(args)  # None, or an exit status of its own (lerojd verify: 1 = files fail)
    except LerojdError as err:
        print(f"lerojd {known.stage}: error: {err}", file=sys.stderr)
        return 2
    return status or 0


if __name__ == "__main__":
    sys.exit(main())
