# Analysis: run files -> tidy tables in results/ (one rule per table family).
# Every rule calls ringbuckle.analysis.<its name> through workflow/scripts/tabulate.py.


rule tabulate_runs:
    input:
        runs=[LAYOUT.run(rid) for rid in RUNS],
    output:
        runs=report(LAYOUT.result("runs.csv"), caption="../report/runs.rst", category="Tables"),
    conda:
        ENV
    log:
        LAYOUT.log("tabulate_runs"),
    benchmark:
        LAYOUT.benchmark("tabulate_runs"),
    params:
        specs=[[rid, spec] for rid, spec in RUNS.items()],
    script:
        "../scripts/tabulate.py"


rule tabulate_modes:
    input:
        runs=runs_of("mode_selection"),
    output:
        mode_selection=report(LAYOUT.result("mode_selection.csv"), caption="../report/mode_selection.rst", category="Tables"),
    conda:
        ENV
    log:
        LAYOUT.log("tabulate_modes"),
    benchmark:
        LAYOUT.benchmark("tabulate_modes"),
    params:
        specs=specs_of("mode_selection"),
    script:
        "../scripts/tabulate.py"


rule tabulate_zoology:
    input:
        runs=runs_of("zoology"),
    output:
        shapes_zoology=LAYOUT.result("shapes_zoology.csv"),
    conda:
        ENV
    log:
        LAYOUT.log("tabulate_zoology"),
    benchmark:
        LAYOUT.benchmark("tabulate_zoology"),
    params:
        specs=specs_of("zoology"),
    script:
        "../scripts/tabulate.py"


rule tabulate_experiment:
    input:
        runs=runs_of("experiment"),
    output:
        experiment=LAYOUT.result("experiment.csv"),
        shapes_experiment=LAYOUT.result("shapes_experiment.csv"),
    conda:
        ENV
    log:
        LAYOUT.log("tabulate_experiment"),
    benchmark:
        LAYOUT.benchmark("tabulate_experiment"),
    params:
        specs=specs_of("experiment"),
    script:
        "../scripts/tabulate.py"


rule tabulate_growth:
    input:
        runs=runs_of("growth"),
    output:
        growth_rates=report(LAYOUT.result("growth_rates.csv"), caption="../report/growth_rates.rst", category="Tables"),
    conda:
        ENV
    log:
        LAYOUT.log("tabulate_growth"),
    benchmark:
        LAYOUT.benchmark("tabulate_growth"),
    params:
        specs=specs_of("growth"),
    script:
        "../scripts/tabulate.py"


rule tabulate_amplitude:
    input:
        runs=runs_of("seeded"),
    output:
        amplitude=LAYOUT.result("amplitude.csv"),
    conda:
        ENV
    log:
        LAYOUT.log("tabulate_amplitude"),
    benchmark:
        LAYOUT.benchmark("tabulate_amplitude"),
    params:
        specs=specs_of("seeded"),
    script:
        "../scripts/tabulate.py"


rule tabulate_area:
    input:
        runs=runs_of("seeded") + runs_of("area_check"),
    output:
        area=LAYOUT.result("area.csv"),
    conda:
        ENV
    log:
        LAYOUT.log("tabulate_area"),
    benchmark:
        LAYOUT.benchmark("tabulate_area"),
    params:
        specs=specs_of("seeded") + specs_of("area_check"),
    script:
        "../scripts/tabulate.py"


rule tabulate_lambda:
    input:
        runs=runs_of("seeded"),
    output:
        lam=LAYOUT.result("lambda.csv"),
    conda:
        ENV
    log:
        LAYOUT.log("tabulate_lambda"),
    benchmark:
        LAYOUT.benchmark("tabulate_lambda"),
    params:
        specs=specs_of("seeded"),
    script:
        "../scripts/tabulate.py"


rule tabulate_shapes:
    input:
        runs=runs_of("seeded"),
    output:
        shapes_wna=LAYOUT.result("shapes_wna.csv"),
    conda:
        ENV
    log:
        LAYOUT.log("tabulate_shapes"),
    benchmark:
        LAYOUT.benchmark("tabulate_shapes"),
    params:
        specs=specs_of("seeded"),
    script:
        "../scripts/tabulate.py"


rule tabulate_length:
    input:
        runs=runs_of("length"),
    output:
        length_error=LAYOUT.result("length_error.csv"),
    conda:
        ENV
    log:
        LAYOUT.log("tabulate_length"),
    benchmark:
        LAYOUT.benchmark("tabulate_length"),
    params:
        specs=specs_of("length"),
    script:
        "../scripts/tabulate.py"


rule tabulate_amplitude_equation:
    output:
        amplitude_equation=LAYOUT.result("amplitude_equation.csv"),
    conda:
        ENV
    log:
        LAYOUT.log("tabulate_amplitude_equation"),
    benchmark:
        LAYOUT.benchmark("tabulate_amplitude_equation"),
    params:
        specs=[],
    script:
        "../scripts/tabulate.py"


rule tabulate_claims:
    input:
        **{pipeline.table_key(name): LAYOUT.result(name) for name in pipeline.TABLES if name != "claims.csv"},
    output:
        claims=report(LAYOUT.result("claims.csv"), caption="../report/claims.rst", category="Tables"),
        claims_md=LAYOUT.result("claims.md"),
    conda:
        ENV
    log:
        LAYOUT.log("tabulate_claims"),
    benchmark:
        LAYOUT.benchmark("tabulate_claims"),
    params:
        specs=[],
    script:
        "../scripts/tabulate.py"


rule write_provenance:
    input:
        runs=[LAYOUT.run(rid) for rid in RUNS],
        tables=[LAYOUT.result(name) for name in pipeline.TABLES],
    output:
        provenance=LAYOUT.result("provenance.json"),
    conda:
        ENV
    log:
        LAYOUT.log("write_provenance"),
    benchmark:
        LAYOUT.benchmark("write_provenance"),
    params:
        specs=[[rid, spec] for rid, spec in RUNS.items()],
    script:
        "../scripts/tabulate.py"
