#!/usr/bin/env bash
# docs/REPRODUCTION.md is generated: regenerate it from the committed campaign results
# (campaigns/paper-8192/results, no run files needed) and fail on any difference, with the diff.
# Usage: reproduction_page.sh REPO. Exit 77 (ctest: skipped) without a working /usr/bin/python3 (the
# page needs only its standard library; --collect needs matplotlib, h5py and yaml).
set -euo pipefail
repo=$1
python=/usr/bin/python3
[ -x "$python" ] || { echo "$python not found: skipped"; exit 77; }
"$python" -c "import json" 2>/dev/null || { echo "$python does not run: skipped"; exit 77; }
out=$(mktemp "${TMPDIR:-/tmp}/avalanche_reproduction_XXXXXX.md")
trap 'rm -f "$out"' EXIT
cd "$repo"
"$python" campaigns/report.py campaigns/paper-8192/results >"$out"
if ! diff -u docs/REPRODUCTION.md "$out"; then
  echo "docs/REPRODUCTION.md differs from campaigns/report.py campaigns/paper-8192/results;" \
       "regenerate it: campaigns/report.py campaigns/paper-8192/results > docs/REPRODUCTION.md" >&2
  exit 1
fi
echo "reproduction_page: docs/REPRODUCTION.md matches campaigns/paper-8192/results"
