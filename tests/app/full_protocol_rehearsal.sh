#!/usr/bin/env bash
# The paper-full campaign's last steps, rehearsed in seconds on campaigns/tiny-full (its layout:
# waves of several grids, packings at two mu, set_by_n, a fast start, and literal.yaml beside
# them): every workflow, `report.py --collect` of each with the other size units and the
# stability fits (each wave into RESULTS/waves/<wave>, the literal one into RESULTS/literal, as
# campaigns/paper-full/README.md says), `report.py --merge` of the waves (from the collected
# results alone: the run directories are gone by then), then the page, which must hold the
# sections those outputs feed and no absolute machine path.
# Usage: full_protocol_rehearsal.sh AVALANCHE_BIN REPO. Exit 77 (ctest: skipped) without snakemake.
set -euo pipefail
bin=$1
repo=$2
snakemake=$(command -v snakemake || true)
[ -n "$snakemake" ] || { echo "snakemake not found: skipped"; exit 77; }
out=$(mktemp -d "${TMPDIR:-/tmp}/avalanche_rehearsal_XXXXXX")
trap 'rm -rf "$out"' EXIT
cd "$repo"
for cfg in sizes friction literal; do
  "$snakemake" -s campaigns/Snakefile --configfile "campaigns/tiny-full/$cfg.yaml" \
    --config avalanche="$bin" --directory "$out/run/$cfg" --cores 2 --quiet
done
collect() { # WAVE RESULTS
  /usr/bin/python3 campaigns/report.py --collect "$out/run/$1" "$2" \
    --config "campaigns/tiny-full/$1.yaml" --run-dir-name "out/tiny-full/$1" --commit rehearsal \
    --binary "$bin" --build-flags rehearsal --size-units k_n pressure --stability
}
for wave in sizes friction; do
  collect "$wave" "$out/results/waves/$wave"
done
collect literal "$out/results/literal"
# The merge reads only what was collected: the run directories are gone, as on a new machine.
rm -rf "$out/run"
/usr/bin/python3 campaigns/report.py --merge "$out/results" "$out/results/waves/sizes" \
  "$out/results/waves/friction" --binary "$bin"
for f in grid.json figures.h5 stability.json units/grid.k_n.json units/grid.pressure.json; do
  for wave in sizes friction; do
    [ -s "$out/results/waves/$wave/$f" ] || { echo "missing: results/waves/$wave/$f"; exit 1; }
  done
done
for f in grid.json stability.json units/grid.k_n.json units/grid.pressure.json walls.json \
         stress_scale.json scaling_window.json literal/grid.json figures/fig4_fss.png \
         figures/fig5_mean_vs_mu.png; do
  [ -s "$out/results/$f" ] || { echo "missing: results/$f"; exit 1; }
done
/usr/bin/python3 - "$out/results" <<'PY'
import json, sys
r = sys.argv[1]
merged = json.load(open(r + "/grid.json"))
waves = [json.load(open(f"{r}/waves/{w}/grid.json")) for w in ("sizes", "friction")]
assert [(g["mu"], g["n"]) for g in merged["groups"]] == sorted(
    (g["mu"], g["n"]) for d in waves for g in d["groups"]), "the merged groups are the waves'"
assert [g["id"] for g in merged["groups"]] == [f"g{i:03d}" for i in range(5)]
assert [f["mu"] for f in merged["across"]] == [0.0], merged["across"]  # sizes 32, 64, 128
assert merged["across"][0]["n"] == [32, 64, 128], merged["across"][0]["n"]  # by avalanche fss
assert not any("finite-size scaling n/a" in n for n in merged["notes"]), merged["notes"]
walls = json.load(open(r + "/walls.json"))
assert len(walls["runs"]) == 7, walls["runs"]
assert {s.split("/")[0] for s in walls["snakemake_sessions"]} == {"sizes", "friction"}
camp = json.load(open(r + "/campaign.json"))
assert [w["name"] for w in camp["waves"]] == ["sizes", "friction"], camp["waves"]
units = json.load(open(r + "/units/grid.pressure.json"))
assert len(units["groups"]) == 5
PY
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
# the paper's strain (>= 1 of steady state per run): what differs, not what was cut
assert "**What differs from the paper's protocol.**" in page
assert "the literal protocol runs beside it" in page and "What was cut" not in page
assert not common.absolute_paths(page), common.absolute_paths(page)
assert not re.search(r"\b(nan|inf)\b", page), "a value that is not a number"
PY
# A unit the paper's ranges admit (N = 64's stresses a hundred times larger, so that S / <p>
# reaches the paper's S = 1e2): its sizes, and the fits in the paper's windows from
# units/grid.pressure.json.
cp -r "$out/results" "$out/admitted"
/usr/bin/python3 - "$out/admitted/stress_scale.json" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))
for run in runs.values():
    for key in ("sigma", "sigma_n", "pressure"):
        run[key] = {k: 100 * v for k, v in run[key].items()}
json.dump(runs, open(sys.argv[1], "w"))
PY
/usr/bin/python3 campaigns/report.py "$out/admitted" > "$out/admitted.md"
grep -q "^### Sizes in the unit \`pressure\` (S / <p>)$" "$out/admitted.md"
grep -q "from \`units/grid.pressure.json\`):$" "$out/admitted.md"
grep -q "^| tau in 1e-4 < S < 1, mu = 0.1 | 1.33 | " "$out/admitted.md"
# Runs with sessions that left no time (killed before the heartbeat existed): the page gives
# them a lower bound and no rate, and still says what differs from the paper's protocol.
cp -r "$out/results" "$out/untimed"
/usr/bin/python3 - "$out/untimed/walls.json" <<'PY'
import json, sys
walls = json.load(open(sys.argv[1]))
for run in walls["runs"].values():
    if run["n"] == 64:
        run["sessions_unrecorded"] = 1
json.dump(walls, open(sys.argv[1], "w"))
PY
/usr/bin/python3 campaigns/report.py "$out/untimed" > "$out/untimed.md"
grep -q "(1 session(s) untimed) | 2 | n/a |" "$out/untimed.md"
grep -q "left no time" "$out/untimed.md"
grep -q "What differs from the paper's protocol.\*\* Every run at N = 64 records" "$out/untimed.md"
# A run session killed outright (SIGKILL: no trap runs) is still timed, by run_point.sh's
# heartbeat; the report counts it as cut, and a session with no line at all as untimed.
mkdir -p "$out/killed/logs/run"
printf '#!/bin/sh\nsleep 30\n' > "$out/killed/fake-avalanche"
chmod +x "$out/killed/fake-avalanche"
RUN_POINT_BEAT_SECONDS=0.2 setsid bash campaigns/run_point.sh "$out/killed/fake-avalanche" scene \
  "$out/killed/runs/mu0_n64/seed1.h5" 1 "$out/killed/logs/run/mu0_n64_seed1.log" &
leader=$!
sleep 1.5
kill -KILL -- -"$leader"
wait "$leader" 2>/dev/null || true
/usr/bin/python3 - "$out/killed" <<'PY'
import sys
sys.path.insert(0, "campaigns")
import collect
log = open(sys.argv[1] + "/logs/run/mu0_n64_seed1.log").read()
walls, cut = collect.session_walls(log)
assert cut == 1 and len(walls) == 1 and 0.5 < walls[0] < 1.6, (walls, cut, log)
assert "run_point: wall" not in log, log  # the trap did not run
# an older log's two finished sessions, then a cut one, then one killed before its heartbeat
walls, cut = collect.session_walls(
    "run_point: wall 10 s\nrun_point: wall 20 s\nrun_point: start x\nrun_point: alive 5 s\n"
    "run_point: alive 65 s\nrun_point: start y\n")
assert walls == [10.0, 20.0, 65.0] and cut == 1, (walls, cut)
PY
echo "full_protocol_rehearsal: every workflow collected, merged and paged in $out"
