"""An independent trajectory: six frictional disks, integrated here in numpy from SPEC.md's
model, against the engine (driven step by step through the Python module) over 1000 steps.

Written from the SPEC, not from the engine's code: linear spring-dashpot normal force
f_n = k_n xi - eta_n v_n (no clamp: the engine's default, contact.clamp_attractive = false),
Coulomb friction with a Cundall-Strack history xi_t (created at first touch, advanced by
v_t dt, erased at separation; slides when |-k_t xi_t - eta_t v_t| > mu |f_n|, then
f_t = mu |f_n| along the trial force, or against v_t in paper.toml's dynamic law, and xi_t
rescaled so the trial force equals f_t), rotation (I = m d^2/8), simple shear under
Lees-Edwards boundaries (x += dgamma y each step, image offset += dgamma L, the streaming
velocity gamma_dot y_ij in the contacts' relative velocity) and velocity Verlet. Two choices
the SPEC leaves to the engine are taken from its documentation: the contact point sits in the
middle of the overlap (lever arms R - xi/2, kernels/contact_law.hpp; the SPEC's R differs by
xi/2, and test_the_comparison_sees_the_lever_arm shows that this difference is far above the
tolerance), and the integration order of systems/integrate.cpp: half kick and drift, affine
step, forces at the new positions with the velocities predicted to the end of the step from the
old forces (v + dt/2 f/m on top of the half kick), second half kick.

The disks are placed so that two pairs collide across the sheared (top/bottom) boundary and
across the periodic sides, obliquely and spinning, so that contacts slide, and so that a
sliding contact meets a trial force that does not oppose its sliding velocity, where the two
laws part (test_the_comparison_sees_the_lever_arm checks that they do).
"""
import math
import os
import tomllib

import numpy as np
import pytest

import avalanche as av  # the module (PYTHONPATH): missing, the test fails to collect

SOURCE_DIR = os.environ.get("AVALANCHE_SOURCE_DIR",
                            os.path.join(os.path.dirname(__file__), "..", ".."))
STEPS = 1000
STRAIN_STEP = 1e-3  # a fast shear (rate 1e-2/t0): the streaming part matters at every contact

# Positions and velocities by tag (d0, d0/t0, 1/t0); no two disks touch at the start.
START = np.array([
    # x,    y,    vx,    vy,   omega
    [0.5, 2.7, 0.0, 0.06, 0.0],  # tag 0 and 1 meet across the sheared boundary
    [1.2, -2.7, -0.01, -0.05, 0.01],
    [-2.0, 0.3, 0.05, 0.0, 0.02],  # tag 2 and 3 collide obliquely in the bulk
    [-0.6, 0.6, -0.03, 0.01, 0.0],
    [2.8, -0.8, 0.05, 0.0, 0.0],  # tag 4 and 5 meet across the periodic sides
    [-2.8, -0.85, -0.04, 0.0, -0.01],
])


def paper_law():
    """scenes/paper.toml's contact law, as scene values; only the keys the reference knows."""
    with open(os.path.join(SOURCE_DIR, "scenes", "paper.toml"), "rb") as f:
        contact = tomllib.load(f)["contact"]
    known = {"restitution", "mu", "kt_over_kn", "slide_direction"}
    assert set(contact) <= known, f"paper.toml's law has keys the reference lacks: {set(contact) - known}"
    return {f"contact.{k}": v for k, v in contact.items()}


def standard_law():
    law = paper_law()
    law.pop("contact.slide_direction", None)  # the default: along the trial force
    return law


def scene(law):
    values = {
        "particles.n": 6, "particles.phi": 0.1, "particles.seed": 3,
        "packing.phi_start": 0.05, "packing.grow_steps": 200, "packing.relax_steps": 200,
        "shear.dt": 0.1, "shear.strain_step": STRAIN_STEP, "shear.steps": STEPS,
        "shear.steady_from": 0.0, "output.series_every": 0, "output.snapshot_every": 0.0,
        "analysis.avalanches": False, "analysis.spectrum": False,
    }
    values.update(law)
    return av.Scene(values)


class Reference:
    """The SPEC's model in numpy, all pairs by minimum image (the box holds at most one touching
    image of a pair), in tag order: pair (a, b), a < b, with n from b to a and t = (-n_y, n_x)."""

    def __init__(self, sc, radius, state, lever="midpoint"):
        d = sc.derived
        e = sc["contact.restitution"]
        # SPEC: k_n = eta_n = 2 / ((pi / ln(1/e))^2 + 1) with t0 = eta_n / k_n = 1.
        self.k_n = 2.0 / ((math.pi / math.log(1.0 / e)) ** 2 + 1.0)
        assert self.k_n == pytest.approx(d["k_n"], rel=1e-15)
        self.eta_n = self.k_n
        self.k_t = sc["contact.kt_over_kn"] * self.k_n
        self.eta_t = self.eta_n  # etat_over_etan = 1
        self.mu = sc["contact.mu"]
        self.velocity_law = sc["contact.slide_direction"] == "velocity"
        self.lever = lever
        self.dt = sc["shear.dt"]
        self.dgamma = sc["shear.strain_step"]
        self.rate = self.dgamma / self.dt
        # SPEC "Particles": L = sqrt(N pi (d_s^2 + d_l^2) / (8 phi)), d_s = 2/2.4, d_l = 1.4 d_s.
        ds = 2 / (1 + sc["particles.diameter_ratio"])
        dl = sc["particles.diameter_ratio"] * ds
        n = sc["particles.n"]
        self.L = math.sqrt(n * math.pi * (ds * ds + dl * dl) / (8 * sc["particles.phi"]))
        assert self.L == pytest.approx(d["box_length"], rel=1e-15)
        self.r = radius
        assert np.all(np.isin(np.round(2 * radius, 12), np.round([ds, dl], 12)))
        self.inv_m = np.ones(n)  # m = 1 for every disk
        self.inv_I = 8.0 / (2 * radius) ** 2  # I = m d^2 / 8
        self.x, self.y, self.vx, self.vy, self.w = (state[:, k].astype(float).copy()
                                                    for k in range(5))
        self.offset = 0.0
        self.a, self.b = np.triu_indices(n, 1)
        self.xi = np.zeros(len(self.a))
        self.fx, self.fy, self.tq = np.zeros(n), np.zeros(n), np.zeros(n)
        self.sliding = np.zeros(len(self.a), bool)
        self.touching = np.zeros(len(self.a), bool)
        self.across = np.zeros(len(self.a), bool)  # touching through the sheared boundary

    def forces(self):
        a, b, L = self.a, self.b, self.L
        dx, dy = self.x[a] - self.x[b], self.y[a] - self.y[b]
        img = np.round(dy / L)  # Lees-Edwards: the image one box up sits offset further in x
        dy = dy - img * L
        dx = dx - img * self.offset
        dx = dx - L * np.round(dx / L)
        dist = np.hypot(dx, dy)
        nx, ny = dx / dist, dy / dist
        overlap = self.r[a] + self.r[b] - dist
        touch = overlap > 0
        h = 0.5 * self.dt
        # Velocities predicted to the end of the step from the last forces.
        vx = self.vx + h * self.fx * self.inv_m
        vy = self.vy + h * self.fy * self.inv_m
        w = self.w + h * self.tq * self.inv_I
        # Relative velocity of a's contact point to b's: peculiar + streaming gamma_dot dy in x,
        # and the spins at lever arms l from the centres (w x (-l_a n) for a, w x (l_b n) for b).
        ux = vx[a] - vx[b] + self.rate * dy
        uy = vy[a] - vy[b]
        if self.lever == "midpoint":
            la, lb = self.r[a] - overlap / 2, self.r[b] - overlap / 2
        else:  # the SPEC's d/2
            la, lb = self.r[a], self.r[b]
        vn = ux * nx + uy * ny  # > 0 separating
        vt = -ux * ny + uy * nx - (la * w[a] + lb * w[b])
        fn = np.where(touch, self.k_n * overlap - self.eta_n * vn, 0.0)
        xi = np.where(touch, self.xi + vt * self.dt, 0.0)  # history: from 0 at first touch
        trial = -self.k_t * xi - self.eta_t * vt
        cap = self.mu * np.abs(fn)
        slide = touch & (np.abs(trial) > cap)
        if self.velocity_law:
            sense = np.where(vt != 0, -vt, trial)  # dynamic friction: against the sliding
        else:
            sense = trial
        ft = np.where(slide, np.copysign(cap, sense), np.where(touch, trial, 0.0))
        self.xi = np.where(slide, -(ft + self.eta_t * vt) / self.k_t, xi)
        self.sliding, self.touching = slide, touch
        self.across = touch & (img != 0)
        # Force on a: f_n n + f_t t; on b the opposite; torque -l f_t on both (l n x f_t t).
        fxa, fya = fn * nx - ft * ny, fn * ny + ft * nx
        n = len(self.x)
        self.fx = np.bincount(a, fxa, n) - np.bincount(b, fxa, n)
        self.fy = np.bincount(a, fya, n) - np.bincount(b, fya, n)
        self.tq = -np.bincount(a, ft * la, n) - np.bincount(b, ft * lb, n)

    def step(self):
        h = 0.5 * self.dt
        self.vx += h * self.fx * self.inv_m
        self.vy += h * self.fy * self.inv_m
        self.x += self.dt * self.vx
        self.y += self.dt * self.vy
        self.w += h * self.tq * self.inv_I
        self.x += self.dgamma * self.y  # affine step (positions stay unwrapped here)
        self.offset = math.fmod(self.offset + self.dgamma * self.L, self.L)
        self.forces()
        self.vx += h * self.fx * self.inv_m
        self.vy += h * self.fy * self.inv_m
        self.w += h * self.tq * self.inv_I


def engine_state(sim):
    p = sim.particles
    o = np.argsort(p.tag)
    return np.stack([p.x[o], p.y[o], p.vx[o], p.vy[o], p.omega[o]], axis=1).copy()


def engine_run(law, tmp_path):
    """The engine's trajectory from START, by tag: (steps + 1, 6, 5) and the radii by tag."""
    sc = scene(law)
    with av.Simulation(sc, threads=1, output=str(tmp_path / "run.h5"), overwrite=True) as sim:
        # Place the start state (by tag) over the packing: place() rebuilds the pairs and
        # recomputes the forces the first half kick uses; no disk touches, so they are zero.
        tags = np.arange(len(START))
        sim.place(tags, x=START[:, 0], y=START[:, 1], vx=START[:, 2], vy=START[:, 3],
                  omega=START[:, 4])
        p = sim.particles
        o = np.argsort(p.tag)
        radius = p.radius[o].copy()
        assert np.all(p.fx == 0) and np.all(p.torque == 0)
        assert np.array_equal(engine_state(sim), START)
        out = [engine_state(sim)]
        offsets = [sim.box.offset]
        for _ in range(STEPS):
            sim.run(steps=1)
            out.append(engine_state(sim))
            offsets.append(sim.box.offset)
    return sc, radius, np.array(out), np.array(offsets)


def reference_run(sc, radius, lever="midpoint", start=START):
    ref = Reference(sc, radius, start, lever)
    ref.forces()
    assert not ref.touching.any(), "the start state must have no contact"
    out = [np.stack([ref.x, ref.y, ref.vx, ref.vy, ref.w], axis=1).copy()]
    slid = across = 0
    for _ in range(STEPS):
        ref.step()
        out.append(np.stack([ref.x, ref.y, ref.vx, ref.vy, ref.w], axis=1).copy())
        slid += ref.sliding.any()
        across += ref.across.any()
    return np.array(out), slid, across, ref.L


def deviation(a, b, L, offsets):
    """Largest difference of positions (modulo the Lees-Edwards lattice at each step's offset),
    velocities and spins between two trajectories of shape (steps + 1, n, 5)."""
    dx, dy = a[..., 0] - b[..., 0], a[..., 1] - b[..., 1]
    img = np.round(dy / L)
    dy = dy - img * L
    dx = dx - img * offsets[:, None]
    dx = dx - L * np.round(dx / L)
    pos = np.max(np.hypot(dx, dy))
    vel = np.max(np.abs(a[..., 2:4] - b[..., 2:4]))
    spin = np.max(np.abs(a[..., 4] - b[..., 4]))
    return pos, vel, spin


# Tolerances, absolute in the units of the state. The affine step adds dgamma y (~1e-3 d0) to x
# at every step, and the two sides hold x in different images (the engine wraps positions into
# the box at its rebuilds, the reference never does), so each step rounds x differently, by up
# to an ulp of |x| < 2 L (1.8e-15 d0): at most 1.8e-12 d0 after 1000 steps if every rounding
# adds up (measured: 7.6e-13). The bound on positions is 1e-11 d0. Velocities and spins see the
# position error through the springs (k_n = 0.025) and their own round-off (measured 3e-14 d0/t0
# and 1.7e-14/t0): bounded at 1e-12. A reference run started 1e-15 d0 away measures how much
# the collisions amplify an error (printed: 1e-15 grows to 1.8e-14). Any change of the physics
# is far above this: the lever arm alone moves the disks by 0.13 d0, dynamic friction by 0.018 d0 (the test below).
POS_TOL, VEL_TOL, SPIN_TOL = 1e-11, 1e-12, 1e-12


@pytest.mark.parametrize("law", ["standard", "paper"])
def test_engine_follows_the_reference(law, tmp_path):
    sc, radius, eng, offsets = engine_run(standard_law() if law == "standard" else paper_law(),
                                          tmp_path)
    ref, slid, across, L = reference_run(sc, radius)
    assert slid > 20, "no sliding contact: the Coulomb branch would go unchecked"
    assert across > 20, "no contact across the sheared boundary"
    # The engine's offset is the lattice's, gamma L, modulo L (when it wraps is its business).
    off = offsets - np.arange(STEPS + 1) * STRAIN_STEP * L
    np.testing.assert_allclose(off - L * np.round(off / L), 0.0, rtol=0, atol=1e-12 * L)
    pos, vel, spin = deviation(eng, ref, L, offsets)
    moved, _, _ = deviation(eng, eng[:1], L, offsets)
    nudged = START.copy()
    nudged[:, :2] += 1e-15
    ref2, _, _, _ = reference_run(sc, radius, start=nudged)
    growth = deviation(ref, ref2, L, offsets)
    print(f"{law}: engine - reference: positions {pos:.2e} d0, velocities {vel:.2e} d0/t0, "
          f"spins {spin:.2e}/t0 over {STEPS} steps (disks moved {moved:.2f} d0); a start 1e-15 "
          f"away grows to {growth[0]:.2e}, {growth[1]:.2e}, {growth[2]:.2e}; "
          f"{slid} steps with sliding, {across} with contacts across the sheared boundary")
    assert moved > 1.0
    assert pos < POS_TOL
    assert vel < VEL_TOL
    assert spin < SPIN_TOL


def test_the_comparison_sees_the_lever_arm(tmp_path):
    """The SPEC's lever arm d/2 instead of the engine's R - xi/2 (a ~1% change of the torque
    arm) moves the disks by orders of magnitude more than the tolerance, and the two friction
    laws differ by more still: the comparison above has teeth."""
    sc, radius, eng, offsets = engine_run(standard_law(), tmp_path)
    ref_mid, _, _, L = reference_run(sc, radius)
    ref_spec, _, _, _ = reference_run(sc, radius, lever="spec")
    sc_paper = scene(paper_law())
    ref_paper, _, _, _ = reference_run(sc_paper, radius)
    lever = deviation(ref_mid, ref_spec, L, offsets)
    laws = deviation(ref_mid, ref_paper, L, offsets)
    print(f"lever arm d/2: {lever[0]:.2e} d0, {lever[2]:.2e}/t0; dynamic friction: "
          f"{laws[0]:.2e} d0, {laws[2]:.2e}/t0")
    assert lever[0] > 1e4 * POS_TOL and lever[2] > 1e4 * SPIN_TOL
    assert laws[0] > 1e4 * POS_TOL
