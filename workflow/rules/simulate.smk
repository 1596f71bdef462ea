# Simulation: one `ringbuckle simulate` per run of the plan.


rule simulate_ring:
    output:
        run=LAYOUT.run("{run}"),
    conda:
        ENV
    log:
        LAYOUT.log("simulate_ring", "{run}"),
    benchmark:
        LAYOUT.benchmark("simulate_ring", "{run}"),
    params:
        spec=lambda wildcards: RUNS[wildcards.run],
        solver=config["solver"],
    wildcard_constraints:
        run=r"[A-Za-z0-9_.\-]+",
    threads: 1
    script:
        "../scripts/simulate_ring.py"
