#!/usr/bin/python3
"""Where avalanches happen, on the paper's system: docs/EVENTS.md from captured events.

Two steps, like campaigns/report.py:

  # the small outputs (per-event summaries, figures) from run files with /events; needs the
  # Python module (PYTHONPATH=build/release/python)
  campaigns/events/report.py --collect RUN.h5... --out campaigns/events/results \\
      --commit COMMIT --command "..." --walls WALLS.txt
  # the page, from the committed outputs only
  campaigns/events/report.py campaigns/events/results > docs/EVENTS.md

The per-event numbers are those of `avalanche events` (analysis/events.cpp): D2_min within
2.5 d0, the participating set above each run's noise floor (the 0.99 quantile of D2_min over
the smallest tenth of its captured events), its count, radius of gyration and axes, and the
contacts opened, closed and slid. Fits: ordinary least squares in log-log over the captured
events, 95% intervals from 2000 bootstrap resamples of the events (seed 1).
"""
import argparse
import json
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
FSS = os.path.join(ROOT, "campaigns", "paper-8192", "results", "grid.json")

BAND_ASPECT = 3.0  # major / minor axis at or above which a participating set is a band
SPANNING = 0.25  # major axis (sqrt of the gyration eigenvalue) above this fraction of L
BOOTSTRAP, SEED = 2000, 1


# ---- fits ---------------------------------------------------------------------------------

def loglog_fit(x, y):
    """Slope and intercept of log10 y on log10 x with a bootstrap 95% interval of the slope."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    keep = (x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y)
    lx, ly = np.log10(x[keep]), np.log10(y[keep])
    if len(lx) < 3 or np.ptp(lx) == 0:
        return None
    slope, icept = np.polyfit(lx, ly, 1)
    rng = np.random.default_rng(SEED)
    boots = []
    for _ in range(BOOTSTRAP):
        k = rng.integers(0, len(lx), len(lx))
        if np.ptp(lx[k]) > 0:
            boots.append(np.polyfit(lx[k], ly[k], 1)[0])
    lo, hi = np.percentile(boots, [2.5, 97.5])
    return {"slope": float(slope), "intercept": float(icept), "ci95": [float(lo), float(hi)],
            "events": int(len(lx)), "x_range": [float(10 ** lx.min()), float(10 ** lx.max())]}


def fits_of(events, part="cluster"):
    """The fits over the events' largest connected participating set ("cluster") or over every
    participating disk ("all")."""
    def get(e, key):
        if part == "cluster":
            return e["cluster"][key]
        return e["participating" if key == "count" else key]
    s = [e["size"] for e in events]
    return {
        "S_vs_rg": loglog_fit([get(e, "rg") for e in events], s),
        "S_vs_count": loglog_fit([get(e, "count") for e in events], s),
        "count_vs_rg": loglog_fit([get(e, "rg") for e in events], [get(e, "count") for e in events]),
    }


def usable(r, part="cluster"):
    """Events whose set has at least three disks (an extent and two axes)."""
    return [e for e in r["events"]
            if (e["cluster"]["count"] if part == "cluster" else e["participating"]) >= 3]


# ---- collect ------------------------------------------------------------------------------

def overlapping(cat, start, duration):
    """Sum of the sizes of a catalogue's events that overlap [start, start + duration]."""
    a, t, s = cat["start_strain"], cat["duration"], cat["size"]
    hit = (a < start + duration) & (a + t > start)
    return float(np.sum(s[hit])), int(np.sum(hit))


def slip_map(ax, event, report_event, radius, threshold, title):
    from matplotlib.collections import EllipseCollection, LineCollection
    import matplotlib.colors as colors
    s = event["start"]
    L, off = event["box_length"], s["box_offset"]
    d2 = np.asarray(report_event["d2min"])
    vmin = max(threshold * 1e-2, np.nanmin(d2[d2 > 0]) if np.any(d2 > 0) else 1e-12)
    norm = colors.LogNorm(vmin=vmin, vmax=max(np.nanmax(d2), vmin * 10))
    colours = np.where(np.isfinite(d2), np.maximum(d2, vmin), vmin)
    coll = EllipseCollection(2 * radius, 2 * radius, np.zeros_like(radius), units="xy",
                             offsets=np.column_stack([s["x"], s["y"]]),
                             offset_transform=ax.transData, cmap="viridis", norm=norm)
    coll.set_array(colours)
    ax.add_collection(coll)
    # Sliding contacts: the pairs that slid during the drop, drawn where both disks are
    # (nearest image of j from i at the start).
    tag_x, tag_y = s["x"], s["y"]
    segs = []
    for i, j in zip(event["slid"]["i"], event["slid"]["j"]):
        dy = tag_y[j] - tag_y[i]
        ky = round(dy / L)
        dx = tag_x[j] - tag_x[i] - ky * off
        dx -= round(dx / L) * L
        segs.append([(tag_x[i], tag_y[i]), (tag_x[i] + dx, tag_y[i] + dy - ky * L)])
    ax.add_collection(LineCollection(segs, colors="red", linewidths=0.4))
    # The cell and its Lees-Edwards images above and below (shifted by the offset).
    for ky, style in ((0, "-"), (1, ":"), (-1, ":")):
        x0 = -L / 2 + ky * off
        y0 = -L / 2 + ky * L
        ax.plot([x0, x0 + L, x0 + L, x0, x0], [y0, y0, y0 + L, y0 + L, y0], "k" + style, lw=0.8)
    ax.set_xlim(-L / 2 - 0.15 * L, L / 2 + 0.15 * L)
    ax.set_ylim(-L / 2 - 0.15 * L, L / 2 + 0.15 * L)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=8)
    ax.set_xticks([])
    ax.set_yticks([])
    return coll


def collect(args):
    import avalanche as av
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(os.path.join(args.out, "figures"), exist_ok=True)
    walls = {}
    if args.walls:
        for line in open(args.walls):
            kv = dict(p.split("=", 1) for p in line.split())
            walls[float(kv["mu"])] = float(kv["wall"])
    runs = []
    for path in args.runs:
        run = av.RunFile(path)
        rep = av.analyze_events(path)
        cats = {p: run.avalanches(p) for p in ("total", "normal", "tangential")}
        events = []
        for e in rep["events"]:
            sn, nn = overlapping(cats["normal"], e["start_strain"], e["duration"])
            st, nt = overlapping(cats["tangential"], e["start_strain"], e["duration"])
            keep = {k: v for k, v in e.items() if not hasattr(v, "dtype") and k != "centre"}
            keep.update({"S_n": sn, "events_n": nn, "S_t": st, "events_t": nt})
            events.append(keep)
        a = run.attrs
        mu = float(run.mu)
        tag = f"mu{mu:g}"
        total = cats["total"]
        steady = total["steady_strain"]
        summary = {
            "mu": mu, "n": int(run.n), "box_length": float(run.box_length),
            "file": os.path.basename(path), "wall_seconds": walls.get(mu),
            "strain_step": float(a["shear.strain_step"]),
            "steady_from": float(a["shear.steady_from"]), "strain_end": float(a["shear.strain_end"]),
            "steady_strain": float(steady),
            "capture_min_size": float(a["analysis.capture_min_size"]),
            "events_total": int(len(total["size"])),
            "events_at_or_above": int(np.sum(total["size"] >= a["analysis.capture_min_size"])),
            "events_captured": len(events), "file_bytes": os.path.getsize(path),
            "radius": rep["radius"], "threshold": rep["threshold"],
            "threshold_rule": rep["threshold_rule"], "floor_events": rep["floor_events"],
            "events": events,
        }
        runs.append(summary)
        # Slip maps of the two largest events, and a gallery over sizes (six events at evenly
        # spaced ranks of S).
        radius = run.event(0)["radius"]
        order = np.argsort([e["size"] for e in rep["events"]])
        fig, axes = plt.subplots(1, 2, figsize=(10, 5.2))
        for ax, k in zip(axes, order[::-1][:2]):
            e = rep["events"][int(k)]
            coll = slip_map(ax, run.event(int(k)), e, radius, rep["threshold"],
                            f"mu = {mu:g}, event {e['name']}: S = {e['size']:.3g}\n"
                            f"{e['participating']} participating, largest set "
                            f"{e['cluster']['count']} (Rg {e['cluster']['rg']:.3g}), "
                            f"{e['slid']} slid")
        fig.colorbar(coll, ax=axes, shrink=0.8, label="D2_min (d0^2)")
        fig.savefig(os.path.join(args.out, "figures", f"slip_map_{tag}.png"), dpi=80,
                    bbox_inches="tight")
        plt.close(fig)
        picks = order[np.linspace(0, len(order) - 1, min(6, len(order))).round().astype(int)]
        fig, axes = plt.subplots(2, 3, figsize=(11, 7.6))
        for ax, k in zip(axes.flat, picks):
            e = rep["events"][int(k)]
            slip_map(ax, run.event(int(k)), e, radius, rep["threshold"],
                     f"S = {e['size']:.3g}\n{e['participating']} part., largest set "
                     f"{e['cluster']['count']}, Rg {e['cluster']['rg']:.3g}, "
                     f"{e['cluster']['major'] / max(e['cluster']['minor'], 1e-12):.2g}:1")
        for ax in list(axes.flat)[len(picks):]:
            ax.axis("off")
        fig.suptitle(f"mu = {mu:g}, N = {run.n}: captured events over sizes (disks by D2_min, "
                     "slid contacts red, the cell and its Lees-Edwards images)", fontsize=9)
        fig.savefig(os.path.join(args.out, "figures", f"gallery_{tag}.png"), dpi=60,
                    bbox_inches="tight")
        plt.close(fig)
    size_extent_figure(runs, os.path.join(args.out, "figures", "size_extent.png"))
    campaign = {"commit": args.commit, "command": args.command, "runs": [r["file"] for r in runs],
                "analysis": "avalanche events (analysis/events.cpp), defaults",
                "bootstrap": BOOTSTRAP, "seed": SEED}
    with open(os.path.join(args.out, "campaign.json"), "w") as f:
        json.dump(campaign, f, indent=1)
    for r in runs:
        with open(os.path.join(args.out, f"mu{r['mu']:g}.json"), "w") as f:
            json.dump(r, f, indent=1)


def size_extent_figure(runs, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    for r, marker in zip(runs, ("o", "s")):
        ev = usable(r)
        fits = fits_of(ev)
        for ax, key, xkey in ((axes[0], "S_vs_rg", "rg"), (axes[1], "S_vs_count", "count")):
            x = np.array([e["cluster"][xkey] for e in ev], float)
            y = np.array([e["size"] for e in ev], float)
            pts = ax.loglog(x, y, marker, ms=3, alpha=0.6, label=f"mu = {r['mu']:g}")[0]
            f = fits[key]
            if f:
                xx = np.logspace(math.log10(f["x_range"][0]), math.log10(f["x_range"][1]), 20)
                ax.loglog(xx, 10 ** f["intercept"] * xx ** f["slope"], "-", color=pts.get_color(),
                          label=f"slope {f['slope']:.2f} [{f['ci95'][0]:.2f}, {f['ci95'][1]:.2f}]")
    axes[0].set_xlabel("radius of gyration of the largest connected participating set (d0)")
    axes[1].set_xlabel("disks in the largest connected participating set")
    for ax in axes:
        ax.set_ylabel("S (m d0^2/t0^2)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)


# ---- page ---------------------------------------------------------------------------------

def interval(f):
    return f"{f['slope']:.2f} [{f['ci95'][0]:.2f}, {f['ci95'][1]:.2f}]" if f else "(too few events)"


def spearman(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) < 3:
        return float("nan")
    ra, rb = np.argsort(np.argsort(a)), np.argsort(np.argsort(b))
    return float(np.corrcoef(ra, rb)[0, 1])


def page(results):
    camp = json.load(open(os.path.join(results, "campaign.json")))
    runs = [json.load(open(os.path.join(results, f"mu{m}.json"))) for m in ("0", "0.1")
            if os.path.exists(os.path.join(results, f"mu{m}.json"))]
    fss = None
    if os.path.exists(FSS):
        for a in json.load(open(FSS)).get("across", []):
            if a["mu"] == 0:
                fss = a.get("d_f")
    out = []
    w = out.append
    w("# Where avalanches happen: captured events on the paper's system\n")
    w("Generated by `campaigns/events/report.py campaigns/events/results` from the committed "
      "small outputs in `campaigns/events/results` (per-event summaries of `avalanche events`, "
      "figures); the run files are not committed.\n")
    w(f"- Commit: `{camp['commit']}`.")
    w(f"- Runs: `{camp['command']}` (scenes/paper.toml, N = 8192, the campaign's protocol of "
      "campaigns/paper-8192/config.yaml: pack, shear at strain step 1e-5 to strain 0.5, settle at "
      "the paper's 1e-7, record).")
    for r in runs:
        wall = f"{r['wall_seconds']:.0f} s wall (one thread, niced, on a shared two-core " \
               "machine)" if r.get("wall_seconds") else "wall time not recorded"
        w(f"- mu = {r['mu']:g}: steady state from strain {r['steady_from']:g} to "
          f"{r['strain_end']:g} ({r['steady_strain']:.3g} of strain at {r['strain_step']:g} per "
          f"step), {r['events_total']} avalanches of sigma, {r['events_at_or_above']} with S >= "
          f"{r['capture_min_size']:g} (analysis.capture_min_size), {r['events_captured']} "
          f"captured; run file {r['file_bytes'] / 2**20:.0f} MiB; {wall}.")
    w("")
    w("Per event (docs/ANALYSIS.md, \"Where avalanches happen\"): D2_min (Falk and Langer) "
      f"within {runs[0]['radius'] if runs else 2.5} d0 of each disk at the start; the "
      "participating disks have D2_min above the run's noise floor, the 0.99 quantile of D2_min "
      "over the smallest tenth of its captured events:")
    for r in runs:
        w(f"- mu = {r['mu']:g}: D2_min > {r['threshold']:.3g} d0^2 ({r['threshold_rule']}).")
    w("")
    w("## d_f in space\n")
    w("S against the extent and the count of the participating disks, over the captured events "
      "whose set holds three disks or more: the largest connected set (participating disks "
      "linked by contacts at the start; the figure) and every participating disk. Ordinary "
      f"least squares in log-log, 95% intervals from {camp['bootstrap']} bootstrap resamples of "
      "the events. If an avalanche of linear extent l has S ~ l^d_f, the slope on Rg is d_f "
      "measured in space; the finite-size d_f comes from S_c = <S^2>/<S> ~ N^(d_f/2) over "
      "N = 512 ... 8192 (docs/REPRODUCTION.md).\n")
    w("| mu | set | events | S ~ Rg^x: x (d_f in space) | S ~ n^y: y | n ~ Rg^z: z | "
      "finite-size d_f | paper |")
    w("|---|---|---|---|---|---|---|---|")
    for r in runs:
        for part, name in (("cluster", "largest connected"), ("all", "all participating")):
            ev = usable(r, part)
            f = fits_of(ev, part)
            fs = (f"{fss['exponent_lsq']:.2f} [{fss['ci95'][0]:.2f}, {fss['ci95'][1]:.2f}]"
                  if fss and r["mu"] == 0 else "-")
            w(f"| {r['mu']:g} | {name} | {len(ev)} | {interval(f['S_vs_rg'])} | "
              f"{interval(f['S_vs_count'])} | {interval(f['count_vs_rg'])} | {fs} | "
              f"{'0.58' if r['mu'] == 0 else '-'} |")
    for r in runs:
        uniform = r["box_length"] / math.sqrt(6)
        for part, name in (("cluster", "largest connected sets"), ("all", "sets of all")):
            ev = usable(r, part)
            rg = [e["cluster"]["rg"] if part == "cluster" else e["rg"] for e in ev]
            big = sum(g > 0.5 * uniform for g in rg)
            w(f"\nmu = {r['mu']:g}, {name}: {big} of {len(ev)} "
              f"({100 * big / max(len(ev), 1):.0f}%) have Rg above half of L/sqrt(6) = "
              f"{uniform:.1f} d0 (a set spread evenly over the box), where the extent measures "
              "the box more than the event.")
    w("\n![S against the extent and the count](../campaigns/events/results/figures/"
      "size_extent.png)\n")
    w("## Bands and compact events\n")
    w(f"An event's largest connected participating set is a band when its gyration tensor's "
      f"axes differ by {BAND_ASPECT:g}:1 or more (major / minor, the square roots of its "
      f"eigenvalues), compact otherwise; it spans the box when its major axis exceeds "
      f"{SPANNING:g} L (a uniform band along the whole box has 0.29 L). The angle is the major "
      "axis' from the shear direction.\n")
    w("| mu | events (set >= 3 disks) | bands | compact | spanning | median angle of bands "
      "(deg) | median set | median participating | median Rg of the set (d0) |")
    w("|---|---|---|---|---|---|---|---|---|")
    for r in runs:
        ev = usable(r)
        cl = [e["cluster"] for e in ev]
        aspect = np.array([c["major"] / max(c["minor"], 1e-12) for c in cl])
        band = aspect >= BAND_ASPECT
        span = np.array([c["major"] > SPANNING * r["box_length"] for c in cl])
        ang = np.array([c["angle"] for c in cl])
        n = max(len(ev), 1)

        def med(v):
            return float(np.median(v)) if len(v) else float("nan")
        w(f"| {r['mu']:g} | {len(ev)} | {band.sum()} ({100 * band.sum() / n:.0f}%) | "
          f"{(~band).sum()} ({100 * (~band).sum() / n:.0f}%) | {span.sum()} "
          f"({100 * span.sum() / n:.0f}%) | {med(ang[band]):.0f} | "
          f"{med([c['count'] for c in cl]):.0f} | {med([e['participating'] for e in ev]):.0f} | "
          f"{med([c['rg'] for c in cl]):.3g} |")
    w("")
    w("## Participating disks, S_n and S_t\n")
    w("For each captured event of sigma, S_n and S_t are the summed sizes of the events of "
      "sigma_n and sigma_t that overlap it in strain. Spearman rank correlations with the "
      "participating count, and the contacts the event changed (medians over the events):\n")
    w("| mu | rho(n_part, S) | rho(n_part, S_n) | rho(n_part, S_t) | median S_n / S | "
      "median S_t / S | opened | closed | slid | contacts at start |")
    w("|---|---|---|---|---|---|---|---|---|---|")
    for r in runs:
        ev = r["events"]
        cnt = [e["participating"] for e in ev]
        s = np.array([e["size"] for e in ev])
        sn = np.array([e["S_n"] for e in ev])
        st = np.array([e["S_t"] for e in ev])
        rt = spearman(cnt, st) if np.ptp(st) > 0 else float("nan")
        w(f"| {r['mu']:g} | {spearman(cnt, s):.2f} | {spearman(cnt, sn):.2f} | "
          f"{'-' if math.isnan(rt) else f'{rt:.2f}'} | {np.median(sn / s):.3g} | "
          f"{np.median(st / s):.3g} | {np.median([e['opened'] for e in ev]):.0f} | "
          f"{np.median([e['closed'] for e in ev]):.0f} | {np.median([e['slid'] for e in ev]):.0f}"
          f" | {np.median([e['contacts_start'] for e in ev]):.0f} |")
    w("")
    w("## Slip maps\n")
    w("Disks coloured by D2_min (log scale), the contacts that slid during the drop in red, the "
      "cell (solid) and its Lees-Edwards images above and below (dotted, shifted by the offset). "
      "The two largest captured events, then six events at evenly spaced ranks of S.\n")
    for r in runs:
        tag = f"mu{r['mu']:g}"
        w(f"![largest events, mu = {r['mu']:g}](../campaigns/events/results/figures/"
          f"slip_map_{tag}.png)\n")
        w(f"![gallery, mu = {r['mu']:g}](../campaigns/events/results/figures/gallery_{tag}.png)\n")
    w("## What this does not settle\n")
    strains = ", ".join(f"{r['steady_strain']:.3g}" for r in runs)
    w(f"- The recorded strain is short ({strains} of strain), so the captured sizes span about "
      "two decades above capture_min_size; the largest events are few and the fits' intervals "
      "say how few.")
    w("- Participating disks need not be connected: scattered ones give a large Rg for their "
      "count (the rows \"all participating\"); the largest set linked by contacts is the "
      "event's core, but an event with two separate cores keeps only the larger.")
    w("- Rg saturates for events that span the box, which bends S ~ Rg^x down at the top.")
    w("- The participating threshold is each run's own noise floor; the smallest captured events "
      "set it, so a different capture_min_size moves it, and so does their duration: D2_min "
      "grows with the strain an event spans, and where the smallest captured events are mostly "
      "one or a few steps long the floor is low and most of the box counts as participating "
      "(compare the two runs' thresholds above and their median participating counts).")
    return "\n".join(out) + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("results", nargs="?", help="results directory (page mode)")
    p.add_argument("--collect", nargs="+", dest="runs", help="run files with /events")
    p.add_argument("--out", help="results directory to write (collect mode)")
    p.add_argument("--commit", default="unknown")
    p.add_argument("--command", default="")
    p.add_argument("--walls", help="lines 'mu=M rc=0 wall=SECONDS' from the runs")
    a = p.parse_args()
    if a.runs:
        if not a.out:
            p.error("--collect needs --out")
        collect(a)
    elif a.results:
        sys.stdout.write(page(a.results))
    else:
        p.error("give a results directory, or --collect RUN.h5... --out DIR")


if __name__ == "__main__":
    main()
