#!/usr/bin/python3
"""Projected cost of a campaign from avalanche-bench throughput.

    campaigns/cost.py campaigns/paper/config.yaml BENCH.jsonl [--cores 2]

BENCH.jsonl holds avalanche-bench output lines (one JSON object per case), e.g. from
    for n in 1024 2048 4096 8192 16384; do for mu in 0 0.1; do
      build/release/bench/avalanche-bench --n $n --mu $mu --threads 1 --steps 5000; done; done
A grid point's throughput is the bench's at the same friction class (mu = 0 or mu > 0), the
thread count the config gives its N (`threads_by_n`, default 1) and the nearest N
(log-interpolated between measured sizes). Steps are each point's (its scene with the config's
overrides, campaigns/grid.py; transient included); packing is counted at the frictionless rate.
Prints one line per group (mu, N), with the steps of its last seed, and the totals: core-hours
(a run's wall time times its threads) and the wall time on --cores cores, where a run of as many
threads as cores runs alone and one-thread runs share the cores, each at its bench rate (two
runs side by side may each go slower than one alone: the bench does not measure that).
"""
import argparse
import json
import math
import os
import tomllib

import yaml

import grid  # campaigns/grid.py

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def rate(bench, n, frictional, threads=1):
    pts = sorted((b["n"], b["particle_steps_per_second"]) for b in bench
                 if (b["mu"] > 0) == frictional and b.get("threads", 1) == threads)
    if not pts:
        raise SystemExit(f"no bench case with {threads} thread(s) and mu "
                         f"{'> 0' if frictional else '= 0'}")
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


def point_steps(scene, sets):
    """Shear steps (transient included) and packing steps of one point's scene and overrides."""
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
    return steps, pack


def point_seconds(scene, cfg, bench, mu, n, seed):
    """Wall seconds of one run (shear and packing) at the threads its config gives its N."""
    threads = grid.threads(cfg, n)
    steps, pack = point_steps(scene, grid.point_sets(cfg, mu, n, seed))
    return (steps * n / rate(bench, n, float(mu) > 0, threads)
            + pack * n / rate(bench, n, False, threads))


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
    core_s = alone_s = shared_s = 0.0  # core-seconds; wall seconds of runs alone / sharing
    print(f"{'mu':>7} {'N':>6} {'runs':>4} {'threads':>7} {'steps/run':>10} {'s/run':>8} "
          f"{'core-h (its runs)':>18}")
    groups = grid.groups(cfg)
    for (mu, n), seeds in groups.items():
        t = 0.0  # wall seconds of the group's runs, one after another
        threads = grid.threads(cfg, n)
        for seed in seeds:
            t += point_seconds(scene, cfg, bench, mu, n, seed)
        steps, _ = point_steps(scene, grid.point_sets(cfg, mu, n, seeds[-1]))
        core_s += t * threads
        if threads >= a.cores:
            alone_s += t
        else:
            shared_s += t * threads
        print(f"{mu:>7} {n:>6} {len(seeds):>4} {threads:>7} {steps:>10.3g} "
              f"{t / len(seeds):>8.0f} {t * threads / 3600:>18.2f}")
    runs = sum(len(s) for s in groups.values())
    wall = alone_s + shared_s / a.cores
    print(f"total: {runs} runs = {core_s / 3600:.2f} core-hours; {wall / 3600:.2f} h of wall "
          f"time on {a.cores} cores (runs of {a.cores} or more threads alone, one after another; "
          f"the others sharing the cores, perfectly packed)")


if __name__ == "__main__":
    main()
