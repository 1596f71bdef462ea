# Verification and speed: `snakemake verify` refreshes both tables with the commit that made them.
# verification.csv is a table of the catalog (rule verify_solver, in analyse.smk) and an input of
# the claims, so `all` builds it too; the speed table is timing, not a result: outside `all`.


rule benchmark_solver:
    output:
        solver=LAYOUT.result("benchmarks/solver.csv"),
    conda:
        ENV
    log:
        LAYOUT.log("benchmark_solver"),
    params:
        # the smoke build times N <= 1024 only (benchmarks/solver.py --quick)
        quick="--quick" if config["root"] != "." else "",
    shell:
        "python benchmarks/solver.py {params.quick} --out {output.solver} > {log} 2>&1"


rule verify:
    input:
        LAYOUT.result("verification.csv"),
        LAYOUT.result("benchmarks/solver.csv"),
