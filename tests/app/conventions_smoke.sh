#!/usr/bin/env bash
# The convention study's workflow end to end on campaigns/conventions/tiny.yaml: three runs,
# their analyses in two size units, summary.json, and docs/FIDELITY.md's generator on it.
# Usage: conventions_smoke.sh AVALANCHE_BIN REPO. Exit 77 (ctest: skipped) without snakemake.
set -euo pipefail
bin=$1
repo=$2
snakemake=$(command -v snakemake || true)
[ -n "$snakemake" ] || { echo "snakemake not found: skipped"; exit 77; }
out=$(mktemp -d "${TMPDIR:-/tmp}/avalanche_conventions_XXXXXX")
trap 'rm -rf "$out"' EXIT
"$snakemake" -s "$repo/campaigns/conventions/Snakefile" \
  --configfile "$repo/campaigns/conventions/tiny.yaml" \
  --config avalanche="$bin" commit=smoke --directory "$out" --cores 2 --quiet
/usr/bin/python3 "$repo/campaigns/conventions/report.py" "$out/summary.json" >"$out/FIDELITY.md"
/usr/bin/python3 - "$out/summary.json" "$out/FIDELITY.md" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert sorted(d["variants"]) == ["dynamic_direction", "standard"], d["variants"].keys()
runs = [r for v in d["variants"].values() for r in v["runs"]]
assert len(runs) == 3 and all(set(r["stats"]) == {"stress", "k_n"} for r in runs), runs
assert all(r["wall_seconds"] and r["wall_seconds"] > 0 for r in runs), runs
# The k_n unit is SPEC's over k_n, run by run.
for r in runs:
    s, k = r["stats"]["stress"], r["stats"]["k_n"]
    assert abs(k["size_scale"] - 1 / 0.02545154) < 1e-3, k["size_scale"]
    if s["means"]["S"]["mean"]:
        assert abs(k["means"]["S"]["mean"] / s["means"]["S"]["mean"] - k["size_scale"]) < 1e-6
page = open(sys.argv[2]).read()
for needle in ("## Every variant at mu > 0", "| dynamic_direction", "`contact.slide_direction = velocity`",
               "### Sizes in the `k_n` unit", "## What the study shows", "commit `smoke`"):
    assert needle in page, needle
PY
echo "conventions: tiny study and report done in $out"
