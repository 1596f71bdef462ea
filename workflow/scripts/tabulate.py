"""tabulate_* and write_provenance: run files and tables -> tables (ringbuckle.analysis)."""

from ringbuckle import analysis, pipeline

with pipeline.logged(snakemake.log[0]) as log:  # noqa: F821 (snakemake is injected)
    analysis.run_rule(snakemake.rule, inputs=dict(snakemake.input.items()),  # noqa: F821
                      outputs=dict(snakemake.output.items()),  # noqa: F821
                      specs=snakemake.params.specs, config=snakemake.config)  # noqa: F821
