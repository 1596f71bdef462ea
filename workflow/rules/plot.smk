# Plotting: tables -> figures. Drawing reads only results/*.csv, so restyling a
# figure never reruns a simulation (or even needs the run files).
# Every rule calls ringbuckle.plotting.<its name> through workflow/scripts/plot_figure.py.


rule plot_fig01:
    output:
        **figure_pair("fig01_schematic"),
    conda:
        ENV
    log:
        LAYOUT.log("plot_fig01"),
    benchmark:
        LAYOUT.benchmark("plot_fig01"),
    script:
        "../scripts/plot_figure.py"


rule plot_fig02:
    input:
        experiment=LAYOUT.result("experiment.csv"),
        shapes=LAYOUT.result("shapes_experiment.csv"),
    output:
        **figure_pair("fig02_experiment"),
    conda:
        ENV
    log:
        LAYOUT.log("plot_fig02"),
    benchmark:
        LAYOUT.benchmark("plot_fig02"),
    script:
        "../scripts/plot_figure.py"


rule plot_fig03:
    input:
        shapes=LAYOUT.result("shapes_zoology.csv"),
    output:
        **figure_pair("fig03_zoology"),
    conda:
        ENV
    log:
        LAYOUT.log("plot_fig03"),
    benchmark:
        LAYOUT.benchmark("plot_fig03"),
    script:
        "../scripts/plot_figure.py"


rule plot_fig04:
    input:
        modes=LAYOUT.result("mode_selection.csv"),
    output:
        **figure_pair("fig04_mode_selection"),
    conda:
        ENV
    log:
        LAYOUT.log("plot_fig04"),
    benchmark:
        LAYOUT.benchmark("plot_fig04"),
    script:
        "../scripts/plot_figure.py"


rule plot_fig05:
    input:
        amplitude_equation=LAYOUT.result("amplitude_equation.csv"),
    output:
        **figure_pair("fig05_amplitude_equation"),
    conda:
        ENV
    log:
        LAYOUT.log("plot_fig05"),
    benchmark:
        LAYOUT.benchmark("plot_fig05"),
    script:
        "../scripts/plot_figure.py"


rule plot_fig06:
    input:
        shapes=LAYOUT.result("shapes_wna.csv"),
    output:
        **figure_pair("fig06_wna_shapes"),
    conda:
        ENV
    log:
        LAYOUT.log("plot_fig06"),
    benchmark:
        LAYOUT.benchmark("plot_fig06"),
    script:
        "../scripts/plot_figure.py"


rule plot_fig07:
    input:
        amplitude=LAYOUT.result("amplitude.csv"),
    output:
        **figure_pair("fig07_amplitude"),
    conda:
        ENV
    log:
        LAYOUT.log("plot_fig07"),
    benchmark:
        LAYOUT.benchmark("plot_fig07"),
    script:
        "../scripts/plot_figure.py"


rule plot_fig08:
    input:
        area=LAYOUT.result("area.csv"),
    output:
        **figure_pair("fig08_area"),
    conda:
        ENV
    log:
        LAYOUT.log("plot_fig08"),
    benchmark:
        LAYOUT.benchmark("plot_fig08"),
    script:
        "../scripts/plot_figure.py"


rule plot_fig09:
    input:
        lam=LAYOUT.result("lambda.csv"),
    output:
        **figure_pair("fig09_lambda"),
    conda:
        ENV
    log:
        LAYOUT.log("plot_fig09"),
    benchmark:
        LAYOUT.benchmark("plot_fig09"),
    script:
        "../scripts/plot_figure.py"


rule plot_fig10:
    input:
        length_error=LAYOUT.result("length_error.csv"),
    output:
        **figure_pair("fig10_length_constraint"),
    conda:
        ENV
    log:
        LAYOUT.log("plot_fig10"),
    benchmark:
        LAYOUT.benchmark("plot_fig10"),
    script:
        "../scripts/plot_figure.py"
