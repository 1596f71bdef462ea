# Local execution profile (Snakemake 9 workflow profile).
#   snakemake --workflow-profile workflow/profiles/default
# Plain `snakemake -j2` gives the same results; this adds the conveniences.
cores: all                # every core of the machine it runs on (a profile must not assume one machine; -j N overrides)
keep-going: true          # a failed job does not stop independent ones
rerun-incomplete: true    # redo jobs that were killed half-way (their partial runs resume)
printshellcmds: true      # show what runs
show-failed-logs: true    # print the log of a failed job
latency-wait: 5           # seconds to wait for output files on slow filesystems
