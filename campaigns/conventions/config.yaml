# The convention study of docs/FIDELITY.md (issue: physics fidelity). Every variant runs the
# same packing (scenes/paper.toml, N = 8192, seed 1) with the same protocol: a fast start to
# strain 0.5 at strain step 1e-5, 0.02 of strain at the paper's strain step 1e-7 to settle, then
# the window 0.52 < strain <= 0.57 in which events count (0.05 of strain, 5e5 steps). The
# protocol variant shears at the paper's strain step from strain 0 instead, at N = 2048 (the
# same protocol at N = 8192 is 5.7e6 steps of 8192 disks); "standard" runs at N = 2048 too, as
# its reference.
#
#   snakemake -s campaigns/conventions/Snakefile \
#             --configfile campaigns/conventions/config.yaml --directory out/conventions --cores 2
#   campaigns/conventions/report.py out/conventions/summary.json > docs/FIDELITY.md
# The standard law, spelled out (scenes/paper.toml now carries the convention this study chose).
base_scene: scenes/reference-law.toml
set:
  shear.strain_step: 1.0e-7
  shear.transient_strain_step: 1.0e-5
  shear.transient_strain: 0.5
  shear.steady_from: 0.52
  shear.strain_end: 0.57
  output.series_every: 100
  output.snapshot_every: 0
  analysis.spectrum: true
  analysis.spectrum_segment: 65536
units: [stress, k_n, pressure]
threads: 1
variants:
  standard:
    mu: [0, 0.1]
    n: [8192, 2048]
  peculiar:
    set: {contact.tangential_velocity: peculiar}
  slip_elastic:
    set: {contact.slip_test: elastic}
  cap_elastic:
    set: {contact.cap: elastic}
  dynamic_direction:
    set: {contact.slide_direction: velocity}
  history_freeze:
    set: {contact.slide_history: freeze}
  history_grow:
    set: {contact.slide_history: grow}
  no_slide_dashpot:
    set: {contact.slide_dashpot: false}
  mass_area:
    set: {particles.mass: area}
    mu: [0, 0.1]
  paper_protocol:
    set: {shear.transient_strain_step: 0, shear.transient_strain: 0}
    mu: [0, 0.1]
    n: [2048]
  elastic_test_and_cap:
    set: {contact.slip_test: elastic, contact.cap: elastic}
  peculiar_dynamic:
    set: {contact.tangential_velocity: peculiar, contact.slide_direction: velocity}
  # Round 2: the dynamic-friction direction, the one convention that brought the paper's
  # numerous small tangential slips in round 1, combined with the slip-test conventions that came
  # closest after it. Its dependence on mu is the N = 8192 campaign's (campaigns/paper-8192,
  # docs/REPRODUCTION.md); with the paper's protocol from strain 0 it was not run (1.2e10
  # particle-steps at N = 2048, more than the time this study had left).
  dynamic_slip_elastic:
    set: {contact.slide_direction: velocity, contact.slip_test: elastic}
  dynamic_elastic_test_and_cap:
    set: {contact.slide_direction: velocity, contact.slip_test: elastic, contact.cap: elastic}
