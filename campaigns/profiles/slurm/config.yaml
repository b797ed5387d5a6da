# Snakemake 7 profile for Slurm clusters (Snakemake >= 7.19 has a built-in Slurm executor).
#
#   snakemake -s campaigns/Snakefile --configfile campaigns/paper/config.yaml \
#             --directory /scratch/$USER/avalanche-paper --profile campaigns/profiles/slurm
#
# Every key is a Snakemake command-line option without its dashes. Edit the account and the
# partition (or pass --default-resources on the command line, which replaces this list).
# Snakemake itself stays on the login node (or in a small long-running job) and submits one
# Slurm job per grid point; the nodes must see the output directory and the avalanche binary
# (set `avalanche: /path/to/avalanche` in the campaign config when it is not the repository's
# build/release/app/avalanche).

slurm: true
# Jobs in the queue at once.
jobs: 200
# Resources of every job unless a rule sets them: the rules set `runtime` (minutes, from the
# campaign's runtime_min per N, times the attempt number) and `mem_mb`; threads become
# --cpus-per-task.
default-resources:
  - slurm_account=CHANGE_ME
  - slurm_partition=CHANGE_ME
  - runtime=60
  - mem_mb=1000
# Slurm's time limit sends SIGTERM: `avalanche run` then checkpoints and exits with 143, the job
# fails, and Snakemake resubmits it (up to this many times) with a longer limit; the new job
# continues the run from its checkpoint (runs/<point>.part.h5) instead of starting again.
restart-times: 3
# Wait for the shared file system to show a job's outputs before declaring them missing.
latency-wait: 60
# Keep going with the other grid points when one fails; rerun the same command to retry it.
keep-going: true
# One line per job instead of the full job description.
printshellcmds: false
rerun-incomplete: true
