# Snakemake 9 profile for a SLURM cluster, through snakemake-executor-plugin-slurm
# (pinned in environment.txt). Use from the repository root:
#
#   snakemake --profile workflow/profiles/slurm                 # paper resolution
#   snakemake --profile workflow/profiles/slurm -n              # dry run
#
# Cluster-specific settings (account, partition) are commented out below: set
# them here or on the command line, e.g.
#   --default-resources slurm_account=myacct slurm_partition=short
# See README.md in this directory.

executor: slurm
# at most this many SLURM jobs queued or running at once
jobs: 50
# the cluster's shared filesystem may show a job's outputs late
latency-wait: 60
printshellcmds: true
rerun-incomplete: true
# a job killed by a node failure is resubmitted once
retries: 1

# Resources of every rule not listed under set-resources.
# runtime in minutes, mem_mb per job, cpus_per_task -> sbatch --cpus-per-task.
default-resources:
  runtime: 20
  mem_mb: 1000
  cpus_per_task: 1
  # slurm_account: "myaccount"
  # slurm_partition: "mypartition"

# Per-rule resources (these belong here, not in the pipeline config).
set-resources:
  simulate:
    runtime: 10
    mem_mb: 500
