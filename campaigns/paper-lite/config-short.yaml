# paper-lite, shortened to what fits beside development work in one session: the same grid
# and protocol as config.yaml (pack, shear fast to strain 0.5, relax 0.02 at the paper's
# strain step 1e-7, then record), with about 1/7 of its production strain (~7e8
# particle-steps per run, ~1.4e10 in all). docs/REPRODUCTION.md reports this grid.
#
#   snakemake -s campaigns/Snakefile --configfile campaigns/paper-lite/config-short.yaml \
#             --directory out/paper-lite-short --cores 2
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
# Production strains 0.27, 0.14, 0.07, 0.035 (strain_end - steady_from).
set_by_n:
  256: {shear.strain_end: 0.79}
  512: {shear.strain_end: 0.66}
  1024: {shear.strain_end: 0.59}
  2048: {shear.strain_end: 0.555}
analyze_args: []
figures: true
runtime_min: {256: 30, 512: 30, 1024: 30, 2048: 30}
