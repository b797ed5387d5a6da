#!/usr/bin/env bash
# docs/REPRODUCTION.md is generated: regenerate it from the committed campaign results
# (campaigns/paper-full/results, merged from its collected waves; no run files needed) and fail
# on any difference, with the diff, or on an absolute machine path in the committed results and
# pages (page_check.sh).
# Usage: reproduction_page.sh REPO. Exit 77 (ctest: skipped) without a working /usr/bin/python3 (the
# page needs only its standard library; --collect needs matplotlib, h5py and yaml).
set -euo pipefail
repo=$1
scratch=$(mktemp -d "${TMPDIR:-/tmp}/avalanche_reproduction_XXXXXX")
trap 'rm -rf "$scratch"' EXIT
"$(dirname "$0")/page_check.sh" "$repo" docs/REPRODUCTION.md "$scratch" -- \
  /usr/bin/python3 campaigns/report.py campaigns/paper-full/results
echo "reproduction_page: docs/REPRODUCTION.md matches campaigns/paper-full/results"
# The plan of the next campaign is generated too (its strain ends checked, its cost computed).
"$(dirname "$0")/page_check.sh" "$repo" campaigns/paper-full/README.md "$scratch" -- \
  /usr/bin/python3 campaigns/paper-full/plan.py
echo "reproduction_page: campaigns/paper-full/README.md is what campaigns/paper-full/plan.py makes"
