# Analysis: run files -> tidy tables in results/, one rule per entry of
# ringbuckle.pipeline.TABLE_RULES (the catalog says which plan groups a rule
# reads, what it writes and which config sections it uses). Every rule calls
# ringbuckle.analysis.rules.run_rule through workflow/scripts/tabulate.py.
# The config sections are params: changing one reruns exactly the rules that read it.


for _spec in pipeline.TABLE_RULES + pipeline.OPT_IN_TABLE_RULES:

    rule:
        name:
            _spec.rule
        input:
            **table_inputs(_spec),
        output:
            **table_outputs(_spec),
        group:
            "post"
        conda:
            ENV
        log:
            log=LAYOUT.log(_spec.rule),
            # the job writes its own timing (pipeline.logged): no Snakemake benchmark sampler
            timing=LAYOUT.benchmark(_spec.rule),
        priority: PRIORITY[_spec.rule]
        params:
            specs=table_specs(_spec),
            runs=table_runs(_spec),
            config=pipeline.config_sections(config, _spec.config),
        script:
            "../scripts/tabulate.py"


# every run's meta as tabulate_runs read it (digest checked), not the run files again
rule write_provenance:
    input:
        metas=LAYOUT.intermediate("run_metas.json"),
        tables=[LAYOUT.result(name) for name in pipeline.TABLES],
    output:
        provenance=LAYOUT.result("provenance.json"),
    group:
        "post"
    conda:
        ENV
    log:
        log=LAYOUT.log("write_provenance"),
        # the job writes its own timing (pipeline.logged): no Snakemake benchmark sampler
        timing=LAYOUT.benchmark("write_provenance"),
    priority: PRIORITY["write_provenance"]
    params:
        specs=[[rid, spec] for rid, spec in RUNS.items()],
        config=config,
    script:
        "../scripts/tabulate.py"


# RATTLE's lobe counts beside BDF2's (analysis.mode_schemes): outside `all` (60 more runs at paper
# resolution, ~30 s of solver time): `snakemake -j2 geometric`
rule geometric:
    input:
        [LAYOUT.result(name) for name in pipeline.OPT_IN_TABLES],
