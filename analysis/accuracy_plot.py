"""Error against wall time for `avalanche accuracy` (run with /usr/bin/python3).

usage: accuracy_plot.py ACCURACY.csv OUT.png
One panel per observable; each ladder is a line through its rungs, the reference rung ringed.
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    rows = list(csv.DictReader(open(sys.argv[1])))
    panels = [
        ("err_sigma", "mean shear stress: relative error"),
        ("err_pressure", "pressure: relative error"),
        ("err_coordination", "coordination: relative error"),
        ("err_sliding", "sliding fraction: relative error"),
        ("err_tau", "tau (MLE): |difference|"),
        ("ks_vs_reference", "P(S): KS distance to reference"),
    ]
    fig, axes = plt.subplots(2, 3, figsize=(15, 8.5))
    ladders = []
    for r in rows:
        if r["ladder"] not in ladders:
            ladders.append(r["ladder"])
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (key, title) in zip(axes.flat, panels):
        for k, lad in enumerate(ladders):
            sel = [r for r in rows if r["ladder"] == lad]
            xs, ys, labels = [], [], []
            for r in sel:
                y = float(r[key])
                if math.isfinite(y) and r["reference"] != "1":
                    xs.append(float(r["seconds"]))
                    ys.append(max(y, 1e-6))
                    labels.append(r["setting"])
            if not xs:
                continue
            c = colors[k % len(colors)]
            ax.plot(xs, ys, "o-", color=c, label=lad)
            for x, y, t in zip(xs, ys, labels):
                ax.annotate(t.split("=")[-1], (x, y), fontsize=6, xytext=(3, 3),
                            textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time of the rung (s, same strain window)")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle("What accuracy costs: error against the finest rung of each ladder "
                 "(errors below 1e-6 drawn at 1e-6)")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
