#!/usr/bin/python3
"""Runs avalanche-bench and writes the Markdown of its medians: the matrix, or A B A B runs.

Matrix (the page bench/RESULTS.md and the README's throughput table):

    /usr/bin/python3 bench/run_table.py [--bench build/release/bench/avalanche-bench] [--repeat 3]
        [--n 1024,8192,65536,1048576] [--mu 0,0.1] [--threads 1,2] [--simd auto,scalar] [--quick]
        [--out bench/RESULTS.md] [--readme README.md] [--jsonl bench-results.jsonl]

Every (N, mu) packs once; each case (threads x simd) then runs `--repeat` times from the same
sheared state, one JSON line each (kept in --jsonl). The table gives the median of the wall-clock
particle-steps per second, its spread, the median per CPU-second, ns per particle-step and bytes
per particle, then the ratios the targets name, then the per-system profile (`--profile`, N =
8192, mu = 0.1, 1 and 2 threads). `--readme` rewrites the block between `<!-- bench-table -->` and
`<!-- /bench-table -->`.

A/B (a before/after claim):

    /usr/bin/python3 bench/run_table.py --ab BIN_A BIN_B [--n 8192] [--mu 0.1] [--threads 1,2]
        [--simd auto] [--repeat 5] [--profile] [--out-ab FILE]

runs A, B, A, B, ... (`--repeat` pairs), each run a separate process with the same packing flags,
and gives the medians of A and B, the ratio of the medians B/A with the min - max of the ratio
within each pair, and the load of every run.

Every page names the command, the commits (of this tree and of each binary's build tree), the
time span and the load; every result carries the bench's own load record (`other_cpu_cores`,
`competing_processes`, `loaded`), and a page with a loaded result says it is not a measurement.
Every page also gives the two CPUs' round trip (`core_round_trip_ns`) and the CPU speed probe
around each run (`cpu_gflops_before`, `cpu_gflops_after`): a run whose probe fell below 90% of the
sitting's median is marked slowed, since a tenant beside the vCPU does not show in the load.
"""
import argparse
import datetime
import json
import os
import re
import shlex
import statistics
import subprocess
import sys
import textwrap

# steps, warm-up steps and packing steps per N: the largest system runs shorter.
PLAN = {
    1024: dict(steps=20000, warmup=5000, grow=5000, relax=2000),
    8192: dict(steps=5000, warmup=5000, grow=5000, relax=2000),
    65536: dict(steps=800, warmup=1000, grow=2000, relax=500),
    1048576: dict(steps=60, warmup=60, grow=40, relax=20),
}
PROFILE_N, PROFILE_MU = 8192, "0.1"  # the per-system profile of the matrix page
MARK_BEGIN, MARK_END = "<!-- bench-table -->", "<!-- /bench-table -->"
HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
# Defaults per mode: the matrix covers the sizes, a comparison the paper's case.
DEFAULTS = {
    "matrix": dict(n="1024,8192,65536,1048576", mu="0,0.1", threads="1,2", simd="auto,scalar",
                   repeat=3),
    "ab": dict(n="8192", mu="0.1", threads="1,2", simd="auto", repeat=5),
}


# ------------------------------------------------------------------------ the machine, the trees


def git(tree, *args):
    """Output of a git command in `tree`, or None outside a work tree."""
    r = subprocess.run(["git", "-C", tree, *args], capture_output=True, text=True)
    return r.stdout.strip() if r.returncode == 0 else None


def commit_of(tree):
    """Short commit of HEAD, with -dirty if a tracked file differs from it; None if no git tree."""
    c = git(tree, "rev-parse", "--short", "HEAD")
    if c is None:
        return None
    clean = subprocess.run(["git", "-C", tree, "diff", "--quiet", "HEAD"]).returncode == 0
    return c if clean else c + "-dirty"


def rel(path):
    """A path as the page names it: relative to this repository."""
    return os.path.relpath(os.path.abspath(path), REPO)


def cmake_cache(binary):
    """CMakeCache.txt entries of the build dir holding `binary` (searched upwards), or {}."""
    d = os.path.dirname(os.path.abspath(binary))
    while d != os.path.dirname(d):
        f = os.path.join(d, "CMakeCache.txt")
        if os.path.exists(f):
            out = {}
            with open(f) as fh:
                for line in fh:
                    m = re.match(r"^([A-Za-z_]+):[A-Z]+=(.*)$", line.rstrip("\n"))
                    if m:
                        out[m.group(1)] = m.group(2)
            return out
        d = os.path.dirname(d)
    return {}


def describe_binary(binary):
    """How the page names a bench binary: path in its build tree, the tree's commit, the build
    type and when it was built; a warning when the binary is older than that commit."""
    cache = cmake_cache(binary)
    home = cache.get("CMAKE_HOME_DIRECTORY")
    commit = commit_of(home) if home else None
    built = datetime.datetime.fromtimestamp(os.path.getmtime(binary), datetime.timezone.utc)
    where = os.path.relpath(os.path.abspath(binary), home) if commit else rel(binary)
    text = f"`{where}`" + (f" of tree `{commit}`" if commit else "")
    text += f", {cache.get('CMAKE_BUILD_TYPE') or 'build type unknown'}, built {stamp(built)}"
    if commit:
        committed = git(home, "log", "-1", "--format=%ct")
        if committed and built.timestamp() < int(committed):
            text += " (**older than that commit: it may not be built from it**)"
    return dict(name=commit or where, text=text)


def para(text):
    """A Markdown paragraph wrapped at 100 columns, as the repository's pages are."""
    return textwrap.fill(text, 100, break_long_words=False, break_on_hyphens=False)


def stamp(t):
    return t.strftime("%Y-%m-%d %H:%M:%S UTC")


def now():
    return datetime.datetime.now(datetime.timezone.utc)


def loadavg():
    return " / ".join(f"{x:.2f}" for x in os.getloadavg())


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def command_line():
    """This script's command line, every path in it relative to the repository."""
    words = ["/usr/bin/python3", rel(sys.argv[0])]
    for w in sys.argv[1:]:
        words.append(rel(w) if not w.startswith("-") and (os.path.isabs(w) or os.path.exists(w))
                     else w)
    return " ".join(shlex.quote(w) for w in words)


# ---------------------------------------------------------------------------- running the bench


def plan_for(n, a):
    p = dict(PLAN.get(n, PLAN[8192]))
    if a.quick:
        p = {k: max(10, v // 10) for k, v in p.items()}
    for key, value in (("steps", a.steps), ("warmup", a.warmup), ("grow", a.grow_steps),
                       ("relax", a.relax_steps)):
        if value:
            p[key] = value
    return p


def run_bench(binary, n, mu, threads, simd, repeat, a, profile, log, tag=None):
    """One avalanche-bench process; its JSON lines, each with `tag` merged in, also kept in log."""
    p = plan_for(n, a)
    cmd = [binary, "--n", str(n), "--mu", mu, "--threads", threads, "--simd", simd, "--repeat",
           str(repeat), "--steps", str(p["steps"]), "--warmup", str(p["warmup"]), "--grow-steps",
           str(p["grow"]), "--relax-steps", str(p["relax"])] + (["--profile"] if profile else [])
    print(" ".join(cmd), file=sys.stderr)
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"{cmd[0]} failed ({res.returncode}): {res.stderr.strip()}")
    rows = [dict(json.loads(line), **(tag or {})) for line in res.stdout.splitlines()
            if line.startswith("{")]
    for r in rows:
        log.write(json.dumps(r) + "\n")
    return rows


def packing_note(ns, a):
    parts = [f"N = {n}: {p['grow']} growth + {p['relax']} relaxation steps, {p['warmup']} "
             f"sheared warm-up, {p['steps']} timed" for n in ns for p in [plan_for(n, a)]]
    return "; ".join(parts)


# ---------------------------------------------------------------------------- medians and load


def key(r):
    return (r["n"], r["mu"], r["threads"], r["simd"])


def key_order(k):
    return (k[0], k[1], k[2], k[3] == "scalar")


def group(rows):
    g = {}
    for r in rows:
        g.setdefault(key(r), []).append(r)
    return g


def median(rows, field):
    return statistics.median(r[field] for r in rows)


def is_loaded(r):
    """True, False, or None where the bench did not record its load (an older binary)."""
    return r.get("loaded")


def load_cell(rows):
    """The load column of a row of medians: loaded runs out of all, other processes' cores."""
    known = [r for r in rows if is_loaded(r) is not None]
    if not known:
        return "**not recorded**"
    bad = sum(1 for r in known if r["loaded"])
    cores = max(r["other_cpu_cores"] for r in known)
    text = f"{bad}/{len(rows)} loaded, others <= {cores:.2f} cores"
    slow = sum(1 for r in rows if r.get("slowed"))
    if any(r.get("slowed") is not None for r in rows):
        text += f", {slow} slowed"
    return f"**{text}**" if bad or slow or len(known) < len(rows) else text


def cpus_cell(rows):
    """The CPUs the runs' calling threads ran their timed steps on ("-": not recorded). A one-
    thread figure is that CPU's: a virtual machine's CPUs need not be alike
    (avalanche-machine-bench --per-cpu)."""
    seen = sorted({c for r in rows for c in r.get("cpus", [])})
    return ", ".join(str(c) for c in seen) if seen else "-"


def command_name(process):
    """"cc1plus[1234]" -> "cc1plus"."""
    return re.sub(r"\[\d+\]$", "", process)


def processes(names):
    """Competing processes by command name and count: "cc1plus x3, ninja"."""
    counts = {}
    for p in names:
        counts[command_name(p)] = counts.get(command_name(p), 0) + 1
    return ", ".join(n + (f" x{c}" if c > 1 else "") for n, c in sorted(counts.items()))


def load_verdict(rows):
    """The page's plain statement on whether its results measure this code."""
    bad = [r for r in rows if is_loaded(r)]
    unknown = [r for r in rows if is_loaded(r) is None]
    cores = max((r["other_cpu_cores"] for r in rows if is_loaded(r) is not None), default=0.0)
    paused = sorted({command_name(p) for r in rows for p in r.get("paused_processes", [])})
    if not bad and not unknown:
        return para(f"**Load: none.** All {len(rows)} results were taken with no competing project "
                    f"process and other processes using at most {cores:.2f} cores during any case"
                    + (f" (stopped with SIGSTOP for the measurement: {', '.join(paused)})"
                       if paused else "") + ".")
    seen = sorted({command_name(p) for r in bad for p in r["competing_processes"]})
    return para(f"**This page is not a measurement.** Loaded results (other processes used the CPU "
                f"or project processes ran): {len(bad)} of {len(rows)} (other processes used up "
                f"to {cores:.2f} cores during a case"
                + (f"; seen: {', '.join(seen)}" if seen else "") + ")"
                + (f"; results with no load record (a bench binary older than the load check): "
                   f"{len(unknown)}" if unknown else "")
                + ". Rerun on an idle machine before quoting any figure.")


def placement_note(rows):
    """The two CPUs' distance over the runs: a two-thread figure is its placement's."""
    trips = [r["core_round_trip_ns"] for r in rows if r.get("core_round_trip_ns")]
    if not trips:
        return para("Core-to-core round trip: not recorded (a bench binary older than "
                    "`core_round_trip_ns`, or one CPU).")
    return para(f"Core-to-core round trip of a cache line, taken before every case "
                f"(`core_round_trip_ns`, bench/core_round_trip.hpp): {min(trips):.0f} - "
                f"{max(trips):.0f} ns, median {statistics.median(trips):.0f}, over "
                f"{len(trips)} of the {len(rows)} runs. The hypervisor places the two vCPUs and "
                "may move them while the machine runs: a two-thread figure is that placement's "
                "(bench/ab/last-block-wait.md measured one such move).")


# A run is "slowed" when its CPU probe fell below this share of the sitting's median probe. The
# median, not the best: one lucky probe would mark every other run (at 98783fa the best of 20 runs
# was 17.7 GFlop/s and every run fell below 90% of it).
SLOWED_SHARE = 0.9


def probe_of(r):
    """A run's lower CPU probe around its timed steps (GFlop/s), or None: not recorded."""
    got = [r[f] for f in ("cpu_gflops_before", "cpu_gflops_after") if r.get(f)]
    return min(got) if got else None


def probes(rows):
    """The runs' lower CPU probes (GFlop/s), of those that recorded one."""
    return [p for p in map(probe_of, rows) if p is not None]


def median_probe(rows):
    """The median of the sitting's runs' lower CPU probes (GFlop/s), or None: none recorded."""
    got = probes(rows)
    return statistics.median(got) if got else None


def mark_slowed(rows):
    """Sets each run's "slowed": its CPU ran below SLOWED_SHARE of the sitting's (these rows')
    median probe; None where the run has no probe."""
    typical = median_probe(rows)
    for r in rows:
        p = probe_of(r)
        r["slowed"] = None if p is None else p < SLOWED_SHARE * typical


def probe_cell(r):
    """A run's CPU probes, before / after, bold and marked when the run was slowed."""
    if probe_of(r) is None:
        return "-"
    text = f"{r['cpu_gflops_before']:.1f} / {r['cpu_gflops_after']:.1f}"
    return f"**{text} slowed**" if r.get("slowed") else text


def probe_correlations(rows):
    """Per case of four or more probed runs, the correlation of its rates with the probe: near 1,
    the case's spread is the CPU's speed, not the code's."""
    out = []
    for k, g in sorted(group([r for r in rows if probe_of(r) is not None]).items(),
                       key=lambda kv: key_order(kv[0])):
        rates = [r["particle_steps_per_second"] for r in g]
        speeds = probes(g)
        if len(g) >= 4 and len(set(rates)) > 1 and len(set(speeds)) > 1:
            out.append(f"N = {k[0]}, mu = {k[1]:g}, {thread_label(k[2])}, {k[3]}: "
                       f"{statistics.correlation(speeds, rates):.2f} over {len(g)} runs")
    return (" Correlation of a case's particle-steps/s with its runs' probe: " + "; ".join(out)
            + ".") if out else ""


def speed_note(rows):
    """The CPU's own speed around the runs: what a neighbouring tenant takes does not show in
    /proc, only as a slower CPU."""
    got = probes(rows)
    if not got:
        return para("CPU speed probe: not recorded (a bench binary older than "
                    "`cpu_gflops_before`).")
    slow = [r for r in rows if r.get("slowed")]
    return para(f"CPU speed probe of the calling thread just before and just after every timed "
                f"run (`cpu_gflops_before`, `cpu_gflops_after`, bench/cpu_speed.hpp): the lower "
                f"of the two {min(got):.1f} - {max(got):.1f} GFlop/s, median "
                f"{median_probe(rows):.1f}, over {len(got)} of the {len(rows)} runs; "
                + (f"{len(slow)} run(s) below {SLOWED_SHARE:.0%} of that median: slowed by "
                   "something outside the machine, which the load check cannot see (their rows say "
                   "so)." if slow else f"none below {SLOWED_SHARE:.0%} of that median.")
                + probe_correlations(rows))


def header(title, tree, binaries, t0, t1, load0, load1):
    """The lines every page opens with: command, commits, binaries, time span, machine, load."""
    out = [f"# {title}", "", "Made with", "", "```sh", command_line(), "```", "",
           f"- tree: `{tree or 'not a git tree'}`"]
    out += [f"- bench{label}: {d['text']}" for label, d in binaries]
    out += [f"- time: {stamp(t0)} to {stamp(t1)} ({(t1 - t0).total_seconds():.0f} s wall)",
            f"- machine: {cpu_model()}, {os.cpu_count()} logical CPUs",
            f"- load average (1 / 5 / 15 min): before {load0}, after {load1}", ""]
    return out


def profile_table(columns):
    """ns per particle-step per system: one column per (label, rows), median over the rows."""
    cols = [(label, rows) for label, rows in columns if rows and all(
        "profile_ns_per_particle_step" in r for r in rows)]
    if not cols:
        return ["(no profile)"]
    # Every column's systems in plan order: two binaries' plans may name different systems (a
    # system one of them does not run shows as "-" there, not as 0).
    systems = []
    for _, rows in cols:
        names = rows[0].get("systems") or sorted(rows[0]["profile_ns_per_particle_step"])
        at = 0
        for s in names:
            if s in systems:
                at = systems.index(s) + 1
            else:
                systems.insert(at, s)
                at += 1
    prof = [{s: statistics.median(r["profile_ns_per_particle_step"][s] for r in rows)
             for s in systems if s in rows[0]["profile_ns_per_particle_step"]}
            for _, rows in cols]
    out = ["| system | " + " | ".join(label for label, _ in cols) + " |",
           "|---|" + "---|" * len(cols)]
    for s in systems:
        out.append(f"| {s} | " + " | ".join(f"{p[s]:.2f}" if s in p else "-" for p in prof)
                   + " |")
    out.append("| sum of systems | " + " | ".join(f"{sum(p.values()):.1f}" for p in prof) + " |")
    out.append("| whole step (timed run, 1e9 / particle-steps/s) | " + " | ".join(
        f"{1e9 / median(rows, 'particle_steps_per_second'):.1f}" for _, rows in cols) + " |")
    return out


def sci(x):
    """3 significant digits as the README writes them: 3.53e7."""
    m, e = f"{x:.2e}".split("e")
    return f"{m}e{int(e)}"


def thread_label(t):
    return f"{t} thread" + ("s" if t != 1 else "")


# ---------------------------------------------------------------------------- the matrix


def matrix_tables(groups):
    """The table of medians and the ratios the targets name."""
    med = {}
    out = ["| N | mu | threads | simd | particle-steps/s (median) | min - max | per CPU-second, "
           "all threads | ns/particle-step | bytes/particle | runs | load | CPUs |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for k in sorted(groups, key=key_order):
        g = groups[k]
        ps = [r["particle_steps_per_second"] for r in g]
        m, cpu = statistics.median(ps), median(g, "particle_steps_per_cpu_second")
        med[k] = (m, cpu)
        n, mu, t, s = k
        out.append(f"| {n} | {mu:g} | {t} | {s} | {m:.3g} | {min(ps):.3g} - {max(ps):.3g} | "
                   f"{cpu:.3g} | {1e9 / m:.1f} | {g[0]['bytes_per_particle']} | {len(g)} | "
                   f"{load_cell(g)} | {cpus_cell(g)} |")

    def get(n, mu, t, vec):
        for (kn, kmu, kt, ks), v in med.items():
            if kn == n and abs(kmu - mu) < 1e-12 and kt == t and ((ks != "scalar") == vec):
                return v
        return None

    out += ["", "| ratio (wall-clock medians) | value |", "|---|---|"]
    ns, mus = sorted({k[0] for k in med}), sorted({k[1] for k in med})
    for n in ns:
        for mu in mus:
            one, two, sc = get(n, mu, 1, True), get(n, mu, 2, True), get(n, mu, 1, False)
            if one and two:
                out.append(f"| 2 threads / 1 thread, N = {n}, mu = {mu:g} | "
                           f"{two[0] / one[0]:.2f} |")
            if one and sc:
                out.append(f"| vectorized / scalar (1 thread), N = {n}, mu = {mu:g} | "
                           f"{one[0] / sc[0]:.2f} (per CPU-second {one[1] / sc[1]:.2f}) |")
    for t in (1, 2):
        for mu in mus:
            small, big = get(ns[0], mu, t, True), get(ns[-1], mu, t, True)
            if small and big and ns[0] != ns[-1]:
                out.append(f"| cost per particle-step N = {ns[-1]} / N = {ns[0]}, "
                           f"{thread_label(t)}, mu = {mu:g} | {small[0] / big[0]:.2f} (per "
                           f"CPU-second {small[1] / big[1]:.2f}) |")
        for n in ns:
            f, r = get(n, 0.0, t, True), get(n, 0.1, t, True)
            if f and r:
                out.append(f"| mu = 0 / mu = 0.1 speed, N = {n}, {thread_label(t)} | "
                           f"{f[0] / r[0]:.2f} |")
    return out


def readme_block(groups, a, t0, tree):
    """The README's table: one row per (N, mu), one column per (threads, simd dispatched)."""
    cases = sorted({(k[2], k[3]) for k in groups}, key=lambda c: (c[0], c[1] == "scalar"))
    rows = sorted({(k[0], k[1]) for k in groups})
    loaded = [r for g in groups.values() for r in g if is_loaded(r) is not False]
    text = ("Particle-steps per second of the whole step in the sheared steady state (the paper's "
            f"dt = 0.1 and strain step 1e-7, avalanche tracking on), medians of {a.repeat} run(s) "
            f"on {cpu_model()} ({os.cpu_count()} logical CPUs), tree `{tree}`, "
            f"{t0.strftime('%Y-%m-%d')}; `simd` is the kernel actually dispatched; the command, "
            "the load and the profile are in [bench/RESULTS.md](bench/RESULTS.md), with the CPU "
            "each (N, mu)'s one-thread runs ran on and what one thread gets on each CPU")
    text += (f". **{len(loaded)} results were loaded or carry no load record (marked *): not a "
             "measurement.**" if loaded else
             ", machine idle during every case (the bench's load record)")
    slow = [r for g in groups.values() for r in g if r.get("slowed")]
    text += (f"; {len(slow)} results ran on a CPU slowed from outside the machine (the speed "
             "probe in bench/RESULTS.md):" if slow else ":")
    out = [para(text), "",
           "| N | mu | " + " | ".join(f"{thread_label(t)}, {s}" for t, s in cases) +
           " | bytes/particle |",
           "|---|---|" + "---|" * (len(cases) + 1)]
    for n, mu in rows:
        cells = []
        for t, s in cases:
            g = groups.get((n, mu, t, s))
            cells.append("" if not g else sci(median(g, "particle_steps_per_second")) +
                         ("*" if any(is_loaded(r) is not False for r in g) else ""))
        bpp = next(g[0]["bytes_per_particle"] for k, g in groups.items() if k[:2] == (n, mu))
        out.append(f"| {n} | {mu:g} | " + " | ".join(cells) + f" | {bpp} |")
    return out


def replace_block(path, lines):
    with open(path) as f:
        text = f.read()
    i, j = text.find(MARK_BEGIN), text.find(MARK_END)
    if i < 0 or j < i:
        sys.exit(f"{rel(path)}: no {MARK_BEGIN} ... {MARK_END} block")
    with open(path, "w") as f:
        f.write(text[:i + len(MARK_BEGIN)] + "\n" + "\n".join(lines) + "\n" + text[j:])


MACHINE_KIB = (256, 4096, 65536)  # in L2, in L3, from memory


def machine_cpus(bench, log):
    """The machine's CPUs one by one (avalanche-machine-bench --per-cpu, beside the bench binary):
    the rate of one thread pinned to each, since a virtual machine's CPUs need not be alike and a
    one-thread figure is then the CPU's it ran on (the table's CPUs column). [] without it."""
    machine = os.path.join(os.path.dirname(bench), "avalanche-machine-bench")
    if not os.access(machine, os.X_OK):
        return []
    cmd = [machine, "--threads", "1", "--kib", ",".join(map(str, MACHINE_KIB)), "--seconds",
           "0.3", "--per-cpu"]
    print(" ".join(cmd), file=sys.stderr)
    res = subprocess.run(cmd, capture_output=True, text=True, check=True)
    lines = [json.loads(x) for x in res.stdout.splitlines() if x.startswith("{")]
    for r in lines:
        log.write(json.dumps(dict(r, machine_bench=True)) + "\n")
    pinned = [r for r in lines if "cpu" in r]
    if not pinned:
        return []
    out = ["", f"One thread pinned to each CPU (`{rel(machine)} {' '.join(cmd[1:])}`, in the same "
           "sitting): multiply-adds, and a[i] += s b[i] over a working set in L2, in L3 and from "
           "memory.", "", "| CPU | arith, GFlop/s | " + " | ".join(
               f"triad {k} KiB, GB/s" for k in MACHINE_KIB) + " |",
           "|---|---|" + "---|" * len(MACHINE_KIB)]
    for c in sorted({r["cpu"] for r in pinned}):
        at = {(r["test"], r.get("kib")): r for r in pinned if r["cpu"] == c}
        out.append(f"| {c} | {at[('arith', None)]['gflops']:.1f} | " + " | ".join(
            f"{at[('triad', k)]['gbs']:.1f}" for k in MACHINE_KIB) + " |")
    return out


def run_matrix(a, log):
    tree, bench = a.tree, a.described[a.bench]
    ns = [int(x) for x in a.n.split(",")]
    t0, load0 = now(), loadavg()
    rows, prof = [], []
    for n in ns:
        for mu in a.mu.split(","):
            profiled = a.profile or (n == PROFILE_N and float(mu) == float(PROFILE_MU))
            got = run_bench(a.bench, n, mu, a.threads, a.simd, a.repeat, a, profiled, log)
            rows += got
            prof += got if profiled else []
    if not prof:  # the matrix did not hold the profile's case: run it alone
        prof = run_bench(a.bench, PROFILE_N, PROFILE_MU, "1,2", "auto", a.repeat, a, True, log,
                         dict(profile_case=True))
    cpus = machine_cpus(a.bench, log)
    t1, load1 = now(), loadavg()
    every = rows + [r for r in prof if r not in rows]  # the matrix's runs and the profile's own
    mark_slowed(every)

    groups = group(rows)
    vec = [r for r in prof if r["simd"] != "scalar"]
    page = header("avalanche-bench results", tree, [("", bench)], t0, t1, load0, load1)
    page += [load_verdict(every), "", placement_note(every), "", speed_note(every), "", para(
             "Scene: the paper's protocol (dt = 0.1 t0, strain step 1e-7, avalanche tracking on), "
             f"packed by the bench, then sheared ({packing_note(ns, a)}); every case of an (N, mu) "
             f"starts from the same sheared state. Runs per case: {a.repeat}; a row's load column "
             "counts its runs taken while anything else used the cores. The raw JSON lines are "
             "what `run_table.py --jsonl` keeps."), ""]
    page += matrix_tables(groups)
    page += cpus
    page += ["", f"## Profile (N = {PROFILE_N}, mu = {PROFILE_MU}, `avalanche-bench --profile`, "
             f"ns per particle-step of wall time, median over {a.repeat} run(s))", ""]
    page += profile_table([(thread_label(t), [r for r in vec if r["threads"] == t
                                              and r["n"] == PROFILE_N
                                              and float(r["mu"]) == float(PROFILE_MU)])
                           for t in sorted({r["threads"] for r in vec})])
    if a.profile:  # every case profiled: where the time goes as N grows, one table per mu
        for mu in sorted({float(r["mu"]) for r in vec}):
            page += ["", f"## Profile by N (mu = {mu:g}, ns per particle-step of wall time, "
                     f"median over {a.repeat} run(s))", ""]
            page += profile_table([(f"N = {n}, {thread_label(t)}", [
                r for r in vec if r["n"] == n and r["threads"] == t and float(r["mu"]) == mu])
                for n in ns for t in sorted({r["threads"] for r in vec})])
    print("\n".join(page))
    if a.out:
        with open(a.out, "w") as f:
            f.write("\n".join(page) + "\n")
    if a.readme:
        replace_block(a.readme, readme_block(groups, a, t0, tree))


# ---------------------------------------------------------------------------- A B A B


def run_ab(a, log):
    tree = a.tree
    bins = [("A", a.ab[0], a.described[a.ab[0]]), ("B", a.ab[1], a.described[a.ab[1]])]
    t0, load0 = now(), loadavg()
    rows = []
    for n in [int(x) for x in a.n.split(",")]:
        for mu in a.mu.split(","):
            for pair in range(a.repeat):
                for label, path, _ in bins:
                    rows += run_bench(path, n, mu, a.threads, a.simd, 1, a, a.profile, log,
                                      dict(ab=label, pair=pair))
    t1, load1 = now(), loadavg()
    mark_slowed(rows)

    page = header(f"A/B: {bins[0][2]['name']} vs {bins[1][2]['name']}",
                  tree, [(" " + label, d) for label, _, d in bins], t0, t1, load0, load1)
    packing = packing_note(sorted({r["n"] for r in rows}), a)
    page += [load_verdict(rows), "", placement_note(rows), "", speed_note(rows), "",
             para(f"Interleaved A B A B: {a.repeat} pairs per case, each run a separate process "
                  f"with the same packing ({packing})."), "",
             "| N | mu | threads | simd | A particle-steps/s (median) | B (median) | B / A of the "
             "medians | B / A within a pair: median (min - max) | load A | load B |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    by = {label: group([r for r in rows if r["ab"] == label]) for label, _, _ in bins}
    for k in sorted(by["A"], key=key_order):
        ga, gb = by["A"][k], by["B"].get(k, [])
        if not gb:
            continue
        ma, mb = median(ga, "particle_steps_per_second"), median(gb, "particle_steps_per_second")
        ratios = [rb["particle_steps_per_second"] / ra["particle_steps_per_second"]
                  for ra in ga for rb in gb if ra["pair"] == rb["pair"]]
        page.append(f"| {k[0]} | {k[1]:g} | {k[2]} | {k[3]} | {ma:.3g} | {mb:.3g} | "
                    f"{mb / ma:.3f} | {statistics.median(ratios):.3f} ({min(ratios):.3f} - "
                    f"{max(ratios):.3f}) | {load_cell(ga)} | "
                    f"{load_cell(gb)} |")
    page += ["", "Every run in order:", "",
             "| pair | binary | N | mu | threads | simd | particle-steps/s | CPUs | CPU probe "
             "before / after, GFlop/s | other processes, cores | competing processes | loaded |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        page.append(f"| {r['pair']} | {r['ab']} | {r['n']} | {r['mu']:g} | {r['threads']} | "
                    f"{r['simd']} | {r['particle_steps_per_second']:.3g} | {cpus_cell([r])} | "
                    f"{probe_cell(r)} | "
                    + (f"{r['other_cpu_cores']:.2f} | "
                       f"{processes(r['competing_processes']) or 'none'} | "
                       f"{'**yes**' if r['loaded'] else 'no'} |" if is_loaded(r) is not None
                       else "not recorded | not recorded | **unknown** |"))
    if a.profile:
        for k in sorted(by["A"], key=key_order):
            page += ["", f"Profile, N = {k[0]}, mu = {k[1]:g}, {thread_label(k[2])}, {k[3]} (ns "
                     "per particle-step of wall time, median over the runs):", ""]
            page += profile_table([(label, by[label].get(k, [])) for label, _, _ in bins])
    print("\n".join(page))
    if a.out_ab:
        with open(a.out_ab, "w") as f:
            f.write("\n".join(page) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", default=os.path.join(REPO, "build", "release", "bench",
                                                    "avalanche-bench"))
    ap.add_argument("--ab", nargs=2, metavar=("BIN_A", "BIN_B"),
                    help="interleaved A B A B runs of two bench binaries instead of the matrix")
    ap.add_argument("--repeat", type=int, help="runs per case (matrix: 3), or A B pairs (5)")
    ap.add_argument("--n", help="particle counts (matrix: 1024,8192,65536,1048576; A/B: 8192)")
    ap.add_argument("--mu", help="friction coefficients (matrix: 0,0.1; A/B: 0.1)")
    ap.add_argument("--threads", help="thread counts (1,2)")
    ap.add_argument("--simd", help="kernels (matrix: auto,scalar; A/B: auto)")
    ap.add_argument("--steps", type=int, help="timed steps of every case (default: per N)")
    ap.add_argument("--warmup", type=int, help="sheared warm-up steps (default: per N)")
    ap.add_argument("--grow-steps", type=int,
                    help="packing growth steps (default: per N; N = 2^20 packs in 40, far from "
                         "the jammed steady state: give 2000 and --relax-steps 500 for that)")
    ap.add_argument("--relax-steps", type=int, help="packing relaxation steps (default: per N)")
    ap.add_argument("--quick", action="store_true", help="a tenth of the steps (smoke test)")
    ap.add_argument("--profile", action="store_true",
                    help="A/B: also the per-system profile; matrix: profile every case and add "
                         "a profile table by N (it always has the N = 8192, mu = 0.1 one)")
    ap.add_argument("--jsonl", default="bench-results.jsonl", help="the raw JSON lines")
    ap.add_argument("--out", help="matrix: write the page (bench/RESULTS.md)")
    ap.add_argument("--readme", help="matrix: rewrite the README's bench-table block")
    ap.add_argument("--out-ab", help="A/B: write the Markdown section")
    a = ap.parse_args()
    mode = "ab" if a.ab else "matrix"
    if a.ab and (a.out or a.readme):
        ap.error("--out and --readme write the matrix's pages; --ab writes --out-ab")
    if a.readme and not a.out:
        ap.error("--readme needs --out: the README's table points at the page of the same run")
    if not a.ab and a.out_ab:
        ap.error("--out-ab needs --ab BIN_A BIN_B")
    for name, value in DEFAULTS[mode].items():
        if getattr(a, name) is None:
            setattr(a, name, value)
    for path in a.ab or [a.bench]:
        if not os.access(path, os.X_OK):
            sys.exit(f"{path}: not an executable bench binary")
    # The tree and the binaries' build trees as the run found them: before --jsonl
    # (bench/results.jsonl is tracked) is rewritten, which would make this tree -dirty.
    a.tree = commit_of(REPO)
    a.described = {path: describe_binary(path) for path in a.ab or [a.bench]}
    with open(a.jsonl, "w") as log:
        (run_ab if a.ab else run_matrix)(a, log)


if __name__ == "__main__":
    main()
