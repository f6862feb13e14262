# Global profile for running the isph pipeline on Slurm:
#
#   snakemake --profile workflow/profiles/slurm [target ...]
#
# Needs snakemake >= 9 and snakemake-executor-plugin-slurm (tested with plugin
# 2.8.0 / jobstep plugin 0.6.1 against Debian bookworm's slurm-wlm 22.05, see
# .ci/slurm-up.sh and tests/test_slurm.py). workflow/profiles/default is
# applied on top of this (cores, rerun-incomplete, printshellcmds, keep-going),
# so those keys are not repeated here.
executor: slurm
jobs: 50                 # max. jobs queued/running in Slurm at once
latency-wait: 60         # shared FS may show job outputs late on the submit host
local-cores: 1

default-resources:
  slurm_partition: debug         # override per cluster: --default-resources slurm_partition=...
  mem_mb: 1000                   # -> sbatch --mem
  runtime: 60                    # minutes -> sbatch -t
  cpus_per_task: threads         # -> --cpus-per-task (the rule's threads)
  # slurm_account: <account>     # set on clusters that require -A; without it
  #                              # the plugin tries to guess one via sacct

# Job-status polling: use squeue, not sacct.
# Plugin option `status_command` (CLI --slurm-status-command, choices
# sacct|squeue, added in plugin 2.x; present in 2.8.0). Its default is `sacct`
# whenever the sacct binary exists -- Debian ships it with the client even
# without slurmdbd, where it cannot report jobs (and on some setups blocks).
# squeue only sees finished jobs while they are younger than the cluster's
# MinJobAge; the plugin itself falls back to sacct if MinJobAge is below
# 3 x slurm-init-seconds-before-status-checks, so keep MinJobAge >= 120
# (.ci/slurm-up.sh sets 300). On a production cluster with slurmdbd,
# `--slurm-status-command sacct` is the more robust choice.
slurm-status-command: squeue
slurm-status-attempts: 5
slurm-init-seconds-before-status-checks: 20   # first poll after 20 s (default 40)
slurm-keep-successful-logs: true              # .snakemake/slurm_logs/rule_*/<wc>/<jobid>.log
