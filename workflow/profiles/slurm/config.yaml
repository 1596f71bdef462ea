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
# cpus_per_task (sbatch --cpus-per-task).
default-resources:
  runtime: 10
  mem_mb: 1000
  cpus_per_task: 1
  # slurm_account: "ACCOUNT"      # sbatch -A
  # slurm_partition: "PARTITION"  # sbatch -p

# Per rule (tests/test_slurm_profile.py checks that every rule of the workflow
# is listed here and nothing else).
set-resources:
  # Sized from the paper-resolution benchmarks (logs/benchmarks/, 2-core
  # machine): simulate_ring <= 45 s and 100 MB per run; tables <= 3 s and
  # 364 MB; figures <= 5 s and 180 MB. The limits leave >10x headroom for
  # slower nodes and cold shared filesystems; raise them for finer sweeps.
  # one solver run each, single-threaded
  simulate_ring:
    runtime: 10
    mem_mb: 500
    cpus_per_task: 1
  # run files -> tables: read many run files, little compute (seconds)
  tabulate_runs:
    runtime: 2
    mem_mb: 1000
    cpus_per_task: 1
  tabulate_modes:
    runtime: 2
    mem_mb: 1000
    cpus_per_task: 1
  tabulate_zoology:
    runtime: 2
    mem_mb: 1000
    cpus_per_task: 1
  tabulate_experiment:
    runtime: 2
    mem_mb: 1000
    cpus_per_task: 1
  tabulate_growth:
    runtime: 2
    mem_mb: 1000
    cpus_per_task: 1
  tabulate_amplitude:
    runtime: 2
    mem_mb: 1000
    cpus_per_task: 1
  tabulate_area:
    runtime: 2
    mem_mb: 1000
    cpus_per_task: 1
  tabulate_lambda:
    runtime: 2
    mem_mb: 1000
    cpus_per_task: 1
  tabulate_shapes:
    runtime: 2
    mem_mb: 1000
    cpus_per_task: 1
  tabulate_length:
    runtime: 2
    mem_mb: 1000
    cpus_per_task: 1
  tabulate_amplitude_equation:
    runtime: 2
    mem_mb: 1000
    cpus_per_task: 1
  tabulate_claims:
    runtime: 2
    mem_mb: 1000
    cpus_per_task: 1
  write_provenance:
    runtime: 2
    mem_mb: 500
    cpus_per_task: 1
  # tables -> one figure (.pdf and .png), seconds
  plot_fig01:
    runtime: 2
    mem_mb: 500
    cpus_per_task: 1
  plot_fig02:
    runtime: 2
    mem_mb: 500
    cpus_per_task: 1
  plot_fig03:
    runtime: 2
    mem_mb: 500
    cpus_per_task: 1
  plot_fig04:
    runtime: 2
    mem_mb: 500
    cpus_per_task: 1
  plot_fig05:
    runtime: 2
    mem_mb: 500
    cpus_per_task: 1
  plot_fig06:
    runtime: 2
    mem_mb: 500
    cpus_per_task: 1
  plot_fig07:
    runtime: 2
    mem_mb: 500
    cpus_per_task: 1
  plot_fig08:
    runtime: 2
    mem_mb: 500
    cpus_per_task: 1
  plot_fig09:
    runtime: 2
    mem_mb: 500
    cpus_per_task: 1
  plot_fig10:
    runtime: 2
    mem_mb: 500
    cpus_per_task: 1

# Each SLURM job costs a queue wait plus ~5 s of start-up, and the tables and
# figures take seconds: run all of them in one SLURM job per connected piece of
# the DAG (group "post"), and give each simulation its own job.
# A group job's runtime limit is the sum of its members' runtimes (with cores: 1
# they run in series): 12 tables x 2 + 2 + 10 figures x 2 = 46 min at most
# (about 1 min of work at paper resolution).
groups:
  tabulate_runs: post
  tabulate_modes: post
  tabulate_zoology: post
  tabulate_experiment: post
  tabulate_growth: post
  tabulate_amplitude: post
  tabulate_area: post
  tabulate_lambda: post
  tabulate_shapes: post
  tabulate_length: post
  tabulate_amplitude_equation: post
  tabulate_claims: post
  write_provenance: post
  plot_fig01: post
  plot_fig02: post
  plot_fig03: post
  plot_fig04: post
  plot_fig05: post
  plot_fig06: post
  plot_fig07: post
  plot_fig08: post
  plot_fig09: post
  plot_fig10: post
