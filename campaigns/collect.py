"""`campaigns/report.py --collect RUN_DIR RESULTS`: a finished campaign's small outputs, copied
and summarised into a results folder that is committed (the page is made from it alone).

RESULTS receives grid.json, figures.h5 (what the figures need of the grid's STATS.h5: merge
draws them from it) and groups/ (the analysis JSONs of stats/), walls.json (wall time per
run session, Snakemake's job times, each run's steps), stress_scale.json (per run: L, k_n and the
steady-state stress and pressure, mean and largest, from the run file: what bounds an avalanche's
size in each unit of S), scaling_window.json (fits in other windows, by the campaign's binary), stability.json
(--stability: the exponents per packing, per sub-window and over the last strain only),
units/grid.<unit>.json (the whole grid analysed in another size unit, --size-units), the config
and scene, the figures, and campaign.json (command, binary by commit and build flags). Paths in
them are relative to the repository root or to the campaign directory, never the machine's.

`campaigns/report.py --merge RESULTS WAVE_RESULTS...` (merge): one results folder from those of
a campaign's waves (configs run and collected one after another, each within a session), read by
the page as if one config had run them all; from the committed JSON and figures.h5 alone.
"""
import atexit
import datetime
import glob
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

import common
from common import REPO

# The figures of `avalanche figures` the page links (docs/ANALYSIS.md names them).
LINKED_FIGURES = ["fig1_stress.png", "fig2_pdf_spectrum.png", "fig3_scaling.png", "fig4_fss.png",
                  "fig5_mean_vs_mu.png"]

# T ~ S^x and M ~ S^x where our sizes are (the paper's window 1e-2 < S < 1e2 lies above them).
OUR_SCALING_WINDOW = (1e-4, 1e-2)

# The spectrum's slope at mu = 0.1 where the paper sees omega^-2 (from omega ~ 1e-3 on).
SPECTRUM_WINDOW_01 = (1e-3, 1e-1)

STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")


def parse_stamp(text):
    return datetime.datetime.strptime(" ".join(text.split()), "%a %b %d %H:%M:%S %Y")


def snakemake_jobs(run_dir):
    """Every job of every Snakemake session of run_dir: rule, output, start, end (UTC text)."""
    jobs, sessions = [], []
    for path in sorted(glob.glob(os.path.join(run_dir, ".snakemake", "log", "*.snakemake.log"))):
        lines = open(path).read().splitlines()
        open_jobs, stamp = {}, None
        sessions.append(os.path.basename(path))
        for i, line in enumerate(lines):
            m = STAMP.match(line.strip())
            if m:
                stamp = parse_stamp(m.group(1))
                continue
            s = line.strip()
            if s.startswith("rule ") and s.endswith(":") and stamp is not None:
                job = {"rule": s[5:-1], "start": stamp.isoformat(), "session": sessions[-1]}
                for follow in lines[i + 1:i + 12]:
                    f = follow.strip()
                    if f.startswith("output:"):
                        job["output"] = f[len("output:"):].strip()
                    elif f.startswith("jobid:"):
                        job["jobid"] = int(f.split()[1])
                    if not f:
                        break
                if "jobid" in job:
                    open_jobs[job["jobid"]] = job
                    jobs.append(job)
            m = re.match(r"Finished job (\d+)\.", s)
            if m and int(m.group(1)) in open_jobs and stamp is not None:
                job = open_jobs.pop(int(m.group(1)))
                job["end"] = stamp.isoformat()
                began = datetime.datetime.fromisoformat(job["start"])
                job["seconds"] = (stamp - began).total_seconds()
    return jobs, sessions


def run_logs(run_dir):
    """(point name, mu text, N, seed, log path) of every run log (logs/run/<point>.log)."""
    for log in sorted(glob.glob(os.path.join(run_dir, "logs", "run", "*.log"))):
        m = re.match(r"mu(.+)_n(\d+)_seed(\d+)\.log$", os.path.basename(log))
        if m:
            yield os.path.basename(log)[:-4], m.group(1), int(m.group(2)), int(m.group(3)), log


def run_file(mu, n, seed):
    return f"runs/mu{mu}_n{n}/seed{seed}.h5"


def session_walls(text):
    """The wall seconds of each run_point session in a run log, and how many of them were cut:
    killed outright (no trap ran), timed only by their last heartbeat, within a minute below the
    truth. A session killed before its first heartbeat, and those of logs older than the
    heartbeat that were killed, left no line: run_walls counts them from run.restarts."""
    def seconds(kind, piece):  # the values of run_point's "<kind> SECONDS s" lines
        return [float(x) for x in re.findall(rf"^run_point: {kind} ([0-9.eE+-]+) s$", piece, re.M)]

    walls, cut = [], 0
    # Before the first "start" line (logs older than the start lines): one session per wall line.
    pieces = re.split(r"^run_point: start .*$", text, flags=re.M)
    walls += seconds("wall", pieces[0])
    for piece in pieces[1:]:
        wall, alive = seconds("wall", piece), seconds("alive", piece)
        if wall:
            walls.append(wall[-1])
        elif alive:
            walls.append(alive[-1])
            cut += 1
    return walls, cut


def run_walls(run_dir):
    """Per run: the wall seconds of each run_point session (logs/run/<point>.log) and its size.
    `sessions_unrecorded` counts the sessions the run file says there were (run.restarts + 1)
    beyond those the log timed: their wall time is unknown, and so is the run's."""
    import h5py  # only --collect reads run files

    runs = {}
    for name, mu, n, seed, log in run_logs(run_dir):
        walls, cut = session_walls(open(log).read())
        run = {"mu": float(mu), "n": n, "seed": seed, "sessions": walls, "wall_s": sum(walls),
               "sessions_cut": cut, "sessions_unrecorded": 0, "file": run_file(mu, n, seed)}
        path = os.path.join(run_dir, run["file"])
        if not os.path.exists(path):  # a run still going: its part file
            path = path[:-len(".h5")] + ".part.h5"
        if os.path.exists(path):
            with h5py.File(path, "r") as f:
                a = f.attrs
                restarts = int(a["run.restarts"]) if "run.restarts" in a else 0
                run["sessions_unrecorded"] = max(0, restarts + 1 - len(walls))
                # No fast start (transient_strain_step 0, the paper's literal protocol): every
                # step at shear.strain_step from strain 0.
                fast_step, fast_to = (float(a["shear.transient_strain_step"]),
                                      float(a["shear.transient_strain"]))
                fast = fast_to / fast_step if fast_step > 0 and fast_to > 0 else 0.0
                slow = ((float(a["shear.strain_end"]) - (fast_to if fast else 0.0))
                        / float(a["shear.strain_step"]))
                run.update({"complete": int(a["complete"]),
                            "strain_end": float(a["shear.strain_end"]),
                            "shear_steps": round(fast + slow),
                            "packing_steps": (int(a["packing.grow_steps"])
                                              + int(a["packing.relax_steps"]))})
        runs[name] = run
    return runs


def stress_scale(run_dir):
    """Per run file: L, k_n, and the mean and largest sigma, sigma_n and pressure of /series in
    the steady state (strain > shear.steady_from). /series is sampled every output.series_every
    steps, so the largest is that of the samples (recorded beside it)."""
    import h5py
    import numpy as np

    out = {}
    for name, mu, n, seed, _ in run_logs(run_dir):
        path = os.path.join(run_dir, run_file(mu, n, seed))
        if not os.path.exists(path):
            continue
        with h5py.File(path, "r") as f:
            a = f.attrs
            strain = f["series/strain"][()]
            steady = strain > float(a["shear.steady_from"])
            row = {"mu": float(mu), "n": n, "seed": seed, "file": run_file(mu, n, seed),
                   "box_length": float(a["derived.box_length"]), "k_n": float(a["derived.k_n"]),
                   "series_every": int(a["output.series_every"]),
                   "samples": int(np.count_nonzero(steady))}
            for key in ("sigma", "sigma_n", "pressure"):
                x = f[f"series/{key}"][()][steady]
                row[key] = ({"mean": float(x.mean()), "max": float(x.max())} if x.size
                            else {"mean": None, "max": None})
        out[name] = row
    return out


def analyze(binary, src, runs, extra, scratch):
    """`avalanche analyze RUNS EXTRA` in the campaign directory: (its JSON, the command)."""
    tmp = os.path.join(os.path.abspath(scratch), ".reanalyze.tmp")
    subprocess.run([binary, "analyze", *runs, "-o", tmp + ".h5", "--json", tmp + ".json",
                    "--quiet", *extra], cwd=src, check=True)
    try:
        d = json.load(open(tmp + ".json"))
    finally:
        for ext in (".h5", ".json"):
            if os.path.exists(tmp + ext):
                os.remove(tmp + ext)
    return d, shlex.join(["avalanche", "analyze", *runs, *extra])


def shifted_scaling(binary, src, grid, scratch):
    """Fits in other windows than the analysis defaults, by `avalanche analyze` on the campaign's
    run files: T_vs_S and M_vs_S of the largest-N groups at mu = 0 and 0.2 in
    OUR_SCALING_WINDOW, the spectrum at mu = 0.1 in SPECTRUM_WINDOW_01."""
    from report import Grid

    gr = Grid(grid)
    out = {"window": list(OUR_SCALING_WINDOW), "groups": [],
           "spectrum_window": list(SPECTRUM_WINDOW_01), "spectrum": []}
    window = ["--scaling-window", *(f"{x:g}" for x in OUR_SCALING_WINDOW)]
    for mu in (0.0, 0.2):
        g = gr.group(mu)
        if g is not None:
            d, cmd = analyze(binary, src, g["runs"], window, scratch)
            gg = d["groups"][0]
            out["groups"].append({"mu": gg["mu"], "n": gg["n"], "T_vs_S": gg["fits"]["T_vs_S"],
                                  "M_vs_S": gg["fits"]["M_vs_S"], "command": cmd})
    g = gr.group(0.1)
    if g is not None:
        spectrum = ["--spectrum-window", *(f"{x:g}" for x in SPECTRUM_WINDOW_01)]
        d, cmd = analyze(binary, src, g["runs"], spectrum, scratch)
        gg = d["groups"][0]
        out["spectrum"].append({"mu": gg["mu"], "n": gg["n"], "fit": gg["fits"]["spectrum"],
                                "command": cmd})
    return out


def other_units(binary, src, grid, units, scratch):
    """unit -> (the analysis of every group of the grid in that size unit, its commands): the
    paper's windows read in another unit of S (`avalanche analyze --size-unit UNIT`)."""
    out = {}
    for unit in units:
        groups, commands = [], []
        for g in grid["groups"]:
            d, cmd = analyze(binary, src, g["runs"], ["--size-unit", unit], scratch)
            groups += d["groups"]
            commands.append(cmd)
        out[unit] = {"size_unit": unit, "groups": groups, "commands": commands}
    return out


# Sub-windows of the paper's window 1e-4 < S < 1, for how far tau moves with the window.
S_SUBWINDOWS = ((1e-4, 1e-2), (1e-3, 1.0))

# The last stretch of steady strain that the N = 8192 campaign recorded (0.2 per mu), for how far
# tau moves between strain 0.2 and the whole steady state.
LAST_STRAIN = 0.2
# Steady strain (runs summed) past which a group of any mu gets the window and last-strain fits.
LONG_STRAIN = 2.0


def stability(binary, src, grid, scratch):
    """How the exponents move: per packing (each run of a group of several, alone), per
    sub-window of S (S_SUBWINDOWS), and over the last LAST_STRAIN of steady strain only
    (`avalanche analyze --steady-from`), for the groups at the largest N of mu = 0 and 0.1 and
    of any mu run past LONG_STRAIN of steady strain (wave long's mu = 0.2, strain 3.9: does tau
    move between its whole run and its last 0.2?); every group for the packings."""
    from report import Grid, fits_of_group as fits_of

    gr = Grid(grid)
    out = {"seeds": [], "windows": [], "last_strain": [], "last_strain_span": LAST_STRAIN}
    for g in grid["groups"]:
        if len(g["runs"]) > 1:
            for run in g["runs"]:
                d, cmd = analyze(binary, src, [run], [], scratch)
                out["seeds"].append(dict(fits_of(d["groups"][0]), command=cmd))
    long_mus = {g["mu"] for g in gr.groups if (g.get("steady_strain") or 0) > LONG_STRAIN}
    for mu in sorted({0.0, 0.1} | long_mus):
        g = gr.group(mu)
        if g is None:
            continue
        for lo, hi in S_SUBWINDOWS:
            d, cmd = analyze(binary, src, g["runs"], ["--s-window", f"{lo:g}", f"{hi:g}"],
                             scratch)
            out["windows"].append(dict(fits_of(d["groups"][0]), command=cmd))
        ends = list(strain_ends(src, g["runs"]))
        if ends and min(ends) - LAST_STRAIN > 0:
            start = min(ends) - LAST_STRAIN
            d, cmd = analyze(binary, src, g["runs"], ["--steady-from", f"{start:g}"], scratch)
            out["last_strain"].append(dict(fits_of(d["groups"][0]), command=cmd))
    return out


def strain_ends(src, runs):
    """shear.strain_end of each run file."""
    import h5py

    for run in runs:
        with h5py.File(os.path.join(src, run), "r") as f:
            yield float(f.attrs["shear.strain_end"])


def draw_parts(grid, mu, out):
    """P(S), P(S_n), P(S_t) of the largest N at mu, with the MLE fits in their windows."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from report import Grid

    g = Grid(grid).group(mu)
    if g is None:
        return None
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    for k, (key, lab) in enumerate((("S", "P(S)"), ("S_n", r"P($S_n$)"), ("S_t", r"P($S_t$)"))):
        p = (g.get("pdfs") or {}).get(key)
        if not p:
            continue
        pts = [(c, dd) for c, dd, n in zip(p["centers"], p["density"], p["counts"]) if n and dd]
        if not pts:
            continue
        fac = 10.0 ** (-k)
        line, = ax.loglog([c for c, _ in pts], [dd * fac for _, dd in pts], "o-", ms=3, lw=1,
                          label=lab + (rf" ($\times 10^{{-{k}}}$)" if k else ""))
        fit = g["fits"].get(key) or {}
        tau = fit.get("exponent_mle")
        if tau is not None:
            lo, hi = fit["window"]
            inside = [(c, dd) for c, dd in pts if lo <= c <= hi]
            if inside:
                c0, d0 = inside[len(inside) // 2]
                xs = [lo * (hi / lo) ** (i / 9) for i in range(10)]
                ax.loglog(xs, [d0 * fac * 3 * (x / c0) ** -tau for x in xs], "--", lw=1,
                          color=line.get_color(), label=rf"$\tau$ = {tau:.2f} (MLE)")
    ax.axvspan(1e-4, 1.0, color="0.93", zorder=0)
    ax.set_xlabel("avalanche size (m d$_0^2$/t$_0^2$)")
    ax.set_ylabel("PDF (1/(m d$_0^2$/t$_0^2$))")
    ax.set_title(rf"$\mu$ = {g['mu']:g}, N = {g['n']}; shaded: the paper's window", fontsize=9)
    ax.legend(fontsize=7)
    name = f"pdf_parts_mu{g['mu']:g}.png"
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)
    return name


# Datasets of a STATS.h5 that analysis/figures.py does not read: the raw spectrum (it draws the
# binned one), 4 MB a group at the campaigns' segment length.
FIGURES_SKIP = ("spectrum/omega", "spectrum/power")


def figure_stats(src, dst):
    """A copy of the STATS.h5 src with what analysis/figures.py draws from it: every group and
    attribute, the raw spectrum left out (FIGURES_SKIP), the events' scatter (S, T, M of the
    events figure 3 draws in grey) as float32, every array compressed (shuffle + deflate) and
    checksummed (Fletcher32): 0.70 MB for a group of N = 8192 with 37202 events in its scatter,
    whose STATS.h5 holds 5.66 MB."""
    import h5py
    import numpy as np

    def copy(a, b):
        for k, v in a.attrs.items():
            b.attrs[k] = v
        for k, o in a.items():
            if isinstance(o, h5py.Group):
                copy(o, b.create_group(k))
                continue
            if any(o.name.endswith("/" + skip) for skip in FIGURES_SKIP):
                continue
            data = o[()]
            if o.name.split("/")[-2:-1] == ["scatter"]:
                data = data.astype(np.float32)
            big = o.shape != () and o.size >= 64
            d = b.create_dataset(k, data=data, **(
                {"compression": "gzip", "shuffle": True, "fletcher32": True} if big else {}))
            for ak, av in o.attrs.items():
                d.attrs[ak] = av

    with h5py.File(src, "r") as a, h5py.File(dst, "w") as b:
        copy(a, b)


def copy_figures(src, dst):
    """Copy the LINKED_FIGURES that the folder src holds into dst; their names, in order."""
    figures = [name for name in LINKED_FIGURES if os.path.exists(os.path.join(src, name))]
    for name in figures:
        shutil.copy(os.path.join(src, name), os.path.join(dst, name))
    return figures


def dump(obj, path):
    with open(path, "w") as f:
        json.dump(obj, f, indent=1, sort_keys=True)


def collect(a):
    """Fill RESULTS (a.collect[1]) from the campaign directory a.collect[0]."""
    src, dst = a.collect
    grid_json = os.path.join(src, "stats", "grid.json")
    if not os.path.exists(grid_json):
        sys.exit(f"report.py: error: {grid_json} does not exist (the campaign has not finished)")
    os.makedirs(os.path.join(dst, "groups"), exist_ok=True)
    os.makedirs(os.path.join(dst, "figures"), exist_ok=True)
    shutil.copy(grid_json, os.path.join(dst, "grid.json"))
    # What the figures of the grid need, so that those of several waves can be drawn together
    # (merge) without their run files.
    figure_stats(os.path.join(src, "stats", "grid.h5"), os.path.join(dst, "figures.h5"))
    for p in sorted(glob.glob(os.path.join(src, "stats", "mu*_n*.json"))):
        shutil.copy(p, os.path.join(dst, "groups", os.path.basename(p)))
    figures = copy_figures(os.path.join(src, "figures"), os.path.join(dst, "figures"))
    grid = json.load(open(grid_json))
    parts = draw_parts(grid, 0.1, os.path.join(dst, "figures"))
    if a.binary:
        dump(shifted_scaling(a.binary, src, grid, dst), os.path.join(dst, "scaling_window.json"))
        if a.stability:
            dump(stability(a.binary, src, grid, dst), os.path.join(dst, "stability.json"))
        units = [u for u in a.size_units if u]
        if units:
            os.makedirs(os.path.join(dst, "units"), exist_ok=True)
            for unit, d in other_units(a.binary, src, grid, units, dst).items():
                dump(d, os.path.join(dst, "units", f"grid.{unit}.json"))
    dump(stress_scale(src), os.path.join(dst, "stress_scale.json"))
    jobs, sessions = snakemake_jobs(src)
    walls = {"runs": run_walls(src), "jobs": jobs, "snakemake_sessions": sessions}
    dump(walls, os.path.join(dst, "walls.json"))
    shutil.copy(a.config, os.path.join(dst, "config.yaml"))
    if a.scene:
        shutil.copy(a.scene, os.path.join(dst, "scene.toml"))
    import yaml  # python3-yaml (Snakemake's dependency); the page itself needs only json

    config = yaml.safe_load(open(a.config))
    # The machine's paths, by what a reader of the repository calls them.
    names = {src: a.run_dir_name, dst: common.repo_rel(dst)}
    if a.binary:
        names[a.binary] = common.BUILT
    if a.scene:
        names[a.scene] = common.repo_rel(os.path.join(dst, "scene.toml"))
    campaign = {
        "set": config.get("set") or {}, "set_by_n": config.get("set_by_n") or {},
        "binary": common.binary_record(a.binary, a.commit, a.build_flags),
        "command": common.portable(a.command, names), "run_dir": a.run_dir_name,
        "config": common.repo_rel(a.config),
        "scene": common.repo_rel(os.path.join(dst, "scene.toml")) if a.scene else None,
        "note": common.portable(a.note, names),
        "scene_matches": next((common.repo_rel(c) for c in
                               sorted(glob.glob(os.path.join(REPO, "scenes", "*.toml")))
                               if a.scene and open(c).read() == open(a.scene).read()), None),
        "figures": figures, "figure_parts": parts,
        "collect_command": common.portable("campaigns/report.py " + shlex.join(a.argv), names),
    }
    dump(campaign, os.path.join(dst, "campaign.json"))
    print(f"report.py: collected {len(walls['runs'])} runs, {len(jobs)} jobs, "
          f"{len(figures) + (parts is not None)} figures into {dst}", file=sys.stderr)


def merge_lists(docs, key):
    return [x for d in docs for x in (d or {}).get(key, [])]


FSS_NA = "finite-size scaling n/a"  # the analysis' note when a grid has no fit across N


def fss_across(binary, waves, scratch):
    """The finite-size fits over the groups of all the waves (`avalanche fss` on their
    grid.json): those of one analysis of all their runs, so that a mu whose sizes lie in two
    waves (paper-full: N = 8192 in mu0, the others in sizes) is fitted over all of them. Returns
    its JSON and the STATS.h5 of the fits alone, for the figures."""
    if not binary or not os.path.exists(binary):
        sys.exit(f"report.py: error: --merge runs `avalanche fss` for the fits across the waves: "
                 f"no binary at '{binary}' (build it, or give --binary)")
    out = os.path.join(scratch, "across")
    subprocess.run([binary, "fss", *[os.path.join(w, "grid.json") for w in waves], "-q",
                    "--json", out + ".json", "-o", out + ".h5"], check=True)
    return json.load(open(out + ".json")), out + ".h5"


def figures_inputs(waves, fss_h5, scratch):
    """The waves' figures.h5 without their own fits across N (each wave's, over its sizes alone),
    and the fits across all of them: what analysis/figures.py draws the merged figures from."""
    import h5py

    paths = []
    for k, w in enumerate(waves):
        p = os.path.join(scratch, f"wave{k}.h5")
        shutil.copy(os.path.join(w, "figures.h5"), p)
        with h5py.File(p, "r+") as f:
            if "across" in f:
                del f["across"]
        paths.append(p)
    return paths + [fss_h5]


def merge(dst, waves, binary):
    """Fill RESULTS (dst) from the results folders of a campaign's waves (each a --collect of
    one config of the campaign: disjoint groups, one binary, one scene, one common `set`): the
    groups, the finite-size fits over all of them (fss_across, with `binary`), the walls, stress
    scales, stability and unit fits side by side; the configs' headers; the figures drawn again
    from the waves' figures.h5 together. Reads no run file, so it runs on a checkout that holds
    the committed waves only."""
    if not waves:
        sys.exit("report.py: error: --merge needs at least one wave's results folder")
    names = [os.path.basename(os.path.normpath(w)) for w in waves]
    if len(set(names)) != len(names):
        sys.exit(f"report.py: error: --merge: two waves with one name in {names}")
    load = {}
    for w in waves:
        for f in ("grid.json", "walls.json", "campaign.json", "config.yaml", "figures.h5"):
            if not os.path.exists(os.path.join(w, f)):
                sys.exit(f"report.py: error: --merge: {os.path.join(w, f)} does not exist "
                         "(collect the wave with this commit's report.py --collect)")
        load[w] = {k: json.load(open(os.path.join(w, k + ".json")))
                   for k in ("grid", "walls", "campaign")}
        for k in ("stress_scale", "scaling_window", "stability"):
            p = os.path.join(w, k + ".json")
            load[w][k] = json.load(open(p)) if os.path.exists(p) else None
    camps = [load[w]["campaign"] for w in waves]
    for key in ("binary", "set"):  # what the page states once for the whole campaign
        if any(c.get(key) != camps[0].get(key) for c in camps):
            sys.exit(f"report.py: error: --merge: the waves differ in their {key} "
                     f"({[c.get(key) for c in camps]}): they are not one campaign")
    scenes = {open(os.path.join(w, "scene.toml")).read() if os.path.exists(
        os.path.join(w, "scene.toml")) else None for w in waves}
    if len(scenes) != 1:
        sys.exit("report.py: error: --merge: the waves ran different scenes")
    os.makedirs(os.path.join(dst, "groups"), exist_ok=True)
    os.makedirs(os.path.join(dst, "figures"), exist_ok=True)
    if camps[0].get("scene"):
        shutil.copy(os.path.join(waves[0], "scene.toml"), os.path.join(dst, "scene.toml"))

    grids = [load[w]["grid"] for w in waves]
    groups = sorted((g for d in grids for g in d["groups"]), key=lambda g: (g["mu"], g["n"]))
    keys = [(g["mu"], g["n"]) for g in groups]
    if len(set(keys)) != len(keys):
        sys.exit("report.py: error: --merge: a (mu, N) group is in two waves")
    for i, g in enumerate(groups):
        g["id"] = f"g{i:03d}"
    scratch = tempfile.mkdtemp(prefix="avalanche-merge-")  # outside RESULTS, gone however we end
    atexit.register(shutil.rmtree, scratch, True)
    across, fss_h5 = fss_across(binary, waves, scratch)
    # A wave's own "no fit across N" note says nothing of the merged grid, whose fits are these.
    grid = {"format": grids[0]["format"], "format_version": grids[0]["format_version"],
            "groups": groups, "across": across["across"],
            "notes": [f"{n_}: {note}" for n_, d in zip(names, grids) for note in d.get("notes", [])
                      if not note.startswith(FSS_NA)] + across["notes"]}
    dump(grid, os.path.join(dst, "grid.json"))
    for w in waves:
        for p in sorted(glob.glob(os.path.join(w, "groups", "*.json"))):
            shutil.copy(p, os.path.join(dst, "groups", os.path.basename(p)))

    walls = {"runs": {}, "jobs": [], "snakemake_sessions": []}
    for name, w in zip(names, waves):
        wl = load[w]["walls"]
        if set(wl["runs"]) & set(walls["runs"]):
            sys.exit(f"report.py: error: --merge: a run is in two waves ({name})")
        walls["runs"].update(wl["runs"])
        walls["jobs"] += [dict(j, wave=name) for j in wl["jobs"]]
        walls["snakemake_sessions"] += [f"{name}/{s}" for s in wl["snakemake_sessions"]]
    dump(walls, os.path.join(dst, "walls.json"))
    stress = {}
    for w in waves:
        stress.update(load[w]["stress_scale"] or {})
    dump(stress, os.path.join(dst, "stress_scale.json"))
    scal = [load[w]["scaling_window"] for w in waves if load[w]["scaling_window"]]
    if scal:
        dump({"window": scal[0]["window"], "spectrum_window": scal[0]["spectrum_window"],
              "groups": merge_lists(scal, "groups"), "spectrum": merge_lists(scal, "spectrum")},
             os.path.join(dst, "scaling_window.json"))
    stab = [load[w]["stability"] for w in waves if load[w]["stability"]]
    if stab:
        dump({"seeds": merge_lists(stab, "seeds"), "windows": merge_lists(stab, "windows"),
              "last_strain": merge_lists(stab, "last_strain"),
              "last_strain_span": stab[0]["last_strain_span"]},
             os.path.join(dst, "stability.json"))
    units = sorted({os.path.basename(p) for w in waves
                    for p in glob.glob(os.path.join(w, "units", "grid.*.json"))})
    for u in units:
        docs = [json.load(open(os.path.join(w, "units", u))) for w in waves
                if os.path.exists(os.path.join(w, "units", u))]
        if len(docs) != len(waves):  # a unit the page reads for every group, or not at all
            print(f"report.py: --merge: {u} is not in every wave: left out", file=sys.stderr)
            continue
        os.makedirs(os.path.join(dst, "units"), exist_ok=True)
        dump({"size_unit": docs[0]["size_unit"],
              "groups": sorted(merge_lists(docs, "groups"), key=lambda g: (g["mu"], g["n"])),
              "commands": merge_lists(docs, "commands")}, os.path.join(dst, "units", u))

    # The configs: their comment lines once each (the page quotes them), and where they are.
    header, seen = [], set()
    for w in waves:
        for line in open(os.path.join(w, "config.yaml")).read().splitlines():
            if line.startswith("#") and line not in seen:
                seen.add(line)
                header.append(line)
    with open(os.path.join(dst, "config.yaml"), "w") as f:
        f.write("\n".join(header) + "\n# Merged by campaigns/report.py --merge from the waves' "
                "results; each wave's own config is its results folder's config.yaml.\n")
        yaml_waves = "".join(f"  {n_}: {c['config']}\n" for n_, c in zip(names, camps))
        f.write("waves:\n" + yaml_waves)

    drawn = os.path.join(scratch, "figures")
    subprocess.run([sys.executable, os.path.join(REPO, "analysis", "figures.py"),
                    *figures_inputs(waves, fss_h5, scratch), "-o", drawn], check=True,
                   stdout=subprocess.DEVNULL)
    figures = copy_figures(drawn, os.path.join(dst, "figures"))
    parts = draw_parts(grid, 0.1, os.path.join(dst, "figures"))
    run_dirs = [c["run_dir"] for c in camps]
    base = os.path.dirname(run_dirs[0])
    same_base = all(r == os.path.join(base, n_) for r, n_ in zip(run_dirs, names))
    campaign = {
        "name": os.path.basename(os.path.dirname(camps[0]["config"])),
        "waves": [{"name": n_, "config": c["config"], "run_dir": c["run_dir"],
                   "command": c["command"], "collect_command": c["collect_command"],
                   "results": common.repo_rel(w)} for n_, c, w in zip(names, camps, waves)],
        "set": camps[0].get("set") or {},
        "set_by_n": {k: v for c in camps for k, v in (c.get("set_by_n") or {}).items()},
        "binary": camps[0]["binary"],
        "command": "\n".join(c["command"] for c in camps),
        "collect_command": "\n".join([c["collect_command"] for c in camps]
                                     + ["campaigns/report.py --merge " + shlex.join(
                                         common.repo_rel(p) for p in [dst, *waves])]),
        "run_dir": os.path.join(base, "<wave>") if same_base else ", ".join(run_dirs),
        "config": ", ".join(c["config"] for c in camps),
        "scene": camps[0].get("scene"), "scene_matches": camps[0].get("scene_matches"),
        "note": " ".join(c["note"] for c in camps if c.get("note")),
        "figures": figures, "figure_parts": parts,
    }
    dump(campaign, os.path.join(dst, "campaign.json"))
    print(f"report.py: merged {len(waves)} waves ({', '.join(names)}): {len(groups)} groups, "
          f"{len(walls['runs'])} runs into {dst}", file=sys.stderr)
