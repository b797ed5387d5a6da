#!/usr/bin/python3
"""The paper's numbers (SPEC.md) beside a campaign's: tables, or the whole docs/REPRODUCTION.md.

    campaigns/report.py out/paper-lite/stats/grid.json > results.md          # tables only
    campaigns/report.py --collect out/paper-8192 campaigns/paper-8192/results \\
        --commit COMMIT --binary build/release/app/avalanche                 # fill a results folder
    campaigns/report.py campaigns/paper-8192/results > docs/REPRODUCTION.md  # the whole page

A grid.json is the JSON summary of `avalanche analyze` over the whole grid (docs/ANALYSIS.md).
A results folder holds a finished campaign's small outputs, written by --collect from the
campaign's directory (campaigns/collect.py says what each file holds). The page is made from
that folder alone: every number on it is read or computed from those files; "n/a" marks what
the analysis could not compute. Prints nothing it did not read. One method of Page per section
of the page, in the page's order (Page.SECTIONS).
"""
import argparse
import datetime
import json
import math
import os
import re
import shlex
import sys
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402  (campaigns/common.py)
from common import REPO, decade, fmt, verdict  # noqa: E402

# The paper's numbers (SPEC.md, "Numbers the paper reports"; N = 8192 unless noted).
PAPER = {
    "tau_0": 0.98, "tau_01": 1.33, "kappa_01": 1.30, "corner_0": 1e-1, "corner_01": 1e-3,
    "beta": 2.0, "x_TS": 0.5, "x_MS": 0.5, "alpha": 0.31, "chi": 0.62, "d_f": 0.58,
    "tau_pred": 0.93, "events": 1e6, "steady_strain": 1.0, "steps_per_run": 2e7, "mu_c": 1e-5,
    "n": 8192,
}

# The sizes the paper's figures reach (SPEC "Numbers the paper reports"): P(S) past S = 1 with a
# bump above it, and T ~ S^1/2 up to S = 1e2. No avalanche can exceed L^2 sigma (a stress drop
# cannot exceed the stress), so a unit of S in which L^2 sigma stays below them cannot be the
# paper's.
PAPER_RANGES = (("P(S) past S = 1 and its bump above it", 1.0),
                ("T ~ S^1/2 up to S = 1e2", 1e2))

# The size units of the analysis (README: analysis.size_unit), SPEC's first.
UNITS = ("stress", "k_n", "pressure")
UNIT_NAMES = {"stress": "SPEC's, S = L^2 Delta sigma in m d0^2/t0^2", "k_n": "S / k_n",
              "pressure": "S / <p>"}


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


def clock(seconds):
    h, rest = divmod(int(round(seconds)), 3600)
    return f"{h} h {rest // 60:02d} min" if h else f"{rest // 60} min {rest % 60:02d} s"


def scene_k_n(scene):
    """k_n of a scene: contact.k_n, or from the restitution e with eta_n = k_n (t0 = 1, m = 1):
    k_n = 2 / ((pi / ln(1/e))^2 + 1), as the engine derives it (engine/scene.cpp, SPEC)."""
    c = scene.get("contact", {})
    if c.get("k_n", 0) > 0:
        return float(c["k_n"])
    a = math.pi / math.log(1.0 / float(c.get("restitution", 1.0)))
    return 2.0 / (a * a + 1.0)


def scene_area(scene, n):
    """L^2 of N disks of the scene's mixture (mean diameter 1) at its area fraction (SPEC)."""
    p = scene.get("particles", {})
    r = float(p.get("diameter_ratio", 1.4))
    ds, dl = 2.0 / (1.0 + r), 2.0 * r / (1.0 + r)
    return n * math.pi * (ds * ds + dl * dl) / (8.0 * float(p.get("phi", 0.9)))


def checks(g):
    return g.get("scale_checks") or {}


ORDERS = (("S_t", "S", "S_n"), ("dgamma_t", "dgamma", "dgamma_n"))


def unresolved_steps(g, keys):
    """(key a, key b, difference of means, events needed) of each step of an order that differs
    by less than twice the combined standard error; the events that would resolve it if the
    standard errors fall as 1/sqrt(events) and the means stay (None when the means are equal)."""
    m = [(g["means"].get(k) or {}) for k in keys]
    out = []
    for (ka, a), (kb, b) in zip(zip(keys, m), zip(keys[1:], m[1:])):
        if a.get("mean") is None or b.get("mean") is None:
            continue
        d = b["mean"] - a["mean"]
        se = math.hypot(a.get("se") or 0.0, b.get("se") or 0.0)
        if abs(d) <= 2 * se:
            out.append((ka, kb, d, g["events"]["total"] * (2 * se / abs(d)) ** 2 if d else None))
    return out


def resolving(g, keys):
    """unresolved_steps as a sentence of the page."""
    parts = []
    for ka, kb, d, need in unresolved_steps(g, keys):
        if need is None:
            parts.append(f"<{ka}> and <{kb}> are equal: no count of events orders them")
        else:
            parts.append(f"<{ka}> {'<' if d > 0 else '>'} <{kb}> at twice the standard error "
                         f"needs about {fmt(need, 2)} events")
    if not parts:
        return ""
    return (" With the standard errors falling as 1/sqrt(events) and the same means: "
            + "; ".join(parts) + ".")


def fits_of_group(g):
    """What the stability table keeps of a group's analysis (collect.stability writes them)."""
    return {"mu": g["mu"], "n": g["n"], "runs": g["runs"], "events": g["events"]["total"],
            "steady_strain": g["steady_strain"], "S": g["fits"].get("S"), "T": g["fits"].get("T")}


def load(path):
    return json.load(open(path)) if os.path.exists(path) else None


class Page:
    """docs/REPRODUCTION.md from one results folder: one method per section, in SECTIONS."""

    SECTIONS = ("header", "size_unit", "what_was_run", "cost", "paper_numbers", "means_vs_mu",
                "protocols", "stability", "finite_size", "figures", "disagreements", "older_runs")

    def __init__(self, results):
        self.grid = json.load(open(os.path.join(results, "grid.json")))
        self.walls = json.load(open(os.path.join(results, "walls.json")))
        self.camp = json.load(open(os.path.join(results, "campaign.json")))
        self.config_text = open(os.path.join(results, "config.yaml")).read()
        self.scaling = load(os.path.join(results, "scaling_window.json"))
        self.stress = load(os.path.join(results, "stress_scale.json"))
        self.stab = load(os.path.join(results, "stability.json"))
        # The same mu run by the paper's literal protocol, collected into RESULTS/literal.
        self.literal = load(os.path.join(results, "literal", "grid.json"))
        self.other = {u: load(os.path.join(results, "units", f"grid.{u}.json")) for u in UNITS}
        scene_path = os.path.join(results, "scene.toml")
        self.scene_text = open(scene_path).read() if os.path.exists(scene_path) else None
        self.scene = tomllib.loads(self.scene_text) if self.scene_text else {}
        for key, value in (self.camp.get("set") or {}).items():  # the config's overrides
            section, name = key.split(".", 1)
            self.scene.setdefault(section, {})[name] = value
        self.gr = Grid(self.grid)
        self.rel = os.path.relpath(os.path.abspath(results), os.path.join(REPO, "docs"))
        self.res_rel = common.repo_rel(results)
        self.big = self.friction_size()
        self.mus = self.gr.mus(self.big)
        self.sizes0 = self.gr.sizes(0.0)
        self.runs = self.walls["runs"]
        self.jobs = self.walls["jobs"]
        self.out, self.why = [], []
        self.strains = sorted({(g["n"], round(g["steady_strain"] / len(g["runs"]), 6))
                               for g in self.gr.groups})

    def friction_size(self):
        """The N the page compares with the paper: the paper's (SPEC: 8192) when a group has it,
        else the N run at the most friction coefficients (the larger on a tie). Not simply the
        largest N: the finite-size scaling adds sizes at mu = 0 alone (paper-full: 16384)."""
        ns = {g["n"] for g in self.gr.groups}
        if PAPER["n"] in ns:
            return PAPER["n"]
        return max(ns, key=lambda n: (len(self.gr.mus(n)), n))

    def w(self, line):
        self.out.append(line)

    def g_at(self, mu, n=None):
        return self.gr.group(mu, self.big if n is None else n)

    def text(self):
        for name in self.SECTIONS:
            getattr(self, name)()
        return "\n".join(self.out) + "\n"

    # ---- header -------------------------------------------------------------------------------
    def header(self):
        w = self.w
        w("<!-- Generated by campaigns/report.py from " + self.res_rel + "; do not edit by hand: "
          "tests/app/reproduction_page.sh checks that the page and the results agree. -->")
        w("# Reproducing the paper at its own size: N = " + str(self.big))
        w("")
        w("This page compares avalanche with K. Saitoh, *The role of microscopic friction in "
          "statistics and scaling laws of avalanches* (`../shared/paper`; model, protocol and the "
          "paper's numbers in `../shared/SPEC.md`). Every number below is read or computed by "
          f"`campaigns/report.py` from the campaign's committed outputs in `{self.res_rel}/` "
          "(the analysis JSON of `avalanche analyze`, docs/ANALYSIS.md; the run wall times; the "
          "figures); nothing is typed by hand.")
        w("")
        missing = self.waves_missing()
        if missing:
            merged = [v["name"] for v in self.camp.get("waves", [])]
            w("**Not complete yet.** This page is made from the waves merged so far ("
              + ", ".join(f"`{v}`" for v in merged) + "); still to run or collect: "
              + ", ".join(f"`{v}`" for v in missing) + ". `campaigns/paper-full/STATUS.md` says "
              "where each stands; the page is made again, with the same commands, when they are "
              "in.")
            w("")

    def waves_missing(self):
        """The waves of campaigns/paper-full a page made from its results does not hold yet: those
        its merge (campaign.json) lacks, and literal when results/literal is absent."""
        if self.res_rel != common.FULL_RESULTS:
            return []
        merged = {v["name"] for v in self.camp.get("waves", [])}
        return [v for v in common.FULL_WAVES
                if (self.literal is None if v == "literal" else v not in merged)]

    # ---- the unit of S -----------------------------------------------------------------------
    def unit_factors(self, g):
        """unit -> the factor that turns a size in m d0^2/t0^2 into that unit, for group g."""
        rows = self.stress_rows(g)
        k_n = rows[0]["k_n"] if rows else scene_k_n(self.scene) if self.scene else None
        p = ((g.get("steady_state") or {}).get("pressure") or {}).get("mean")
        return {"stress": 1.0, "k_n": 1.0 / k_n if k_n else None,
                "pressure": 1.0 / p if p else None}

    def stress_rows(self, g):
        """The rows of stress_scale.json of group g's runs (none before the file existed)."""
        files = set(g["runs"])
        return [r for r in (self.stress or {}).values() if r["file"] in files]

    def area(self, g):
        rows = self.stress_rows(g)
        if rows:
            return rows[0]["box_length"] ** 2
        return scene_area(self.scene, g["n"]) if self.scene else None

    def largest(self, g, key):
        """The largest sampled steady-state value of /series key over group g's runs, or None."""
        xs = [r[key]["max"] for r in self.stress_rows(g) if (r.get(key) or {}).get("max")]
        return max(xs) if xs else None

    def size_unit(self):
        w = self.w
        groups = sorted(self.gr.groups, key=lambda g: (g["n"] != self.big, g["mu"], g["n"]))
        stress_groups = [g for g in groups if g.get("size_unit") == "stress"]
        have_max = all(self.largest(g, "sigma") for g in stress_groups)
        w("## The unit of S the paper's ranges admit")
        w("")
        w("A stress drop cannot exceed the stress, so no avalanche is larger than L^2 sigma at its "
          "start. The paper's figures reach sizes that this bounds: "
          + "; ".join(f"{what} (S = {decade(s)})" for what, s in PAPER_RANGES)
          + ". Per group, L^2 times the steady-state shear stress in each size unit of the "
          "analysis (README: `analysis.size_unit`; k_n "
          + ("from the run files" if self.stress else
             "derived from the scene's restitution as the engine does, "
             f"{fmt(scene_k_n(self.scene), 4) if self.scene else 'n/a'}") + ", <p> the group's "
          "mean pressure), beside the largest avalanche s_max each unit gives:")
        w("")
        w("| mu | N | L^2 | <sigma> | largest sigma | <p> | "
          + " | ".join(f"L^2 <sigma>, {u}" for u in UNITS) + " | "
          + " | ".join(f"s_max, {u}" for u in UNITS) + " |")
        w("|" + "---|" * (6 + 2 * len(UNITS)))
        for g in stress_groups:
            f = self.unit_factors(g)
            l2 = self.area(g)
            s = g["steady_state"]["sigma"]["mean"]
            smax = checks(g).get("s_max")
            top = self.largest(g, "sigma")
            w(f"| {fmt(g['mu'])} | {g['n']} | {fmt(l2, 4)} | {fmt(s)} | "
              f"{fmt(top) if top else 'not collected'} | "
              f"{fmt(g['steady_state']['pressure']['mean'])} | "
              + " | ".join(fmt(l2 * s * f[u]) if l2 and f[u] else "n/a" for u in UNITS) + " | "
              + " | ".join(fmt(smax * f[u]) if smax and f[u] else "n/a" for u in UNITS) + " |")
        w("")
        if have_max:
            bound, basis = "largest", "the largest sampled stress of the steady state"
        else:
            bound, basis = "mean", "the mean stress"
            w("The largest stress of each run is not in these committed results (the campaign "
              "predates `stress_scale.json`, which `campaigns/report.py --collect` now writes "
              "from each run file's `/series`), so the bound below is read on the mean stress: "
              "a size S needs a stress S/L^2 at the avalanche's start, i.e. S/(L^2 <sigma>) "
              "times the mean.")
            w("")
        at_big = [g for g in stress_groups if g["n"] == self.big]
        w(f"Per unit, against the paper's sizes at N = {self.big} ({basis}; \"admits\" when "
          f"L^2 sigma reaches the size in every group at N = {self.big}):")
        w("")
        w(f"| unit | L^2 sigma over the groups at N = {self.big} | "
          + " | ".join(f"{what}: sigma needed / {'largest' if have_max else 'mean'} sigma"
                       for what, _ in PAPER_RANGES) + " | admits the paper's ranges |")
        w("|" + "---|" * (3 + len(PAPER_RANGES)))
        self.admitted = []
        for u in UNITS:
            caps = []
            for g in at_big:
                f, l2 = self.unit_factors(g)[u], self.area(g)
                sig = self.largest(g, "sigma") if have_max else g["steady_state"]["sigma"]["mean"]
                if f and l2 and sig:
                    caps.append(l2 * sig * f)
            if not caps:
                w(f"| {u} ({UNIT_NAMES[u]}) | n/a | " + " | ".join("n/a" for _ in PAPER_RANGES)
                  + " | n/a |")
                continue
            need = [s / min(caps) for _, s in PAPER_RANGES]
            ok = all(x <= 1.0 for x in need)
            if ok:
                self.admitted.append(u)
            w(f"| {u} ({UNIT_NAMES[u]}) | {fmt(min(caps))} to {fmt(max(caps))} | "
              + " | ".join(f"{fmt(x)}" for x in need) + f" | {'yes' if ok else 'no'} |")
        w("")
        if self.admitted:
            w("The paper's ranges admit " + " and ".join(f"`{u}` ({UNIT_NAMES[u]})"
                                                       for u in self.admitted)
              + f" on the {bound} stress; the rest of this page reads S in SPEC's unit, where the "
              "analysis fixed its windows (the paper's windows taken in m d0^2/t0^2). This is a "
              "consequence of the paper's stated sizes and of our stresses, not of how well an "
              "exponent agrees in one unit or another.")
        else:
            w("No unit of the analysis admits the paper's ranges on "
              f"the {bound} stress in every group at N = {self.big}.")
        if not have_max and len(self.admitted) < len(UNITS):
            w("On the mean stress, admitting a unit is settled (the largest stress is at least "
              "the mean), excluding one is not: it needs the stress to reach the factors above "
              "at an avalanche's start, which the largest stress of the next campaign's "
              "`stress_scale.json` decides.")
        w("")
        for u in self.admitted:
            self.admitted_unit(u, stress_groups)

    def admitted_unit(self, u, groups):
        """The means and largest sizes in an admitted unit (exact: a factor per group), and the
        fits in the paper's windows when the results hold the grid analysed in that unit."""
        w = self.w
        w(f"### Sizes in the unit `{u}` ({UNIT_NAMES[u]})")
        w("")
        w("The mean sizes and the largest avalanche per group, converted exactly (one factor per "
          "group) from the analysis in m d0^2/t0^2 (± standard error):")
        w("")
        w("| mu | N | events | <S_t> | <S> | <S_n> | S_c = <S^2>/<S> | s_max |")
        w("|---|---|---|---|---|---|---|---|")
        for g in groups:
            f = self.unit_factors(g)[u]
            smax = checks(g).get("s_max")

            def m(k):
                e = (g.get("means") or {}).get(k) or {}
                if e.get("mean") is None:
                    return "n/a"
                return f"{fmt(e['mean'] * f)} ± {fmt(e['se'] * f, 2)}"
            w(f"| {fmt(g['mu'])} | {g['n']} | {g['events']['total']} | {m('S_t')} | {m('S')} | "
              f"{m('S_n')} | {m('S_c')} | {fmt(smax * f if smax is not None else None)} |")
        w("")
        other = self.other.get(u)
        if other:
            og = Grid(other)
            w(f"The paper's windows in this unit (`{other['commands'][0]}` and the same per "
              "group, from `units/grid." + u + ".json`):")
            w("")
            w("| quantity | paper | here (95% interval) | |")
            w("|---|---|---|---|")
            for mu, key, paper, what in ((0.0, "S", PAPER["tau_0"], "tau"),
                                         (0.1, "S", PAPER["tau_01"], "tau"),
                                         (0.0, "T_vs_S", PAPER["x_TS"], "T ~ S^x"),
                                         (0.2, "T_vs_S", PAPER["x_TS"], "T ~ S^x"),
                                         (0.0, "M_vs_S", PAPER["x_MS"], "M ~ S^x"),
                                         (0.2, "M_vs_S", PAPER["x_MS"], "M ~ S^x")):
                f, n = og.fit(mu, key, self.big)
                if n:
                    w(f"| {what} in {win(f)}, mu = {fmt(mu)} | {fmt(paper)} | {exponent(f)}, "
                      f"N = {n} | {verdict(paper, (f or {}).get('ci95'))} |")
            w("")
        else:
            runs = self.g_at(0.1)["runs"] if self.g_at(0.1) else ["RUN.h5"]
            w("The exponents in the paper's windows taken in this unit need the run files "
              "re-analysed, and they are not committed: per group, in the campaign directory, "
              f"`{shlex.join(['avalanche', 'analyze', *runs, '--size-unit', u])}` (likewise "
              "for every group), or for the whole grid at once "
              f"`campaigns/report.py --collect out/{self.camp_name()} {self.res_rel} --binary "
              f"{common.BUILT} --size-units {u}`, which keeps them in `units/grid.{u}.json` "
              "for this page.")
            w("")

    def camp_name(self):
        return self.camp.get("name") or os.path.basename(os.path.dirname(self.camp["config"]))

    def what_was_run(self):
        camp, config_text, gr = self.camp, self.config_text, self.gr
        res_rel, big = self.res_rel, self.big
        mus, sizes0, g_at, w, strains = self.mus, self.sizes0, self.g_at, self.w, self.strains
        w("## What was run")
        w("")
        header = [l[1:].strip() for l in config_text.splitlines() if l.startswith("#")]
        header = [l for l in header if l and not l.startswith(("snakemake", "--", "campaigns/"))]
        waves = camp.get("waves")
        if waves:  # collected wave by wave and merged (collect.merge)
            w(f"The campaign `campaigns/{self.camp_name()}` (Snakemake workflow "
              f"`campaigns/Snakefile`), run in {len(waves)} waves, one config each ("
              + ", ".join(f"`{v['config']}`" for v in waves) + "), each collected on its own "
              "(" + ", ".join(f"`{v['results']}`" for v in waves) + ") and merged; the configs "
              "say:")
        else:
            w(f"The campaign `{camp['config']}` (Snakemake workflow `campaigns/Snakefile`), whose "
              "config says:")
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
        if sets.get("shear.transient_strain_step") and sets.get("shear.transient_strain"):
            steps = (f"{fmt(sets['shear.transient_strain_step'])} up to strain "
                     f"{fmt(sets['shear.transient_strain'])}, then "
                     f"{fmt(sets.get('shear.strain_step'))}")
        else:
            steps = f"{fmt(sets.get('shear.strain_step'))} throughout"
        w(f"| strain step | 1e-7 throughout | {steps} |")
        w(f"| steady state counted from strain | 1 | {fmt(sets.get('shear.steady_from'))} |")
        w("| recorded steady strain per run | 1 (strain 1 to 2) | "
          + "; ".join(f"{fmt(s)} at N = {n}" for n, s in strains) + " |")
        ev_big = [g_at(m)["events"]["total"] for m in mus]
        w(f"| avalanches per group | 1e6 | {min(ev_big)} to {max(ev_big)} at N = {big}; "
          + "; ".join(f"{g_at(0.0, n)['events']['total']} at N = {n}" for n in sizes0 if n != big)
          + " (mu = 0) |")
        w("")
        if self.scene_text:
            m = re.search(r'^slide_direction\s*=\s*"(\w+)"', self.scene_text, re.M)
            same = camp.get("scene_matches")
            w(f"The scene is `{res_rel}/scene.toml`"
              + (f" (identical to `{same}` when collected)" if same else "")
              + f", with `contact.slide_direction = \"{m.group(1) if m else 'n/a'}\"` (dynamic "
              "friction, chosen by the convention study of issue 10, `campaigns/conventions`); the "
              "config's `set` and `set_by_n` override it per point.")
            w("")

    def cost(self):
        walls, camp, res_rel, big = self.walls, self.camp, self.res_rel, self.big
        mus, runs, jobs, w, strains = self.mus, self.runs, self.jobs, self.w, self.strains
        w("### Command, commit and wall time")
        w("")
        w(f"Binary: {common.binary_text(camp['binary'])}. The campaign, from the repository root; "
          "paths are written as a checkout sees them (the campaign directory as "
          f"`{camp['run_dir']}`, the binary as `{common.BUILT}`), not where they lay on the "
          "machine that ran it:")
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
        # Sessions killed outright before the run logs had heartbeats left no time (collect.py:
        # run_walls): a run with one has no known wall time, and the sums are lower bounds.
        untimed = {k: r for k, r in runs.items() if r.get("sessions_unrecorded")}
        cut = sum(r.get("sessions_cut", 0) for r in runs.values())
        if starts and ends:
            span = (max(ends) - min(starts)).total_seconds()
            w(f"Wall time: {clock(span)} from the first job ({min(starts):%Y-%m-%d %H:%M}) to the "
              f"last ({max(ends):%H:%M}) over {len(walls['snakemake_sessions'])} Snakemake "
              f"session(s), {len(jobs)} jobs, two cores; the runs took "
              f"{'at least ' if untimed else ''}{clock(total_run)} of wall "
              f"time added up ({fmt(total_run / 3600)} core-hours at one thread per run).")
        if untimed:
            w(f"{sum(r['sessions_unrecorded'] for r in untimed.values())} session(s) of "
              f"{len(untimed)} run(s) were killed outright (the machine or the working session "
              "ending) and left no time: before `campaigns/run_point.sh` had its heartbeat, or "
              "before its first beat. Their wall time is unknown, so those runs have a lower "
              "bound and no rate below.")
        if cut:
            w(f"{cut} session(s) were killed outright and are timed by their last heartbeat "
              "(within a minute below the truth).")
        if camp.get("note"):
            w(camp["note"])
        w("")
        w("| run | N | mu | seed | shear steps | wall (s) | sessions | particle-steps/s |")
        w("|---|---|---|---|---|---|---|---|")
        for name, r in sorted(runs.items(),
                              key=lambda kv: (kv[1]["n"], kv[1]["mu"], kv[1]["seed"])):
            steps = r.get("shear_steps")
            lost = r.get("sessions_unrecorded", 0)
            rate = r["n"] * steps / r["wall_s"] if steps and r["wall_s"] and not lost else None
            wall = (f"{r['wall_s']:.0f}" if r["sessions"] else "not finished") if not lost else (
                f">= {r['wall_s']:.0f} ({lost} session(s) untimed)")
            w(f"| {r['file']} | {r['n']} | {fmt(r['mu'])} | {r['seed']} | {fmt(steps)} | "
              f"{wall} | {len(r['sessions']) + lost} | {fmt(rate)} |")
        an = [j for j in jobs if j["rule"].startswith("analyze") and "seconds" in j]
        fig = [j for j in jobs if j["rule"] == "figures" and "seconds" in j]
        w("")
        w(f"Analysis: {len(an)} `avalanche analyze` jobs, {fmt(sum(j['seconds'] for j in an))} s "
          f"together; figures {fmt(sum(j['seconds'] for j in fig))} s (Snakemake's job times, "
          "1 s resolution).")
        w("")
        big_runs = [r for r in runs.values() if r["n"] == big and r.get("shear_steps")
                    and not r.get("sessions_unrecorded")]
        recorded = min(st for n, st in strains if n == big)
        if big_runs:  # the paper's protocol at the speed of the timed runs
            per_step = sum(r["wall_s"] / r["shear_steps"] for r in big_runs) / len(big_runs)
            paper_h = per_step * PAPER["steps_per_run"] * len(mus) / 3600 / 2
        if recorded >= PAPER["steady_strain"]:  # the paper's strain, not cut
            cost = ""
            if big_runs:
                cost = (f": {fmt(paper_h, 2)} h on two cores for {len(mus)} friction "
                        f"coefficients at the measured {fmt(per_step, 3)} s per step of an "
                        f"N = {big} run here, mean over {len(big_runs)} timed runs")
            w(f"**What differs from the paper's protocol.** Every run at N = {big} records at "
              f"least {fmt(recorded)} of steady strain, the paper's {fmt(PAPER['steady_strain'])}; "
              f"the paper shears at strain step 1e-7 from the packing ({fmt(PAPER['steps_per_run'])} "
              f"steps per mu{cost}), where these runs reach the steady state by the fast start "
              "above"
              + ("; the literal protocol runs beside it (below)" if self.literal else "")
              + ". The event counts per group and the per-group `scale_checks` are below.")
            w("")
        elif big_runs:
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

    def paper_numbers(self):
        w, big = self.w, self.big
        w("## The paper's numbers beside ours")
        w("")
        w(f"Per-group numbers at N = {big} (the paper's size); exponents are maximum-likelihood fits "
          "of a truncated power law with a bootstrap 95% interval where one applies (least squares "
          "of the binned PDF in parentheses; docs/ANALYSIS.md), else least squares with a Student-t "
          "95% interval. \"agrees\" means the paper's value lies in our 95% interval.")
        w("")
        w("| quantity | paper | here (95% interval) | |")
        w("|---|---|---|---|")
        self.rows = []
        for part in (self.tau_rows, self.kappa_rows, self.spectrum_rows, self.scaling_rows,
                     self.fss_rows):
            part()
        for r in self.rows:
            w(r)
        w("")

    def exp_row(self, label, paper, fit, n, extra=""):
        """One exponent's row of the table; its verdict."""
        ci = (fit or {}).get("ci95")
        v = verdict(paper, ci)
        self.rows.append(f"| {label} | {fmt(paper)} | {exponent(fit)}, N = {n}{extra} | {v} |")
        return v

    def tau_rows(self):
        """tau at mu = 0 and 0.1 in the paper's window."""
        rows, why, g_at, exp_row = self.rows, self.why, self.g_at, self.exp_row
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

    def kappa_rows(self):
        """P(T) at mu = 0 (no power law) and kappa at mu = 0.1."""
        rows, why, g_at, exp_row = self.rows, self.why, self.g_at, self.exp_row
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

    def spectrum_rows(self):
        """The spectrum's corner frequency and slope at mu = 0 and 0.1."""
        rows, why, g_at, scaling = self.rows, self.why, self.g_at, self.scaling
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

    def scaling_rows(self):
        """T ~ S^x and M ~ S^x at mu = 0 and 0.2, in the paper's window and in ours."""
        rows, why, g_at, scaling = self.rows, self.why, self.g_at, self.scaling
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

    def fss_rows(self):
        """alpha, chi, d_f and tau = 2 - alpha d/d_f over the sizes at mu = 0."""
        rows, why, g_at, gr, sizes0 = self.rows, self.why, self.g_at, self.gr, self.sizes0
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

    def means_vs_mu(self):
        big, mus, why, g_at, w = self.big, self.mus, self.why, self.g_at, self.w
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
            keys = ORDERS[0] if what == "sizes" else ORDERS[1]
            why.append(f"**Order of the mean {what} at mu = {fmt(mu)}**: {o} (\"~\": the two "
                       "means differ by less than twice their combined standard error): "
                       + " vs ".join(f"<{k}> = {mean_text(g, k)}" for k in keys)
                       + f" ({g['events']['total']} events, {g['events']['normal']} normal, "
                       f"{g['events']['tangential']} tangential)." + resolving(g, keys))

    def protocols(self):
        """The literal protocol's groups (strain step 1e-7 from the packing) beside the fast
        start's of the same mu and N, when the results hold them (RESULTS/literal)."""
        if not self.literal:
            return
        w = self.w
        pairs = [(lg, self.gr.group(lg["mu"], lg["n"])) for lg in Grid(self.literal).groups]
        pairs = [(lg, fg) for lg, fg in pairs if fg]
        w("### The literal protocol beside the fast start")
        w("")
        w("The paper shears at strain step 1e-7 from the packing and counts events from strain "
          "1; the runs above reach the steady state fast (`results/literal` holds the literal "
          "runs; the fast start's column pools all its packings, the table of how far the "
          "exponents move has each alone). Means ± standard error, and their difference in combined standard errors; "
          "exponents with 95% intervals, and whether the intervals overlap:")
        w("")
        w("| mu | N | quantity | literal | fast start | difference |")
        w("|---|---|---|---|---|---|")
        for lg, fg in pairs:
            head = f"| {fmt(lg['mu'])} | {lg['n']} |"
            w(f"{head} events (steady strain) | {lg['events']['total']} "
              f"({fmt(lg['steady_strain'])}) | {fg['events']['total']} "
              f"({fmt(fg['steady_strain'])}) | |")
            for k in ("S", "S_n", "S_t", "dgamma", "T"):
                a, b = (lg.get("means") or {}).get(k) or {}, (fg.get("means") or {}).get(k) or {}
                z = None
                if a.get("mean") is not None and b.get("mean") is not None:
                    se = math.hypot(a.get("se") or 0.0, b.get("se") or 0.0)
                    z = (a["mean"] - b["mean"]) / se if se else None
                w(f"{head} <{k}> | {mean_text(lg, k)} | {mean_text(fg, k)} | "
                  f"{fmt(z, 2) + ' standard errors' if z is not None else 'n/a'} |")
            for key, what in (("S", "tau"), ("T", "kappa")):
                fa, fb = lg["fits"].get(key) or {}, fg["fits"].get(key) or {}
                ca, cb = fa.get("ci95"), fb.get("ci95")
                both = ca and cb
                w(f"{head} {what} in {win(fa, 'S' if key == 'S' else 'T')} | {exponent(fa)} | "
                  f"{exponent(fb)} | "
                  + (("intervals overlap" if ca[0] <= cb[1] and cb[0] <= ca[1]
                      else "intervals do not overlap") if both else "n/a") + " |")
        w("")

    def stability(self):
        """tau and kappa per packing, per sub-window of S, and over the last strain only."""
        w = self.w
        w("### How far the exponents move")
        w("")
        if not self.stab:
            w("Per packing, per sub-window and over part of the strain: not in these results "
              f"(`campaigns/report.py --collect out/{self.camp_name()} {self.res_rel} --binary "
              f"{common.BUILT} --stability` fits them from the run files into "
              "`stability.json`).")
            w("")
            return

        def row(label, x, strain=None):
            w(f"| {label} | {fmt(x['mu'])} | {x['n']} | {x['events']} | "
              f"{strain or fmt(x['steady_strain'])} | {exponent(x['S'])} ({win(x['S'])}) | "
              f"{exponent(x['T'])} |")

        w("| fit | mu | N | events | steady strain | tau (window) | kappa |")
        w("|---|---|---|---|---|---|---|")
        for x in self.stab.get("seeds", []):
            row(f"one packing, `{x['runs'][0]}`", x)
        for g in self.gr.groups:
            if len(g["runs"]) > 1 and any(same_mu(x["mu"], g["mu"]) and x["n"] == g["n"]
                                          for x in self.stab.get("seeds", [])):
                row(f"its {len(g['runs'])} packings pooled", fits_of_group(g))
        for x in self.stab.get("windows", []):
            row("sub-window of S", x)
        for x in self.stab.get("last_strain", []):
            span = fmt(self.stab["last_strain_span"])
            row(f"the last {span} of steady strain only", x,
                f"{span} of each of {len(x['runs'])} run(s)")
        for mu in (0.0, 0.1):
            g = self.g_at(mu)
            if g and (self.stab.get("windows") or self.stab.get("last_strain")):
                row("the whole steady state, the paper's window", fits_of_group(g))
        w("")
        w("Commands (in the campaign directory): "
          + "; ".join(f"`{x['command']}`" for k in ("seeds", "windows", "last_strain")
                      for x in self.stab.get(k, [])) + ".")
        w("")

    def finite_size(self):
        sizes0, g_at, w, a = self.sizes0, self.g_at, self.w, self.gr.fss(0.0)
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

    def figures(self):
        camp, rel, res_rel, big, w = self.camp, self.rel, self.res_rel, self.big, self.w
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

    def disagreements(self):
        grid, gr, why, w = self.grid, self.gr, self.why, self.w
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

    @staticmethod
    def full_progress():
        """How far campaigns/paper-full is: merged (results/grid.json), or the waves collected
        so far (common.full_wave_results), or not run."""
        if os.path.exists(os.path.join(REPO, common.FULL_RESULTS, "grid.json")):
            return f", collected in `{common.FULL_RESULTS}`"
        waves = [v for v in common.FULL_WAVES if os.path.isdir(common.full_wave_results(v))]
        if waves:
            return (", run in waves (collected so far: " + ", ".join(f"`{w}`" for w in waves)
                    + "; `campaigns/paper-full/STATUS.md`)")
        return ", not run yet"

    def older_runs(self):
        w = self.w
        plan = os.path.join(REPO, "campaigns", "paper-full", "README.md")
        full = self.res_rel == os.path.join("campaigns", "paper-full", "results")  # this page's
        if os.path.exists(plan) and not full:
            w("## The full protocol, next")
            w("")
            w("The paper's protocol end to end at N = 8192 (strain >= 1 of steady state per mu, "
              "three packings, 1e6 events at mu = 0.2, mu = 0.1 by the literal protocol, N up to "
              "16384) is configured in `campaigns/paper-full`"
              + self.full_progress()
              + ": `campaigns/paper-full/README.md` gives its commands, the strain each group "
              "needs and its cost.")
            w("")
        w("## The older runs")
        w("")
        if full:
            w("The first N = 8192 campaign (`campaigns/paper-8192`: a fifth of the paper's steady "
              "strain per mu, one packing) keeps its config and its committed results in "
              "`campaigns/paper-8192/results`; the page made from them, which this one replaces, "
              "is in the history of this file (`git log -- docs/REPRODUCTION.md`).")
            w("")
        w("The paper-lite campaign (N = 256 ... 2048, `campaigns/paper-lite`) keeps its config and "
          "command; its shortened run's results, which this page replaces, are in the history of "
          "this file (`git log -- docs/REPRODUCTION.md`) and in `docs/figures/paper-lite/`.")


def page(results):
    return Page(results).text()


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("source", nargs="?", help="a grid.json (tables only) or a results folder (page)")
    p.add_argument("--collect", nargs=2, metavar=("RUN_DIR", "RESULTS"),
                   help="copy a finished campaign's small outputs into RESULTS")
    p.add_argument("--merge", nargs="+", metavar="DIR",
                   help="RESULTS WAVE_RESULTS...: RESULTS from the results folders of a "
                        "campaign's waves (collected one by one), read by the page as one campaign")
    p.add_argument("--commit", default="unknown",
                   help="commit the campaign's binary was built from")
    p.add_argument("--binary", default="",
                   help="the campaign's avalanche binary: named in the record by --commit and its "
                        "build flags, and run for the fits in other windows and units; with "
                        "--merge, the binary run for the fits across the waves (`avalanche fss`; "
                        "default build/release/app/avalanche)")
    p.add_argument("--build-flags", default="",
                   help="the binary's build flags, when it is not in a build tree whose "
                        "CMakeCache.txt says them (e.g. a copy)")
    p.add_argument("--stability", action="store_true",
                   help="also fit each packing alone, sub-windows of S and the last strain only "
                        "into RESULTS/stability.json (needs --binary)")
    p.add_argument("--size-units", nargs="*", default=[],
                   help="also analyse the whole grid in these size units (k_n, pressure) into "
                        "RESULTS/units/ (needs --binary)")
    p.add_argument("--command", default="",
                   help="the exact campaign command line (default: the Snakefile on --config)")
    p.add_argument("--config", default=os.path.join("campaigns", "paper-8192", "config.yaml"),
                   help="the campaign config (copied into RESULTS)")
    p.add_argument("--scene", default="",
                   help="the scene the campaign ran (default RUN_DIR/scene.toml)")
    p.add_argument("--run-dir-name", default="",
                   help="how the record names RUN_DIR (default: RUN_DIR when relative, else "
                        "out/<the config's folder>)")
    p.add_argument("--note", default="", help="one sentence on the machine while it ran")
    a = p.parse_args()
    a.argv = sys.argv[1:]
    if a.collect:
        import collect  # campaigns/collect.py

        if a.binary:  # run from the campaign directory: the path as given from here
            a.binary = os.path.abspath(a.binary)

        a.config = common.repo_path(a.config) if not os.path.exists(a.config) else a.config
        if not a.run_dir_name:  # as given when relative, else out/<the config's folder>
            a.run_dir_name = (os.path.normpath(a.collect[0]) if not os.path.isabs(a.collect[0])
                              else os.path.join("out", os.path.basename(os.path.dirname(
                                  os.path.abspath(a.config)))))
        if not a.command:
            a.command = shlex.join(["snakemake", "-s", "campaigns/Snakefile", "--configfile",
                                    common.repo_rel(a.config), "--directory", a.collect[0],
                                    "--cores", "2"])
        if not a.scene and os.path.exists(os.path.join(a.collect[0], "scene.toml")):
            a.scene = os.path.join(a.collect[0], "scene.toml")
        collect.collect(a)
    elif a.merge:
        import collect  # campaigns/collect.py

        collect.merge(a.merge[0], a.merge[1:],
                      a.binary or os.path.join(REPO, "build", "release", "app", "avalanche"))
    elif a.source and os.path.isdir(a.source):
        sys.stdout.write(page(a.source))
    elif a.source:
        print("\n".join(tables(json.load(open(a.source)))))
    else:
        p.error("give a grid.json, a results folder, or --collect RUN_DIR RESULTS")


if __name__ == "__main__":
    main()
