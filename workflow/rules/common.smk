# Shared definitions: the checked config, where files go, and the run plan.

from ringbuckle import pipeline

pipeline.check_finite(config)  # JSON Schema cannot reject .nan / .inf; name the key here

ENV = "../envs/ringbuckle.yaml"  # for --use-conda; see the file
LAYOUT = pipeline.Layout(config["root"])
GROUPS = pipeline.plan(config)
RUNS = pipeline.all_runs(GROUPS)


def runs_of(group):
    """Run files of one group of the plan, in plan order."""
    return [LAYOUT.run(rid) for rid, _ in GROUPS[group]]


def specs_of(group):
    """(run id, spec) pairs of one group, for the analysis scripts."""
    return [[rid, spec] for rid, spec in GROUPS[group]]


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


ALL_TARGETS = (
    [LAYOUT.figure(stem, ext) for stem in pipeline.FIGURES for ext in ("pdf", "png")]
    + [LAYOUT.result(name) for name in pipeline.TABLES]
    + [LAYOUT.result("claims.md"), LAYOUT.result("provenance.json")]
)
