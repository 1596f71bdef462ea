# Snakemake 9 profile for a SLURM cluster, through snakemake-executor-plugin-slurm
# (pinned in environment.txt). From the repository root:
#
#   snakemake --profile workflow/profiles/slurm -n       # dry run
#   snakemake --profile workflow/profiles/slurm          # paper resolution
#
# Your cluster's account and partition: uncomment them under default-resources,
# or give them on the command line (see README.md in this directory):
#   --default-resources slurm_account=ACCOUNT slurm_partition=PARTITION
# Resources are set per rule here, never in the pipeline config.

executor: slurm
jobs: 100                 # SLURM jobs queued or running at once
latency-wait: 60          # seconds to wait for outputs to appear on a shared filesystem
printshellcmds: true      # show what runs
rerun-incomplete: true    # redo jobs killed half-way (e.g. by a time limit)
keep-going: true          # a failed job does not stop independent ones
# With a SLURM executor, --cores does not limit how many jobs run on the cluster:
# it is the core budget of one group job. 1: the jobs of a group run one after
# another in a single 1-CPU SLURM job (otherwise Snakemake sums the CPUs and
# memory of all jobs of a group that could run in parallel).
cores: 1
retries: 1                # resubmit a failed job once (node failure, preemption)

# Every job: runtime in minutes (sbatch -t), mem_mb per job (sbatch --mem),
# cpus_per_task (sbatch --cpus-per-task). The defaults are sized for the
# table and figure jobs, sized from the paper-resolution benchmarks
# (logs/benchmarks/, 2-core machine): tables <= 3 s and 364 MB, figures <= 5 s
# and 180 MB; the limits leave >10x headroom for slower nodes and cold shared
# filesystems.
default-resources:
  runtime: 2
  mem_mb: 1000
  cpus_per_task: 1
  # slurm_account: "ACCOUNT"      # sbatch -A
  # slurm_partition: "PARTITION"  # sbatch -p

# The simulate jobs (rules simulate_ring_<group>_<i>, each several runs in
# turn, about solver.steps_per_job fixed steps) carry their own time limit,
# pipeline.job_runtime_minutes: 10 ms per N = 256 step (~10x this machine)
# plus 5 minutes; they use < 200 MB. To override one: set-resources with its
# rule name under set-resources, e.g.
#   set-resources:
#     simulate_ring_loading_rate_0: {runtime: 60}

# Each SLURM job costs a queue wait plus ~5 s of start-up, and the tables and
# figures take seconds: every analysis and plot rule is in the group "post"
# (set in workflow/rules/analyse.smk and plot.smk), so they run in one SLURM
# job per connected piece of the DAG, and each simulation gets its own job. A
# group job's runtime limit is the sum of its members' runtimes (with cores: 1
# they run in series).
