"""simulate_ring_*: the runs of one job, in turn (see ringbuckle.pipeline.simulate_batch)."""

import os
import sys

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core per job; -j sets the parallelism
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from ringbuckle import pipeline  # noqa: E402

with pipeline.logged(snakemake.log.log, timing=snakemake.log.timing) as log:  # noqa: F821 (snakemake is injected)
    status = pipeline.simulate_batch(snakemake.params.specs, snakemake.output.runs,  # noqa: F821
                                     snakemake.params.solver, log=log,  # noqa: F821
                                     index=snakemake.output.index)  # noqa: F821
sys.exit(status)
