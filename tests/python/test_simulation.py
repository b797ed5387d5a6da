"""Simulation: the same run file as `avalanche run`, views without copies, Ctrl-C."""
import os
import signal
import threading

import h5py
import numpy as np
import pytest

import avalanche as av
from conftest import QUICK, SHORT, assert_identical


def short_scene(**more):
    return av.Scene.load(QUICK, set={**SHORT, **more})


def test_run_in_pieces_writes_the_cli_run_file_bit_for_bit(cli_run, tmp_path):
    out, copy = str(tmp_path / "py.h5"), str(tmp_path / "copy.h5")
    with av.Simulation(short_scene(), threads=2, output=out) as sim:
        assert sim.packing["steps"] == 10000
        first = sim.run(steps=1234)
        assert (first["steps"], first["step"], first["finished"]) == (1234, 1234, False)
        sim.run(strain=0.15)
        # The step shear.strain_end = 0.15 runs to, and the clock's product there (not a sum).
        assert sim.step == 1500 and sim.strain == 1500 * 1e-4
        assert sim.save(copy) == copy  # a checkpoint, and a copy of the file with it
        last = sim.run(progress=True)
        assert last["finished"] and sim.step == sim.end_step == 3000
        with pytest.raises(RuntimeError, match="complete"):
            sim.run(steps=1)
    assert_identical(cli_run, out)

    # The copy restarts from its checkpoint (step 1500) to the same file.
    with av.Simulation.restart(copy, threads=1) as sim:
        assert sim.step == 1500
        sim.run()
    assert_identical(cli_run, copy)


def test_views_do_not_copy_and_write_only_where_allowed(tmp_path):
    with av.Simulation(short_scene(), output=str(tmp_path / "v.h5")) as sim:
        sim.run(steps=50)
        p, c = sim.particles, sim.contacts
        for view, names in ((p, p.columns), (c, c.columns)):
            for name in names:
                a = getattr(view, name)
                assert a.ctypes.data == view.address(name), name  # the engine's own memory
                assert a.base is not None and not a.flags.owndata
        assert len(p) == 512 and len(c) == len(c.i) > 0
        assert p.x.dtype == np.float64 and p.tag.dtype == np.uint32
        assert c.sliding.dtype == np.uint8
        assert sorted(p.tag) == list(range(512))

        # Writable: positions and velocities (the engine integrates from them).
        for name in ("x", "y", "vx", "vy", "omega"):
            assert getattr(p, name).flags.writeable
        for name in ("fx", "radius", "inv_mass", "species", "tag"):
            with pytest.raises(ValueError, match="read-only"):
                getattr(p, name)[0] = 0
        with pytest.raises(ValueError, match="read-only"):
            c.fn[0] = 0

        # A write is seen by the engine: no velocity, no kinetic energy.
        p.vx[:] = 0.0
        p.vy[:] = 0.0
        p.omega[:] = 0.0
        sim.system("stress")()
        assert sim.observables.kinetic_energy == 0.0
        assert p.valid

        # Views go stale at the next run (a rebuild re-sorts the particles).
        sim.run(steps=1)
        assert not p.valid
        with pytest.raises(RuntimeError, match="stale"):
            p.x
        assert sim.particles.valid


def test_observables_and_avalanches_match_the_run_file(cli_run, tmp_path):
    out = str(tmp_path / "o.h5")
    with av.Simulation(short_scene(), output=out) as sim:
        sim.run(strain=0.25)
        o = sim.observables
        assert o.at_step == sim.step
        assert o.sigma == pytest.approx(o.sigma_n + o.sigma_t, rel=1e-12)
        events = sim.avalanches("total")
        assert events["present"] and len(events["size"]) > 10
        assert np.all(events["start_strain"] > 0.1)  # steady state only
        ref = av.RunFile(cli_run).avalanches("total")
        n = len(events["size"])
        # The same events as the reference run up to here (the rest complete later).
        assert np.array_equal(events["size"], ref["size"][:n])
        assert set(sim.avalanches("tangential")) == set(events)
        with pytest.raises(ValueError, match="total, normal or tangential"):
            sim.avalanches("shear")
        assert sim.step == 2500
        sim.run(steps=10)  # to step 2510, a /series sample (every 10 steps)
        series = av.RunFile(out).series
        assert series["strain"][-1] == sim.strain  # the file is flushed up to this step
        assert series["sigma"][-1] == sim.observables.sigma


def test_ctrl_c_stops_cleanly_with_a_checkpoint(tmp_path):
    out = str(tmp_path / "int.h5")
    sim = av.Simulation(av.Scene.load(QUICK), output=out)  # 150000 steps: seconds
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        sim.run()
    timer.join()
    stopped = sim.step
    assert 0 < stopped < sim.end_step
    with h5py.File(out, "r") as f:
        assert f["checkpoint"].attrs["box.step"] == stopped
        assert f.attrs["complete"] == 0
    assert sim.run(steps=10)["step"] == stopped + 10  # it goes on
    sim.close()  # checkpoints the unfinished run
    with h5py.File(out, "r") as f:
        assert f["checkpoint"].attrs["box.step"] == stopped + 10
    with av.Simulation.restart(out) as again:
        assert again.step == stopped + 10
