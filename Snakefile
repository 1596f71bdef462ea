# ringbuckle: every figure and table of Kodio, Goriely & Vella, "Dynamic buckling
# of an inextensible elastic ring: Linear and nonlinear analyses".
#
#   snakemake -j2                                              # paper resolution -> figures/, results/
#   snakemake -j2 --configfile workflow/config/smoke.yaml      # reduced, -> smoke/
#   snakemake -j1 verify                                       # + the solver's speed table
#
# Thin by design: load and validate the config, include the rules, define `all`.
# Which runs a config implies, and all computing, lives in the package
# (ringbuckle.pipeline, ringbuckle.analysis, ringbuckle.plotting).

from snakemake.utils import min_version, validate

from ringbuckle import pipeline

min_version("9.0")


configfile: "workflow/config/paper.yaml"


# `--config 'noise={eps: 0.005}'` arrives as text: read it as YAML, then validate
pipeline.parse_config_strings(config)
validate(config, schema="workflow/schemas/config.schema.yaml")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyse.smk"
include: "workflow/rules/plot.smk"
include: "workflow/rules/animate.smk"
include: "workflow/rules/verify.smk"


rule all:
    input:
        ALL_TARGETS,
    default_target: True
