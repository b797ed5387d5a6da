#!/usr/bin/env bash
# avalanche-bench on a tiny scene, 1 and 2 threads, with --profile and --isolate: one JSON line per
# case, a positive rate over the asked steps, every system of the plan in the profile, the isolated
# timings of the systems that ran, the CPUs' round trip, the CPU speed probes, and a refused
# option; then avalanche-machine-bench's lines on a small working set.
# Usage: bench_smoke.sh AVALANCHE_BENCH_BIN AVALANCHE_MACHINE_BENCH_BIN
set -euo pipefail
bin=$1
machine=$2
out=$(mktemp "${TMPDIR:-/tmp}/avalanche_bench_XXXXXX")
trap 'rm -f "$out"' EXIT
"$bin" --n 256 --mu 0.1 --threads 1,2 --steps 40 --warmup 20 --grow-steps 60 --relax-steps 20 \
  --profile --isolate 3 > "$out"
/usr/bin/python3 - "$out" <<'PY'
import json, sys
import os
lines = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
allowed = os.sched_getaffinity(0)
assert [r["threads"] for r in lines] == [1, 2], lines
for r in lines:
    assert r["n"] == 256 and r["mu"] == 0.1 and r["steps"] == 40, r
    assert r["particle_steps_per_second"] > 0 and r["seconds"] > 0, r
    assert isinstance(r["loaded"], bool), r
    # the CPUs the calling thread ran the timed steps on: some of the process's own
    assert r["cpus"] and set(r["cpus"]) <= allowed, (r["cpus"], allowed)
    # the two CPUs' round trip taken before the case: a time when there are two, else 0
    assert (r["core_round_trip_ns"] > 0) == (len(allowed) >= 2), r["core_round_trip_ns"]
    # the calling thread's arithmetic rate just before and just after the timed steps
    assert r["cpu_gflops_before"] > 0 and r["cpu_gflops_after"] > 0, r
    systems = r["systems"]
    for name in ("kick_drift_shear", "neighbor_rebuild", "contact_force", "force_accumulate"):
        assert name in systems, systems
    prof = r["profile_ns_per_particle_step"]
    assert sorted(prof) == sorted(systems), (prof, systems)
    assert all(v >= 0 for v in prof.values()) and prof["contact_force"] > 0, prof
    assert r["isolated_runs"] == 3, r
    iso = r["isolated_ns_per_particle_step"]
    assert set(iso) <= set(systems), (iso, systems)
    for name in ("kick_drift_shear", "contact_force", "force_accumulate"):
        assert iso[name] > 0, iso
print("bench: %d cases, %s" % (len(lines), ", ".join(
    "%d thread(s) %.3g particle-steps/s" % (r["threads"], r["particle_steps_per_second"])
    for r in lines)))
PY
if "$bin" --n 256 --isolate -1 > /dev/null 2>&1; then
  echo "--isolate -1 was accepted"
  exit 1
fi
"$machine" --threads 1,2 --kib 64 --seconds 0.01 --per-cpu > "$out"
/usr/bin/python3 - "$out" <<'PY'
import json, os, sys
lines = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
cpus = sorted(os.sched_getaffinity(0))
# the two CPUs' round trip (with two or more), the unpinned cases, then the one-thread cases
# pinned to each CPU in turn (--per-cpu)
assert [(r["test"], r.get("threads"), r.get("cpu")) for r in lines] == (
    [("round_trip", None, None)] if len(cpus) >= 2 else []) + [
    ("arith", 1, None), ("arith", 2, None), ("triad", 1, None), ("triad", 2, None)] + [
    (t, 1, c) for c in cpus for t in ("arith", "triad")], lines
for r in lines:
    rate = {"arith": r.get("gflops"), "triad": r.get("gbs"), "round_trip": r.get("ns")}[r["test"]]
    assert rate > 0, r
assert all(r["kib"] == 64 for r in lines if r["test"] == "triad"), lines
print("machine bench: %d cases" % len(lines))
PY
