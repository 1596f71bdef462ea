# Analysis: run files -> tidy tables in results/, one rule per entry of
# ringbuckle.pipeline.TABLE_RULES (the catalog says which plan groups a rule
# reads, what it writes and which config sections it uses). Every rule calls
# ringbuckle.analysis.rules.run_rule through workflow/scripts/tabulate.py.
# The config sections are params: changing one reruns exactly the rules that read it.


def _table_outputs(spec):
    out = {}
    for key, name in spec.outputs:
        path = LAYOUT.result(name)
        if key in spec.captions:
            path = report(path, caption=f"../report/{name.rsplit('.', 1)[0]}.rst", category="Tables")
        out[key] = path
    return out


def _table_inputs(spec):
    if spec.reads_tables:
        own = {name for _, name in spec.outputs}
        return {pipeline.table_key(n): LAYOUT.result(n) for n in pipeline.TABLES if n not in own}
    if spec.groups == ("*",):
        return {"runs": [LAYOUT.run(rid) for rid in RUNS]}
    return {"runs": [path for group in spec.groups for path in runs_of(group)]} if spec.groups else {}


def _table_specs(spec):
    if spec.groups == ("*",):
        return [[rid, s] for rid, s in RUNS.items()]
    return [item for group in spec.groups for item in specs_of(group)]


for _spec in pipeline.TABLE_RULES:

    rule:
        name:
            _spec.rule
        input:
            **_table_inputs(_spec),
        output:
            **_table_outputs(_spec),
        conda:
            ENV
        log:
            LAYOUT.log(_spec.rule),
        benchmark:
            LAYOUT.benchmark(_spec.rule),
        params:
            specs=_table_specs(_spec),
            config=pipeline.config_sections(config, _spec.config),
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
        config=config,
    script:
        "../scripts/tabulate.py"
