#!/usr/bin/env bash
# The campaign workflow end to end on the tiny grid (campaigns/tiny): two runs on two cores, the
# per-group and whole-grid analyses, the figures. Usage: campaign_smoke.sh AVALANCHE_BIN REPO
# Exit 77 (ctest: skipped) when snakemake is not installed.
set -euo pipefail
bin=$1
repo=$2
snakemake=$(command -v snakemake || true)
[ -n "$snakemake" ] || { echo "snakemake not found: skipped"; exit 77; }
out=$(mktemp -d "${TMPDIR:-/tmp}/avalanche_campaign_XXXXXX")
trap 'rm -rf "$out"' EXIT
"$snakemake" -s "$repo/campaigns/Snakefile" --configfile "$repo/campaigns/tiny/config.yaml" \
  --config avalanche="$bin" --directory "$out" --cores 2 --quiet
for f in runs/mu0_n64/seed1.h5 runs/mu0.1_n64/seed1.h5 stats/mu0_n64.h5 stats/mu0.1_n64.json \
         stats/grid.h5 stats/grid.json figures/fig2_pdf_spectrum.png; do
  [ -s "$out/$f" ] || { echo "missing: $f"; exit 1; }
done
# The grid analysis saw both groups, each complete.
/usr/bin/python3 - "$out/stats/grid.json" <<'PY'
import json, sys
groups = json.load(open(sys.argv[1]))["groups"]
assert sorted(g["mu"] for g in groups) == [0.0, 0.1], groups
assert all(g["complete"] for g in groups), groups
assert all(g["events"]["total"] > 0 for g in groups), groups
PY
# The status page of a campaign directory: both runs done, their strain and events.
/usr/bin/python3 "$repo/campaigns/paper-full/plan.py" \
  --status-page "$out=$repo/campaigns/tiny/config.yaml" --out "$out/STATUS.md"
/usr/bin/python3 - "$out/STATUS.md" <<'PY'
import sys
text = open(sys.argv[1]).read()
assert "2 of 2 runs done" in text, text
rows = [l for l in text.splitlines() if l.startswith("| 0")]
assert len(rows) == 2 and all("| done |" in r for r in rows), rows
assert all(int(r.rstrip(" |").split("|")[-1]) > 0 for r in rows), rows  # events
PY
echo "campaign: tiny grid done in $out"
