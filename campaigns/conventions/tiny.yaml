# A tiny convention study that runs in seconds (the ctest `conventions` test): two variants,
# N = 64, a fast shear. Not physics: a smoke test of the workflow and the report.
base_scene: scenes/quick.toml
set:
  particles.n: 64
  packing.grow_steps: 2000
  packing.relax_steps: 2000
  shear.strain_step: 1.0e-4
  shear.strain_end: 0.4
  shear.steady_from: 0.1
  output.series_every: 10
  output.snapshot_every: 0
  analysis.spectrum: true
  analysis.spectrum_segment: 256
units: [stress, k_n]
variants:
  standard:
    mu: [0, 0.1]
  dynamic_direction:
    set: {contact.slide_direction: velocity}
analyze_args: ["--bootstrap", "20"]
