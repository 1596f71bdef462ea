# Shared definitions: the checked config, where files go, and the run plan.

from ringbuckle import pipeline

pipeline.check_finite(config)  # JSON Schema cannot reject .nan / .inf; name the key here
pipeline.config.check_root(config)  # root: / or ../../etc refused unless allow_outside_root: true

ENV = "../envs/ringbuckle.yaml"  # for --use-conda; see the file
LAYOUT = pipeline.Layout(config["root"])
GROUPS = pipeline.plan(config)
RUNS = pipeline.all_runs(GROUPS)
# the plan groups outside `all` (snakemake geometric), after the default groups: their jobs come last
OPT_IN = pipeline.opt_in_groups(config)
PLAN = {**GROUPS, **OPT_IN}
SPECS = {**RUNS, **pipeline.all_runs(OPT_IN)}
JOBS = pipeline.batches(PLAN, config["solver"]["steps_per_job"])
# the longest chain first: each job's priority is its estimated path to the end of the build
# (the default build's from its own groups, so an opt-in group never reorders it)
_DEFAULT_JOBS = {name: rids for name, rids in JOBS.items() if set(rids) <= set(RUNS)}
PRIORITY = {
    **pipeline.priorities(PLAN, JOBS, pipeline.TABLE_RULES + pipeline.OPT_IN_TABLE_RULES,
                          pipeline.FIGURE_RULES, pipeline.ANIMATION_RULES),
    **pipeline.priorities(GROUPS, _DEFAULT_JOBS, pipeline.TABLE_RULES, pipeline.FIGURE_RULES,
                          pipeline.ANIMATION_RULES),
}
# `--unlock` while a build runs, then a second build: refused while a run file is being written
# (its output lock is held by a live process); checked in the main snakemake process only
if workflow.is_main_process:
    pipeline.execute.refuse_live_writers(LAYOUT.run("x").rsplit("/", 1)[0])
# the solver options of `ringbuckle simulate` (stepping, rtol and dense_output are in each run's spec;
# how runs are packed into jobs changes no result)
SOLVER = {k: v for k, v in config["solver"].items()
          if k not in ("steps_per_job", "stepping", "rtol", "dense_output", "dense_dt_max")}


def specs_of(group):
    """(run id, spec) pairs of one group, for the analysis scripts."""
    return [[rid, spec] for rid, spec in PLAN[group]]


def figure_pair(stem):
    """The .pdf and .png of a figure (the png goes into the report)."""
    return {
        "pdf": LAYOUT.figure(stem, "pdf"),
        "png": report(
            LAYOUT.figure(stem, "png"),
            caption=f"../report/{stem}.rst",
            category="Figures",
        ),
    }


# The run files are targets too: Snakemake deletes every output of a failed simulate job, and
# without this a plain rerun would see the (newer) tables and say "Nothing to be done" with the
# runs gone; as targets, the job runs again and restores its finished runs from their kept copies.
ALL_TARGETS = (
    [LAYOUT.run(rid) for rid in RUNS]
    + [LAYOUT.figure(stem, ext) for stem in pipeline.FIGURES for ext in ("pdf", "png")]
    + [LAYOUT.result(name) for name in pipeline.TABLES]
    + [LAYOUT.result("claims.md"), LAYOUT.result("provenance.json")]
    + [LAYOUT.animation(a.stem) for a in pipeline.ANIMATION_RULES]
)


# Inputs, outputs and specs of the analysis rules generated from pipeline.TABLE_RULES.
def table_outputs(spec):
    out = {}
    for key, name in spec.outputs:
        path = LAYOUT.intermediate(name) if key in spec.intermediates else LAYOUT.result(name)
        if key in spec.captions:
            path = report(path, caption=f"../report/{name.rsplit('.', 1)[0]}.rst", category="Tables")
        out[key] = path
    return out


# A rule that reads run files takes as input the indexes of the simulate jobs that write them
# (Layout.job_index), not the run files: Snakemake stats every input of every ready job at each
# job it starts or ends, and ~940 run files made that a quarter of a core for a whole build. The
# run files themselves are passed as params.runs (tabulate.py hands them to the rule as
# inputs["runs"]); their ids come from the specs, which are params already.
JOB_OF = {rid: job for job, rids in JOBS.items() for rid in rids}


def table_runs(spec):
    """The run files a table rule reads, in plan order (its params.runs)."""
    if spec.specs_only or spec.reads_tables or not spec.groups:
        return []
    return [LAYOUT.run(rid) for rid, _ in table_specs(spec)]


def job_indexes(rids):
    """The indexes of the simulate jobs holding these runs, each once, in job order."""
    jobs = {JOB_OF[rid] for rid in rids}
    return [LAYOUT.job_index(job) for job in JOBS if job in jobs]


def table_inputs(spec):
    extra = {key: LAYOUT.intermediate(name) for key, name in spec.inputs}
    if spec.specs_only:
        return extra
    if spec.reads_tables:
        own = {name for _, name in spec.outputs}
        return {pipeline.table_key(n): LAYOUT.result(n) for n in pipeline.TABLES if n not in own}
    rids = [rid for rid, _ in table_specs(spec)] if spec.groups else []
    return {**({"jobs": job_indexes(rids)} if rids else {}), **extra}


def table_specs(spec):
    if spec.groups == ("*",):
        return [[rid, s] for rid, s in RUNS.items()]
    return [item for group in spec.groups for item in specs_of(group)]
