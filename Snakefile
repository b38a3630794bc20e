# lerojd: the LEROjD study as a workflow. Configuration, validation, rule files and the default target only;
# every rule calls `lerojd <stage>` (the package knows nothing of Snakemake).
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml", set_default=True)


include: "workflow/rules/common.smk"
include: "workflow/rules/data.smk"
include: "workflow/rules/train.smk"
include: "workflow/rules/evaluate.smk"


rule all:
    input:
        all_targets(),
    default_target: True


# Stage targets: `snakemake <name>` (or `--until <name>`) builds one stage with everything it needs.
# (`--until thin` would stop after the first halving: thin depends on itself along the fraction chain.)
rule thinned_datasets:
    input:
        f"{DATA}/base/indices.npz",
        thinned_targets(),


rule paper_figures:
    input:
        paper_figures(),


rule sstm_trainings:
    input:
        sstm_targets(),
