# paper-lite: the paper's observables on a grid that runs in about an hour on two cores.
#
#   snakemake -s campaigns/Snakefile --configfile campaigns/paper-lite/config.yaml \
#             --directory out/paper-lite --cores 2
#
# Protocol (docs/REPRODUCTION.md): pack at phi = 0.9, shear at strain step 1e-5 (rate 1e-4/t0)
# to strain 0.5 to reach the steady state fast, then at the paper's strain step 1e-7 (rate
# 1e-6/t0). Avalanches count from strain 0.52: the 0.02 of slow shear after the switch (2e5
# steps, 2e4 t0, far beyond the collision time 14 t0) lets the stress relax to the slow rate.
# Production strain per size is chosen so every run costs about the same, ~5.2e9
# particle-steps: 20 runs, ~1 hour on two cores at the throughput avalanche-bench measured before
# the SIMD kernels (campaigns/cost.py), ~40 minutes at the 2.2e7 particle-steps/s per core a
# full run of the current engine reaches (N = 256, mu = 0.1, on-CPU time), plus the analysis.
base_scene: scenes/paper.toml
grid:
  mu: [0, 1.0e-4, 1.0e-2, 0.1, 0.2]
  n: [256, 512, 1024, 2048]
  seeds: [1]
set:
  packing.grow_steps: 20000
  packing.relax_steps: 20000
  shear.strain_step: 1.0e-7
  shear.transient_strain_step: 1.0e-5
  shear.transient_strain: 0.5
  shear.steady_from: 0.52
  output.series_every: 100
  output.snapshot_every: 0
  analysis.spectrum_segment: 262144
# Production strains 2.0, 1.0, 0.5, 0.25 (strain_end - steady_from).
set_by_n:
  256: {shear.strain_end: 2.52}
  512: {shear.strain_end: 1.52}
  1024: {shear.strain_end: 1.02}
  2048: {shear.strain_end: 0.77}
analyze_args: []
figures: true
runtime_min: {256: 30, 512: 30, 1024: 30, 2048: 30}
