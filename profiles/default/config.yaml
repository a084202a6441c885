# Default workflow profile: a bare `snakemake --cores 2` inside the environment uses these.
cores: 2
printshellcmds: true
rerun-incomplete: true
show-failed-logs: true
rerun-triggers: [mtime, params, input, software-env, code]
