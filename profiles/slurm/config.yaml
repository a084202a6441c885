# SLURM profile (docs/cluster.md): `snakemake --profile profiles/slurm --cores 1` from the login node, in the
# environment (`make setup` installs the snakemake-executor-plugin-slurm it needs). The workflow profile
# profiles/default (rerun-incomplete, show-failed-logs, ...) still applies; this adds the scheduler.
executor: slurm
# Jobs in the queue at once (each group job counts as one).
jobs: 100
# Local rules (localrules: in workflow/rules) run on the submitting host with this many cores.
local-cores: 2
# The shared file system may show a job's outputs on the login node a little after the job ends.
latency-wait: 60

# Account and partition of every job: uncomment and set (or pass on the command line, for example
# --default-resources slurm_account=mylab slurm_partition=short). Without an account the executor guesses
# one from your past jobs, and without a partition SLURM takes the cluster's default.
# default-resources:
#   slurm_account: mylab
#   slurm_partition: short

# The EMG stage of 20 participants per SLURM job, one after another in one process
# (participants_per_emg_job, config/README.md; docs/cluster.md): one queue entry and one start-up per 20
# participants. A --config on the command line replaces this list: repeat participants_per_emg_job=20 in it.
config:
  - participants_per_emg_job=20
# The other per-participant jobs (group "participant" in workflow/rules: the per-participant model and
# optimisation, and emg_participant with participants_per_emg_job=1) go to SLURM in bundles of this many
# participants: one queue entry per bundle instead of per participant (but still one Snakemake start-up
# per job inside the bundle, which is why the EMG stage uses batches instead).
group-components:
  participant: 20
# Inside a bundle the executor's job step runs one job after another, so a bundle needs one CPU: run
# with --cores 1 on the command line, which caps what a bundle asks for (a `cores:` here would not do:
# profiles/default's cores: 2 takes precedence over this profile, and would book a second, idle CPU).

# Per-rule overrides of the resources declared in workflow/rules (mem_mb, runtime in minutes,
# cpus_per_task), for example for a cohort with longer recordings:
# set-resources:
#   emg_participant:
#     mem_mb: 2000
#     runtime: 30

# The executor's own settings (snakemake --help, section "slurm").
# First status check this many seconds after a submission (the plugin's default is 40).
slurm-init-seconds-before-status-checks: 20
# Status is queried with sacct when the cluster has accounting (slurmdbd), else with squeue; set
# slurm-status-command: squeue to force squeue (needs the cluster's MinJobAge >= 3 x the delay above).
