# Local execution profile (Snakemake 9 workflow profile).
#   snakemake --workflow-profile workflow/profiles/default
# Plain `snakemake -j2` gives the same results; this adds the conveniences.
cores: 2                  # this machine has 2 cores; each simulate_ring job uses one
keep-going: true          # a failed job does not stop independent ones
rerun-incomplete: true    # redo jobs that were killed half-way (their partial runs resume)
printshellcmds: true      # show what runs
show-failed-logs: true    # print the log of a failed job
latency-wait: 5           # seconds to wait for output files on slow filesystems
