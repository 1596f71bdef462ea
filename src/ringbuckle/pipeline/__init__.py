"""The pipeline's side of the package: config -> runs, file layout, running a job.

* :mod:`~ringbuckle.pipeline.plan`: which runs a config implies and their ids;
* :mod:`~ringbuckle.pipeline.layout`: where files go, the figures and tables of a build;
* :mod:`~ringbuckle.pipeline.config`: checks beyond the JSON schema;
* :mod:`~ringbuckle.pipeline.jobs`: the runs of a plan packed into simulate jobs;
* :mod:`~ringbuckle.pipeline.execute`: one simulate job (its runs in turn, resume, status policy);
* :mod:`~ringbuckle.pipeline.tabulate`: the analysis rules as the workflow runs them;
* :mod:`~ringbuckle.pipeline.logs`: the log of a workflow script, the per-rule timing of a build.

The names the Snakefile and the workflow scripts use are re-exported here.
"""

from .config import check_finite, parse_config_strings
from .execute import kept_path, partial_path, simulate, simulate_batch
from .logs import logged, timing
from .layout import (ANIMATION_RULES, FIGURE_RULES, FIGURES, TABLE_RULES, TABLES, Layout, animation_run,
                     config_sections, table_key)
from .plan import (SPEC_KEYS, all_runs, batches, check_config, experiment_pressure, job_runtime_minutes, mode_spec,
                   noise_spec, plan, run_id, simulate_argv)

__all__ = ["ANIMATION_RULES", "FIGURES", "FIGURE_RULES", "SPEC_KEYS", "TABLES", "TABLE_RULES", "Layout", "all_runs",
           "animation_run", "batches", "check_config", "check_finite", "config_sections", "experiment_pressure",
           "parse_config_strings",
           "job_runtime_minutes", "kept_path", "logged", "mode_spec", "noise_spec", "partial_path", "plan", "run_id", "simulate",
           "simulate_argv", "simulate_batch", "table_key", "timing"]
