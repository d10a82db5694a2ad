# Default workflow profile: `snakemake --workflow-profile workflow/profiles/default` (the Makefile
# and .ci/run pass it). Two cores, one numba thread per job (set in the Makefile environment).
cores: 2
printshellcmds: true
rerun-triggers: [mtime, params, input, software-env, code]
keep-going: false
