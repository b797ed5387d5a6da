#!/usr/bin/env bash
# One campaign point, restartable: run_point.sh AVALANCHE SCENE OUT THREADS LOG [--set k=v ...]
#
# The run writes OUT's .part.h5 and renames it to OUT when it completes. If the .part file is
# there (the job was killed, or a time limit sent SIGTERM, which makes the run checkpoint and
# stop), this continues it with `avalanche run --restart`; exit status 1 from --restart means no
# usable checkpoint (killed before the first one), and the point starts afresh. Any other
# failure (3: blow-up, 128+signal: stopped again) is the job's status. Used by the Snakefiles
# of campaigns/ (Snakemake deletes the outputs of failed jobs but not the .part files).
set -euo pipefail
avalanche=$1 scene=$2 out=$3 threads=$4 log=$5
shift 5
part=${out%.h5}.part.h5
mkdir -p "$(dirname "$out")" "$(dirname "$log")"
start=$(date +%s.%N)
elapsed() { awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }'; }
# Each session's wall time, for the campaign's report: "run_point: start", then "run_point: wall
# SECONDS s" at its end. A session killed outright (SIGKILL, the machine or the session going
# away) runs no trap, so a heartbeat ("run_point: alive SECONDS s", once a minute, or every
# RUN_POINT_BEAT_SECONDS) keeps its wall time to within a minute (campaigns/collect.py: run_walls).
echo "run_point: start $(date -u +%Y-%m-%dT%H:%M:%SZ)" >>"$log"
(while sleep "${RUN_POINT_BEAT_SECONDS:-60}"; do echo "run_point: alive $(elapsed) s" >>"$log"; done) &
beat=$!
trap 'kill "$beat" 2>/dev/null || true; echo "run_point: wall $(elapsed) s" >>"$log"' EXIT
rc=1
if [ -f "$part" ]; then
  rc=0
  "$avalanche" run --restart "$part" --threads "$threads" --quiet >>"$log" 2>&1 || rc=$?
fi
if [ "$rc" -eq 1 ]; then
  "$avalanche" run "$scene" -o "$part" --overwrite --threads "$threads" --quiet "$@" >>"$log" 2>&1
elif [ "$rc" -ne 0 ]; then
  exit "$rc"
fi
mv "$part" "$out"
