"""tabulate_* and write_provenance: run files and tables -> tables (ringbuckle.pipeline.tabulate)."""

import sys

from ringbuckle import pipeline
from ringbuckle.pipeline import tabulate

with pipeline.logged(snakemake.log.log, timing=snakemake.log.timing) as log:  # noqa: F821 (snakemake is injected)
    # the run files come as params.runs: the rule's inputs are the simulate jobs' indexes
    try:
        inputs = tabulate.rule_inputs(dict(snakemake.input.items()), snakemake.params.get("runs"))  # noqa: F821
    except FileNotFoundError as exc:            # a run deleted by hand: one line, not a traceback
        print(f"analysis: {snakemake.rule}: {exc}", file=log)  # noqa: F821
        sys.exit(1)
    tabulate.run_rule(snakemake.rule, inputs=inputs,  # noqa: F821
                      outputs=dict(snakemake.output.items()),  # noqa: F821
                      specs=snakemake.params.specs, config=snakemake.params.config)  # noqa: F821
