# lerojd: the LEROjD study as a workflow. Configuration, validation, rule files and the default target only;
# every rule calls `lerojd <stage>` (the package knows nothing of Snakemake).
from snakemake.utils import min_version, validate

from lerojd.study.schema import prepare_config

min_version("9.0")


# The study's configuration is ONE file: config/config.yaml, the default, or the file(s) given with
# --configfile, which replace it (they are not merged onto it, so a key a user file leaves out takes the
# schema's default, as workflow/schemas/config.schema.yaml says); --config key=value goes on top of either.
# The default is found beside this Snakefile, so `-s <checkout>/Snakefile` and `--directory` work from any
# folder (environment.md, "The configuration"; docs/snakemake.md, section 1).
if not workflow.overwrite_configfiles:

    configfile: f"{workflow.basedir}/config/config.yaml"


# `--config` strings typed against the schema, one line per violation, the `vod_root` shortcut; then the
# schema's defaults (Snakemake's validate).
prepare_config(config, f"{workflow.basedir}/workflow/schemas/config.schema.yaml")
validate(config, "workflow/schemas/config.schema.yaml", set_default=True)


include: "workflow/rules/common.smk"
include: "workflow/rules/code.smk"
include: "workflow/rules/data.smk"
include: "workflow/rules/train.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        all_targets(),
    default_target: True


# Stage targets: `snakemake <name>` (or `--until <name>`) builds one stage with everything it needs.
# (`--until thin` would stop after the first halving: thin depends on itself along the fraction chain.)
rule thinned_datasets:
    input:
        STUDY_RECORD,
        f"{DATA}/base/indices.npz",
        thinned_targets(),


rule paper_figures:
    input:
        STUDY_RECORD,
        paper_figures(),
        result_figures(),


rule sstm_grid:
    input:
        STUDY_RECORD,
        family_targets("sstm"),


rule mstm_chains:
    input:
        STUDY_RECORD,
        family_targets("mstm"),


rule mstm_to_radar:
    input:
        STUDY_RECORD,
        family_targets("mstm_to_radar"),


rule teachers:
    input:
        STUDY_RECORD,
        family_targets("teachers"),


rule kd_students:
    input:
        STUDY_RECORD,
        family_targets("kd"),


rule paper_tables:
    input:
        STUDY_RECORD,
        paper_tables(),


rule metrics:
    input:
        STUDY_RECORD,
        "results/metrics.csv",
        "results/runs.csv",

