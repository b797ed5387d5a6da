# paper-full, literal: mu = 0.1 at N = 8192 by the paper's literal protocol (scenes/paper.toml:
# strain step 1e-7 from the packing on, events from strain 1, to strain 2), from packing seed 1,
# the same packing as mu0.1.yaml's first fast-start run at mu = 0.1, so that the page can set
# the two protocols' statistics side by side. One of the campaign's six waves, collected into
# results/literal; README.md (plan.py) has its commands and cost. Its run on two threads (the
# same bits as one).
base_scene: scenes/paper.toml
grid: {mu: [0.1], n: [8192], seeds: [1]}
set:
  shear.strain_step: 1.0e-7
  shear.steady_from: 1.0
  shear.strain_end: 2.0
  output.series_every: 100
  output.snapshot_every: 0
  analysis.spectrum: true
  analysis.spectrum_segment: 262144
threads_by_n: {8192: 2}
runtime_min: {8192: 720}
figures: true
