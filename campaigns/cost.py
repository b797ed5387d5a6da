#!/usr/bin/python3
"""Projected cost of a campaign from avalanche-bench throughput.

    campaigns/cost.py campaigns/paper/config.yaml BENCH.jsonl [--cores 2]

BENCH.jsonl holds avalanche-bench output lines (one JSON object per case), e.g. from
    for n in 1024 2048 4096 8192 16384; do for mu in 0 0.1; do
      build/release/bench/avalanche-bench --n $n --mu $mu --threads 1 --steps 5000; done; done
A grid point's throughput is the bench's at the same friction class (mu = 0 or mu > 0) and the
nearest N (log-interpolated between measured sizes). Steps are the scene's (transient included);
packing is counted at the frictionless rate. Prints one line per size and the totals.
"""
import argparse
import json
import math
import os
import tomllib

import yaml

import grid  # campaigns/grid.py

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def rate(bench, n, frictional):
    pts = sorted((b["n"], b["particle_steps_per_second"]) for b in bench
                 if (b["mu"] > 0) == frictional and b.get("threads", 1) == 1)
    if not pts:
        raise SystemExit(f"no single-thread bench case with mu {'> 0' if frictional else '= 0'}")
    if n <= pts[0][0]:
        return pts[0][1]
    if n >= pts[-1][0]:
        return pts[-1][1]
    for (n0, r0), (n1, r1) in zip(pts, pts[1:]):
        if n0 <= n <= n1:
            t = (math.log(n) - math.log(n0)) / (math.log(n1) - math.log(n0))
            return math.exp((1 - t) * math.log(r0) + t * math.log(r1))


# Engine defaults (`avalanche keys`) of the keys used here that a scene may leave out.
DEFAULTS = {"transient_strain_step": 0, "transient_strain": 0, "steps": 0, "grow_steps": 20000,
            "relax_steps": 20000}


def scene_value(scene, sets, key):
    if key in sets:
        return float(sets[key])
    section, name = key.split(".")
    value = scene.get(section, {}).get(name)
    return float(DEFAULTS[name] if value is None else value)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("config")
    ap.add_argument("bench")
    ap.add_argument("--cores", type=int, default=2)
    a = ap.parse_args()
    cfg = yaml.safe_load(open(a.config))
    bench = [json.loads(l) for l in open(a.bench) if l.strip().startswith("{")]
    scene_path = cfg["base_scene"]
    scene = tomllib.load(open(scene_path if os.path.isabs(scene_path)
                              else os.path.join(REPO, scene_path), "rb"))
    pts = grid.points(cfg)
    total = 0.0
    print(f"{'N':>7} {'steps':>10} {'s/run mu=0':>11} {'s/run mu>0':>11} "
          f"{'core-h (its runs)':>18}")
    for n in sorted({p[1] for p in pts}):
        sets = dict(cfg.get("set", {}) or {})
        sets.update((cfg.get("set_by_n", {}) or {}).get(n, {}) or {})
        step = scene_value(scene, sets, "shear.strain_step")
        fast = scene_value(scene, sets, "shear.transient_strain_step")
        fast_strain = scene_value(scene, sets, "shear.transient_strain")
        end = scene_value(scene, sets, "shear.strain_end")
        fixed = scene_value(scene, sets, "shear.steps")
        fast_steps = round(fast_strain / fast) if fast > 0 and fast_strain > 0 else 0
        steps = fixed if fixed > 0 else fast_steps + round(
            (end - (fast_strain if fast_steps else 0)) / step)
        pack = scene_value(scene, sets, "packing.grow_steps") + scene_value(
            scene, sets, "packing.relax_steps")
        r0, r1 = rate(bench, n, False), rate(bench, n, True)
        t0 = (steps + pack) * n / r0
        t1 = steps * n / r1 + pack * n / r0
        row = sum(t1 if float(mu) > 0 else t0 for mu, m, _ in pts if m == n)
        total += row
        print(f"{n:>7} {steps:>10.3g} {t0:>11.0f} {t1:>11.0f} {row / 3600:>18.2f}")
    print(f"total: {len(pts)} runs = {total / 3600:.2f} core-hours; "
          f"{total / 3600 / a.cores:.2f} h of wall time on {a.cores} cores (single-thread runs, "
          f"perfect packing of jobs)")


if __name__ == "__main__":
    main()
