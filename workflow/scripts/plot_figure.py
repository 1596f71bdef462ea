"""plot_fig*: tables -> one figure as .pdf and .png (ringbuckle.plotting)."""

import matplotlib

matplotlib.use("Agg")

from ringbuckle import pipeline, plotting  # noqa: E402

with pipeline.logged(snakemake.log.log, timing=snakemake.log.timing):  # noqa: F821 (snakemake is injected)
    plotting.run_rule(snakemake.rule, inputs=dict(snakemake.input.items()),  # noqa: F821
                      outputs=dict(snakemake.output.items()), config=snakemake.params.config)  # noqa: F821
