# The paper at its own size (docs/REPRODUCTION.md): N = 8192 at six friction coefficients, and
# the frictionless system at five sizes for the finite-size scaling, with the conventions that
# scenes/paper.toml settles (docs/FIDELITY.md).
#
#   snakemake -s campaigns/Snakefile --configfile campaigns/paper-8192/config.yaml \
#             --directory out/paper-8192 --cores 2
#   campaigns/report.py --collect out/paper-8192 campaigns/paper-8192/results --commit COMMIT \
#       --binary BINARY   # the small outputs, committed
#   campaigns/report.py campaigns/paper-8192/results > docs/REPRODUCTION.md
#
# Protocol: pack at phi = 0.9; shear at strain step 1e-5 to strain 0.5 (the steady state, fast);
# 0.02 of strain at the paper's strain step 1e-7 to settle; then record. The paper's steady
# state starts at strain 1 and it counts 1e6 events; what fits about 90 minutes of two cores is
# 0.2 of recorded strain at N = 8192 (2e6 steps per mu), and, at mu = 0, the strain that gives
# each smaller size about as many events as N = 8192 has (>= 3e4: the event rate per unit strain
# grows as about N^0.55 at mu = 0). Two packings (seeds) at N = 512 and 1024.
# N = 2048 and 4096 first ran to strain 0.86 and 0.75 (25511 and 29435 events) and were
# continued (avalanche run --restart --set shear.strain_end=...) to the ends below, for >= 3e4.
base_scene: scenes/paper.toml
grids:
  - {mu: [0, 1.0e-4, 1.0e-3, 1.0e-2, 0.1, 0.2], n: [8192], seeds: [1]}
  - {mu: [0], n: [512, 1024], seeds: [1, 2]}
  - {mu: [0], n: [2048, 4096], seeds: [1]}
set:
  shear.strain_step: 1.0e-7
  shear.transient_strain_step: 1.0e-5
  shear.transient_strain: 0.5
  shear.steady_from: 0.52
  output.series_every: 100
  output.snapshot_every: 0
  analysis.spectrum: true
  analysis.spectrum_segment: 262144
set_by_n:
  512: {shear.strain_end: 1.25}
  1024: {shear.strain_end: 1.02}
  2048: {shear.strain_end: 0.95}
  4096: {shear.strain_end: 0.77}
  8192: {shear.strain_end: 0.72}
threads_by_n: {8192: 1}
runtime_min: {512: 60, 1024: 60, 2048: 60, 4096: 60, 8192: 120}
figures: true
