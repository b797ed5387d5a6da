#!/usr/bin/python3
"""Runs the avalanche-bench matrix and prints the Markdown table of medians.

    /usr/bin/python3 bench/run_table.py [--bench build/release/bench/avalanche-bench]
                                         [--repeat 3] [--n 1024,8192,65536,1048576] [--quick]

Every (N, mu) packs once; each case (threads x simd) then runs `--repeat` times from the same
sheared state, one JSON line each (kept in --jsonl). The table gives the median of the wall-clock
particle-steps per second, its spread, the median per CPU-second (the same run's CPU time: with
other jobs on the machine wall time stretches, CPU time much less), ns per particle-step and
bytes per particle, then the ratios the targets name. The machine's load average before and
after is printed, since a shared 2-core machine makes the 2-thread figures depend on it.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

# steps, warm-up steps and packing steps per N: the largest system runs shorter.
PLAN = {
    1024: dict(steps=20000, warmup=5000, grow=5000, relax=2000),
    8192: dict(steps=5000, warmup=5000, grow=5000, relax=2000),
    65536: dict(steps=800, warmup=1000, grow=2000, relax=500),
    1048576: dict(steps=60, warmup=60, grow=40, relax=20),
}


def load():
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--bench", default=os.path.join(here, "..", "build", "release", "bench",
                                                    "avalanche-bench"))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--n", default="1024,8192,65536,1048576")
    ap.add_argument("--mu", default="0,0.1")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--simd", default="auto,scalar")
    ap.add_argument("--quick", action="store_true", help="a tenth of the steps (smoke test)")
    ap.add_argument("--jsonl", default="bench-results.jsonl")
    a = ap.parse_args()

    print(f"load average before: {load()}", file=sys.stderr)
    rows = []
    with open(a.jsonl, "w") as out:
        for n in [int(x) for x in a.n.split(",")]:
            p = dict(PLAN.get(n, PLAN[8192]))
            if a.quick:
                p = {k: max(10, v // 10) for k, v in p.items()}
            for mu in a.mu.split(","):
                cmd = [a.bench, "--n", str(n), "--mu", mu, "--threads", a.threads, "--simd",
                       a.simd, "--repeat", str(a.repeat), "--steps", str(p["steps"]),
                       "--warmup", str(p["warmup"]), "--grow-steps", str(p["grow"]),
                       "--relax-steps", str(p["relax"])]
                print(" ".join(cmd), file=sys.stderr)
                res = subprocess.run(cmd, check=True, capture_output=True, text=True)
                for line in res.stdout.splitlines():
                    if line.startswith("{"):
                        out.write(line + "\n")
                        rows.append(json.loads(line))
    print(f"load average after: {load()}", file=sys.stderr)

    groups = {}
    for r in rows:
        groups.setdefault((r["n"], r["mu"], r["threads"], r["simd"]), []).append(r)
    med = {}
    print("| N | mu | threads | simd | particle-steps/s (median) | min - max | per CPU-second, all threads "
          "| ns/particle-step | bytes/particle | runs |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for key in sorted(groups, key=lambda k: (k[0], k[1], k[2], k[3] == "scalar")):
        g = groups[key]
        ps = [r["particle_steps_per_second"] for r in g]
        cpu = statistics.median(r["particle_steps_per_cpu_second"] for r in g)
        m = statistics.median(ps)
        med[key] = (m, cpu)
        n, mu, t, s = key
        print(f"| {n} | {mu:g} | {t} | {s} | {m:.3g} | {min(ps):.3g} - {max(ps):.3g} | "
              f"{cpu:.3g} | {1e9 / m:.1f} | {g[0]['bytes_per_particle']} | {len(g)} |")

    def get(n, mu, t, vec):
        for (kn, kmu, kt, ks), v in med.items():
            if kn == n and abs(kmu - mu) < 1e-12 and kt == t and ((ks != "scalar") == vec):
                return v
        return None

    print()
    print("| ratio (wall-clock medians) | value |")
    print("|---|---|")
    ns = sorted({k[0] for k in med})
    for n in ns:
        for mu in sorted({k[1] for k in med}):
            one, two, sc = get(n, mu, 1, True), get(n, mu, 2, True), get(n, mu, 1, False)
            if one and two:
                print(f"| 2 threads / 1 thread, N = {n}, mu = {mu:g} | {two[0] / one[0]:.2f} |")
            if one and sc:
                print(f"| vectorized / scalar (1 thread), N = {n}, mu = {mu:g} | "
                      f"{one[0] / sc[0]:.2f} (per CPU-second {one[1] / sc[1]:.2f}) |")
    for t in (1, 2):
        for mu in sorted({k[1] for k in med}):
            small, big = get(ns[0], mu, t, True), get(ns[-1], mu, t, True)
            if small and big and ns[0] != ns[-1]:
                print(f"| cost per particle-step N = {ns[-1]} / N = {ns[0]}, {t} thread(s), "
                      f"mu = {mu:g} | {small[0] / big[0]:.2f} (per CPU-second "
                      f"{small[1] / big[1]:.2f}) |")
        for n in ns:
            f, r = get(n, 0.0, t, True), get(n, 0.1, t, True)
            if f and r:
                print(f"| mu = 0 / mu = 0.1 speed, N = {n}, {t} thread(s) | {f[0] / r[0]:.2f} |")


if __name__ == "__main__":
    main()
