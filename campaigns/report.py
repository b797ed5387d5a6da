#!/usr/bin/python3
"""The paper's numbers (SPEC.md) beside a campaign's, as Markdown tables for docs/REPRODUCTION.md.

    campaigns/report.py out/paper-lite/stats/grid.json > results.md

Reads the JSON summary of `avalanche analyze` over the whole grid (docs/ANALYSIS.md). Per-group
quantities are taken at the largest N of the named mu; "n/a" marks what the analysis could not
compute (too few events, no second size, ...). Prints nothing it did not read.
"""
import json
import math
import sys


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


def main():
    d = json.load(open(sys.argv[1]))
    groups = d.get("groups", [])
    across = d.get("across", [])

    def largest(mu):
        gs = [g for g in groups if abs(g["mu"] - mu) <= 1e-12 * max(1.0, mu)]
        return max(gs, key=lambda g: g["n"]) if gs else None

    def fit(mu, key):
        g = largest(mu)
        return (g["fits"].get(key) if g else None), (g["n"] if g else None)

    def fss(mu, key):
        for a in across:
            if abs(a["mu"] - mu) <= 1e-12 * max(1.0, mu):
                return a.get(key), a
        return None, None

    def at(mu, key):
        f, n = fit(mu, key)
        return f"{exponent(f)}, N = {n}" if n else "n/a (no group)"

    def lr(mu, key):
        f, _ = fit(mu, key)
        tests = (f or {}).get("likelihood_ratio") or {}
        parts = [f"vs {alt}: {t.get('favoured', 'n/a')}" for alt, t in tests.items()
                 if isinstance(t, dict)]
        return "; ".join(parts) if parts else "no test"

    def spectrum(mu):
        f, n = fit(mu, "spectrum")
        if not f:
            return "n/a"
        return (f"corner omega_c = {fmt(f.get('corner_frequency'))}, slope beta = "
                f"{exponent(f)}, N = {n}, {fmt(f.get('segments'))} segments")

    def fss_row(mu, key):
        v, a = fss(mu, key)
        if not v:
            return "n/a (needs two sizes)"
        return f"{exponent(v)}, N in {v.get('window')}"

    def tau_pred(mu):
        v, a = fss(mu, "tau_pred")
        if a is None:
            return "n/a"
        fit = a.get("tau_fit")
        fitted = exponent(fit) if isinstance(fit, dict) else fmt(fit)
        return f"{fmt(v if not isinstance(v, dict) else v.get('value'))} (fitted tau: {fitted})"

    print("| quantity | paper, mu = 0 | here, mu = 0 | paper, frictional | here, frictional |")
    print("|---|---|---|---|---|")
    print(f"| tau, P(S) in 1e-4 < S < 1 | 0.98 | {at(0.0, 'S')} | 1.33 (mu = 0.1) | "
          f"{at(0.1, 'S')} |")
    print(f"| kappa, P(T) in 1e-6 < T < 1e-4 | no power law | {at(0.0, 'T')}; LR {lr(0.0, 'T')} | "
          f"1.30 (mu = 0.1) | {at(0.1, 'T')}; LR {lr(0.1, 'T')} |")
    print(f"| F(omega) ~ omega^-2 | from omega ~ 1e-1 | {spectrum(0.0)} | from omega ~ 1e-3 "
          f"(mu = 0.1) | {spectrum(0.1)} |")
    print(f"| T ~ S^x in 1e-2 < S < 1e2 | x = 1/2 | {at(0.0, 'T_vs_S')} | x = 1/2 (mu = 0.2) | "
          f"{at(0.2, 'T_vs_S')} |")
    print(f"| M ~ S^x in 1e-2 < S < 1e2 | x = 1/2 | {at(0.0, 'M_vs_S')} | x = 1/2 (mu = 0.2) | "
          f"{at(0.2, 'M_vs_S')} |")
    print(f"| <S> ~ N^alpha | 0.31 | {fss_row(0.0, 'alpha')} | not a power law | "
          f"{fss_row(0.1, 'alpha')} (mu = 0.1) |")
    print(f"| <Delta gamma> ~ N^-chi | 0.62 | {fss_row(0.0, 'chi')} | not a power law | "
          f"{fss_row(0.1, 'chi')} (mu = 0.1) |")
    print(f"| S_c ~ N^(d_f/d): d_f | 0.58 | {fss_row(0.0, 'd_f')} | | {fss_row(0.1, 'd_f')} "
          f"(mu = 0.1) |")
    print(f"| tau = 2 - alpha d/d_f | 0.93 (vs 0.98) | {tau_pred(0.0)} | does not hold | "
          f"{tau_pred(0.1)} (mu = 0.1) |")
    print()
    print("Means per group (m d0^2/t0^2 for S, strain for Delta gamma; ± standard error):")
    print()
    print("| mu | N | events | steady strain | <S_t> | <S> | <S_n> | <dgamma_t> | <dgamma> | "
          "<dgamma_n> | <sigma_t>/<sigma_n> |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for g in sorted(groups, key=lambda g: (g["mu"], g["n"])):
        m = g.get("means", {})

        def mean(k):
            e = m.get(k) or {}
            return f"{fmt(e.get('mean'))} ± {fmt(e.get('se'), 2)}" if e else "n/a"

        ratio = (g.get("fluctuations") or {}).get("ratio_sigma_t_sigma_n")
        print(f"| {fmt(g['mu'])} | {g['n']} | {g['events'].get('total')} | "
              f"{fmt(g.get('steady_strain'))} | {mean('S_t')} | {mean('S')} | {mean('S_n')} | "
              f"{mean('dgamma_t')} | {mean('dgamma')} | {mean('dgamma_n')} | {fmt(ratio)} |")


if __name__ == "__main__":
    main()
