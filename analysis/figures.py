#!/usr/bin/python3
"""Figures 1-7 of Saitoh's paper and a contact-network snapshot from STATS.h5 files.

Run by `avalanche figures STATS.h5... -o DIR` with Debian's /usr/bin/python3 (matplotlib, h5py,
numpy). Every panel the inputs allow is drawn; a panel without data says what it would need.
The layout of STATS.h5 is documented in docs/ANALYSIS.md.
"""
import argparse
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")  # no display; PNG only
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

# Axis units of sizes and drop rates, per the groups' size_unit (avalanche analyze
# --size-unit): SPEC units by default; set_units() switches them when the groups say otherwise.
UNIT_LABELS = {"stress": (r"$m d_0^2/t_0^2$", r"$m/t_0^3$"),
               "k_n": (r"$d_0^2$, stress in $k_n$", r"$1/t_0$, stress in $k_n$"),
               "pressure": (r"$d_0^2$, stress in $\langle p\rangle$",
                            r"$1/t_0$, stress in $\langle p\rangle$")}
SIZE_UNITS, RATE_UNITS = UNIT_LABELS["stress"]


def set_units(groups):
    """Axis units from the groups' size_unit (all must agree: one figure, one unit)."""
    global SIZE_UNITS, RATE_UNITS
    units = {attr(g, "size_unit", "stress") for g in groups}
    if len(units) > 1:
        sys.exit(f"figures.py: groups with different size units {sorted(units)}; "
                 "analyze them with one --size-unit")
    SIZE_UNITS, RATE_UNITS = UNIT_LABELS.get(units.pop() if units else "stress",
                                             UNIT_LABELS["stress"])


# Version-1 STATS.h5 (before analysis/result_fields.hpp named every field once) read under the
# version-2 names: (version-1 path, version-2 path or None to drop), applied in order to the
# tree read_tree() makes. A path is slash-separated from the file's root, "@name" an attribute;
# a "*" matches any text of one name and fills the "*"s of the target in turn.
V1_ALIASES = (
    ("groups/*/pdf", "groups/*/pdfs"),
    ("groups/*/@events_*", "groups/*/events/@*"),
    ("groups/*/@scale_*", "groups/*/scale_checks/@*"),
    ("groups/*/@run_count", None),  # len(runs)
    ("groups/*/fits/*/@tau_lsq", "groups/*/fits/*/@exponent_lsq"),
    ("groups/*/fits/*/@tau_lsq_ci95", "groups/*/fits/*/@ci95_lsq"),
    ("groups/*/fits/*/@tau_mle", "groups/*/fits/*/@exponent_mle"),
    ("groups/*/fits/*/@tau_mle_ci95", "groups/*/fits/*/@ci95_mle"),
    ("groups/*/fits/*/@mle_n", "groups/*/fits/*/@mle_samples"),
    ("groups/*/fits/*/@scan_xlo", "groups/*/fits/*/clauset_xlo/@x_lo"),
    ("groups/*/fits/*/@scan_tau", "groups/*/fits/*/clauset_xlo/@exponent_mle"),
    ("groups/*/fits/*/@scan_ks", "groups/*/fits/*/clauset_xlo/@ks"),
    ("groups/*/fits/*/@scan_n", "groups/*/fits/*/clauset_xlo/@samples"),
    ("groups/*/fits/*/@lr_exp_params",
     "groups/*/fits/*/likelihood_ratio/truncated_exponential/params"),
    ("groups/*/fits/*/@lr_exp_*", "groups/*/fits/*/likelihood_ratio/truncated_exponential/@*"),
    ("groups/*/fits/*/@lr_lognormal_params",
     "groups/*/fits/*/likelihood_ratio/truncated_lognormal/params"),
    ("groups/*/fits/*/@lr_lognormal_*",
     "groups/*/fits/*/likelihood_ratio/truncated_lognormal/@*"),
    ("groups/*/scaling/events", "groups/*/scatter"),
    ("groups/*/scaling/*_vs_S/@exponent", "groups/*/fits/*_vs_S/@exponent_lsq"),
    ("groups/*/scaling/*_vs_S/@fit_ok", "groups/*/fits/*_vs_S/@fit_ok"),
    ("groups/*/scaling/*_vs_S/@prefactor", "groups/*/fits/*_vs_S/@prefactor"),
    ("groups/*/scaling/*_vs_S/@ci95", "groups/*/fits/*_vs_S/@ci95"),
    ("groups/*/scaling/*_vs_S/@window", "groups/*/fits/*_vs_S/@window"),
    ("groups/*/scaling/*_vs_S/@points", "groups/*/fits/*_vs_S/@points"),
    ("groups/*/scaling/*", "groups/*/binned/*"),
    ("groups/*/scaling", None),
    ("groups/*/spectrum/@beta", "groups/*/fits/spectrum/@exponent_lsq"),
    ("groups/*/spectrum/@beta_ci95", "groups/*/fits/spectrum/@ci95"),
    ("groups/*/spectrum/@*", "groups/*/fits/spectrum/@*"),  # fit_ok, window, corner_*, ...
    ("groups/*/means/*/value", "groups/*/means/*/@mean"),
    ("groups/*/steady_state/*/value", "groups/*/steady_state/*/@mean"),
    ("groups/*/fluctuations/@stress_units", None),
    ("across/mu_table", None),  # a copy of groups/*/means
    ("across/fss/*", "across/*"),
    ("across/fss", None),
    ("across/*/@alpha", "across/*/alpha/@exponent_lsq"),
    ("across/*/@alpha_ci95", "across/*/alpha/@ci95"),
    ("across/*/@alpha_prefactor", "across/*/alpha/@prefactor"),
    ("across/*/@chi", "across/*/chi/@exponent_lsq"),
    ("across/*/@chi_ci95", "across/*/chi/@ci95"),
    ("across/*/@chi_prefactor", "across/*/chi/@prefactor"),
    ("across/*/@d_f", "across/*/d_f/@exponent_lsq"),
    ("across/*/@d_f_ci95", "across/*/d_f/@ci95"),
    ("across/*/@S_c_prefactor", "across/*/d_f/@prefactor"),
    ("across/*/@tau_pred", "across/*/tau_pred/@value"),
    ("across/*/@tau_pred_ci95", "across/*/tau_pred/@ci95"),
    ("across/*/@tau_fit_mle", "across/*/tau_fit/@exponent_mle"),
    ("across/*/@tau_fit_mle_ci95", "across/*/tau_fit/@ci95"),
    ("across/*/@tau_fit_lsq", "across/*/tau_fit/@exponent_lsq"),
    ("across/*/@tau_fit_n", "across/*/tau_fit/@n"),
)


def _matches(node, segs, caps=()):
    """(the dict holding it, its key, the texts the "*"s matched) for each match of segs."""
    seg, rest = segs[0], segs[1:]
    is_attr = seg.startswith("@")
    if is_attr:
        holder, seg = node.get("attrs", {}), seg[1:]
        pool = holder if not rest else {}
    else:
        holder = node
        pool = {k: v for k, v in node.items() if k != "attrs"}
    pattern = re.compile("(.*)".join(re.escape(part) for part in seg.split("*")))
    for name in list(pool):
        m = pattern.fullmatch(name)
        if m is None:
            continue
        if not rest:
            yield holder, name, caps + m.groups()
        elif isinstance(pool[name], dict):
            yield from _matches(pool[name], rest, caps + m.groups())


def _put(root, segs, value):
    node = root
    for seg in segs[:-1]:
        node = node.setdefault(seg, {"attrs": {}})
    if segs[-1].startswith("@"):
        node.setdefault("attrs", {})[segs[-1][1:]] = value
    else:
        node[segs[-1]] = value


def upgrade(tree, aliases=V1_ALIASES):
    """A version-1 file's tree under the version-2 names, in place (V1_ALIASES)."""
    for old, new in aliases:
        for holder, name, caps in list(_matches(tree, old.split("/"))):
            value = holder.pop(name)
            if new is not None:
                texts = iter(caps)
                _put(tree, [re.sub(r"\*", lambda _: next(texts), seg) for seg in new.split("/")],
                     value)
    return tree


def read_stats(path):
    """A STATS.h5 file as a tree of dicts (read_tree), under the version-2 names."""
    with h5py.File(path, "r") as f:
        if f.attrs.get("format", b"") not in ("avalanche-stats", b"avalanche-stats"):
            sys.exit(f"figures.py: {path} is not an avalanche STATS.h5")
        tree = read_tree(f)
    return upgrade(tree) if int(tree["attrs"].get("format_version", 1)) < 2 else tree


def children(node):
    return [(k, v) for k, v in node.items() if k != "attrs"]


def load(paths):
    """All groups of all files, as dicts of numpy arrays and attributes (read eagerly)."""
    groups, fss = [], []
    for path in paths:
        tree = read_stats(path)
        for gid, g in children(tree.get("groups", {})):
            g.update(file=path, id=gid, mu=float(g["attrs"]["mu"]), n=int(g["attrs"]["n"]))
            groups.append(g)
        fss += [f for _, f in children(tree.get("across", {}))]
    return groups, fss


def read_data(v):
    """A dataset's values; a damaged chunk (its checksum does not match) is one line naming the
    dataset and the file, exit status 4 (the CLI's I/O error)."""
    try:
        return v[()]
    except OSError as e:
        print(f"avalanche figures: I/O error: damaged data reading {v.name} in {v.file.filename} "
              f"({e})", file=sys.stderr)
        sys.exit(4)


def read_tree(g):
    out = {"attrs": dict(g.attrs)}
    for k, v in g.items():
        if isinstance(v, h5py.Group):
            out[k] = read_tree(v)
        elif v.shape == ():  # scalar datasets (means) carry their error as attributes
            out[k] = {"value": read_data(v), "attrs": dict(v.attrs)}
        else:
            out[k] = read_data(v)
    return out


def label(g):
    return rf"$\mu$={g['mu']:g}, N={g['n']}"


def na(ax, text):
    ax.text(0.5, 0.5, "n/a: " + text, transform=ax.transAxes, ha="center", va="center",
            fontsize=9, color="0.4", wrap=True)


def attr(d, name, default=float("nan")):
    v = d.get("attrs", {}).get(name, default)
    if isinstance(v, bytes):
        v = v.decode()
    return v


def finite(v):
    try:
        return v is not None and math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def reference_n(groups):
    """The system size most groups share (ties: the largest), the paper's N = 8192 role."""
    if not groups:
        return None
    ns = [g["n"] for g in groups]
    return max(set(ns), key=lambda n: (ns.count(n), n))


def colors(k):
    return plt.cm.viridis(np.linspace(0.0, 0.85, max(k, 1)))


def save(fig, out, name, dpi):
    for ax in fig.axes:
        if not ax.has_data():  # an n/a panel: log axes without positive data cannot be drawn
            ax.set_xscale("linear")
            ax.set_yscale("linear")
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=dpi)
    plt.close(fig)
    print("wrote", os.path.join(out, name))


def shade(ax, window, what="fit window"):
    """Shades the fit window [lo, hi] on the x axis (the paper's, unless the analysis was given
    another) and names it in the legend."""
    lo, hi = window
    if finite(lo) and finite(hi) and 0 < lo < hi:
        ax.axvspan(lo, hi, color="0.9", lw=0, zorder=0, label=f"shaded: {what}")


def pdf_panel(ax, groups, key, xlabel, fit_key=None, shift=True):
    """Log-log PDFs by mu; groups after the first are shifted down by 10^-k (as the paper);
    the fit window shaded."""
    drawn = 0
    window = None
    cs = colors(len(groups))
    for k, g in enumerate(groups):
        p = g.get("pdfs", {}).get(key)
        if p is None or len(p["counts"]) == 0:
            continue
        m = p["counts"] > 0
        fac = 10.0 ** (-drawn) if shift else 1.0
        lab = label(g) + (rf" ($\times 10^{{-{drawn}}}$)" if shift and drawn else "")
        ax.loglog(p["centers"][m], p["density"][m] * fac, "o-", ms=3, lw=1, color=cs[k], label=lab)
        fit = g.get("fits", {}).get(fit_key or key)
        if fit is not None and finite(attr(fit, "exponent_mle")):
            lo, hi = attr(fit, "window")
            window = window or (lo, hi)
            tau = float(attr(fit, "exponent_mle"))
            x = np.geomspace(lo, hi, 20)
            # anchor the line on the PDF at the window's geometric centre
            xc = math.sqrt(lo * hi)
            yc = np.interp(math.log(xc), np.log(p["centers"][m]), np.log(p["density"][m]))
            ax.loglog(x, np.exp(yc) * (x / xc) ** (-tau) * fac, "k--", lw=1)
            ax.text(hi, np.exp(yc) * (hi / xc) ** (-tau) * fac, rf" $\tau$={tau:.2f}", fontsize=7)
        drawn += 1
    if drawn == 0:
        na(ax, f"no {key} samples")
    else:
        if window:
            shade(ax, window)
        ax.legend(fontsize=7)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(f"P({key.replace('_', '$_')}{'$' if '_' in key else ''})")
    return drawn


def fig1(groups, out, dpi):
    fig, axs = plt.subplots(1, 3, figsize=(13, 4), gridspec_kw={"width_ratios": [2, 1, 1]})
    have = [g for g in groups if "fluctuations" in g and len(g["fluctuations"]["u"])]
    if not have:
        for ax in axs:
            na(ax, "no /series in the runs")
    else:
        g = max(have, key=lambda g: (g["mu"], g["n"]))
        fl = g["fluctuations"]
        gam = fl["strain"]
        axs[0].plot(gam, fl["u"], lw=0.8, label="$u$")
        axs[0].plot(gam, fl["u_n"], lw=0.8, label="$u_n$")
        if np.isfinite(fl["u_t"]).any():
            axs[0].plot(gam, fl["u_t"], lw=0.8, label="$u_t$")
        axs[0].set_xlabel(r"strain $\gamma$")
        axs[0].set_ylabel("scaled stress fluctuation (1)")
        axs[0].set_title("(a) " + label(g), fontsize=9)
        axs[0].legend(fontsize=8)
        axs[1].plot(fl["u"], fl["u_n"], ".", ms=1)
        axs[1].set_xlabel("$u$")
        axs[1].set_ylabel("$u_n$")
        axs[1].set_title(f"(b) corr = {attr(fl, 'corr_u_un'):.2f}", fontsize=9)
        if np.isfinite(fl["u_t"]).any():
            axs[2].plot(fl["u"], fl["u_t"], ".", ms=1)
            axs[2].set_title(f"(c) corr = {attr(fl, 'corr_u_ut'):.2f}", fontsize=9)
        else:
            na(axs[2], r"$\sigma_t$ does not fluctuate ($\mu$ = 0)")
        axs[2].set_xlabel("$u$")
        axs[2].set_ylabel("$u_t$")
    save(fig, out, "fig1_stress.png", dpi)


def fig2(groups, out, dpi):
    n_ref = reference_n(groups)
    sel = sorted([g for g in groups if g["n"] == n_ref], key=lambda g: g["mu"])
    fig, axs = plt.subplots(1, 3, figsize=(15, 4.5))
    pdf_panel(axs[0], sel, "S", f"avalanche size S ({SIZE_UNITS})")
    axs[0].set_title("(a)")
    pdf_panel(axs[1], sel, "T", "avalanche duration T (strain, 1)")
    axs[1].set_title("(b)")
    ax = axs[2]
    drawn = 0
    cs = colors(len(sel))
    for k, g in enumerate(sel):
        sp = g.get("spectrum")
        if sp is None:
            continue
        fac = 10.0 ** (-drawn)
        w, p = sp["omega_binned"], sp["power_binned"]
        m = p > 0
        ax.loglog(w[m], p[m] * fac, "-", lw=1, color=cs[k],
                  label=label(g) + (rf" ($\times 10^{{-{drawn}}}$)" if drawn else ""))
        fit = g["fits"].get("spectrum", {})
        if finite(attr(fit, "exponent_lsq")):
            lo, hi = attr(fit, "window")
            if drawn == 0:
                shade(ax, (lo, hi), "slope window")
            x = np.geomspace(lo, hi, 10)
            yc = np.interp(math.log(math.sqrt(lo * hi)), np.log(w[m]), np.log(p[m]))
            ax.loglog(x, np.exp(yc) * (x / math.sqrt(lo * hi)) ** -2.0 * fac * 2, "k--", lw=1)
        if attr(fit, "corner_ok", 0):
            wc = float(attr(fit, "corner_frequency"))
            ax.axvline(wc, color=cs[k], ls=":", lw=1)
        drawn += 1
    if drawn == 0:
        na(ax, "no /spectrum (scene without analysis.spectrum)")
    else:
        ax.legend(fontsize=7, title="dashed: slope -2; dotted: corner", title_fontsize=7)
    ax.set_xlabel(r"angular frequency $\omega$ ($1/t_0$)")
    ax.set_ylabel(r"$F(\omega)$ ($(m/t_0^3)^2 t_0^2$)")
    ax.set_title("(c)")
    save(fig, out, "fig2_pdf_spectrum.png", dpi)


def binned_line(ax, b, color, lab, fmt="o"):
    m = (b["count"] >= 1) & np.isfinite(b["mean"])
    se = np.where(np.isfinite(b["se"]), b["se"], 0.0)
    ax.errorbar(b["centers"][m], b["mean"][m], yerr=se[m], fmt=fmt, ms=4, color=color,
                mfc="none", label=lab, lw=1)


def fig3(groups, out, dpi):
    fig, axs = plt.subplots(2, 2, figsize=(10, 8.5))
    have = [g for g in groups if "scatter" in g and len(g["scatter"]["S"])]
    if not have:
        for ax in axs.flat:
            na(ax, "no avalanches")
        save(fig, out, "fig3_scaling.png", dpi)
        return
    g = max(have, key=lambda g: (g["mu"], g["n"]))
    ev = g["scatter"]
    for ax, key, ylab, title in ((axs[0, 0], "T", "avalanche duration T (strain, 1)", "(a)"),
                                 (axs[0, 1], "M", f"max. drop rate M ({RATE_UNITS})", "(b)")):
        ax.loglog(ev["S"], ev[key], ",", color="0.6", alpha=0.5)
        binned_line(ax, g["binned"][f"{key}_vs_S"], "C3", "bin averages")
        fit = g["fits"][f"{key}_vs_S"]
        lo, hi = attr(fit, "window")
        shade(ax, (lo, hi))
        if finite(attr(fit, "exponent_lsq")):
            x = np.geomspace(lo, hi, 10)
            ax.loglog(x, attr(fit, "prefactor") * x ** attr(fit, "exponent_lsq"), "k-", lw=1.5,
                      label=rf"fit: $S^{{{attr(fit, 'exponent_lsq'):.2f}}}$")
            # the paper's S^1/2 through the same point at the window centre
            xc = math.sqrt(lo * hi)
            yc = attr(fit, "prefactor") * xc ** attr(fit, "exponent_lsq")
            ax.loglog(x, yc * (x / xc) ** 0.5, "b:", lw=1.5, label=r"$S^{1/2}$")
        if key == "M" and attr(g, "dt", 0) > 0 and attr(g, "box_length", 0) > 0:
            s = np.geomspace(np.min(ev["S"]), np.max(ev["S"]), 10)
            ax.loglog(s, s / (attr(g, "box_length") ** 2 * attr(g, "dt")), "k--", lw=1,
                      label=r"$S/(L^2\delta t)$")
        if key == "T" and attr(g, "strain_step", 0) > 0:
            ax.axhline(attr(g, "strain_step"), color="k", ls="--", lw=1,
                       label=r"$\delta\gamma$")
        ax.set_xlabel(f"avalanche size S ({SIZE_UNITS})")
        ax.set_ylabel(ylab)
        ax.set_title(title + " " + label(g), fontsize=9)
        ax.legend(fontsize=7)
    n_ref = reference_n(groups)
    sel = sorted([g for g in groups if g["n"] == n_ref and "binned" in g], key=lambda g: g["mu"])
    cs = colors(len(sel))
    for ax, key, ylab, title in ((axs[1, 0], "T_shape", r"$T/S^{1/2}$", "(c)"),
                                 (axs[1, 1], "M_shape", r"$M/S^{1/2}$", "(d)")):
        drawn = 0
        for k, gg in enumerate(sel):
            b = dict(gg["binned"][key])
            fac = 10.0 ** (-drawn)
            b["mean"] = b["mean"] * fac
            b["se"] = b["se"] * fac
            binned_line(ax, b, cs[k], label(gg) + (rf" ($\times 10^{{-{drawn}}}$)" if drawn else ""),
                        fmt="o-")
            drawn += 1
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"avalanche size S ({SIZE_UNITS})")
        unit = (f"strain ({SIZE_UNITS})" + r"$^{-1/2}$" if key == "T_shape"
                else f"{RATE_UNITS} ({SIZE_UNITS})" + r"$^{-1/2}$")
        ax.set_ylabel(f"{ylab} ({unit})")
        ax.set_title(title)
        ax.legend(fontsize=7)
    save(fig, out, "fig3_scaling.png", dpi)


def fig4(fss, out, dpi):
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2))
    if not fss:
        for ax in axs:
            na(ax, "needs one mu at two or more system sizes N")
        save(fig, out, "fig4_fss.png", dpi)
        return
    f = min(fss, key=lambda f: f["attrs"]["mu"])  # the paper: frictionless
    n = f["n"]
    x = np.geomspace(n.min(), n.max(), 10)
    ax = axs[0]
    ax.errorbar(n, f["mean_S"], yerr=f["se_S"], fmt="s", mfc="none", label=r"$\langle S\rangle$")
    ax.errorbar(n, f["S_c"], yerr=f["se_S_c"], fmt="o", mfc="none", label=r"$S_c$")
    mu = f["attrs"]["mu"]
    alpha, d_f, chi = (f[k]["attrs"] for k in ("alpha", "d_f", "chi"))
    if finite(alpha["exponent_lsq"]):
        ax.loglog(x, alpha["prefactor"] * x ** alpha["exponent_lsq"], "k-",
                  label=rf"$N^{{\alpha}}$, $\alpha$={alpha['exponent_lsq']:.2f}")
    if finite(d_f["exponent_lsq"]):
        ax.loglog(x, d_f["prefactor"] * x ** (d_f["exponent_lsq"] / 2), "k:",
                  label=rf"$N^{{d_f/d}}$, $d_f$={d_f['exponent_lsq']:.2f}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("number of particles N")
    ax.set_ylabel(f"size ({SIZE_UNITS})")
    tp, fitted = f["tau_pred"]["attrs"]["value"], f["tau_fit"]["attrs"]["exponent_mle"]
    ax.set_title(rf"(a) $\mu$={mu:g}; $\tau$=2-$\alpha d/d_f$={tp:.2f}"
                 + (rf", fitted {fitted:.2f}" if finite(fitted) else ""), fontsize=9)
    ax.legend(fontsize=7)
    ax = axs[1]
    ax.errorbar(n, f["mean_dgamma"], yerr=f["se_dgamma"], fmt="s", mfc="none",
                label=r"$\langle\Delta\gamma\rangle$")
    if finite(chi["exponent_lsq"]):
        ax.loglog(x, chi["prefactor"] * x ** (-chi["exponent_lsq"]), "k-",
                  label=rf"$N^{{-\chi}}$, $\chi$={chi['exponent_lsq']:.2f}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("number of particles N")
    ax.set_ylabel(r"mean interval $\langle\Delta\gamma\rangle$ (strain, 1)")
    ax.set_title("(b)")
    ax.legend(fontsize=7)
    save(fig, out, "fig4_fss.png", dpi)


def fig5(groups, out, dpi):
    n_ref = reference_n(groups)
    sel = sorted([g for g in groups if g["n"] == n_ref], key=lambda g: g["mu"])
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2))
    for ax, keys, ylab, title in (
            (axs[0], [("S", r"$\langle S\rangle$"), ("S_n", r"$\langle S_n\rangle$"),
                      ("S_t", r"$\langle S_t\rangle$")], f"mean size ({SIZE_UNITS})", "(a)"),
            (axs[1], [("dgamma", r"$\langle\Delta\gamma\rangle$"),
                      ("dgamma_n", r"$\langle\Delta\gamma_n\rangle$"),
                      ("dgamma_t", r"$\langle\Delta\gamma_t\rangle$")],
             "mean interval (strain, 1)", "(b)")):
        mus = np.array([g["mu"] for g in sel])
        drawn = 0
        for (key, lab), mk in zip(keys, "sov"):
            vals = np.array([g["means"][key]["attrs"]["mean"] for g in sel], dtype=float)
            ses = np.array([g["means"][key]["attrs"]["se"] for g in sel], dtype=float)
            m = np.isfinite(vals) & (vals > 0)
            if m.any():
                ax.errorbar(mus[m], vals[m], yerr=np.nan_to_num(ses[m]), fmt=mk + "-", mfc="none",
                            label=lab)
                drawn += 1
        if drawn == 0 or len(sel) < 2:
            na(ax, "needs groups at two or more mu (same N)")
        else:
            ax.legend(fontsize=8, title=f"N = {n_ref}", title_fontsize=8)
        ax.set_yscale("log")
        ax.set_xlabel(r"friction coefficient $\mu$ (1)")
        ax.set_ylabel(ylab)
        ax.set_title(title)
    save(fig, out, "fig5_mean_vs_mu.png", dpi)


def fig6(groups, out, dpi):
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    have = [g for g in groups if g.get("pdfs", {}).get("S_t") is not None
            and len(g["pdfs"]["S_t"]["counts"])]
    if not have:
        na(ax, r"no tangential avalanches (needs $\mu$ > 0)")
        save(fig, out, "fig6_pdf_parts.png", dpi)
        return
    n_ref = reference_n(have)
    g = max([g for g in have if g["n"] == n_ref], key=lambda g: g["mu"])
    for k, (key, lab) in enumerate((("S", "P(S)"), ("S_n", r"P($S_n$)"), ("S_t", r"P($S_t$)"))):
        p = g["pdfs"].get(key)
        if p is None or not len(p["counts"]):
            continue
        m = p["counts"] > 0
        fac = 10.0 ** (-k)
        ax.loglog(p["centers"][m], p["density"][m] * fac, "o-", ms=3, lw=1,
                  label=lab + (rf" ($\times 10^{{-{k}}}$)" if k else ""))
    fit = g["fits"]["S_t"]
    if finite(attr(fit, "exponent_mle")):
        lo, hi = attr(fit, "window")
        shade(ax, (lo, hi))
        tau = attr(fit, "exponent_mle")
        p = g["pdfs"]["S_t"]
        m = p["counts"] > 0
        xc = math.sqrt(lo * hi)
        yc = np.exp(np.interp(math.log(xc), np.log(p["centers"][m]), np.log(p["density"][m])))
        x = np.geomspace(lo, hi, 10)
        ax.loglog(x, yc * (x / xc) ** -tau * 1e-2 * 3, "k-", lw=1,
                  label=rf"$S^{{-\tau}}$, $\tau$={tau:.2f}")
    ax.set_xlabel(f"avalanche size ({SIZE_UNITS})")
    ax.set_ylabel(f"PDF (1/({SIZE_UNITS}))")
    ax.set_title(label(g), fontsize=9)
    ax.legend(fontsize=8)
    save(fig, out, "fig6_pdf_parts.png", dpi)


def fig7(groups, out, dpi):
    fig, axs = plt.subplots(2, 2, figsize=(10, 8))
    ns = sorted(set(g["n"] for g in groups))
    cs = colors(len(ns))
    panels = ((axs[0, 0], "S", f"mean size ({SIZE_UNITS})", "(a)"),
              (axs[0, 1], "dgamma", "mean interval (strain, 1)", "(b)"),
              (axs[1, 0], "T", "mean duration (strain, 1)", "(c)"),
              (axs[1, 1], "M", f"mean max. drop rate ({RATE_UNITS})", "(d)"))
    for ax, key, ylab, title in panels:
        drawn = 0
        for c, n in zip(cs, ns):
            sel = sorted([g for g in groups if g["n"] == n], key=lambda g: g["mu"])
            fr = [g for g in sel if g["mu"] > 0]
            zero = [g for g in sel if g["mu"] == 0]
            if fr:
                mu = np.array([g["mu"] for g in fr])
                v = np.array([g["means"][key]["attrs"]["mean"] for g in fr], dtype=float)
                se = np.array([g["means"][key]["attrs"]["se"] for g in fr], dtype=float)
                m = np.isfinite(v) & (v > 0)
                if m.any():
                    ax.errorbar(mu[m], v[m], yerr=np.nan_to_num(se[m]), fmt="o-", mfc="none",
                                color=c, label=f"N = {n}")
                    drawn += 1
            for g in zero[:1]:
                v = float(g["means"][key]["attrs"]["mean"])
                if finite(v):
                    ax.axhline(v, color=c, ls="--", lw=1, label=rf"N = {n}, $\mu$ = 0")
        if drawn == 0:
            na(ax, r"needs runs with $\mu$ > 0")
        else:
            mus = [g["mu"] for g in groups if g["mu"] > 0]
            ax.set_yscale("log")
            ax.set_xscale("log")
            ax.set_xlim(min(min(mus) / 3, 3e-6), max(mus) * 3)
            ax.axvspan(ax.get_xlim()[0], 1e-5, color="0.9", zorder=0)
            ax.legend(fontsize=7, title=r"dashed: $\mu$=0; shaded: $\mu<\mu_c\sim10^{-5}$",
                      title_fontsize=7)
        ax.set_xlabel(r"friction coefficient $\mu$ (1)")
        ax.set_ylabel(ylab)
        ax.set_title(title)
    save(fig, out, "fig7_mean_vs_mu_n.png", dpi)


def snapshot(groups, out, dpi):
    have = [g for g in groups if "snapshot" in g]
    fig, ax = plt.subplots(figsize=(7, 7))
    if not have:
        na(ax, "no /snapshots in the runs")
        save(fig, out, "snapshot.png", dpi)
        return
    g = max(have, key=lambda g: (g["mu"], -g["n"]))
    s = g["snapshot"]
    L = float(attr(s, "box_length"))
    off = float(attr(s, "box_offset"))
    x, y, r, sp = s["x"], s["y"], s["radius"], s["species"]
    face = np.where(sp == 1, "#9ecae1", "#fdd0a2")
    ax.add_collection(PatchCollection([Circle((a, b), c) for a, b, c in zip(x, y, r)],
                                      facecolors=face, edgecolors="0.5", linewidths=0.2))
    if attr(s, "has_contacts", 0) and len(s["contact_i"]):
        i, j = s["contact_i"], s["contact_j"]
        dx, dy = x[j] - x[i], y[j] - y[i]
        # Lees-Edwards minimum image: crossing y shifts x by the offset.
        wrap_y = np.round(dy / L)
        dy -= wrap_y * L
        dx -= wrap_y * off
        dx -= np.round(dx / L) * L
        seg = np.stack([np.column_stack([x[i], y[i]]), np.column_stack([x[i] + dx, y[i] + dy])],
                       axis=1)
        fn = np.abs(s["contact_fn"])
        w = 3.0 * fn / fn.max() if fn.max() > 0 else np.ones_like(fn)
        sl = s["contact_sliding"].astype(bool)
        ax.add_collection(LineCollection(seg[~sl], linewidths=w[~sl], colors="k"))
        if sl.any():
            ax.add_collection(LineCollection(seg[sl], linewidths=w[sl], colors="r"))
        ax.plot([], [], "k-", label=r"contact, width $\propto |f_n|$")
        ax.plot([], [], "r-", label="sliding contact")
    else:
        na(ax, "snapshot has no contacts")
    ax.plot([], [], "o", color="#fdd0a2", label="small")
    ax.plot([], [], "o", color="#9ecae1", label="large")
    ax.set_xlim(-L / 2, L / 2)
    ax.set_ylim(-L / 2, L / 2)
    ax.set_aspect("equal")
    ax.set_xlabel("x ($d_0$)")
    ax.set_ylabel("y ($d_0$)")
    ax.set_title(label(g) + rf", $\gamma$={attr(s, 'strain'):.3g}", fontsize=9)
    ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    save(fig, out, "snapshot.png", dpi)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("stats", nargs="+")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--dpi", type=int, default=150)
    a = ap.parse_args(argv)
    os.makedirs(a.output, exist_ok=True)
    groups, fss = load(a.stats)
    set_units(groups)
    if not groups:
        sys.exit("figures.py: no groups in the inputs")
    for fig in (fig1, fig2, fig3, fig5, fig6, fig7, snapshot):
        fig(groups, a.output, a.dpi)
    fig4(fss, a.output, a.dpi)


if __name__ == "__main__":
    main()
