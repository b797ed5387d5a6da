#!/usr/bin/python3
"""docs/FIDELITY.md from the convention study's summary (campaigns/conventions/Snakefile).

    campaigns/conventions/report.py out/conventions/summary.json [--figures DIR] > docs/FIDELITY.md

The study's summary is committed (campaigns/conventions/results/summary.json.gz, with note.txt), so
the page regenerates without the run files (tests/app/fidelity_page.sh checks that it does):

    campaigns/conventions/report.py campaigns/conventions/results/summary.json.gz \
        --note-file campaigns/conventions/results/note.txt --figures docs/figures/fidelity \
        > docs/FIDELITY.md

Every number on the page is read from summary.json (the `avalanche analyze` JSON of each run, in
each size unit); the paper's numbers are SPEC.md's. Each claim of the paper is tested the same
way for every variant, with the thresholds stated in the claims table; a claim that cannot be
tested (too few events, no mu = 0 reference) is "n/a", never a pass.
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import common  # noqa: E402  (campaigns/common.py)
from common import fmt, mark  # noqa: E402

# The paper's numbers (SPEC "Numbers the paper reports"), N = 8192.
PAPER = {"tau0": 0.98, "tau": 1.33, "kappa": 1.30, "corner0": 1e-1, "corner": 1e-3}
TAU_TOL = 0.15      # |tau - paper| below this counts as agreement
KAPPA_TOL = 0.15
INSENSITIVE = 2.0   # <S>(mu = 0.1) / <S>(mu = 0) within this factor: "quite insensitive"
SIGMA_RATIO = 0.2   # <sigma_t>/<sigma_n> below this: "<sigma_t> << <sigma_n>"
MIN_EVENTS = 50     # fewer events than this in a window: the claim is n/a
MU = 0.1            # the friction coefficient the paper's frictional claims are stated at
MAIN_N = 8192       # the study's main system size: the largest N it ran (set in main)

# The claims, in the order of the paper's text. Each: (id, statement, how it is tested).
CLAIMS = [
    ("C1", "friction brings numerous small avalanches",
     "events per unit strain at mu = 0.1 >= at mu = 0 (same variant, or the standard law's mu = 0"
     " for the variants that only change friction)"),
    ("C2", "log <dgamma_t> < log <dgamma> < log <dgamma_n>", "the three mean intervals, in order"),
    ("C3", "log <S_t> < log <S> < log <S_n>", "the three mean sizes, in order"),
    ("C4", "<S> quite insensitive to mu",
     f"<S>(mu = 0.1) / <S>(mu = 0) within a factor {INSENSITIVE:g}"),
    ("C5", "tau = 1.33 at mu = 0.1 in 1e-4 < S < 1",
     f"MLE tau within {TAU_TOL:g} of 1.33 (at least {MIN_EVENTS} events in the window)"),
    ("C6", "tau = 0.98 at mu = 0 in 1e-4 < S < 1",
     f"MLE tau of the mu = 0 reference within {TAU_TOL:g} of 0.98"),
    ("C7", "<sigma_t> << <sigma_n>", f"<sigma_t>/<sigma_n> < {SIGMA_RATIO:g}"),
    ("C8", "P(T) ~ T^-1.30 in 1e-6 < T < 1e-4 at mu = 0.1",
     f"MLE kappa within {KAPPA_TOL:g} of 1.30 (at least {MIN_EVENTS} events in the window)"),
    ("C9", "power law up to S ~ 1, then a bump", "events with S > 1 exist (largest S > 1)"),
    ("C10", "T ~ S^1/2 in 1e-2 < S < 1e2",
     f"at least {MIN_EVENTS} events in the window and the binned <T>(S) slope in [0.35, 0.65]"),
    ("C11", "the spectrum's corner frequency falls with friction",
     "corner frequency at mu = 0.1 below that at mu = 0"),
]
UNIT_DEPENDENT = {"C5", "C6", "C9", "C10"}


def mean(g, key):
    m = (g.get("means") or {}).get(key) or {}
    return m.get("mean")


def rate(g, part):
    """Events of one part per unit of steady strain."""
    s = g.get("steady_strain")
    return g["events"][part] / s if s else None


def fit(g, key):
    f = (g.get("fits") or {}).get(key) or {}
    return f.get("exponent_mle"), f.get("ci95"), f.get("mle_samples", 0)


def ordered(a, b, c):
    """a < b < c, or None when one is missing."""
    if None in (a, b, c) or not all(x > 0 for x in (a, b, c)):
        return None
    return a < b < c


class Point:
    """One run: its variant, mu, N, and its analysis in every unit."""

    def __init__(self, variant, run, sets):
        self.variant, self.mu, self.n = variant, run["mu"], run["n"]
        self.stats, self.sets, self.wall = run["stats"], sets, run.get("wall_seconds")

    def g(self, unit="stress"):
        return self.stats.get(unit) or self.stats["stress"]


def load(path):
    d = common.load_json(path)
    points = [Point(v, r, e.get("set", {})) for v, e in d["variants"].items() for r in e["runs"]]
    return d, points


def reference0(p, points):
    """The mu = 0 run that a mu > 0 point is compared with: the same N and the same keys but
    those of [contact], which do nothing at mu = 0 (the same variant at mu = 0 when it ran, the
    standard law's for a variant of the contact law alone, the protocol's for the protocol)."""
    def rest(q):
        return {k: v for k, v in q.sets.items() if not k.startswith("contact.")}
    same = [q for q in points if q.mu == 0 and q.n == p.n and rest(q) == rest(p)]
    same.sort(key=lambda q: q.variant != p.variant)
    return same[0] if same else None


def verdicts(p, points, unit):
    """Claim id -> (True / False / None, the measured value as text) for a mu > 0 point."""
    g, g0 = p.g(unit), None
    ref = reference0(p, points)
    if ref:
        g0 = ref.g(unit)
    v = {}
    r, r0 = rate(g, "total"), rate(g0, "total") if g0 else None
    v["C1"] = (None if r0 is None else r >= r0, f"{fmt(r)} vs {fmt(r0)} per unit strain")
    dg = [mean(g, k) for k in ("dgamma_t", "dgamma", "dgamma_n")]
    v["C2"] = (ordered(*dg), " < ".join(fmt(x) for x in dg))
    s = [mean(g, k) for k in ("S_t", "S", "S_n")]
    v["C3"] = (ordered(*s), " < ".join(fmt(x) for x in s))
    s1, s0 = mean(g, "S"), mean(g0, "S") if g0 else None
    ratio = s1 / s0 if s1 and s0 else None
    v["C4"] = (None if ratio is None else 1 / INSENSITIVE <= ratio <= INSENSITIVE,
               f"ratio {fmt(ratio)}")
    tau, ci, nwin = fit(g, "S")
    v["C5"] = (None if tau is None or nwin < MIN_EVENTS else abs(tau - PAPER["tau"]) < TAU_TOL,
               f"{fmt(tau)} ({nwin} events)")
    if g0:
        tau0, _, n0 = fit(g0, "S")
        v["C6"] = (None if tau0 is None or n0 < MIN_EVENTS else abs(tau0 - PAPER["tau0"]) < TAU_TOL,
                   f"{fmt(tau0)} ({n0} events)")
    else:
        v["C6"] = (None, "no mu = 0 reference")
    fl = g.get("fluctuations") or {}
    rt = fl.get("ratio_sigma_t_sigma_n")
    v["C7"] = (None if rt is None else rt < SIGMA_RATIO, fmt(rt))
    kap, _, nk = fit(g, "T")
    v["C8"] = (None if kap is None or nk < MIN_EVENTS else abs(kap - PAPER["kappa"]) < KAPPA_TOL,
               f"{fmt(kap)} ({nk} events)")
    sc = g.get("scale_checks") or {}
    smax = sc.get("s_max")
    v["C9"] = (None if smax is None else smax > 1, f"largest S {fmt(smax)}")
    tf = (g.get("fits") or {}).get("T_vs_S") or {}
    x, nwin = tf.get("exponent_lsq"), sc.get("events_in_scaling_window", 0)
    v["C10"] = (None if x is None or nwin < MIN_EVENTS else 0.35 <= x <= 0.65,
                f"slope {fmt(x)} ({int(nwin)} events)")
    c1 = ((g.get("fits") or {}).get("spectrum") or {}).get("corner_frequency")
    c0 = ((g0.get("fits") or {}).get("spectrum") or {}).get("corner_frequency") if g0 else None
    v["C11"] = (None if c1 is None or c0 is None else c1 < c0, f"{fmt(c1)} vs {fmt(c0)}")
    return v


def shape_at(g, s_target):
    """T/S^1/2 of the populated bin nearest s_target (log distance), and that bin's centre."""
    b = (g.get("binned") or {}).get("T_shape") or {}
    best = None
    for c, m, n in zip(b.get("centers", []), b.get("mean", []), b.get("count", [])):
        if c and m is not None and n and n >= 5:
            d = abs(math.log10(c / s_target))
            if best is None or d < best[0]:
                best = (d, m, c)
    return (best[1], best[2]) if best else (None, None)


def label(p):
    return f"{p.variant} (N = {p.n})" if p.n != MAIN_N else p.variant


def keys_text(p):
    return (", ".join(f"`{k} = {common.set_text(v)}`"
                      for k, v in p.sets.items()) or "the standard law")


def draw(points, best, out_dir):
    """P(S) of every variant at mu = 0.1 beside the standard law's mu = 0, and P(S), P(S_n),
    P(S_t) of the best variant and of the standard law (SPEC units), from the summary's PDFs."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(out_dir, exist_ok=True)
    names = []

    def curve(ax, g, key, **kw):
        pdf = (g.get("pdfs") or {}).get(key) or {}
        xy = [(c, d) for c, d in zip(pdf.get("centers", []), pdf.get("density", []))
              if c and d and d > 0]
        if xy:
            ax.loglog(*zip(*xy), **kw)

    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for p in points:
        if p.n != MAIN_N:
            continue
        style = {"lw": 2.5, "color": "k"} if p.variant == "standard" else {"lw": 1}
        curve(ax, p.g("stress"), "S", label=f"{p.variant}, mu = {p.mu:g}",
              ls="--" if p.mu == 0 else "-", marker=".", **style)
    ax.axvspan(1e-4, 1, color="0.9", zorder=-1)
    ax.set_xlabel("S = L^2 Delta sigma (m d0^2/t0^2)")
    ax.set_ylabel("P(S)")
    ax.set_title(f"N = {MAIN_N}; grey: the paper's fitting window")
    ax.legend(fontsize=6, ncol=2)
    names.append("pdf_s_variants.png")
    fig.savefig(os.path.join(out_dir, names[-1]), dpi=130, bbox_inches="tight")
    plt.close(fig)

    shown = [p for p in points if p.n == MAIN_N and p.mu > 0 and p.variant == "standard"]
    if best and best not in shown:
        shown.append(best)
    fig, axs = plt.subplots(1, len(shown), figsize=(5.2 * len(shown), 4.2), squeeze=False)
    for ax, p in zip(axs[0], shown):
        for key, c in (("S", "k"), ("S_n", "C0"), ("S_t", "C3")):
            curve(ax, p.g("stress"), key, color=c, marker=".", label=key)
        ax.set_title(f"{p.variant}, mu = {p.mu:g}")
        ax.set_xlabel("size (m d0^2/t0^2)")
        ax.set_ylabel("PDF")
        ax.legend()
    names.append("pdf_parts.png")
    fig.savefig(os.path.join(out_dir, names[-1]), dpi=130, bbox_inches="tight")
    plt.close(fig)
    return names


def shipped_text(points, units):
    """What scenes/paper.toml runs, and the claims the study's run of that law holds."""
    import tomllib
    root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
    with open(os.path.join(root, "scenes", "paper.toml"), "rb") as f:
        scene = tomllib.load(f)
    chosen = {f"contact.{k}": v for k, v in scene.get("contact", {}).items()
              if k in ("tangential_velocity", "slip_test", "cap", "slide_direction",
                       "slide_history", "slide_dashpot")}
    chosen.update({f"particles.{k}": v for k, v in scene.get("particles", {}).items()
                   if k == "mass"})
    unit = scene.get("analysis", {}).get("size_unit", "stress")
    text = ("## What scenes/paper.toml runs\n\n`scenes/paper.toml` sets " +
            (", ".join(f"`{k} = \"{v}\"`" for k, v in chosen.items()) or "no convention key") +
            f" (sizes in the `{unit}` unit); `scenes/reference-law.toml` keeps the standard law. ")
    match = [p for p in points if p.n == MAIN_N and p.mu > 0 and
             {k: str(v) for k, v in p.sets.items() if k.startswith(("contact.", "particles."))}
             == {k: str(v) for k, v in chosen.items()}]
    for p in match:
        held = [c for c, (ok, _) in verdicts(p, points, unit).items() if ok]
        text += (f"Its run in this study ({p.variant}) holds {len(held)} of {len(CLAIMS)} claims "
                 f"in the `{unit}` unit: {', '.join(held) or 'none'}. ")
        others = []
        for u in units:
            v = verdicts(p, points, u)
            dep = sorted(UNIT_DEPENDENT, key=lambda c: int(c[1:]))
            others.append(f"`{u}` {sum(1 for c in v.values() if c[0])} (of the unit-dependent "
                          f"claims {', '.join(dep)}: {', '.join(c for c in dep if v[c][0]) or 'none'})")
        text += ("In each size unit it holds: " + "; ".join(others) + ". No unit holds every "
                 "unit-dependent claim at once, so the default stays SPEC's S = L^2 Delta sigma; "
                 "`--size-unit` (or `analysis.size_unit`) reads the same runs in the others.")
    return text + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("summary")
    ap.add_argument("--figures", help="draw the page's figures into this directory")
    ap.add_argument("--figures-link", default="figures/fidelity",
                    help="the figures directory as the page links it")
    ap.add_argument("--command", default="snakemake -s campaigns/conventions/Snakefile "
                    "--configfile campaigns/conventions/config.yaml --directory out/conventions "
                    "--cores 2")
    ap.add_argument("--note", default="", help="a sentence added to the page's header (how the "
                    "runs were made, when that is not what summary.json records)")
    ap.add_argument("--note-file", help="the same sentence read from a file")
    a = ap.parse_args()
    if a.note_file:
        with open(a.note_file) as f:
            a.note = f.read().strip()
    d, points = load(a.summary)
    global MAIN_N
    MAIN_N = max(p.n for p in points)
    out = []
    w = out.append
    frictional = sorted([p for p in points if p.mu > 0], key=lambda p: (p.n != MAIN_N, p.variant != "standard", p.variant))
    zero = sorted([p for p in points if p.mu == 0], key=lambda p: (p.n != MAIN_N, p.variant))
    units = sorted({u for p in points for u in p.stats}, key=["stress", "k_n", "pressure"].index)
    walls = [p.wall for p in points if p.wall]

    w("# Physics fidelity: the conventions the paper leaves open\n")
    w("<!-- Generated by campaigns/conventions/report.py from the study's summary.json; "
      "do not edit by hand. -->\n")
    w(f"Made by `{a.command}` then `campaigns/conventions/report.py "
      f"out/conventions/summary.json > docs/FIDELITY.md` (or, from the committed summary, "
      f"`campaigns/conventions/report.py campaigns/conventions/results/summary.json.gz "
      f"--note-file campaigns/conventions/results/note.txt --figures docs/figures/fidelity > "
      f"docs/FIDELITY.md`), with the binary of commit "
      f"`{d.get('commit', 'unknown')}`; {len(points)} runs, {fmt(sum(walls) / 3600, 2)} hours of "
      f"run time in all (one thread each, two at a time on the 2-core machine, shared with other "
      f"work).{' ' + a.note if a.note else ''}\n")
    prot = d.get("set", {})
    w("**Protocol** (every run, `campaigns/conventions/config.yaml`): `" + d["base_scene"] +
      f"` (N = {MAIN_N} unless the row says otherwise, seed 1: one packing for all), " +
      ", ".join(f"`{k} = {common.set_text(v)}`" for k, v in prot.items()) + ". Events count from strain "
      f"{fmt(prot.get('shear.steady_from'))} to {fmt(prot.get('shear.strain_end'))}; sizes in "
      "SPEC units (S = L^2 Delta sigma, m d0^2/t0^2) unless a column says otherwise.\n")

    # ---- the main table ------------------------------------------------------------------
    w("## Every variant at mu > 0\n")
    w("| variant | keys | events / strain: total, normal, tangential | <S>, <S_n>, <S_t> | "
      "<dgamma>, <dgamma_n>, <dgamma_t> | tau (stress) [95%] | tau (S in k_n) | kappa | largest S |"
      " T/S^1/2 at S near 1 (bin used) | <sigma_t>/<sigma_n> | claims held (stress units) |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|")
    best = None
    for p in frictional:
        g = p.g("stress")
        rates = ", ".join(fmt(rate(g, k)) for k in ("total", "normal", "tangential"))
        sizes = ", ".join(fmt(mean(g, k)) for k in ("S", "S_n", "S_t"))
        ints = ", ".join(fmt(mean(g, k)) for k in ("dgamma", "dgamma_n", "dgamma_t"))
        tau, ci, _ = fit(g, "S")
        tauk = fit(p.g("k_n"), "S")[0] if "k_n" in p.stats else None
        kap = fit(g, "T")[0]
        smax = (g.get("scale_checks") or {}).get("s_max")
        shape, at = shape_at(g, 1.0)
        ratio = (g.get("fluctuations") or {}).get("ratio_sigma_t_sigma_n")
        v = verdicts(p, points, "stress")
        held = [c for c, (ok, _) in v.items() if ok]
        cis = f" [{fmt(ci[0])}, {fmt(ci[1])}]" if ci else ""
        w(f"| {label(p)} | {keys_text(p)} | {rates} | {sizes} | {ints} | {fmt(tau)}{cis} | "
          f"{fmt(tauk)} | {fmt(kap)} | {fmt(smax)} | {fmt(shape)} (S = {fmt(at, 2)}) | {fmt(ratio)} |"
          f" {len(held)}/{len(v)}: {', '.join(held) or '-'} |")
        if p.n == MAIN_N and (best is None or len(held) > best[0]):
            best = (len(held), p)
    w("")
    w("The paper (N = 8192): tau = 1.33 at mu = 0.1 and 0.98 at mu = 0, kappa = 1.30, "
      "log <S_t> < log <S> < log <S_n> and log <dgamma_t> < log <dgamma> < log <dgamma_n> for "
      "every mu, <S> nearly independent of mu, <sigma_t> << <sigma_n>.\n")

    w("## The frictionless references (mu = 0)\n")
    w("| variant | keys | events / strain | <S> | <dgamma> | tau (stress) [95%] | tau (S in k_n) |"
      " largest S | corner frequency |")
    w("|---|---|---|---|---|---|---|---|---|")
    for p in zero:
        g = p.g("stress")
        tau, ci, _ = fit(g, "S")
        tauk = fit(p.g("k_n"), "S")[0] if "k_n" in p.stats else None
        cis = f" [{fmt(ci[0])}, {fmt(ci[1])}]" if ci else ""
        corner = ((g.get("fits") or {}).get("spectrum") or {}).get("corner_frequency")
        w(f"| {label(p)} | {keys_text(p)} | {fmt(rate(g, 'total'))} | {fmt(mean(g, 'S'))} | "
          f"{fmt(mean(g, 'dgamma'))} | {fmt(tau)}{cis} | {fmt(tauk)} | "
          f"{fmt((g.get('scale_checks') or {}).get('s_max'))} | {fmt(corner)} |")
    w("")

    # ---- the claims, each variant, each unit -----------------------------------------------
    w("## The paper's claims, variant by variant\n")
    w("| claim | the paper says | tested as |")
    w("|---|---|---|")
    for cid, text, how in CLAIMS:
        w(f"| {cid} | {text} | {how}{' (depends on the size unit)' if cid in UNIT_DEPENDENT else ''} |")
    w("")
    for unit in units:
        w(f"### Sizes in the `{unit}` unit (`avalanche analyze --size-unit {unit}`)\n")
        w("| variant | " + " | ".join(c[0] for c in CLAIMS) + " | held |")
        w("|---|" + "---|" * (len(CLAIMS) + 1))
        for p in frictional:
            v = verdicts(p, points, unit)
            cells = [f"{mark(v[c][0])}: {v[c][1]}" for c, _, _ in CLAIMS]
            w(f"| {label(p)} | " + " | ".join(cells) +
              f" | {sum(1 for c in v.values() if c[0])} |")
        w("")

    # ---- the size normalisation against the paper's statements of scale ---------------------
    w("## Which size unit puts the paper's windows where its text says\n")
    w("The paper states scales that any normalisation of S must meet at once: P(S) is a power law "
      "for 1e-4 < S < 1 with a bump above 1; T ~ S^1/2 holds for 1e-2 < S < 1e2; P(T) is a power "
      "law for 1e-6 < T < 1e-4 (strain) with its own bump above 1e-4, so the events of the S bump "
      "(S > 1) are those with T above about 1e-4; T >= 1e-7; and M = S / (L^2 dt) for one-step "
      "events, which holds in any unit shared by S and M. Per unit, for the standard law at "
      "mu = 0.1 and mu = 0 and for the variant that holds the most claims:\n")
    w("| run | unit | S scale factor | largest S | share of S in [1e-4, 1] | share above 1 | events "
      "in [1e-2, 1e2] | S where median T reaches 1e-6 | ... reaches 1e-4 | share of T in "
      "[1e-6, 1e-4] | M L^2 dt / S (one-step events) |")
    w("|---|---|---|---|---|---|---|---|---|---|---|")
    shown = [p for p in points if p.variant == "standard" and p.n == MAIN_N]
    if best and best[1] not in shown:
        shown.append(best[1])
    for p in shown:
        for unit in units:
            g = p.g(unit)
            sc = g.get("scale_checks") or {}
            w(f"| {label(p)}, mu = {fmt(p.mu)} | {unit} | {fmt(g.get('size_scale'))} | "
              f"{fmt(sc.get('s_max'))} | {fmt(sc.get('frac_s_in_window'))} | "
              f"{fmt(sc.get('frac_s_above_window'))} | {fmt(sc.get('events_in_scaling_window'))} | "
              f"{fmt(sc.get('s_at_t_window_lo'))} | {fmt(sc.get('s_at_t_window_hi'))} | "
              f"{fmt(sc.get('frac_t_in_window'))} | {fmt(sc.get('one_step_m_ratio'))} |")
    w("")
    std = [p for p in points if p.variant == "standard" and p.n == MAIN_N and p.mu > 0]
    if std:
        sc = std[0].g("stress").get("scale_checks") or {}
        s_hi = sc.get("s_at_t_window_hi")
        if s_hi:
            w(f"For the paper's S bump (S > 1) to hold the events whose median duration reaches "
              f"1e-4, S must be measured in a unit {fmt(1 / s_hi)} times SPEC's "
              f"(S = {fmt(s_hi)} in SPEC units is where the standard law's median T reaches 1e-4 "
              f"at mu = 0.1). The candidate units multiply SPEC's S by: " +
              ", ".join(f"{u} {fmt(std[0].g(u).get('size_scale'))}" for u in units) + ".\n")

    # ---- protocol ---------------------------------------------------------------------------
    two = [p for p in points if p.n != MAIN_N]
    if two:
        w("## The protocol at N = 2048: the fast start against the paper's strain step from 0\n")
        w("| variant | mu | events / strain | <S> | <dgamma> | tau (stress) | <sigma_t>/<sigma_n> |"
          " run time (s) |")
        w("|---|---|---|---|---|---|---|---|")
        for p in sorted(two, key=lambda p: (p.variant, p.mu)):
            g = p.g("stress")
            w(f"| {p.variant} | {fmt(p.mu)} | {fmt(rate(g, 'total'))} | {fmt(mean(g, 'S'))} | "
              f"{fmt(mean(g, 'dgamma'))} | {fmt(fit(g, 'S')[0])} | "
              f"{fmt((g.get('fluctuations') or {}).get('ratio_sigma_t_sigma_n'))} | {fmt(p.wall, 4)} |")
        w("")

    if a.figures:
        w("## Figures\n")
        for name in draw(points, best[1] if best else None, a.figures):
            w(f"![{name}]({a.figures_link}/{name})\n")

    # ---- the decision -------------------------------------------------------------------------
    w("## What the study shows\n")
    if best:
        n_held, p = best
        w(f"The variant that holds the most of the paper's claims in SPEC units is **{p.variant}** "
          f"({keys_text(p)}): {n_held} of {len(CLAIMS)}. ")
        per_unit = []
        for unit in units:
            held = {q.variant: sum(1 for c in verdicts(q, points, unit).values() if c[0])
                    for q in frictional if q.n == MAIN_N}
            top = max(held.values())
            names = ", ".join(sorted(v for v, k in held.items() if k == top))
            per_unit.append(f"in the `{unit}` unit {top} ({names})")
        w("The most claims any variant holds: " + "; ".join(per_unit) + ".\n")
        never = [cid for cid, _, _ in CLAIMS
                 if not any(verdicts(q, points, u)[cid][0] for q in frictional for u in units)]
        w("Claims that no variant reaches in any unit: " +
          (", ".join(never) if never else "none") + ".\n")
    w(shipped_text(points, units))
    print("\n".join(out))


if __name__ == "__main__":
    main()
