# Cluster profile: the same workflow through Snakemake's SLURM executor plugin
# (snakemake-executor-plugin-slurm, pinned in environment.lock).
#
#   snakemake --profile workflow/profiles/slurm all                    # submit from a login node
#   snakemake --profile workflow/profiles/slurm --configfile=my.yaml all
#   snakemake --profile workflow/profiles/slurm -n all                 # plan only (no SLURM needed)
#
# Every compute rule declares `threads` and `resources: mem_mb, runtime` (minutes); the plugin
# turns them into sbatch --cpus-per-task, --mem and --time. Site settings (account, partition)
# go in default-resources below or on the command line, e.g.
#   --default-resources slurm_account=myproj slurm_partition=standard
# The jobs run in the locked virtual environment (.venv, from environment.lock) on a shared
# filesystem: build it once with `make .venv` on the login node; the job environment passes it on.
executor: slurm
jobs: 50                          # jobs queued at once
latency-wait: 60                  # s, shared-filesystem delay before outputs count as missing
retries: 1                        # resubmit a job once (node failures)
printshellcmds: true
rerun-triggers: [mtime, params, input, software-env, code]
keep-going: true
default-resources:
  mem_mb: 2000                    # MB, for rules that declare none (there should be none)
  runtime: 30                     # min
  # slurm_account: "myproject"    # site specific
  # slurm_partition: "standard"   # site specific
