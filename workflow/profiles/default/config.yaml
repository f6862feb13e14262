# Workflow profile for local runs of the isph pipeline.
#
# Snakemake picks this up *implicitly* for workflow/Snakefile (it searches
# `profiles/default/` next to the Snakefile unless `--workflow-profile none`),
# and it is layered *on top of* any `--profile`, key by key. So it is also in
# effect for `--profile workflow/profiles/slurm`: keep it to keys that are
# right for every executor, and keep the keys disjoint from the slurm profile.
cores: all              # local executor: use every core; with --executor slurm
                        # this only bounds the local rules
rerun-incomplete: true  # re-make outputs left incomplete by a killed run
printshellcmds: true
keep-going: true        # one unstable study run must not stop the others
