#!/usr/bin/env python3
"""Worked example of the avalanche module (docs/PYTHON.md): shear a small packing to strain 2,
plot P(S) with the exponent `avalanche analyze` fits, and draw the force network from the views.

Writes example.h5, pdf.png and network.png into the current directory, nothing else. Run it in
an empty directory:  PYTHONPATH=<build>/python /usr/bin/python3 python/examples/worked_example.py
"""
import matplotlib
matplotlib.use("Agg")  # write files, open no window
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import EllipseCollection, LineCollection

import avalanche as av

scene = av.Scene({
    "particles": {"n": 256, "seed": 2},
    "contact": {"mu": 0.1},
    "packing": {"grow_steps": 5000, "relax_steps": 5000},
    "shear": {"strain_step": 1e-4, "strain_end": 2.0, "steady_from": 0.5},
    "output": {"path": "example.h5", "series_every": 10},
})
with av.Simulation(scene, threads=1, overwrite=True) as sim:  # N < 4096: one thread
    sim.run(strain=0.5)                         # the transient
    summary = sim.run()                         # the steady state, to the end of the run
    print(f"{summary['steps']} steps at {summary['particle_steps_per_second']:.3g} particle-steps/s")
    events = sim.avalanches("total")
    print(f"{len(events['size'])} avalanches; largest S = {events['size'].max():.3g}")

    # The force network of the final state, from the views (no copies until here).
    p, c = sim.particles, sim.contacts
    touching = c.overlap > 0
    i, fn = c.i[touching], c.fn[touching]
    # From particle i towards the nearest image of j: n points from j to i, |r_ij| = dist.
    start = np.stack([p.x[i], p.y[i]], axis=1)
    end = start - c.dist[touching, None] * np.stack([c.nx[touching], c.ny[touching]], axis=1)
    sliding = c.sliding[touching] == 1
    disks = np.stack([p.x, p.y], axis=1), 2 * p.radius  # copies: the views end with the block
    L = sim.box.length

stats = av.analyze(["example.h5"])
group = stats["groups"][0]
pdf, fit = group["pdfs"]["S"], group["fits"]["S"]
lo95, hi95 = fit["ci95_mle"]
print(f"tau = {fit['exponent_mle']:.3f} [{lo95:.3f}, {hi95:.3f}] (MLE, {fit['mle_samples']} events"
      f" in S > {fit['window'][0]:g}); sliding fraction "
      f"{group['steady_state']['sliding_fraction']['mean']:.3f}")

fig, ax = plt.subplots(figsize=(4.5, 3.5))
seen = pdf["density"] > 0
ax.loglog(pdf["centers"][seen], pdf["density"][seen], "o", label="P(S)")
lo, hi = fit["window"][0], events["size"].max()
k = np.argmax(pdf["centers"][seen] >= lo)  # anchor the fitted line at the window's start
s = np.array([pdf["centers"][seen][k], hi])
ax.loglog(s, pdf["density"][seen][k] * (s / s[0]) ** -fit["exponent_mle"], "-",
          label=f"$S^{{-{fit['exponent_mle']:.2f}}}$ (MLE)")
ax.set_xlabel("S"); ax.set_ylabel("P(S)"); ax.legend()
fig.tight_layout(); fig.savefig("pdf.png", dpi=120)

fig, ax = plt.subplots(figsize=(5, 5))
ax.add_collection(EllipseCollection(disks[1], disks[1], 0, offsets=disks[0], units="xy",
                                    offset_transform=ax.transData, facecolors="0.92",
                                    edgecolors="0.6", linewidths=0.3))
ax.add_collection(LineCollection(np.stack([start, end], axis=1), linewidths=3 * fn / fn.max(),
                                 colors=np.where(sliding, "red", "black")))
ax.set_xlim(-L / 2, L / 2); ax.set_ylim(-L / 2, L / 2); ax.set_aspect("equal")
ax.set_title("force network: width ∝ $f_n$, sliding red")
fig.tight_layout(); fig.savefig("network.png", dpi=120)
