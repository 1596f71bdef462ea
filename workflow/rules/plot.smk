# Plotting: tables -> figures, one rule per entry of ringbuckle.pipeline.FIGURE_RULES.
# Drawing reads only results/*.csv, so restyling a figure never reruns a
# simulation (or even needs the run files). Every rule calls
# ringbuckle.plotting.run_rule through workflow/scripts/plot_figure.py.

for _fig in pipeline.FIGURE_RULES:

    rule:
        name:
            _fig.rule
        input:
            **{key: LAYOUT.result(name) for key, name in _fig.inputs},
        output:
            **figure_pair(_fig.stem),
        group:
            "post"
        conda:
            ENV
        log:
            log=LAYOUT.log(_fig.rule),
            # the job writes its own timing (pipeline.logged): no Snakemake benchmark sampler
            timing=LAYOUT.benchmark(_fig.rule),
        priority: PRIORITY[_fig.rule]
        params:
            config=pipeline.config_sections(config, _fig.config),
        script:
            "../scripts/plot_figure.py"
