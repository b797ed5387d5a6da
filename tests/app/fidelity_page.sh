#!/usr/bin/env bash
# docs/FIDELITY.md is generated: regenerate it from the convention study's committed summary
# (campaigns/conventions/results, no run files needed) and fail on any difference, with the diff,
# or on an absolute machine path in the committed results and pages (page_check.sh). The figures
# are drawn into a scratch directory (the page's text links them the same way).
# Usage: fidelity_page.sh REPO. Exit 77 (ctest: skipped) without /usr/bin/python3 and matplotlib.
set -euo pipefail
repo=$1
python=/usr/bin/python3
[ -x "$python" ] || { echo "$python not found: skipped"; exit 77; }
"$python" -c "import matplotlib" 2>/dev/null || { echo "no matplotlib for $python: skipped"; exit 77; }
scratch=$(mktemp -d "${TMPDIR:-/tmp}/avalanche_fidelity_XXXXXX")
trap 'rm -rf "$scratch"' EXIT
MPLBACKEND=Agg "$(dirname "$0")/page_check.sh" "$repo" docs/FIDELITY.md "$scratch" -- \
  "$python" campaigns/conventions/report.py campaigns/conventions/results/summary.json.gz \
  --note-file campaigns/conventions/results/note.txt --figures "$scratch/figures"
cd "$repo"
for f in "$scratch"/figures/*.png; do
  [ -f "docs/figures/fidelity/$(basename "$f")" ] || { echo "docs/figures/fidelity/$(basename "$f") missing" >&2; exit 1; }
done
echo "fidelity_page: docs/FIDELITY.md matches campaigns/conventions/results"
