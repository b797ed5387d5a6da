#!/usr/bin/env bash
# The paper-full campaign's last steps, rehearsed in seconds on campaigns/tiny-full (its layout:
# several grids, packings at two mu, set_by_n, a fast start, and literal.yaml beside it): both
# workflows, `report.py --collect` of each with the other size units and the stability fits (the
# literal one into RESULTS/literal, as campaigns/paper-full/README.md says), then the page, which
# must hold the sections those outputs feed and no absolute machine path.
# Usage: full_protocol_rehearsal.sh AVALANCHE_BIN REPO. Exit 77 (ctest: skipped) without snakemake.
set -euo pipefail
bin=$1
repo=$2
snakemake=$(command -v snakemake || true)
[ -n "$snakemake" ] || { echo "snakemake not found: skipped"; exit 77; }
out=$(mktemp -d "${TMPDIR:-/tmp}/avalanche_rehearsal_XXXXXX")
trap 'rm -rf "$out"' EXIT
cd "$repo"
for cfg in config literal; do
  "$snakemake" -s campaigns/Snakefile --configfile "campaigns/tiny-full/$cfg.yaml" \
    --config avalanche="$bin" --directory "$out/$cfg" --cores 2 --quiet
done
collect() { # RUN_DIR RESULTS CONFIG
  /usr/bin/python3 campaigns/report.py --collect "$1" "$2" --config "$3" --commit rehearsal \
    --binary "$bin" --size-units k_n pressure --stability
}
collect "$out/config" "$out/results" campaigns/tiny-full/config.yaml
collect "$out/literal" "$out/results/literal" campaigns/tiny-full/literal.yaml
for f in grid.json stability.json units/grid.k_n.json units/grid.pressure.json \
         literal/grid.json; do
  [ -s "$out/results/$f" ] || { echo "missing: results/$f"; exit 1; }
done
/usr/bin/python3 campaigns/report.py "$out/results" > "$out/page.md"
/usr/bin/python3 - "$out/page.md" <<'PY'
import re
import sys
sys.path.insert(0, "campaigns")
import common
page = open(sys.argv[1]).read()
for heading in ("## The unit of S the paper's ranges admit", "### Means against mu (N = 64)",
                "### The literal protocol beside the fast start",
                "### How far the exponents move", "### Finite-size scaling at mu = 0"):
    assert "\n" + heading + "\n" in page, heading
# every unit's row in the admitted-unit table, each packing fitted alone, the literal run beside
# the fast start of its mu
for unit in ("| stress (SPEC's", "| k_n (S / k_n)", "| pressure (S / <p>)"):
    assert unit in page, unit
for run in ("mu0_n64/seed1.h5", "mu0_n64/seed2.h5", "mu0.1_n64/seed1.h5", "mu0.1_n64/seed2.h5"):
    assert f"| one packing, `runs/{run}` |" in page, run
assert "| 0.1 | 64 | events (steady strain) |" in page
assert not common.absolute_paths(page), common.absolute_paths(page)
assert not re.search(r"\b(nan|inf)\b", page), "a value that is not a number"
PY
echo "full_protocol_rehearsal: both workflows collected and paged in $out"
