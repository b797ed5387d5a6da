# paper: the paper's full grid with its literal protocol (scenes/paper.toml: strain step 1e-7
# from the first step, strain 2, steady state from 1; SPEC.md). Far beyond two cores: run it on
# a cluster,
#   snakemake -s campaigns/Snakefile --configfile campaigns/paper/config.yaml \
#             --directory /scratch/$USER/avalanche-paper --profile campaigns/profiles/slurm
# Projected cost (docs/REPRODUCTION.md):
#   campaigns/cost.py campaigns/paper/config.yaml campaigns/paper/bench-1629e61.jsonl
# Friction: 0 and decades up to 0.2, down to 1e-6 as in the paper's appendix (mu_c ~ 1e-5).
# Sizes: 1024..16384 for the finite-size scaling of <S>, <Delta gamma> and S_c (the paper's
# figures use N = 8192 for the distributions). Seeds: independent packings pooled per (mu, N).
base_scene: scenes/paper.toml
grid:
  mu: [0, 1.0e-6, 1.0e-5, 1.0e-4, 1.0e-3, 1.0e-2, 0.1, 0.2]
  n: [1024, 2048, 4096, 8192, 16384]
  seeds: [1, 2, 3, 4]
set:
  output.series_every: 1000
  output.snapshot_every: 0.5
analyze_args: []
figures: true
# Slurm limits per run (minutes): ~1.5x the projected single-thread time of a frictional run;
# a run that hits its limit checkpoints and is resubmitted with a longer one (restart-times).
runtime_min: {1024: 60, 2048: 120, 4096: 360, 8192: 600, 16384: 1800}
