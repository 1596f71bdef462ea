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

import importlib
import sys
import types

#: where each re-exported name lives; imported on first use (PEP 562), so that a workflow
#: script that only needs :func:`logged` does not pay for the solver's modules (``execute``
#: imports the run parameters, and with them numba's kernels and scipy: 0.7 s per job)
_WHERE = {
    "check_finite": "config", "parse_config_strings": "config",
    "kept_path": "execute", "partial_path": "execute", "simulate": "execute", "simulate_batch": "execute",
    "write_job_index": "jobs",
    "logged": "logs", "timing": "logs",
    "ANIMATION_RULES": "layout", "FIGURE_RULES": "layout", "FIGURES": "layout", "TABLE_RULES": "layout",
    "TABLES": "layout", "Layout": "layout", "animation_run": "layout", "config_sections": "layout",
    "table_key": "layout", "OPT_IN_TABLE_RULES": "layout", "OPT_IN_TABLES": "layout",
    "opt_in_groups": "plan",
    "SPEC_KEYS": "plan", "all_runs": "plan", "batches": "plan", "check_config": "plan",
    "experiment_pressure": "plan", "job_runtime_minutes": "plan", "mode_spec": "plan", "noise_spec": "plan",
    "plan": "plan", "run_id": "plan", "simulate_argv": "plan", "priorities": "jobs",
}
_MODULES = ("config", "execute", "jobs", "layout", "logs", "plan", "specs", "tabulate")

__all__ = sorted(_WHERE)


def __getattr__(name):
    if name in _WHERE:
        value = getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
        globals()[name] = value
        return value
    if name in _MODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class _Package(types.ModuleType):
    """This package; importing its submodule ``plan`` binds the function of that name here, not
    the module (as the eager ``from .plan import plan`` did; the module: ``importlib.import_module``)."""

    def __setattr__(self, name, value):
        if name == "plan" and isinstance(value, types.ModuleType):
            value = value.plan
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


def __dir__():
    return sorted(set(globals()) | set(_WHERE) | set(_MODULES))
