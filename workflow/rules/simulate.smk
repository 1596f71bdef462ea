# Simulation: the runs of the plan, packed into jobs (ringbuckle.pipeline.batches:
# about solver.steps_per_job fixed steps each, one job per run if 0); a job runs
# its runs one after another in one process (ringbuckle.pipeline.simulate_batch), then
# writes its index (runs/jobs/JOB.json), which the analysis rules take as input.


for _job, _rids in JOBS.items():

    rule:
        name:
            f"simulate_ring_{_job}"
        output:
            runs=[LAYOUT.run(rid) for rid in _rids],
            # written last, once every run has a result: the analysis rules' input (Layout.job_index)
            index=LAYOUT.job_index(_job),
        conda:
            ENV
        log:
            log=LAYOUT.log("simulate_ring", _job),
            # the job writes its own timing (pipeline.logged): no Snakemake benchmark sampler
            timing=LAYOUT.benchmark("simulate_ring", _job),
        params:
            specs=[SPECS[rid] for rid in _rids],
            solver=SOLVER,
        priority: PRIORITY[f"simulate_ring_{_job}"]
        threads: 1
        resources:
            runtime=pipeline.job_runtime_minutes([SPECS[rid] for rid in _rids]),
        script:
            "../scripts/simulate_ring.py"
