# Default workflow profile, found by Snakemake 9 by itself: with no --workflow-profile,
# `snakemake` searches profiles/default/ beside the Snakefile (and in the current
# directory); `--workflow-profile none` turns it off. workflow/profiles/default is not
# searched (the Snakefile is at the top level), so the defaults a user needs live here.
cores: all                # every core of the machine (each simulate_ring job uses one); -j N overrides
keep-going: true          # a failed job does not stop independent ones
rerun-incomplete: true    # after a kill, redo the jobs left incomplete (their partial runs resume)
show-failed-logs: true    # print the log of a failed job
latency-wait: 5           # seconds to wait for output files on slow filesystems
# Not `nolock: true`: the lock stops a second snakemake in this directory from deleting the
# outputs the first is writing (rerun-incomplete would). After `kill -9` of snakemake, run
# `snakemake --unlock` once, then the same command again (README, "Behaviour a user can rely on").
# Greedy job selection, not the default ILP: on 2 cores the ILP scheduler's solves (one per
# finished job, over ~50 ready jobs with priorities) take CPU from the jobs. Smoke build,
# interleaved on this 2-core machine: greedy 74.8 s and 78.5 s, ilp 84.8 s and 100.3 s (the
# snakemake process's own CPU about 25 s against 40-50 s). Greedy takes the ready job of highest
# priority (pipeline.priorities: the longest chain first), which is all this build needs.
scheduler: greedy
