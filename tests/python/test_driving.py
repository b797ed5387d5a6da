"""Driving a run from Python: callbacks during run(), the progress line, hand-placed states
(place, refresh, stale pairs)."""
import math
import re

import numpy as np
import pytest

import avalanche as av
from conftest import QUICK, SHORT, few_disks


def short_scene(**more):
    return av.Scene.load(QUICK, set={**SHORT, **more})


def test_a_callback_runs_every_k_steps_and_reads_fresh_views(tmp_path):
    seen = []

    def look(sim):
        p = sim.particles  # valid inside the callback
        seen.append((sim.step, sim.observables.at_step, float(np.mean(p.x)), len(sim.contacts)))

    with av.Simulation(short_scene(), output=tmp_path / "cb.h5") as sim:
        sim.run(steps=5)
        sim.run(steps=1000, callback=look, every=100)  # steps 6 .. 1005
        assert [s for s, *_ in seen] == list(range(100, 1001, 100))
        assert all(at == s for s, at, *_ in seen)  # the stress ran at that step (tracking on)
        with pytest.raises(ValueError, match="every must be >= 1"):
            sim.run(steps=1, callback=look, every=0)
        with pytest.raises(TypeError, match="callback must be callable"):
            sim.run(steps=1, callback=3)


def test_a_callback_cannot_drive_and_its_exception_stops_the_run(tmp_path):
    def drive(sim):
        sim.run(steps=1)

    def fail(sim):
        if sim.step == 300:
            raise KeyError("stop here")

    with av.Simulation(short_scene(), output=tmp_path / "cbx.h5") as sim:
        with pytest.raises(RuntimeError, match=r"run\(\) cannot be called from a run\(\) callback"):
            sim.run(steps=10, callback=drive, every=10)
        assert sim.step == 10  # stopped at the callback's step, with a checkpoint
        with pytest.raises(KeyError, match="stop here"):
            sim.run(steps=1000, callback=fail, every=100)
        assert sim.step == 300
        assert sim.run(steps=10)["step"] == 310  # the simulation goes on


def test_a_non_finite_write_in_a_callback_is_refused(tmp_path):
    def poison(sim):
        sim.particles.vy[7] = math.inf

    with av.Simulation(short_scene(), output=tmp_path / "cbn.h5") as sim:
        with pytest.raises(ValueError, match=r"non-finite state at step 50: vy = inf for the "
                           r"particle of tag \d+"):
            sim.run(steps=100, callback=poison, every=50)
        assert sim.step == 50


def test_the_progress_line_gives_the_returned_speed(tmp_path, capsys):
    with av.Simulation(short_scene(), output=tmp_path / "pr.h5") as sim:
        summary = sim.run(steps=600, progress=True)
    last = capsys.readouterr().err.rstrip("\n").split("\r")[-1]
    steps_s, particle_steps_s = re.search(r"([\d.e+]+) steps/s  ([\d.e+]+) particle-steps/s",
                                          last).groups()
    assert f"{summary['particle_steps_per_second']:.3g}" == particle_steps_s
    assert f"{summary['steps'] / summary['seconds']:.3g}" == steps_s
    assert "step 600/600" in last


def test_place_by_tag_refreshes_forces_observables_and_views(tmp_path):
    # The three disks of tests/systems/test_stress.cpp (A(0,0), B(0.9,0), C(0,0.95), radius
    # 0.5, k_n = 1, no damping): placed by tag, the stress is there at once.
    sim = av.Simulation(few_disks(3, 10.0, **{"contact.k_n": 1.0, "contact.eta_n": 0.0}),
                        output=str(tmp_path / "place.h5"))
    old = sim.particles
    sim.place(x=[0.0, 0.9, 0.0], y=[0.0, 0.0, 0.95], vx=0.0, vy=0.0, omega=0.0)
    assert not old.valid
    o = sim.observables
    scale = 100.0 / sim.box.length**2
    assert (o.contacts, o.sliding) == (2, 0)
    assert o.sxx == pytest.approx(-9e-4 * scale, rel=1e-12)
    assert o.syy == pytest.approx(-4.75e-4 * scale, rel=1e-12)
    p = sim.particles
    order = np.argsort(p.tag)
    assert np.array_equal(p.x[order], [0.0, 0.9, 0.0])
    # The forces of the placed state: overlap 0.1 along x at k_n = 1, to rounding.
    assert p.fx[order] == pytest.approx([-0.1, 0.1, 0.0], rel=1e-12, abs=1e-15)
    # One tag alone: C moved away, one contact left.
    sim.place([2], x=3.0, y=3.0)
    assert sim.observables.contacts == 1
    with pytest.raises(ValueError, match="no particle of tag 3"):
        sim.place([3], x=0.0)
    with pytest.raises(ValueError, match="a tag is given twice"):
        sim.place([1, 1], x=[0.0, 1.0])
    with pytest.raises(ValueError, match="x has 2 values for 3 particles"):
        sim.place(x=[0.0, 1.0])
    with pytest.raises(ValueError, match=r"y = nan for the particle of tag 0 is not finite"):
        sim.place([0], y=float("nan"))
    sim.close()


def test_a_system_alone_on_stale_pairs_says_so(tmp_path):
    sim = av.Simulation(few_disks(3, 10.0, **{"contact.k_n": 1.0, "contact.eta_n": 0.0}),
                        output=str(tmp_path / "stale.h5"))
    p = sim.particles
    order = np.argsort(p.tag)
    p.x[order] = [0.0, 0.9, 0.0]
    p.y[order] = [0.0, 0.0, 0.95]
    # The pair list is the packing's: stress alone would count the packing's contacts.
    with pytest.raises(RuntimeError, match="stress reads the contacts, but the pair list is "
                       r"stale.*refresh\(\) first"):
        sim.system("stress")()
    sim.refresh()
    assert sim.observables.contacts == 2
    sim.system("stress")()  # fresh pairs: it runs
    assert sim.observables.contacts == 2
    sim.close()
