#!/usr/bin/env bash
# The runs of docs/EVENTS.md: scenes/paper.toml at N = 8192, mu = 0 and 0.1, with the protocol
# of campaigns/paper-8192/config.yaml (pack; shear at strain step 1e-5 to strain 0.5; settle at
# the paper's 1e-7 to 0.52; record to 0.53), every avalanche with S >= 1e-4 captured, no caps.
# Usage (from the repository): campaigns/events/run.sh AVALANCHE_BINARY OUT_DIR
# Writes OUT_DIR/mu0.h5, OUT_DIR/mu0.1.h5 (about 90 MB each: not committed) and
# OUT_DIR/walls.txt (one line per run: mu, exit status, wall seconds). Then:
#   PYTHONPATH=build/release/python campaigns/events/report.py --collect OUT_DIR/mu0.h5 \
#       OUT_DIR/mu0.1.h5 --out campaigns/events/results --walls OUT_DIR/walls.txt \
#       --commit COMMIT --command "campaigns/events/run.sh build/release/app/avalanche OUT"
#   campaigns/events/report.py campaigns/events/results > docs/EVENTS.md
set -euo pipefail
bin=$1 out=$2
mkdir -p "$out"
for mu in 0 0.1; do
  start=$(date +%s)
  rc=0
  nice -n 19 "$bin" run scenes/paper.toml -o "$out/mu$mu.h5" --overwrite --threads 1 --quiet \
    --set contact.mu=$mu --set shear.strain_step=1e-7 --set shear.transient_strain_step=1e-5 \
    --set shear.transient_strain=0.5 --set shear.steady_from=0.52 --set shear.strain_end=0.53 \
    --set output.series_every=1000 --set output.snapshot_every=0 --set analysis.spectrum=false \
    --set analysis.capture_min_size=1e-4 --set analysis.capture_events_per_strain=0 \
    --set analysis.capture_mib_per_strain=0 || rc=$?
  echo "mu=$mu rc=$rc wall=$(( $(date +%s) - start ))" >> "$out/walls.txt"
done
