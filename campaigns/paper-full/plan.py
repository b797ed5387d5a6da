#!/usr/bin/python3
"""The plan of the paper-full campaign: the strain each group needs, its cost, its progress.

    campaigns/paper-full/plan.py > campaigns/paper-full/README.md   # the plan (generated)
    campaigns/paper-full/plan.py --status out/paper-full/mu0.1      # what is done in a wave
    campaigns/paper-full/plan.py --status-page out/paper-full       # every wave, into STATUS.md

The campaign runs in waves (WAVES: one config each), each short enough to finish within one
working session: only what is committed outlives a session (the machine may be a new one), so a
wave is collected into results/waves/<wave> (results/literal) and committed as soon as it is
done, and a lost machine costs at most the wave in progress.

The strain a group needs follows from the event rates the N = 8192 campaign measured
(campaigns/paper-8192/results/grid.json: events per unit of steady strain, per (mu, N)) and
the protocol's targets (target_events): at least strain 1 of steady state per run, the event
counts the issue names, and the events that resolve the orders of the means it left open. A size that campaign did not run takes the rate of a power law in N
fitted to the measured frictionless sizes. The plan fails (exit 1) when a config gives a group
less strain than it needs; the cost is campaigns/cost.py's, on the bench file BENCH.
"""
import argparse
import datetime
import json
import math
import statistics
import os
import subprocess
import sys

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import common  # noqa: E402  (campaigns/common.py)
import grid  # noqa: E402  (campaigns/grid.py)
import report  # noqa: E402  (campaigns/report.py: the orders of the means)
from common import REPO, fmt  # noqa: E402

WAVES = common.FULL_WAVES  # in the order they run


def wave_config(wave):
    """A wave's config, relative to the repository root."""
    return f"campaigns/paper-full/{wave}.yaml"


CONFIGS = tuple(wave_config(w) for w in WAVES)
MEASURED = "campaigns/paper-8192/results/grid.json"
BENCH = "campaigns/paper/bench-2881087.jsonl"
# The runs' binary: the release build of the commit the campaign was started with (the one the
# bench file measured), frozen in the campaign directory so that every session runs it.
RUN_COMMIT = "2881087"
RUN_BINARY = f"out/paper-full/bin/avalanche-{RUN_COMMIT}-release"
RUN_FLAGS = "CMAKE_BUILD_TYPE=Release (the release preset)"
MIN_STRAIN = 1.0      # steady strain per run: the paper's strain 1 to 2
MARGIN = 1.1          # on a measured rate: the event rate may drift with strain and packing


RESULTS = common.FULL_RESULTS
WAVE_WHAT = {"mu0.1": "mu = 0.1 at N = 8192, three packings",
             "weak": "mu in {1e-4, 1e-3, 1e-2} at N = 8192",
             "mu0": "mu = 0 at N = 8192, three packings",
             "sizes": "mu = 0 at N = 512, 1024, 2048, 4096, 16384",
             "long": "mu = 0.2 at N = 8192 to 1e6 avalanches",
             "literal": "mu = 0.1 by the literal protocol"}


wave_results = common.full_wave_results


def snakemake(wave):
    return (f"snakemake -s campaigns/Snakefile --configfile {wave_config(wave)} "
            f"--directory out/paper-full/{wave} --cores 2 --keep-going "
            f"--config avalanche={RUN_BINARY}")


def target_events(mu, n, measured):
    """Events a group must reach: 1e6 at mu = 0.2 (the count the paper names), 1e5 per size
    at mu = 0 (the finite-size scaling); at mu > 0, at least what resolves each order of the
    mean sizes and intervals that the N = 8192 campaign left unresolved (report.py:
    unresolved_steps, standard errors falling as 1/sqrt(events))."""
    if float(mu) == 0.0:
        return 1e5, "finite-size scaling"
    target, why = 0, ""
    if float(mu) == 0.2 and n == 8192:
        target, why = 1e6, "the paper's count"
    g = measured.get((mu, n))
    if g is not None:
        for keys in report.ORDERS:
            for ka, kb, _, need in report.unresolved_steps(g, keys):
                if need is not None and need > target:
                    target, why = need, f"resolves <{ka}> vs <{kb}>"
    return target, why


def measured_groups():
    """(mu text, N) -> the N = 8192 campaign's group."""
    d = json.load(open(os.path.join(REPO, MEASURED)))
    return {(grid.mu_text(g["mu"]), g["n"]): g for g in d["groups"]}


def measured_rates():
    """(mu text, N) -> events per unit of steady strain in the N = 8192 campaign."""
    return {k: g["events"]["total"] / g["steady_strain"]
            for k, g in measured_groups().items() if g["steady_strain"]}


def power_law(rates):
    """(prefactor, exponent) of rate = A N^x, least squares in log-log over the mu = 0 sizes."""
    pts = [(math.log(n), math.log(r)) for (mu, n), r in rates.items() if float(mu) == 0]
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    x = (sum((a - mx) * (b - my) for a, b in pts) / sum((a - mx) ** 2 for a, _ in pts))
    return math.exp(my - x * mx), x


def rows(config_path, rates, law):
    """One row per group of a config: what it needs and what the config gives."""
    cfg = yaml.safe_load(open(os.path.join(REPO, config_path)))
    out = []
    for (mu, n), seeds in grid.groups(cfg).items():
        sets = grid.point_sets(cfg, mu, n, seeds[0])
        strain = float(sets["shear.strain_end"]) - float(sets["shear.steady_from"])
        rate = rates.get((mu, n))
        source = "measured"
        if rate is None and float(mu) == 0:
            rate, source = law[0] * n ** law[1], "power law in N"
        need = MIN_STRAIN
        events, why = target_events(mu, n, measured_groups())
        if events and rate:
            need = max(need, MARGIN * events / (rate * len(seeds)))
        out.append({"mu": mu, "n": n, "seeds": len(seeds), "rate": rate, "source": source,
                    "events": events, "why": why, "need": need, "strain": strain,
                    "expected": rate * strain * len(seeds) if rate else None,
                    "ok": strain >= need - 1e-9,
                    "protocol": "strain step 1e-7 throughout" if not float(
                        sets.get("shear.transient_strain", 0)) else "fast start"})
    return out


def readme():
    rates = measured_rates()
    law = power_law(rates)
    out = []
    w = out.append
    w("<!-- Generated by campaigns/paper-full/plan.py; do not edit by hand: "
      "tests/app/reproduction_page.sh checks that it is what the script makes. -->")
    w("# paper-full: the paper's full protocol at N = 8192")
    w("")
    collected = [w_ for w_ in WAVES if os.path.isdir(wave_results(w_))]
    started = os.path.exists(os.path.join(HERE, "STATUS.md"))
    w("The campaign of issue 24: N = 8192 at mu in {0, 1e-4, 1e-3, 1e-2, 0.1, 0.2}, each with at "
      "least strain 1 of steady state (a fast start, strain step 1e-5 to strain 0.5, as the "
      "N = 8192 campaign ran), three packings (seeds) at mu = 0 and 0.1, mu = 0.2 long enough for "
      "1e6 avalanches, mu = 0 at N = 512 ... 16384 with at least 1e5 events each, and mu = 0.1 by "
      "the paper's literal protocol (strain step 1e-7 from the packing, events from strain 1 to "
      "2; packing seed 1 as the fast start's first) for the comparison of the two on the page.")
    w("")
    w("It runs in waves, one config each, every one short enough to finish within a working "
      "session (its cost below): only what is committed outlives a session, since the next one "
      "may start on a new machine with no run directory (the first start of this campaign, with "
      "7 of 17 runs done, was lost so). So each wave is collected and committed as soon as it is "
      "done, and a lost machine costs at most the wave in progress: "
      + "; ".join(f"`{w_}.yaml` ({WAVE_WHAT[w_]})" for w_ in WAVES) + ". "
      + ("Collected: " + ", ".join(f"`{w_}`" for w_ in collected) + "."
         if collected else "None is collected yet.")
      + (" `STATUS.md` says what the runs had done when it was last made." if started else ""))
    w("")
    w("## Commands (from the repository root)")
    w("")
    w(f"Every run, in every session, uses one binary: the release build of commit {RUN_COMMIT}, "
      f"frozen as `{RUN_BINARY}` (it is not committed; the first two commands make it again). "
      "The collection fits the other size units and the stability windows with it too, so that "
      "every fit on the page comes from the same analysis code. Per wave (`WAVE` one of "
      + ", ".join(f"`{w_}`" for w_ in WAVES) + "), one wave at a time:")
    w("")
    w("```sh")
    w(f"git worktree add ../avalanche-{RUN_COMMIT} {RUN_COMMIT} && (cd ../avalanche-{RUN_COMMIT} "
      "&& cmake --preset release && cmake --build build/release -j2 --target avalanche)")
    w(f"mkdir -p out/paper-full/bin && cp ../avalanche-{RUN_COMMIT}/build/release/app/avalanche "
      f"{RUN_BINARY}")
    w(snakemake("WAVE"))
    w("campaigns/paper-full/plan.py --status out/paper-full/WAVE "
      "--config campaigns/paper-full/WAVE.yaml   # what is done")
    w("campaigns/paper-full/plan.py --status-page out/paper-full   # every wave, into STATUS.md")
    w(f"campaigns/report.py --collect out/paper-full/WAVE {RESULTS}/waves/WAVE \\")
    w(f"    --config campaigns/paper-full/WAVE.yaml --binary {RUN_BINARY} \\")
    w(f"    --commit {RUN_COMMIT} --build-flags \"{RUN_FLAGS}\" \\")
    w(f"    --command \"{snakemake('WAVE')}\" \\")
    w("    --size-units k_n pressure --stability   # the literal wave into results/literal")
    w("```")
    w("")
    w("Once every wave is collected (from the committed results alone: no run file is read; the "
      "merge fits the finite-size scaling over the waves' groups together with `avalanche fss` of "
      "this checkout's build, `build/release/app/avalanche`, which the frozen binary predates; "
      "the same commands with the waves collected so far make the page before, marked as not "
      "complete):")
    w("")
    w("```sh")
    w(f"campaigns/report.py --merge {RESULTS} "
      + " ".join(f"{RESULTS}/waves/{w_}" for w_ in WAVES if w_ != "literal"))
    w(f"campaigns/report.py {RESULTS} > docs/REPRODUCTION.md")
    w("```")
    w("")
    w("Within a session: the same snakemake command continues a wave. A run that was stopped "
      "(killed, a time limit's SIGTERM) left `runs/mu<mu>_n<N>/seed<s>.part.h5` with its last "
      "checkpoint, and `campaigns/run_point.sh` continues it with `avalanche run --restart`; "
      "finished runs are not rerun. A snakemake that was killed leaves its directory locked "
      "(`LockException: Directory cannot be locked`): run the same command once with `--unlock` "
      "added, then again without it. A finished run is continued to a longer strain with "
      "`avalanche run --restart RUN --set shear.strain_end=...`. The run files stay in "
      "`out/paper-full/WAVE` (not committed: tens of MB per run); "
      "what is committed is what `--collect` writes: small summaries, and figures.h5 (the part of "
      "the grid's STATS.h5 that the figures draw).")
    w("")
    w("## The strain each group needs")
    w("")
    w(f"Event rates from `{MEASURED}` (events per unit of steady strain, one run); for sizes "
      f"it did not run, rate = {fmt(law[0])} N^{fmt(law[1])} fitted to its mu = 0 sizes. "
      f"Needed: at least strain {fmt(MIN_STRAIN)} of steady state per run, and {fmt(MARGIN)} "
      "times the target count over the rate, split over the seeds.")
    w("")
    w("| config | mu | N | seeds | protocol | events per strain | target events | "
      "strain needed per run | config's strain per run | expected events | |")
    w("|---|---|---|---|---|---|---|---|---|---|---|")
    bad = []
    for path in CONFIGS:
        for r in rows(path, rates, law):
            w(f"| `{os.path.basename(path)}` | {r['mu']} | {r['n']} | {r['seeds']} | "
              f"{r['protocol']} | {fmt(r['rate'])} ({r['source']}) | "
              f"{fmt(r['events'], 2) + ' (' + r['why'] + ')' if r['events'] else '-'} | "
              f"{fmt(r['need'])} | "
              f"{fmt(r['strain'])} | {fmt(r['expected'])} | {'ok' if r['ok'] else 'TOO SHORT'} |")
            if not r["ok"]:
                bad.append(f"{path}: mu = {r['mu']}, N = {r['n']}")
    w("")
    w(f"## Cost (`campaigns/cost.py CONFIG {BENCH}`)")
    w("")
    w(f"On the throughput of that bench file (commit {RUN_COMMIT}'s engine, the one the campaign "
      "runs: per (N, mu, threads) the median of three avalanche-bench runs of 5000 steps on an "
      "idle machine; one thread at 05:49 UTC, two threads at N = 8192 and 16384 at 09:28 UTC "
      "with the campaign paused), each run at the threads its config gives its N.")
    w("")
    bench = bench_lines()
    speedup = [f"{fmt(r2['particle_steps_per_second'] / r1['particle_steps_per_second'])} "
               f"(N = {r2['n']}, mu = {fmt(r2['mu'])})"
               for r2 in bench if r2.get("threads") == 2
               for r1 in bench if r1.get("threads", 1) == 1
               and (r1["n"], r1["mu"]) == (r2["n"], r2["mu"])]
    longest = max((run_seconds(p, bench) for path in CONFIGS for p in points(path)))
    ratios = sorted(production_ratios(bench))
    w(f"The longest single run takes {fmt(longest[0] / 3600)} h on {longest[3]} thread(s) "
      f"(mu = {longest[1]}, N = {longest[2]}). Every run of N >= 8192 runs on two threads (the "
      "same bits as one), one at a time, so that a wave's runs finish one by one with no core "
      "idle at its end. Two threads against one in the file: " + ", ".join(speedup) + " (the "
      "two sittings hours apart, on a host with slow and quiet periods)."
      + (f" In production the collected waves' {len(ratios)} timed two-thread runs went "
         f"{fmt(statistics.median(ratios))} ({fmt(ratios[0])} - {fmt(ratios[-1])}) times the "
         "file's rate at their N, mu and threads (steps over wall time, each run's pauses and "
         "the other work on the machine included, collect.py's walls.json)" if ratios else "")
      + ".")
    w("")
    for path in CONFIGS:
        res = subprocess.run([sys.executable, os.path.join(REPO, "campaigns", "cost.py"),
                              os.path.join(REPO, path), os.path.join(REPO, BENCH)],
                             check=True, capture_output=True, text=True)
        w(f"`{os.path.basename(path)}`:")
        w("")
        w("```")
        w(res.stdout.rstrip())
        w("```")
        w("")
    return "\n".join(out), bad


def points(path):
    cfg = yaml.safe_load(open(os.path.join(REPO, path)))
    return [(cfg, mu, n, seed) for mu, n, seed in grid.points(cfg)]


def bench_lines():
    return [json.loads(l) for l in open(os.path.join(REPO, BENCH)) if l.strip()]


def run_seconds(point, bench):
    """(wall seconds, mu, N, threads) of one run of a config at cost.py's throughput on bench."""
    import tomllib

    import cost  # campaigns/cost.py

    cfg, mu, n, seed = point
    scene = tomllib.load(open(common.repo_path(cfg["base_scene"]), "rb"))
    return cost.point_seconds(scene, cfg, bench, mu, n, seed), mu, n, grid.threads(cfg, n)


def production_ratios(bench):
    """Per timed run of the collected waves on two threads: its rate as run (shear and packing
    steps over its wall time, pauses and other work on the machine included) over the bench
    file's at its N, mu and threads."""
    import cost  # campaigns/cost.py

    out = []
    for wave in WAVES:
        walls = os.path.join(wave_results(wave), "walls.json")
        if not os.path.exists(walls):
            continue
        cfg = yaml.safe_load(open(os.path.join(REPO, wave_config(wave))))
        for r in json.load(open(walls))["runs"].values():
            threads = grid.threads(cfg, r["n"])
            if threads != 2 or r.get("sessions_unrecorded") or not r.get("wall_s"):
                continue
            steps = r["shear_steps"] + r.get("packing_steps", 0)
            out.append(r["n"] * steps / r["wall_s"]
                       / cost.rate(bench, r["n"], r["mu"] > 0, threads))
    return out


def run_states(run_dir, config):
    """Per point of a config: (mu, N, seed, state, strain reached, strain_end, events); state is
    done, stopped (a checkpointed part file), running (read while its writer has it open:
    the last flushed rows) or not started."""
    import h5py

    cfg = yaml.safe_load(open(common.repo_path(config)))
    rows = []
    for mu, n, seed in grid.points(cfg):
        base = os.path.join(run_dir, "runs", f"mu{mu}_n{n}", f"seed{seed}")
        end = float(grid.point_sets(cfg, mu, n, seed)["shear.strain_end"])
        state, reached, events = "not started", 0.0, 0
        for path, what in ((base + ".h5", "done"), (base + ".part.h5", "stopped")):
            if not os.path.exists(path):
                continue
            try:
                f = h5py.File(path, "r")
            except BlockingIOError:  # HDF5's lock: its `avalanche run` has it open
                what = "running"
                try:  # the rows it last flushed (no lock: it is being written)
                    f = h5py.File(path, "r", locking=False)
                except OSError:
                    f = None
            if f is None:
                state = what
                break
            with f:  # a part file made just before a stop may hold no series yet
                s = f["series/strain"] if "series/strain" in f else None
                reached = float(s[-1]) if s is not None and s.shape[0] else 0.0
                events = int(f["avalanches/total/size"].shape[0]) if (
                    "avalanches/total/size" in f) else 0
            state = what
            break
        rows.append((mu, n, seed, state, reached, end, events))
    return rows


def status(run_dir, config):
    """Per point of a config: done / stopped at strain X / running / not started."""
    for mu, n, seed, state, reached, end, events in run_states(run_dir, config):
        text = state if state == "not started" else (
            f"{state} at strain {reached:.4g} of {end:g}, {events} events")
        print(f"mu = {mu:>7} N = {n:>6} seed {seed}: {text}")


def status_page(dirs, argv):
    """The Markdown of what is done in each (run directory, config), for STATUS.md."""
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    out = ["<!-- Generated by campaigns/paper-full/plan.py --status-page; a snapshot of the run "
           "directories named below, which are not committed. -->",
           "# paper-full: what is done", "",
           f"As of {stamp}, at commit `{common.commit_of(REPO)}`; made with", "", "```sh",
           "campaigns/paper-full/plan.py " + " ".join(argv), "```", "",
           "The runs continue from these states with the commands of `README.md` (a stopped run "
           "from its part file's last checkpoint; a running one from its last checkpoint if the "
           "session ends). Strain is the box strain reached (of the run's end); events are the "
           "total avalanches recorded so far.", ""]
    for run_dir, config in dirs:
        wave = os.path.splitext(os.path.basename(config))[0]
        res = wave_results(wave) if common.repo_rel(config) in CONFIGS else None
        if res and os.path.exists(os.path.join(res, "grid.json")):
            groups = json.load(open(os.path.join(res, "grid.json")))["groups"]
            out += [f"## `{common.repo_rel(config)}`: collected", "",
                    f"Collected into `{common.repo_rel(res)}` (committed): "
                    f"{sum(len(g['runs']) for g in groups)} runs in {len(groups)} groups, "
                    f"{sum(g['events']['total'] for g in groups)} events. A first look (SPEC's "
                    "unit of S; the page, once every wave is in, compares them with the paper):",
                    "", "| mu | N | runs | steady strain (runs summed) | events | <S> (se) | "
                    "tau, MLE in its window (95%) | window | <T> (se) |",
                    "|---|---|---|---|---|---|---|---|---|"]
            for g in groups:
                fit, m = g["fits"].get("S") or {}, g["means"]
                ci = fit.get("ci95_mle") or [None, None]
                out.append(f"| {g['mu']:g} | {g['n']} | {len(g['runs'])} | "
                           f"{fmt(g['steady_strain'])} | {g['events']['total']} | "
                           f"{fmt(m['S']['mean'])} ({fmt(m['S']['se'], 2)}) | "
                           f"{fmt(fit.get('exponent_mle'))} ({fmt(ci[0])} - {fmt(ci[1])}) | "
                           + " - ".join(common.decade(x) for x in fit.get("window") or []) + " | "
                           f"{fmt(m['T']['mean'])} ({fmt(m['T']['se'], 2)}) |")
            out.append("")
            continue
        if not os.path.isdir(run_dir):
            out += [f"## `{common.repo_rel(config)}`: not started", "",
                    f"No run directory `{os.path.normpath(run_dir)}` on this machine and no "
                    "collected results.", ""]
            continue
        rows = run_states(run_dir, config)
        done = sum(1 for r in rows if r[3] == "done")
        need = sum(r[5] for r in rows)
        reached = sum(min(r[4], r[5]) for r in rows)
        bins = sorted(os.listdir(os.path.join(run_dir, "bin"))) if os.path.isdir(
            os.path.join(run_dir, "bin")) else []
        out += [f"## `{common.repo_rel(config)}` in `{os.path.normpath(run_dir)}`", "",
                f"{done} of {len(rows)} runs done; strain {reached:.3g} of {need:.3g} "
                f"({100 * reached / need:.0f}%) summed over the runs"
                + ("; the runs' binary: " + ", ".join(f"`bin/{b}`" for b in bins)
                   if bins else "") + ".", "",
                "| mu | N | seed | state | strain | of | events |",
                "|---|---|---|---|---|---|---|"]
        for mu, n, seed, state, r, end, events in rows:
            out.append(f"| {mu} | {n} | {seed} | {state} | {r:.4g} | {end:g} | {events} |")
        out.append("")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--status", metavar="RUN_DIR", help="what is done in a campaign directory")
    ap.add_argument("--config", help="the config RUN_DIR runs (--status; default: the wave "
                                     "RUN_DIR is named after)")
    ap.add_argument("--status-page", nargs="+", metavar="RUN_DIR=CONFIG",
                    help="write STATUS.md: what is done in each run directory (with its config); "
                         "one ROOT: every wave, in ROOT/<wave>")
    ap.add_argument("--out", default=os.path.join(HERE, "STATUS.md"),
                    help="where --status-page writes (default campaigns/paper-full/STATUS.md)")
    a = ap.parse_args()
    if a.status_page:
        if len(a.status_page) == 1 and "=" not in a.status_page[0]:  # the root of the waves
            root = a.status_page[0]
            a.status_page = [f"{os.path.join(root, w)}={c}" for w, c in zip(WAVES, CONFIGS)]
        dirs = [tuple(d.split("=", 1)) for d in a.status_page]
        if any(len(d) != 2 for d in dirs):
            ap.error("--status-page takes RUN_DIR=CONFIG pairs")
        argv = [x for x in sys.argv[1:] if x != "--out" and x != a.out]
        text = status_page(dirs, argv)  # before opening: its stamp checks the tree, STATUS.md too
        with open(a.out, "w") as f:
            f.write(text + "\n")
        return
    if a.status:
        wave = os.path.basename(os.path.normpath(a.status))
        status(a.status, a.config or wave_config(wave))
        return
    text, bad = readme()
    sys.stdout.write(text + "\n")
    if bad:
        sys.exit("plan.py: too little strain for " + "; ".join(bad))


if __name__ == "__main__":
    main()
