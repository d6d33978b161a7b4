# Local runs: `snakemake` from the project root picks this profile up by itself.
cores: 2
rerun-incomplete: true
show-failed-logs: true
printshellcmds: true
