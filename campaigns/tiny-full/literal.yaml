# campaigns/tiny-full's literal protocol: mu = 0.1 at one strain step from the packing on, events
# from steady_from, packing seed 1 as friction.yaml's first run at mu = 0.1.
base_scene: scenes/quick.toml
grid: {mu: [0.1], n: [64], seeds: [1]}
set:
  packing.grow_steps: 2000
  packing.relax_steps: 2000
  shear.strain_step: 1.0e-4
  shear.steady_from: 0.12
  shear.strain_end: 0.4
  output.series_every: 10
  output.snapshot_every: 0
  analysis.spectrum_segment: 256
analyze_args: ["--bootstrap", "50"]
figures: true
