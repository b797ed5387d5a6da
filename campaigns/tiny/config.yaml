# A tiny grid that runs end to end in seconds (the ctest `campaign` test uses it): two friction
# coefficients, one small size, one seed, a short fast shear. Not physics: a smoke test.
#   snakemake -s campaigns/Snakefile --configfile campaigns/tiny/config.yaml -d out/tiny --cores 2
base_scene: scenes/quick.toml
grid:
  mu: [0, 0.1]
  n: [64]
  seeds: [1]
set:
  packing.grow_steps: 2000
  packing.relax_steps: 2000
  shear.strain_step: 1.0e-4
  shear.strain_end: 0.4
  shear.steady_from: 0.1
  output.series_every: 10
  output.snapshot_every: 0
  analysis.spectrum_segment: 256
analyze_args: ["--bootstrap", "50"]
figures: true
