"""Systems driven one at a time from Python give what the C++ tests of those systems get."""
import math

import numpy as np
import pytest

import avalanche as av
from conftest import QUICK, SHORT, few_disks


def place(sim, xs, ys, vxs=None):
    p = sim.particles
    p.x[:], p.y[:] = xs, ys
    p.vx[:] = vxs if vxs is not None else 0.0
    p.vy[:] = 0.0
    p.omega[:] = 0.0


def three_disk_stress(tmp_path, theta):
    # tests/systems/test_stress.cpp: A(0,0), B(0.9,0), C(0,0.95), radius 0.5, rotated by theta;
    # A-B overlap 0.1, A-C overlap 0.05, B-C apart; k_n = 1, no damping (the normal part).
    sim = av.Simulation(few_disks(3, 10.0, **{"contact.k_n": 1.0, "contact.eta_n": 0.0}),
                        output=str(tmp_path / f"three{theta}.h5"))
    c, s = math.cos(theta), math.sin(theta)
    pts = [(0, 0), (0.9, 0), (0, 0.95)]
    place(sim, [c * x - s * y for x, y in pts], [s * x + c * y for x, y in pts])
    for name in ("neighbor_rebuild", "contact_force", "stress"):
        sim.system(name)()
    box = sim.box.length
    obs = sim.observables
    sim.close()
    return obs, box


def test_three_disk_stress_is_the_hand_computed_tensor(tmp_path):
    o, box = three_disk_stress(tmp_path, 0.0)
    scale = 100.0 / box**2  # the C++ test's box is L = 10 exactly
    assert box == pytest.approx(10.0, rel=1e-14)
    # sum f_a r_b: xx = 0.09, yy = 0.0475 (normal forces along the axes); sigma = -sum / L^2.
    assert o.sxx == pytest.approx(-9e-4 * scale, rel=1e-12)
    assert o.syy == pytest.approx(-4.75e-4 * scale, rel=1e-12)
    assert abs(o.sxy) < 1e-18 and abs(o.syx) < 1e-18
    assert o.pressure == pytest.approx(6.875e-4 * scale, rel=1e-12)
    assert abs(o.sigma_n) < 1e-18 and o.sigma_t == 0.0
    assert (o.contacts, o.sliding) == (2, 0)

    # Rotating the configuration rotates the tensor: sigma' = R sigma R^T.
    th = 0.5236
    r, _ = three_disk_stress(tmp_path, th)
    c, s = math.cos(th), math.sin(th)
    xx, yy = -9e-4 * scale, -4.75e-4 * scale
    assert r.sxx == pytest.approx(c * c * xx + s * s * yy, rel=1e-10)
    assert r.syy == pytest.approx(s * s * xx + c * c * yy, rel=1e-10)
    assert r.sxy == pytest.approx(c * s * (xx - yy), rel=1e-10)
    assert r.sxy == pytest.approx(r.syx, rel=1e-12)
    assert r.pressure == pytest.approx(6.875e-4 * scale, rel=1e-12)


def test_head_on_collision_restitution_and_contact_time(tmp_path):
    # tests/systems/test_collision.cpp at dt = 0.01 t0: restitution 0.7 within 1e-3, contact
    # time 14.01 t0 within 1%, stepping the plan's systems by hand in step order.
    dt, v0 = 0.01, 0.01
    sim = av.Simulation(few_disks(2, 20.0, **{"shear.dt": dt}), output=str(tmp_path / "c.h5"))
    place(sim, [-0.6, 0.6], [0.0, 0.0], [v0, -v0])
    # force_accumulate's sweep ends with the second half kick of velocity Verlet
    step = [sim.system(n) for n in ("integrate_first_half", "neighbor_rebuild", "contact_force",
                                    "force_accumulate", "advance_clock")]
    for s in step[1:4]:  # the forces of the start (no contact yet)
        s()
    touching, was, done = 0, False, False
    for _ in range(20000):
        for s in step:
            s()
        c = sim.contacts
        t = len(c) > 0 and c.overlap[0] > 0
        touching += t
        if was and not t:
            done = True
            break
        was = was or t
    assert done
    p = sim.particles
    left, right = np.argsort(p.x)  # the disk that came from the left is still on the left
    restitution = (p.vx[right] - p.vx[left]) / (2 * v0)
    assert abs(restitution - 0.7) < 1e-3
    assert abs(touching * dt - 14.01) < 0.01 * 14.01
    assert sim.step > 1000  # advance_clock ran once per step
    sim.close()


def test_stress_alone_reproduces_the_step_s_observables(tmp_path):
    with av.Simulation(av.Scene.load(QUICK, set=SHORT), output=str(tmp_path / "s.h5")) as sim:
        sim.run(steps=777)
        before = sim.observables  # the plan's stress system ran at every step (tracking on)
        assert before.at_step == 777
        sim.system("stress")()
        after = sim.observables
        for k in ("sxx", "sxy", "syx", "syy", "sigma", "sigma_n", "sigma_t", "pressure",
                  "contacts", "sliding", "kinetic_energy", "at_step"):
            assert getattr(after, k) == getattr(before, k), k
