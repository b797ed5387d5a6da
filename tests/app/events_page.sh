#!/usr/bin/env bash
# docs/EVENTS.md is generated: regenerate it from the committed event results
# (campaigns/events/results, no run files needed) and fail on any difference, with the diff, or on
# an absolute machine path in the committed results and pages (page_check.sh).
# Usage: events_page.sh REPO. Exit 77 (ctest: skipped) without a working /usr/bin/python3 (the
# page needs numpy; --collect also the module and matplotlib).
set -euo pipefail
repo=$1
scratch=$(mktemp -d "${TMPDIR:-/tmp}/avalanche_events_page_XXXXXX")
trap 'rm -rf "$scratch"' EXIT
"$(dirname "$0")/page_check.sh" "$repo" docs/EVENTS.md "$scratch" -- \
  /usr/bin/python3 campaigns/events/report.py campaigns/events/results
echo "events_page: docs/EVENTS.md matches campaigns/events/results"
