# The layout of campaigns/paper-full in seconds (the ctest `full_protocol_rehearsal` uses it), in
# its waves: this one (sizes) has packings (seeds) at mu = 0 and sizes with set_by_n, one of
# them (128) larger than the friction coefficients' N, as paper-full's 16384 is;
# friction.yaml packings at mu = 0.1 and one mu with its own strain end; all a fast start;
# literal.yaml beside them. Not physics: a rehearsal of the collection, the merge and the page.
#   snakemake -s campaigns/Snakefile --configfile campaigns/tiny-full/sizes.yaml -d out/tf --cores 2
base_scene: scenes/quick.toml
grids:
  - {mu: [0], n: [64], seeds: [1, 2]}
  - {mu: [0], n: [32, 128], seeds: [1]}
set:
  packing.grow_steps: 2000
  packing.relax_steps: 2000
  shear.strain_step: 1.0e-4
  shear.transient_strain_step: 5.0e-4
  shear.transient_strain: 0.1
  shear.steady_from: 0.12
  shear.strain_end: 1.2
  output.series_every: 10
  output.snapshot_every: 0
  analysis.spectrum_segment: 256
set_by_n:
  32: {shear.strain_end: 1.4}
analyze_args: ["--bootstrap", "50"]
figures: true
