#!/usr/bin/python3
"""The paper's numbers (SPEC.md) beside a campaign's: tables, or the whole docs/REPRODUCTION.md.

    campaigns/report.py out/paper-lite/stats/grid.json > results.md          # tables only
    campaigns/report.py --collect /work/runs/paper-8192 campaigns/paper-8192/results \\
        --commit e6ea90e --command "snakemake ..."                          # fill a results folder
    campaigns/report.py campaigns/paper-8192/results > docs/REPRODUCTION.md  # the whole page

A grid.json is the JSON summary of `avalanche analyze` over the whole grid (docs/ANALYSIS.md).
A results folder holds a finished campaign's small outputs, written by --collect from the
campaign's directory: grid.json and the per-group JSONs (stats/), walls.json (each run's wall
time from `run_point: wall` in logs/run/, each job's start and end from Snakemake's log, each
run's size and steps from its run file), campaign.json (command, binary, commit), the config and
scene, and the figures the page links (from figures/, plus P(S), P(S_n), P(S_t) at mu = 0.1
drawn from grid.json). The page is made from that folder alone: every number on it is read or
computed from those files; "n/a" marks what the analysis could not compute. Prints nothing it
did not read.
"""
import argparse
import datetime
import glob
import json
import math
import os
import re
import shlex
import shutil
import subprocess
import sys

REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

# The paper's numbers (SPEC.md, "Numbers the paper reports"; N = 8192 unless noted).
PAPER = {
    "tau_0": 0.98, "tau_01": 1.33, "kappa_01": 1.30, "corner_0": 1e-1, "corner_01": 1e-3,
    "beta": 2.0, "x_TS": 0.5, "x_MS": 0.5, "alpha": 0.31, "chi": 0.62, "d_f": 0.58,
    "tau_pred": 0.93, "events": 1e6, "steady_strain": 1.0, "steps_per_run": 2e7, "mu_c": 1e-5,
}


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}g}"


def interval(ci):
    return f"[{fmt(ci[0])}, {fmt(ci[1])}]" if ci else ""


def exponent(fit):
    """'value [ci95] (MLE; LSQ value)' of one fit entry, or n/a."""
    if not fit:
        return "n/a"
    mle, lsq = fit.get("exponent_mle"), fit.get("exponent_lsq")
    main = mle if mle is not None else lsq
    if main is None:
        return "n/a"
    text = f"{fmt(main)} {interval(fit.get('ci95'))}"
    if mle is not None and lsq is not None:
        text += f" (MLE; LSQ {fmt(lsq)})"
    elif mle is None:
        text += " (LSQ)"
    return text


def same_mu(a, b):
    return abs(a - b) <= 1e-12 * max(1.0, abs(b))


class Grid:
    """Look-ups in one grid.json."""

    def __init__(self, d):
        self.d = d
        self.groups = d.get("groups", [])
        self.across = d.get("across", [])

    def group(self, mu, n=None):
        gs = [g for g in self.groups if same_mu(g["mu"], mu) and (n is None or g["n"] == n)]
        return max(gs, key=lambda g: g["n"]) if gs else None

    def fit(self, mu, key, n=None):
        g = self.group(mu, n)
        return (g["fits"].get(key) if g else None), (g["n"] if g else None)

    def fss(self, mu):
        for a in self.across:
            if same_mu(a["mu"], mu):
                return a
        return None

    def mus(self, n):
        return sorted(g["mu"] for g in self.groups if g["n"] == n)

    def sizes(self, mu):
        return sorted(g["n"] for g in self.groups if same_mu(g["mu"], mu))


# --- the older use: tables of one grid.json ------------------------------------------------


def tables(d):
    """The comparison and means tables of one grid.json (largest N of each named mu)."""
    gr = Grid(d)
    out = []

    def at(mu, key):
        f, n = gr.fit(mu, key)
        return f"{exponent(f)}, N = {n}" if n else "n/a (no group)"

    def lr(mu, key):
        f, _ = gr.fit(mu, key)
        tests = (f or {}).get("likelihood_ratio") or {}
        parts = [f"vs {alt}: {t.get('favoured', 'n/a')}" for alt, t in tests.items()
                 if isinstance(t, dict)]
        return "; ".join(parts) if parts else "no test"

    def spectrum(mu):
        f, n = gr.fit(mu, "spectrum")
        if not f:
            return "n/a"
        return (f"corner omega_c = {fmt(f.get('corner_frequency'))}, slope beta = "
                f"{exponent(f)}, N = {n}, {fmt(f.get('segments'))} segments")

    def fss_row(mu, key):
        a = gr.fss(mu)
        v = (a or {}).get(key)
        if not v:
            return "n/a (needs two sizes)"
        return f"{exponent(v)}, N in {v.get('window')}"

    def tau_pred(mu):
        a = gr.fss(mu)
        if a is None:
            return "n/a"
        v = a.get("tau_pred")
        fit = a.get("tau_fit")
        fitted = exponent(fit) if isinstance(fit, dict) else fmt(fit)
        return f"{fmt(v if not isinstance(v, dict) else v.get('value'))} (fitted tau: {fitted})"

    w = out.append
    w("| quantity | paper, mu = 0 | here, mu = 0 | paper, frictional | here, frictional |")
    w("|---|---|---|---|---|")
    w(f"| tau, P(S) in 1e-4 < S < 1 | 0.98 | {at(0.0, 'S')} | 1.33 (mu = 0.1) | {at(0.1, 'S')} |")
    w(f"| kappa, P(T) in 1e-6 < T < 1e-4 | no power law | {at(0.0, 'T')}; LR {lr(0.0, 'T')} | "
      f"1.30 (mu = 0.1) | {at(0.1, 'T')}; LR {lr(0.1, 'T')} |")
    w(f"| F(omega) ~ omega^-2 | from omega ~ 1e-1 | {spectrum(0.0)} | from omega ~ 1e-3 "
      f"(mu = 0.1) | {spectrum(0.1)} |")
    w(f"| T ~ S^x in 1e-2 < S < 1e2 | x = 1/2 | {at(0.0, 'T_vs_S')} | x = 1/2 (mu = 0.2) | "
      f"{at(0.2, 'T_vs_S')} |")
    w(f"| M ~ S^x in 1e-2 < S < 1e2 | x = 1/2 | {at(0.0, 'M_vs_S')} | x = 1/2 (mu = 0.2) | "
      f"{at(0.2, 'M_vs_S')} |")
    w(f"| <S> ~ N^alpha | 0.31 | {fss_row(0.0, 'alpha')} | not a power law | "
      f"{fss_row(0.1, 'alpha')} (mu = 0.1) |")
    w(f"| <Delta gamma> ~ N^-chi | 0.62 | {fss_row(0.0, 'chi')} | not a power law | "
      f"{fss_row(0.1, 'chi')} (mu = 0.1) |")
    w(f"| S_c ~ N^(d_f/d): d_f | 0.58 | {fss_row(0.0, 'd_f')} | | {fss_row(0.1, 'd_f')} "
      f"(mu = 0.1) |")
    w(f"| tau = 2 - alpha d/d_f | 0.93 (vs 0.98) | {tau_pred(0.0)} | does not hold | "
      f"{tau_pred(0.1)} (mu = 0.1) |")
    w("")
    w("Means per group (m d0^2/t0^2 for S, strain for Delta gamma; ± standard error):")
    w("")
    out += means_table(gr.groups)
    return out


def mean_text(g, k):
    e = (g.get("means") or {}).get(k) or {}
    return f"{fmt(e.get('mean'))} ± {fmt(e.get('se'), 2)}" if e else "n/a"


def means_table(groups):
    out = ["| mu | N | events | steady strain | <S_t> | <S> | <S_n> | <dgamma_t> | <dgamma> | "
           "<dgamma_n> | <sigma_t>/<sigma_n> |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for g in sorted(groups, key=lambda g: (g["mu"], g["n"])):
        ratio = (g.get("fluctuations") or {}).get("ratio_sigma_t_sigma_n")
        out.append(f"| {fmt(g['mu'])} | {g['n']} | {g['events'].get('total')} | "
                   f"{fmt(g.get('steady_strain'))} | {mean_text(g, 'S_t')} | {mean_text(g, 'S')} | "
                   f"{mean_text(g, 'S_n')} | {mean_text(g, 'dgamma_t')} | "
                   f"{mean_text(g, 'dgamma')} | "
                   f"{mean_text(g, 'dgamma_n')} | {fmt(ratio)} |")
    return out


# --- --collect: a campaign directory's small outputs into a results folder ---------------------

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


def run_walls(run_dir):
    """Per run: the wall seconds of each run_point session (logs/run/<point>.log) and its size."""
    import h5py  # only --collect reads run files

    runs = {}
    for log in sorted(glob.glob(os.path.join(run_dir, "logs", "run", "*.log"))):
        m = re.match(r"mu(.+)_n(\d+)_seed(\d+)\.log$", os.path.basename(log))
        if not m:
            continue
        walls = [float(w) for w in re.findall(r"^run_point: wall ([0-9.eE+-]+) s$",
                                              open(log).read(), re.M)]
        mu, n, seed = m.group(1), int(m.group(2)), int(m.group(3))
        run = {"mu": float(mu), "n": n, "seed": seed, "sessions": walls, "wall_s": sum(walls),
               "file": f"runs/mu{mu}_n{n}/seed{seed}.h5"}
        path = os.path.join(run_dir, run["file"])
        if os.path.exists(path):
            with h5py.File(path, "r") as f:
                a = f.attrs
                fast = float(a["shear.transient_strain"]) / float(a["shear.transient_strain_step"])
                slow = ((float(a["shear.strain_end"]) - float(a["shear.transient_strain"]))
                        / float(a["shear.strain_step"]))
                run.update({"complete": int(a["complete"]),
                            "strain_end": float(a["shear.strain_end"]),
                            "shear_steps": round(fast + slow),
                            "packing_steps": (int(a["packing.grow_steps"])
                                              + int(a["packing.relax_steps"]))})
        runs[os.path.basename(log)[:-4]] = run
    return runs


def draw_parts(grid, mu, out):
    """P(S), P(S_n), P(S_t) of the largest N at mu, with the MLE fits in their windows."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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


# T ~ S^x and M ~ S^x where our sizes are (the paper's window 1e-2 < S < 1e2 lies above them).
OUR_SCALING_WINDOW = (1e-4, 1e-2)


# The spectrum's slope at mu = 0.1 where the paper sees omega^-2 (from omega ~ 1e-3 on).
SPECTRUM_WINDOW_01 = (1e-3, 1e-1)


def reanalyze(a, src, runs, option, window):
    """`avalanche analyze RUNS option LO HI` in the campaign directory: (group, command)."""
    tmp = os.path.join(os.path.abspath(a.collect[1]), ".reanalyze.tmp")
    extra = [option, *(f"{x:g}" for x in window)]
    subprocess.run([a.binary, "analyze", *runs, "-o", tmp + ".h5", "--json", tmp + ".json",
                    "--quiet", *extra], cwd=src, check=True)
    try:
        d = json.load(open(tmp + ".json"))
    finally:
        for ext in (".h5", ".json"):
            if os.path.exists(tmp + ext):
                os.remove(tmp + ext)
    return d["groups"][0], shlex.join(["avalanche", "analyze", *runs, *extra])


def shifted_scaling(a, src, grid):
    """Fits in other windows than the analysis defaults, by `avalanche analyze` on the campaign's
    run files (needs --binary): T_vs_S and M_vs_S of the largest-N groups at mu = 0 and 0.2 in
    OUR_SCALING_WINDOW, the spectrum at mu = 0.1 in SPECTRUM_WINDOW_01."""
    if not a.binary:
        return None
    gr = Grid(grid)
    out = {"window": list(OUR_SCALING_WINDOW), "groups": [],
           "spectrum_window": list(SPECTRUM_WINDOW_01), "spectrum": []}
    for mu in (0.0, 0.2):
        g = gr.group(mu)
        if g is not None:
            gg, cmd = reanalyze(a, src, g["runs"], "--scaling-window", OUR_SCALING_WINDOW)
            out["groups"].append({"mu": gg["mu"], "n": gg["n"], "T_vs_S": gg["fits"]["T_vs_S"],
                                  "M_vs_S": gg["fits"]["M_vs_S"], "command": cmd})
    g = gr.group(0.1)
    if g is not None:
        gg, cmd = reanalyze(a, src, g["runs"], "--spectrum-window", SPECTRUM_WINDOW_01)
        out["spectrum"].append({"mu": gg["mu"], "n": gg["n"], "fit": gg["fits"]["spectrum"],
                                "command": cmd})
    return out


# The figures of `avalanche figures` the page links (docs/ANALYSIS.md names them).
LINKED_FIGURES = ["fig1_stress.png", "fig2_pdf_spectrum.png", "fig3_scaling.png", "fig4_fss.png",
                  "fig5_mean_vs_mu.png"]


def collect(a):
    src, dst = a.collect
    grid_json = os.path.join(src, "stats", "grid.json")
    if not os.path.exists(grid_json):
        sys.exit(f"report.py: error: {grid_json} does not exist (the campaign has not finished)")
    os.makedirs(os.path.join(dst, "groups"), exist_ok=True)
    os.makedirs(os.path.join(dst, "figures"), exist_ok=True)
    shutil.copy(grid_json, os.path.join(dst, "grid.json"))
    for p in sorted(glob.glob(os.path.join(src, "stats", "mu*_n*.json"))):
        shutil.copy(p, os.path.join(dst, "groups", os.path.basename(p)))
    figures = []
    for name in LINKED_FIGURES:
        p = os.path.join(src, "figures", name)
        if os.path.exists(p):
            shutil.copy(p, os.path.join(dst, "figures", name))
            figures.append(name)
    grid = json.load(open(grid_json))
    parts = draw_parts(grid, 0.1, os.path.join(dst, "figures"))
    scaling = shifted_scaling(a, src, grid)
    if scaling:
        json.dump(scaling, open(os.path.join(dst, "scaling_window.json"), "w"), indent=1,
                  sort_keys=True)
    jobs, sessions = snakemake_jobs(src)
    walls = {"runs": run_walls(src), "jobs": jobs, "snakemake_sessions": sessions}
    json.dump(walls, open(os.path.join(dst, "walls.json"), "w"), indent=1, sort_keys=True)
    shutil.copy(a.config, os.path.join(dst, "config.yaml"))
    if a.scene:
        shutil.copy(a.scene, os.path.join(dst, "scene.toml"))
    import yaml  # python3-yaml (Snakemake's dependency); the page itself needs only json

    config = yaml.safe_load(open(a.config))
    campaign = {
        "set": config.get("set") or {}, "set_by_n": config.get("set_by_n") or {},
        "commit": a.commit, "binary": a.binary, "command": a.command, "run_dir": src,
        "config": os.path.relpath(os.path.abspath(a.config), REPO),
        "scene": os.path.abspath(a.scene) if a.scene else None, "note": a.note,
        "scene_matches": next((os.path.relpath(c, REPO) for c in
                               sorted(glob.glob(os.path.join(REPO, "scenes", "*.toml")))
                               if a.scene and open(c).read() == open(a.scene).read()), None),
        "figures": figures, "figure_parts": parts,
        "collect_command": "campaigns/report.py " + shlex.join(a.argv),
    }
    json.dump(campaign, open(os.path.join(dst, "campaign.json"), "w"), indent=1, sort_keys=True)
    print(f"report.py: collected {len(walls['runs'])} runs, {len(jobs)} jobs, "
          f"{len(figures) + (parts is not None)} figures into {dst}", file=sys.stderr)


# --- the whole page from a results folder -------------------------------------------------------


def unit_scale(g):
    """The largest size in the other size units of the analysis (README: analysis.size_unit)."""
    p = ((g.get("steady_state") or {}).get("pressure") or {}).get("mean")
    smax = (g.get("scale_checks") or {}).get("s_max")
    if not p or not smax or g.get("size_unit") != "stress":
        return ""
    return (f" For scale: the window is fixed in m d0^2/t0^2 (`analysis.size_unit = stress`); "
            f"with the mean pressure <p> = {fmt(p)} of this group as the unit "
            f"(`analysis.size_unit = pressure`), s_max would be {fmt(smax / p)}.")


def win(fit, x="S"):
    """'lo < x < hi' of a fit's window, as the analysis wrote it."""
    lo, hi = (fit or {}).get("window") or (None, None)
    return f"{decade(lo)} < {x} < {decade(hi)}"


def decade(x):
    """1e-4 for 0.0001: powers of ten as the paper writes them, anything else as fmt."""
    if x and x > 0 and abs(math.log10(x) - round(math.log10(x))) < 1e-9:
        k = round(math.log10(x))
        return "1" if k == 0 else f"1e{k}"
    return fmt(x)


def verdict(paper, ci):
    if not ci:
        return "n/a"
    return "agrees" if ci[0] <= paper <= ci[1] else "differs"


def clock(seconds):
    h, rest = divmod(int(round(seconds)), 3600)
    return f"{h} h {rest // 60:02d} min" if h else f"{rest // 60} min {rest % 60:02d} s"


def page(results):
    grid = json.load(open(os.path.join(results, "grid.json")))
    walls = json.load(open(os.path.join(results, "walls.json")))
    camp = json.load(open(os.path.join(results, "campaign.json")))
    config_text = open(os.path.join(results, "config.yaml")).read()
    sp = os.path.join(results, "scaling_window.json")
    scaling = json.load(open(sp)) if os.path.exists(sp) else None
    gr = Grid(grid)
    out = []
    w = out.append
    rel = os.path.relpath(os.path.abspath(results), os.path.join(REPO, "docs"))
    res_rel = os.path.relpath(os.path.abspath(results), REPO)
    big = max(g["n"] for g in gr.groups)
    mus = gr.mus(big)
    sizes0 = gr.sizes(0.0)
    runs = walls["runs"]
    jobs = walls["jobs"]

    def g_at(mu, n=big):
        return gr.group(mu, n)

    # ---- header -------------------------------------------------------------------------------
    w("<!-- Generated by campaigns/report.py from " + res_rel + "; do not edit by hand: "
      "tests/app/reproduction_page.sh checks that the page and the results agree. -->")
    w("# Reproducing the paper at its own size: N = " + str(big))
    w("")
    w("This page compares avalanche with K. Saitoh, *The role of microscopic friction in "
      "statistics and scaling laws of avalanches* (`../shared/paper`; model, protocol and the "
      "paper's numbers in `../shared/SPEC.md`). Every number below is read or computed by "
      f"`campaigns/report.py` from the campaign's committed outputs in `{res_rel}/` "
      "(the analysis JSON of `avalanche analyze`, docs/ANALYSIS.md; the run wall times; the "
      "figures); nothing is typed by hand.")
    w("")
    w("## What was run")
    w("")
    header = [l[1:].strip() for l in config_text.splitlines() if l.startswith("#")]
    header = [l for l in header if l and not l.startswith(("snakemake", "--", "campaigns/"))]
    w(f"The campaign `{camp['config']}` (Snakemake workflow `campaigns/Snakefile`), whose config "
      "says:")
    w("")
    for l in header:
        w("> " + l)
    w("")
    sets = camp.get("set") or {}
    w("| | paper | here |")
    w("|---|---|---|")
    w(f"| N at each mu | 8192 | {big} at mu in {{{', '.join(fmt(m) for m in mus)}}} |")
    w(f"| sizes at mu = 0 (finite-size scaling) | several N | "
      f"{', '.join(str(n) for n in sizes0)} |")
    seeds = {}
    for g in gr.groups:
        seeds[(g["mu"], g["n"])] = len(g["runs"])
    multi = sorted((n, m, c) for (m, n), c in seeds.items() if c > 1)
    w("| packings (seeds) | not stated | one per (mu, N)"
      + "".join(f"; {c} at N = {n}, mu = {fmt(m)}" for n, m, c in multi) + " |")
    w(f"| strain step | 1e-7 throughout | {fmt(sets.get('shear.transient_strain_step'))} up to "
      f"strain {fmt(sets.get('shear.transient_strain'))}, then "
      f"{fmt(sets.get('shear.strain_step'))} |")
    w(f"| steady state counted from strain | 1 | {fmt(sets.get('shear.steady_from'))} |")
    strains = sorted({(g["n"], round(g["steady_strain"] / len(g["runs"]), 6)) for g in gr.groups})
    w("| recorded steady strain per run | 1 (strain 1 to 2) | "
      + "; ".join(f"{fmt(s)} at N = {n}" for n, s in strains) + " |")
    ev_big = [g_at(m)["events"]["total"] for m in mus]
    w(f"| avalanches per group | 1e6 | {min(ev_big)} to {max(ev_big)} at N = {big}; "
      + "; ".join(f"{g_at(0.0, n)['events']['total']} at N = {n}" for n in sizes0 if n != big)
      + " (mu = 0) |")
    w("")
    scene = os.path.exists(os.path.join(results, "scene.toml"))
    if scene:
        st = open(os.path.join(results, "scene.toml")).read()
        m = re.search(r'^slide_direction\s*=\s*"(\w+)"', st, re.M)
        same = camp.get("scene_matches")
        w(f"The scene is `{res_rel}/scene.toml`"
          + (f" (identical to `{same}` when collected)" if same else "")
          + f", with `contact.slide_direction = \"{m.group(1) if m else 'n/a'}\"` (dynamic "
          "friction, chosen by the convention study of issue 10, `campaigns/conventions`); the "
          "config's `set` and `set_by_n` override it per point.")
        w("")

    # ---- cost ---------------------------------------------------------------------------------
    w("### Command, commit and wall time")
    w("")
    w(f"Binary built from commit `{camp['commit']}` (`{camp['binary']}`). The campaign, from the "
      "repository root:")
    w("")
    w("```sh")
    w(camp["command"])
    w(camp["collect_command"])
    w(f"campaigns/report.py {res_rel} > docs/REPRODUCTION.md")
    w("```")
    w("")
    starts = [datetime.datetime.fromisoformat(j["start"]) for j in jobs]
    ends = [datetime.datetime.fromisoformat(j["end"]) for j in jobs if "end" in j]
    total_run = sum(r["wall_s"] for r in runs.values())
    if starts and ends:
        span = (max(ends) - min(starts)).total_seconds()
        w(f"Wall time: {clock(span)} from the first job ({min(starts):%Y-%m-%d %H:%M}) to the "
          f"last ({max(ends):%H:%M}) over {len(walls['snakemake_sessions'])} Snakemake "
          f"session(s), {len(jobs)} jobs, two cores; the runs took {clock(total_run)} of wall "
          f"time added up ({fmt(total_run / 3600)} core-hours at one thread per run).")
    if camp.get("note"):
        w(camp["note"])
    w("")
    w("| run | N | mu | seed | shear steps | wall (s) | sessions | particle-steps/s |")
    w("|---|---|---|---|---|---|---|---|")
    for name, r in sorted(runs.items(), key=lambda kv: (kv[1]["n"], kv[1]["mu"], kv[1]["seed"])):
        steps = r.get("shear_steps")
        rate = r["n"] * steps / r["wall_s"] if steps and r["wall_s"] else None
        wall = f"{r['wall_s']:.0f}" if r["sessions"] else "not finished"
        w(f"| {r['file']} | {r['n']} | {fmt(r['mu'])} | {r['seed']} | {fmt(steps)} | "
          f"{wall} | {len(r['sessions'])} | {fmt(rate)} |")
    an = [j for j in jobs if j["rule"].startswith("analyze") and "seconds" in j]
    fig = [j for j in jobs if j["rule"] == "figures" and "seconds" in j]
    w("")
    w(f"Analysis: {len(an)} `avalanche analyze` jobs, {fmt(sum(j['seconds'] for j in an))} s "
      f"together; figures {fmt(sum(j['seconds'] for j in fig))} s (Snakemake's job times, "
      "1 s resolution).")
    w("")
    big_runs = [r for r in runs.values() if r["n"] == big and r.get("shear_steps")]
    if big_runs:
        per_step = sum(r["wall_s"] / r["shear_steps"] for r in big_runs) / len(big_runs)
        paper_h = per_step * PAPER["steps_per_run"] * len(mus) / 3600 / 2
        w(f"**What was cut and why.** The paper shears N = {big} to strain 2 at strain step 1e-7 "
          f"({fmt(PAPER['steps_per_run'])} steps per mu) and counts 1e6 avalanches. At the "
          f"measured {fmt(per_step, 3)} s per step of an N = {big} run here (mean over its "
          f"{len(big_runs)} runs), that protocol at {len(mus)} friction coefficients would take "
          f"{fmt(paper_h, 2)} h on two cores, against the campaign's budget of about 90 minutes "
          "(issue 13): hence the fast shear to the steady state, the "
          f"{fmt(strains[-1][1])} of recorded steady strain per mu at N = {big}, and one packing "
          "there. The consequences are measured below: the event counts per group, and the "
          "per-group `scale_checks` (largest size s_max, events in each window).")
        w("")

    # ---- the paper's numbers beside ours ---------------------------------------------------
    w("## The paper's numbers beside ours")
    w("")
    w(f"Per-group numbers at N = {big} (the paper's size); exponents are maximum-likelihood fits "
      "of a truncated power law with a bootstrap 95% interval where one applies (least squares "
      "of the binned PDF in parentheses; docs/ANALYSIS.md), else least squares with a Student-t "
      "95% interval. \"agrees\" means the paper's value lies in our 95% interval.")
    w("")
    w("| quantity | paper | here (95% interval) | |")
    w("|---|---|---|---|")
    rows, why = [], []

    def exp_row(label, paper, fit, n, extra=""):
        ci = (fit or {}).get("ci95")
        v = verdict(paper, ci)
        rows.append(f"| {label} | {fmt(paper)} | {exponent(fit)}, N = {n}{extra} | {v} |")
        return v

    def checks(g):
        return g.get("scale_checks") or {}

    # tau
    for mu, key, paper in ((0.0, "tau_0", PAPER["tau_0"]), (0.1, "tau_01", PAPER["tau_01"])):
        g = g_at(mu)
        if g is None:
            rows.append(f"| tau at mu = {fmt(mu)} | {fmt(paper)} | n/a (no group) | |")
            continue
        f = g["fits"]["S"]
        v = exp_row(f"tau, P(S) ~ S^-tau in {win(f)}, mu = {fmt(mu)}", paper, f, g["n"])
        if v == "differs":
            c = checks(g)
            lr = f.get("likelihood_ratio") or {}
            xl = f.get("clauset_xlo") or {}
            why.append(
                f"**tau at mu = {fmt(mu)}**: the interval {interval(f.get('ci95'))} excludes "
                f"{fmt(paper)}. The window {win(f)} holds {f.get('mle_samples')} of "
                f"{f.get('samples')} events "
                f"({fmt(100 * c.get('frac_s_in_window', float('nan')), 2)}%); "
                f"{fmt(100 * c.get('frac_s_below_window', float('nan')), 2)}% lie below it and the "
                f"largest size is s_max = {fmt(c.get('s_max'))}, so the fit spans "
                f"{fmt(math.log10(c['s_max'] / 1e-4), 2) if c.get('s_max') else 'n/a'} of the "
                "window's 4 decades. Inside, the data are not one power law: least squares "
                f"gives {fmt(f.get('exponent_lsq'))} {interval(f.get('ci95_lsq'))}, the KS "
                f"distance is {fmt(f.get('ks'))}, the likelihood ratio favours "
                f"{(lr.get('truncated_lognormal') or {}).get('favoured', 'n/a')} over the power "
                f"law (z = {fmt((lr.get('truncated_lognormal') or {}).get('z'))}), and the "
                f"Clauset scan puts x_lo at {fmt(xl.get('x_lo'))} with tau = "
                f"{fmt(xl.get('exponent_mle'))} ({xl.get('samples')} events)." + unit_scale(g))
    # kappa
    g0, g1 = g_at(0.0), g_at(0.1)
    if g0:
        f = g0["fits"]["T"]
        lr = f.get("likelihood_ratio") or {}
        fav = {alt: (t or {}).get("favoured") for alt, t in lr.items()}
        holds = any(v not in ("power_law", "inconclusive") for v in fav.values())
        rows.append(f"| P(T) in {win(f, 'T')}, mu = 0 | no power law | {exponent(f)}; "
                    "likelihood ratio: " + "; ".join(f"vs {k}: {v}" for k, v in sorted(fav.items()))
                    + f" | {'agrees' if holds else 'differs'} |")
    if g1:
        f = g1["fits"]["T"]
        v = exp_row(f"kappa, P(T) ~ T^-kappa in {win(f, 'T')}, mu = 0.1", PAPER["kappa_01"], f,
                    g1["n"])
        if v == "differs":
            c = checks(g1)
            lr = f.get("likelihood_ratio") or {}
            why.append(
                f"**kappa at mu = 0.1**: {interval(f.get('ci95'))} excludes 1.30. Durations are "
                f"whole numbers of strain steps (t_min = {fmt(c.get('t_min'))}); "
                f"{fmt(100 * c.get('frac_t_in_window', float('nan')), 2)}% of the events lie in "
                f"the window ({f.get('mle_samples')}), "
                f"{int(c.get('one_step_events') or 0)} of {int(c.get('events') or 0)} last one "
                f"step. KS distance "
                f"{fmt(f.get('ks'))}; least squares {fmt(f.get('exponent_lsq'))} "
                f"{interval(f.get('ci95_lsq'))}; likelihood ratio vs truncated exponential: "
                f"{(lr.get('truncated_exponential') or {}).get('favoured', 'n/a')}, vs lognormal: "
                f"{(lr.get('truncated_lognormal') or {}).get('favoured', 'n/a')}.")
    # spectrum
    for mu, paper in ((0.0, PAPER["corner_0"]), (0.1, PAPER["corner_01"])):
        g = g_at(mu)
        if not g:
            continue
        f = g["fits"].get("spectrum") or {}
        wc = f.get("corner_frequency")
        dec = math.log10(wc / paper) if wc else None
        v = "n/a" if dec is None else ("agrees" if abs(dec) < 0.5 else "differs")
        rows.append(f"| corner frequency of F(omega), mu = {fmt(mu)} | ~{fmt(paper)} | "
                    f"{fmt(wc)} ({fmt(f.get('segments'))} segments) | {v} (log10 of the ratio "
                    f"{fmt(dec, 2)}; agreement: within half a decade) |")
        v2 = verdict(PAPER["beta"], f.get("ci95"))
        rows.append(f"| F ~ omega^-beta in {f.get('window')}, mu = {fmt(mu)} | 2 | "
                    f"{exponent(f)} | {v2} |")
        sw = [x for x in (scaling or {}).get("spectrum", [])
              if same_mu(x["mu"], mu) and x["n"] == g["n"]]
        if sw:
            fw = sw[0]["fit"]
            rows.append(f"| F ~ omega^-beta in {fw.get('window')}, mu = {fmt(mu)} | 2 (from "
                        f"omega ~ {fmt(paper)}) | {exponent(fw)} | "
                        f"{verdict(PAPER['beta'], fw.get('ci95'))} |")
            if verdict(PAPER["beta"], fw.get("ci95")) == "differs":
                why.append(f"**Spectral slope at mu = {fmt(mu)} in {fw.get('window')}**: "
                           f"{exponent(fw)} excludes 2 (`{sw[0]['command']}`).")
        if v == "differs":
            why.append(f"**Corner frequency at mu = {fmt(mu)}**: {fmt(wc)} is "
                       f"{fmt(abs(dec), 2)} decades {'above' if dec > 0 else 'below'} the paper's "
                       f"~{fmt(paper)} (fit of A/(1+(omega/omega_c)^2) to the binned spectrum of "
                       f"{fmt(f.get('segments'))} Welch segments).")
        if v2 == "differs":
            why.append(f"**Spectral slope at mu = {fmt(mu)}**: {exponent(f)} excludes 2 in the "
                       f"window {f.get('window')} (1/t0).")
    # T ~ S^x and M ~ S^x
    for mu in (0.0, 0.2):
        g = g_at(mu)
        if not g:
            continue
        for key, name in (("T_vs_S", "T"), ("M_vs_S", "M")):
            f = g["fits"].get(key) or {}
            v = verdict(PAPER["x_TS"], f.get("ci95"))
            rows.append(f"| {name} ~ S^x in {win(f)}, mu = {fmt(mu)} | 1/2 | "
                        f"{exponent(f)} ({f.get('points')} bins) | {v} |")
        sh = [x for x in (scaling or {}).get("groups", [])
              if same_mu(x["mu"], mu) and x["n"] == g["n"]]
        for key, name in (("T_vs_S", "T"), ("M_vs_S", "M")):
            if sh:
                f = sh[0][key]
                lo, hi = scaling["window"]
                inside = verdict(PAPER["x_TS"], f.get("ci95")) == "agrees"
                rows.append(f"| {name} ~ S^x in {decade(lo)} < S < {decade(hi)} (our sizes), "
                            f"mu = {fmt(mu)} | 1/2 (in 1e-2 < S < 1e2) | {exponent(f)} "
                            f"({f.get('points')} bins) | not the paper's window: 1/2 "
                            f"{'inside' if inside else 'outside'} |")
        c = checks(g)
        f = g["fits"].get("T_vs_S") or {}
        if not f.get("ci95"):
            why.append(f"**T ~ S^x and M ~ S^x at mu = {fmt(mu)}**: no fit, because the window "
                       f"{win(f)} holds {int(c.get('events_in_scaling_window') or 0)} of "
                       f"{int(c.get('events') or 0)} events (the fit needs two bins of two "
                       "events): "
                       f"the largest avalanche is s_max = {fmt(c.get('s_max'))}. Figure 3 shows "
                       "T and M against S over the whole range of our sizes"
                       + (f"; the rows for {decade(scaling['window'][0])} < S < "
                          f"{decade(scaling['window'][1])} fit the same laws where our events are "
                          f"(`{sh[0]['command']}` in the campaign directory)." if sh else "."))
    # finite-size scaling
    a = gr.fss(0.0)
    if a:
        for key in ("alpha", "chi", "d_f"):
            f = a.get(key) or {}
            v = verdict(PAPER[key], f.get("ci95"))
            nwin = f.get("window") or [0, 0]
            rows.append(f"| {key} ({f.get('law')}), mu = 0, "
                        f"N = {int(nwin[0])} ... {int(nwin[1])} | "
                        f"{fmt(PAPER[key])} | {exponent(f)} | {v} |")
        tp = a.get("tau_pred") or {}
        v = verdict(PAPER["tau_pred"], tp.get("ci95"))
        rows.append(f"| tau = 2 - alpha d/d_f, mu = 0 | 0.93 (vs 0.98 fitted) | "
                    f"{fmt(tp.get('value'))} {interval(tp.get('ci95'))} (vs "
                    f"{exponent(a.get('tau_fit'))} fitted at N = "
                    f"{(a.get('tau_fit') or {}).get('n')}) | {v} |")
        fs = [(n, g_at(0.0, n)) for n in sizes0]
        al = a.get("alpha") or {}
        if verdict(PAPER["alpha"], al.get("ci95")) == "differs":
            s = [g["means"]["S"] for _, g in fs]
            why.append(
                f"**alpha**: {interval(al.get('ci95'))} excludes 0.31: <S> goes from "
                f"{fmt(s[0]['mean'])} ± {fmt(s[0]['se'], 2)} at N = {sizes0[0]} to "
                f"{fmt(s[-1]['mean'])} ± {fmt(s[-1]['se'], 2)} at N = {sizes0[-1]}, a factor "
                f"{fmt(s[-1]['mean'] / s[0]['mean'], 3)} where N^0.31 would give "
                f"{fmt((sizes0[-1] / sizes0[0]) ** 0.31, 3)}. At every size most events are "
                "below the paper's scaling window (fraction below 1e-4: "
                + ", ".join(f"{fmt(100 * checks(g).get('frac_s_below_window', float('nan')), 2)}% "
                            f"at N = {n}" for n, g in fs)
                + "); the largest size s_max is "
                + ", ".join(fmt(checks(g).get("s_max")) for _, g in fs)
                + f" (a factor {fmt(checks(fs[-1][1])['s_max'] / checks(fs[0][1])['s_max'], 3)} "
                f"while N grows {fmt(sizes0[-1] / sizes0[0], 3)}-fold)"
                + (", so no event reaches the paper's bump at S > 1."
                   if all((checks(g).get("s_max") or 0) < 1 for _, g in fs) else "."))
        ch = a.get("chi") or {}
        if verdict(PAPER["chi"], ch.get("ci95")) == "differs":
            dg = [g["means"]["dgamma"] for _, g in fs]
            why.append(
                f"**chi**: {interval(ch.get('ci95'))} excludes 0.62: <Delta gamma> falls from "
                f"{fmt(dg[0]['mean'])} at N = {sizes0[0]} to {fmt(dg[-1]['mean'])} at "
                f"N = {sizes0[-1]} (factor {fmt(dg[0]['mean'] / dg[-1]['mean'], 3)}; N^0.62 "
                f"would give {fmt((sizes0[-1] / sizes0[0]) ** 0.62, 3)}).")
        df = a.get("d_f") or {}
        if verdict(PAPER["d_f"], df.get("ci95")) == "differs":
            sc = [g["means"]["S_c"] for _, g in fs]
            why.append(
                f"**d_f**: {interval(df.get('ci95'))} excludes 0.58: S_c = <S^2>/<S> is "
                + ", ".join(f"{fmt(x['mean'])} ± {fmt(x['se'], 2)}" for x in sc)
                + f" at N = {', '.join(str(n) for n in sizes0)}.")
        if v == "differs":
            tf = a.get("tau_fit") or {}
            tci, pci = tf.get("ci95"), tp.get("ci95")
            overlap = bool(tci and pci and tci[0] <= pci[1] and pci[0] <= tci[1])
            why.append(
                f"**tau = 2 - alpha d/d_f**: {fmt(tp.get('value'))} {interval(pci)} is "
                f"2 - 2 alpha/d_f with our alpha = {fmt(al.get('exponent_lsq'))} and d_f = "
                f"{fmt(df.get('exponent_lsq'))}, so it carries the disagreement of alpha; its "
                f"interval {'overlaps' if overlap else 'does not overlap'} that of our fitted tau "
                f"at N = {tf.get('n')}, {exponent(tf)}.")
        if al.get("ci95") and ch.get("ci95"):
            s_ = al["exponent_lsq"] + ch["exponent_lsq"]
            h_ = math.hypot((al["ci95"][1] - al["ci95"][0]) / 2,
                            (ch["ci95"][1] - ch["ci95"][0]) / 2)
            why.append(
                "**alpha + chi** (the exponent of <S>/<Delta gamma>, the size released per unit "
                f"strain): {fmt(s_)} ± {fmt(h_, 2)} here (95%, half-widths added in quadrature), "
                f"{fmt(PAPER['alpha'] + PAPER['chi'])} in the paper, "
                f"{'inside' if abs(s_ - PAPER['alpha'] - PAPER['chi']) <= h_ else 'outside'} "
                "our interval.")
    for r in rows:
        w(r)
    w("")

    # ---- orderings and means ----------------------------------------------------------------
    w(f"### Means against mu (N = {big})")
    w("")
    w("The paper: log <S_t> < log <S> < log <S_n> and log <Delta gamma_t> < log <Delta gamma> < "
      "log <Delta gamma_n> for every mu; <S_n> one to two decades above <S_t>; <S_t> falls and "
      "<S_n> grows as mu decreases, so that <S> is insensitive to mu; <sigma_t> << <sigma_n> ~ "
      "<sigma>, u and u_t uncorrelated; every mean departs from the frictionless one above "
      "mu_c ~ 1e-5. Ours (± standard error; an order holds when each step exceeds twice the "
      "combined standard error):")
    w("")
    w("| mu | events | <S_t> | <S> | <S_n> | sizes ordered | log10 <S_n>/<S_t> | <dgamma_t> | "
      "<dgamma> | <dgamma_n> | intervals ordered | <sigma_t>/<sigma_n> | <sigma_n>/<sigma> | "
      "corr(u, u_t) |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")

    def order(g, keys):
        m = [(g["means"].get(k) or {}) for k in keys]
        if any(x.get("mean") is None for x in m):
            return "n/a"
        parts = []
        for lo, hi in zip(m, m[1:]):
            d = hi["mean"] - lo["mean"]
            se = math.hypot(lo.get("se") or 0.0, hi.get("se") or 0.0)
            parts.append("<" if d > 2 * se else (">" if d < -2 * se else "~"))
        word = "yes" if parts == ["<", "<"] else ("no" if ">" in parts else "not resolved")
        return word + " (" + " ".join(parts) + ")"

    order_fail = []
    for mu in mus:
        g = g_at(mu)
        fl = g.get("fluctuations") or {}
        st = (g["means"].get("S_t") or {}).get("mean")
        sn = (g["means"].get("S_n") or {}).get("mean")
        o1 = order(g, ("S_t", "S", "S_n")) if mu > 0 else "n/a (mu = 0)"
        o2 = order(g, ("dgamma_t", "dgamma", "dgamma_n")) if mu > 0 else "n/a (mu = 0)"
        for o, what in ((o1, "sizes"), (o2, "intervals")):
            if not o.startswith(("yes", "n/a")):
                order_fail.append((mu, what, o, g))
        ratio_n = (fl.get("mean_sigma_n") / fl["mean_sigma"]) if fl.get("mean_sigma") else None
        w(f"| {fmt(mu)} | {g['events']['total']} | {mean_text(g, 'S_t')} | {mean_text(g, 'S')} | "
          f"{mean_text(g, 'S_n')} | {o1} | "
          f"{fmt(math.log10(sn / st), 2) if st and sn and mu > 0 else 'n/a'} | "
          f"{mean_text(g, 'dgamma_t')} | {mean_text(g, 'dgamma')} | {mean_text(g, 'dgamma_n')} | "
          f"{o2} | {fmt(fl.get('ratio_sigma_t_sigma_n'))} | {fmt(ratio_n)} | "
          f"{fmt(fl.get('corr_u_ut'), 2)} |")
    w("")
    fr = [g_at(m) for m in mus if m > 0]
    sm = [g["means"]["S"]["mean"] for g in [g_at(m) for m in mus]]
    w(f"<S> over mu at N = {big}: from {fmt(min(sm))} to {fmt(max(sm))} (factor "
      f"{fmt(max(sm) / min(sm), 3)} over mu = {fmt(mus[0])} ... {fmt(mus[-1])}).")
    if len(fr) >= 2:
        st = [(g["mu"], g["means"]["S_t"]["mean"]) for g in fr]
        sn = [(g["mu"], g["means"]["S_n"]["mean"]) for g in fr]
        inc = all(b[1] > a[1] for a, b in zip(st, st[1:]))
        dec = all(b[1] < a[1] for a, b in zip(sn, sn[1:]))
        w(f"<S_t> {'grows' if inc else 'does not grow monotonically'} with mu "
          f"({', '.join(fmt(v) for _, v in st)}); <S_n> "
          f"{'falls' if dec else 'does not fall monotonically'} with mu "
          f"({', '.join(fmt(v) for _, v in sn)}), mu = {', '.join(fmt(m) for m, _ in st)}.")
    g0b, gmin = g_at(0.0), (fr[0] if fr else None)
    if g0b and gmin:
        zs = []
        for k in ("S", "dgamma", "T", "M"):
            x, y = g0b["means"][k], gmin["means"][k]
            zs.append(f"<{k}> {fmt(y['mean'])} vs {fmt(x['mean'])} "
                      f"({fmt((y['mean'] - x['mean']) / math.hypot(x['se'], y['se']), 2)} standard "
                      "errors)")
        w(f"The smallest friction, mu = {fmt(gmin['mu'])} (above the paper's mu_c ~ 1e-5), against "
          "mu = 0: " + "; ".join(zs) + ".")
    def extreme(g, key, pick):
        b = (g.get("binned") or {}).get(key) or {}
        pts = [(m, c) for c, m, n in zip(b.get("centers", []), b.get("mean", []),
                                         b.get("count", [])) if m is not None and n and n >= 10]
        return pick(pts)[1] if pts else None

    dips = [(m, extreme(g_at(m), "T_shape", min), extreme(g_at(m), "M_shape", max)) for m in mus]
    w("Shape indexes (the paper: T/S^1/2 dips and M/S^1/2 peaks near S = 1e-4 as mu grows; "
      "figure 3), the bin of S (at least 10 events) where T/S^1/2 is smallest and M/S^1/2 "
      "largest: " + "; ".join(f"mu = {fmt(m)}: {fmt(t, 2)} and {fmt(x, 2)}" for m, t, x in dips)
      + ".")
    fb = [(m, checks(g_at(m)).get("frac_s_below_window")) for m in mus]
    w("Plateau of P(S) below S = 1e-4 (the paper: it grows with mu), as the fraction of events "
      "below 1e-4: " + ", ".join(f"{fmt(100 * f, 3)}% at mu = {fmt(m)}" for m, f in fb
                                  if f is not None) + ".")
    w("")
    for mu, what, o, g in order_fail:
        keys = ("S_t", "S", "S_n") if what == "sizes" else ("dgamma_t", "dgamma", "dgamma_n")
        why.append(f"**Order of the mean {what} at mu = {fmt(mu)}**: {o} (\"~\": the two "
                   "means differ by less than twice their combined standard error): "
                   + " vs ".join(f"<{k}> = {mean_text(g, k)}" for k in keys)
                   + f" ({g['events']['total']} events, {g['events']['normal']} normal, "
                   f"{g['events']['tangential']} tangential).")

    # ---- finite size -------------------------------------------------------------------------
    w("### Finite-size scaling at mu = 0")
    w("")
    w("| N | runs | events | steady strain | <S> | S_c | <dgamma> | s_max | events below 1e-4 |")
    w("|---|---|---|---|---|---|---|---|---|")
    for n in sizes0:
        g = g_at(0.0, n)
        c = checks(g)
        below = c.get("frac_s_below_window")
        w(f"| {n} | {len(g['runs'])} | {g['events']['total']} | {fmt(g['steady_strain'])} | "
          f"{mean_text(g, 'S')} | {mean_text(g, 'S_c')} | {mean_text(g, 'dgamma')} | "
          f"{fmt(c.get('s_max'))} | {fmt(100 * below, 3) + '%' if below is not None else 'n/a'} |")
    w("")
    if a:
        w(f"Fits over N = {', '.join(str(int(n)) for n in a.get('n', []))} (weighted least squares "
          "in log-log, Student-t 95% intervals): alpha = "
          f"{exponent(a.get('alpha'))}, chi = {exponent(a.get('chi'))}, d_f = "
          f"{exponent(a.get('d_f'))}.")
        w("")

    # ---- figures --------------------------------------------------------------------------------
    w("## Figures")
    w("")
    w(f"Drawn by `avalanche figures stats/grid.h5` in the campaign (copied to "
      f"`{res_rel}/figures/`), "
      "except the parts figure, drawn by `report.py --collect` from grid.json.")
    w("")
    captions = {
        "fig1_stress.png": "Figure 1: scaled stress fluctuations u, u_n, u_t and their scatter "
                           "plots (the group of largest mu and N).",
        "fig2_pdf_spectrum.png": f"Figures 2 and 4: P(S) and P(T) per mu at N = {big}, and the "
                                 "spectrum of the drop rate with its corner frequencies.",
        "fig3_scaling.png": "Figure 3: T and M against S (largest mu and N) and the shape "
                            "indexes T/S^1/2, M/S^1/2 per mu.",
        "fig4_fss.png": "Figure 5: finite-size scaling at mu = 0: <S>, S_c and <Delta gamma> "
                        "against N with the fits.",
        "fig5_mean_vs_mu.png": f"Figure 7: the means of S, S_n, S_t and of the intervals against "
                               f"mu at N = {big}.",
    }
    for name in camp.get("figures", []):
        w(f"![{name}]({rel}/figures/{name})")
        w("")
        w(captions.get(name, name))
        w("")
    if camp.get("figure_parts"):
        w(f"![parts]({rel}/figures/{camp['figure_parts']})")
        w("")
        w(f"Figure 6: P(S), P(S_n), P(S_t) at mu = 0.1, N = {big}, with the MLE fits (dashed) in "
          "the window 1e-4 < S < 1 (shaded).")
        w("")

    # ---- disagreements -------------------------------------------------------------------------
    w("## Where we differ, and the evidence")
    w("")
    if not why:
        w("Every compared number agrees within its 95% interval.")
    for s in why:
        w("- " + s)
    w("")
    notes = list(grid.get("notes", [])) + [f"{g['id']} (mu = {fmt(g['mu'])}, N = {g['n']}): {n}"
                                           for g in gr.groups for n in g.get("notes", [])]
    if notes:
        w("Notes of the analysis: " + "; ".join(notes) + ".")
        w("")
    w("## The older runs")
    w("")
    w("The paper-lite campaign (N = 256 ... 2048, `campaigns/paper-lite`) keeps its config and "
      "command; its shortened run's results, which this page replaces, are in the history of "
      "this file (`git log -- docs/REPRODUCTION.md`) and in `docs/figures/paper-lite/`.")
    return "\n".join(out) + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("source", nargs="?", help="a grid.json (tables only) or a results folder (page)")
    p.add_argument("--collect", nargs=2, metavar=("RUN_DIR", "RESULTS"),
                   help="copy a finished campaign's small outputs into RESULTS")
    p.add_argument("--commit", default="unknown",
                   help="commit the campaign's binary was built from")
    p.add_argument("--binary", default="",
                   help="the campaign's avalanche binary: recorded, and run for the T, M ~ S^x "
                        "fits where our sizes are (analyze --scaling-window)")
    p.add_argument("--command", default="",
                   help="the exact campaign command line (default: the Snakefile on --config)")
    p.add_argument("--config", default=os.path.join(REPO, "campaigns", "paper-8192", "config.yaml"),
                   help="the campaign config (copied into RESULTS)")
    p.add_argument("--scene", default="",
                   help="the scene the campaign ran (default RUN_DIR/scene.toml)")
    p.add_argument("--note", default="", help="one sentence on the machine while it ran")
    a = p.parse_args()
    a.argv = sys.argv[1:]
    if a.collect:
        if not a.command:
            a.command = shlex.join(["snakemake", "-s", "campaigns/Snakefile", "--configfile",
                                    os.path.relpath(os.path.abspath(a.config), REPO),
                                    "--directory", a.collect[0], "--cores", "2"])
        if not a.scene and os.path.exists(os.path.join(a.collect[0], "scene.toml")):
            a.scene = os.path.join(a.collect[0], "scene.toml")
        collect(a)
    elif a.source and os.path.isdir(a.source):
        sys.stdout.write(page(a.source))
    elif a.source:
        print("\n".join(tables(json.load(open(a.source)))))
    else:
        p.error("give a grid.json, a results folder, or --collect RUN_DIR RESULTS")


if __name__ == "__main__":
    main()
