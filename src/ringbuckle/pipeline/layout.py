"""Where the pipeline writes, and what a build makes (figures and tables)."""

from __future__ import annotations

import os
from dataclasses import dataclass

@dataclass(frozen=True)
class Layout:
    """Where the pipeline writes, below one root (``.`` for paper, ``smoke`` for CI)."""

    root: str = "."

    def _p(self, *parts) -> str:
        return os.path.normpath(os.path.join(self.root, *parts))

    def run(self, rid: str) -> str:
        return self._p("runs", "simulate_ring", f"{rid}.npz")

    def job_index(self, job: str) -> str:
        """The index a simulate job writes once every run of it has a result (``runs/jobs/JOB.json``).

        The analysis rules take these as inputs instead of the run files: Snakemake's
        scheduler stats every input of every ready job at each job it starts or ends,
        and with the ~940 run files as inputs that was a quarter of a core for a whole
        build (`snakemake -j2`, the main process 112 s of CPU, 65 s of it in those stats).
        """
        return self._p("runs", "jobs", f"{job}.json")

    def result(self, name: str) -> str:
        return self._p("results", name)

    def intermediate(self, name: str) -> str:
        """A file one rule writes for another (not a result: ``runs/analysis/NAME``)."""
        return self._p("runs", "analysis", name)

    def animation(self, stem: str) -> str:
        return self._p("figures", f"{stem}.gif")

    def figure(self, stem: str, ext: str) -> str:
        return self._p("figures", f"{stem}.{ext}")

    def log(self, rule: str, name: str | None = None) -> str:
        return self._p("logs", rule, f"{name}.log") if name else self._p("logs", f"{rule}.log")

    def benchmark(self, rule: str, name: str | None = None) -> str:
        """A job's timing (wall, CPU, peak memory), summarised per rule in the README: written by the
        job itself for the script rules (:func:`ringbuckle.pipeline.logs.write_timing`), by
        Snakemake's ``benchmark:`` for the shell rules."""
        return (self._p("logs", "benchmarks", rule, f"{name}.tsv") if name
                else self._p("logs", "benchmarks", f"{rule}.tsv"))


@dataclass(frozen=True)
class TableRule:
    """An analysis rule: run files (of plan groups) or tables -> tables.

    ``config`` names the config sections the builder reads; the workflow passes
    exactly these (as ``params``), so changing one of them reruns the rule and
    reading any other is an error.
    """

    rule: str
    outputs: tuple                # ((output key, file name), ...)
    groups: tuple = ()            # plan groups whose run files it reads ("*": every run)
    config: tuple = ()            # config sections it reads
    captions: tuple = ()          # output keys shown in the report, caption workflow/report/<stem>.rst
    reads_tables: bool = False    # reads every other table instead of run files (claims)
    specs_only: bool = False      # gets the specs of its groups but reads no run file (a prediction)
    intermediates: tuple = ()     # output keys that are intermediate files (Layout.intermediate), not results
    inputs: tuple = ()            # ((input key, intermediate file name), ...) written by another rule


@dataclass(frozen=True)
class FigureRule:
    """A plot rule: tables -> one figure (.pdf and .png)."""

    rule: str
    stem: str
    inputs: tuple = ()            # ((input key, table file name), ...)
    config: tuple = ()            # config sections it reads


_CLAIM_SECTIONS = ("seeded", "resolution", "mode_selection", "length", "experiment", "growth",
                   "loading_rate", "long_time", "mode_statistics", "coarsening")

TABLE_RULES = (
    # runs.csv, and every run's digest-checked meta for write_provenance (pipeline.tabulate)
    TableRule("tabulate_runs", (("runs", "runs.csv"), ("metas", "run_metas.json")), groups=("*",),
              captions=("runs",), intermediates=("metas",)),
    TableRule("tabulate_modes", (("mode_selection", "mode_selection.csv"),), groups=("mode_selection",),
              config=("mode_selection",), captions=("mode_selection",)),
    TableRule("tabulate_zoology", (("shapes_zoology", "shapes_zoology.csv"),), groups=("zoology",),
              config=("zoology", "mode_selection")),
    TableRule("tabulate_experiment", (("experiment", "experiment.csv"), ("shapes_experiment", "shapes_experiment.csv")),
              groups=("experiment",), config=("experiment", "mode_selection")),
    TableRule("tabulate_growth", (("growth_rates", "growth_rates.csv"),), groups=("growth",),
              config=("growth",), captions=("growth_rates",)),
    TableRule("tabulate_amplitude", (("amplitude", "amplitude.csv"),), groups=("seeded",), config=("seeded",)),
    TableRule("tabulate_area", (("area", "area.csv"),), groups=("seeded", "area_check"), config=("seeded",)),
    TableRule("tabulate_lambda", (("lam", "lambda.csv"),), groups=("seeded",), config=("seeded",)),
    TableRule("tabulate_shapes", (("shapes_wna", "shapes_wna.csv"),), groups=("seeded",), config=("seeded",)),
    TableRule("tabulate_length", (("length_error", "length_error.csv"),), groups=("length",), config=("length",)),
    TableRule("tabulate_amplitude_equation", (("amplitude_equation", "amplitude_equation.csv"),),
              config=("amplitude_equation",)),
    # verification.csv: the solver against its references, made by the pipeline so that a forced
    # rebuild refreshes it (builder: ringbuckle.analysis.verification; the claims read it); its runs
    # are planned (group verification) and simulated beside the others
    TableRule("verify_solver", (("verification", "verification.csv"),), groups=("verification",)),
    # -- loading rate (analysis.loading_rate) --
    TableRule("tabulate_loading_rate", (("loading_rate", "loading_rate.csv"),), groups=("loading_rate",),
              config=("mode_selection",), captions=("loading_rate",)),
    TableRule("tabulate_loading_prediction", (("loading_rate_prediction", "loading_rate_prediction.csv"),),
              config=("loading_rate", "noise", "mode_selection")),
    # -- the long-time study, both time schemes (analysis.long_time) --
    TableRule("tabulate_long_time", (("long_time", "long_time.csv"), ("long_time_series", "long_time_series.csv")),
              groups=("long_time", "long_time_seed"), config=("long_time",), captions=("long_time",)),
    # --
    # -- mode selection as statistics, and the coarsening --
    # the linear prediction of every seed needs only the run specs: it runs beside the simulations
    TableRule("tabulate_mode_prediction", (("prediction", "mode_prediction.json"),), groups=("mode_statistics",),
              config=("mode_statistics", "mode_selection", "resolution", "noise"), specs_only=True,
              intermediates=("prediction",)),
    TableRule("tabulate_mode_statistics", (("mode_statistics", "mode_statistics.csv"),
                                           ("mode_statistics_summary", "mode_statistics_summary.csv"),
                                           ("mode_statistics_distribution", "mode_statistics_distribution.csv"),
                                           ("mode_statistics_sensitivity", "mode_statistics_sensitivity.csv")),
              groups=("mode_statistics",), config=("mode_statistics", "mode_selection", "resolution", "noise"),
              captions=("mode_statistics_summary",), inputs=(("prediction", "mode_prediction.json"),)),
    TableRule("tabulate_coarsening", (("coarsening", "coarsening.csv"), ("coarsening_events", "coarsening_events.csv"),
                                      ("coarsening_counts", "coarsening_counts.csv"),
                                      ("coarsening_crests", "coarsening_crests.csv"),
                                      ("coarsening_shapes", "coarsening_shapes.csv")),
              groups=("coarsening",), config=("coarsening", "mode_selection"), captions=("coarsening",)),
    TableRule("tabulate_claims", (("claims", "claims.csv"), ("claims_md", "claims.md")), config=_CLAIM_SECTIONS,
              captions=("claims",), reads_tables=True),
)

#: table rules outside ``all``, each built by its target (``snakemake geometric``); their runs are
#: the plan groups of :func:`~ringbuckle.pipeline.plan.opt_in_groups`
OPT_IN_TABLE_RULES = (
    # -- RATTLE's lobe counts beside BDF2's, seed by seed (analysis.mode_schemes) --
    TableRule("tabulate_schemes", (("mode_schemes", "mode_schemes.csv"),
                                   ("mode_schemes_summary", "mode_schemes_summary.csv")),
              groups=("geometric",), config=("mode_selection",)),
)

FIGURE_RULES = (
    FigureRule("plot_fig01", "fig01_schematic"),
    FigureRule("plot_fig02", "fig02_experiment", (("experiment", "experiment.csv"), ("shapes", "shapes_experiment.csv"),
                                                  ("distribution", "mode_statistics_distribution.csv"))),
    FigureRule("plot_fig03", "fig03_zoology", (("shapes", "shapes_zoology.csv"),)),
    FigureRule("plot_fig04", "fig04_mode_selection", (("modes", "mode_selection.csv"),)),
    FigureRule("plot_fig05", "fig05_amplitude_equation", (("amplitude_equation", "amplitude_equation.csv"),)),
    FigureRule("plot_fig06", "fig06_wna_shapes", (("shapes", "shapes_wna.csv"),)),
    FigureRule("plot_fig07", "fig07_amplitude", (("amplitude", "amplitude.csv"),), config=("seeded",)),
    FigureRule("plot_fig08", "fig08_area", (("area", "area.csv"),), config=("seeded", "resolution")),
    FigureRule("plot_fig09", "fig09_lambda", (("lam", "lambda.csv"),)),
    FigureRule("plot_fig10", "fig10_length_constraint", (("length_error", "length_error.csv"),),
               config=("length", "resolution")),
    # -- loading rate (plotting.loading_rate) --
    FigureRule("plot_fig14", "fig14_loading_rate", (("runs", "loading_rate.csv"),
                                                    ("prediction", "loading_rate_prediction.csv"))),
    # -- the long-time study, both time schemes (analysis.long_time) --
    FigureRule("plot_fig11", "fig11_long_time", (("long_time", "long_time.csv"),
                                                 ("series", "long_time_series.csv")), config=("long_time",)),
    # -- mode selection as statistics, and the coarsening --
    FigureRule("plot_fig12", "fig12_mode_statistics", (("summary", "mode_statistics_summary.csv"),
                                                       ("distribution", "mode_statistics_distribution.csv")),
               config=("resolution",)),
    FigureRule("plot_fig15", "fig15_sensitivity", (("sensitivity", "mode_statistics_sensitivity.csv"),),
               config=("resolution", "noise", "mode_selection")),
    FigureRule("plot_fig13", "fig13_coarsening", (("coarsening", "coarsening.csv"), ("events", "coarsening_events.csv"),
                                                  ("counts", "coarsening_counts.csv"), ("crests", "coarsening_crests.csv"),
                                                  ("shapes", "coarsening_shapes.csv")), config=("coarsening",)),
)

@dataclass(frozen=True)
class AnimationRule:
    """An animation rule: one run file of a plan group -> a GIF (``ringbuckle animate``)."""

    rule: str
    stem: str
    group: str                    # plan group of the run
    pick: str = "first"           # which run of the group: "first" or "max_pressure"
    options: tuple = ()           # extra ``ringbuckle animate`` arguments


ANIMATION_RULES = (
    # the Fig. 2 counterpart: the paper's soap-film ring in mm and ms
    AnimationRule("animate_experiment", "anim_experiment", "experiment",
                  options=("--units", "physical", "--fps", "12", "--skip-static")),
    # the highest-pressure panel of Fig. 3 (P = 256 at paper resolution), coloured by curvature
    AnimationRule("animate_zoology", "anim_zoology", "zoology", pick="max_pressure",
                  options=("--color", "curvature", "--fps", "20")),
)


def animation_run(groups: dict, spec: AnimationRule) -> str:
    """The run id an animation rule draws."""
    items = groups[spec.group]
    if spec.pick == "max_pressure":
        return max(items, key=lambda item: item[1]["pressure"])[0]
    return items[0][0]


#: the figures and tables (csv) a build makes, derived from the rules
FIGURES = tuple(f.stem for f in FIGURE_RULES)
TABLES = tuple(name for r in TABLE_RULES for key, name in r.outputs
               if name.endswith(".csv") and key not in r.intermediates)
OPT_IN_TABLES = tuple(name for r in OPT_IN_TABLE_RULES for _, name in r.outputs)


def config_sections(config: dict, sections) -> dict:
    """The named sections of a config (what a rule declares it reads)."""
    return {k: config[k] for k in sections}


def table_key(name: str) -> str:
    """Python-safe key of a table file name (``lambda.csv`` -> ``lam``)."""
    stem = name.rsplit(".", 1)[0]
    return "lam" if stem == "lambda" else stem
