"""Bad input raises Python exceptions carrying the engine's one-line messages."""
import os

import pytest

import avalanche as av
from conftest import QUICK, SHORT


def test_simulation_refuses_bad_output_and_arguments(tmp_path):
    existing = tmp_path / "exists.h5"
    existing.write_bytes(b"")
    scene = av.Scene.load(QUICK, set=SHORT)
    with pytest.raises(RuntimeError, match="output file exists"):
        av.Simulation(scene, output=str(existing))
    with pytest.raises(RuntimeError, match="does not exist"):
        av.Simulation(scene, output=str(tmp_path / "no" / "dir.h5"))
    out = str(tmp_path / "a.h5")
    with av.Simulation(scene, output=out) as sim:
        # A second Simulation on the same open file, or a restart of it, would corrupt it.
        with pytest.raises(RuntimeError, match="open in a live Simulation"):
            av.Simulation(scene, output=out, overwrite=True)
        with pytest.raises(RuntimeError, match="open in a live Simulation"):
            av.Simulation.restart(out)
        with pytest.raises(ValueError, match="not both"):
            sim.run(steps=1, strain=0.1)
        with pytest.raises(ValueError, match="steps must be >= 0"):
            sim.run(steps=-1)
        with pytest.raises(TypeError):
            sim.run(steps=1.5)
        with pytest.raises(ValueError, match="no system 'strss'.*stress"):
            sim.system("strss")
        with pytest.raises(ValueError, match="threads"):
            av.Simulation(scene, output=str(tmp_path / "t.h5"), threads=-2)
    with pytest.raises(RuntimeError, match="closed"):
        sim.run()
    assert sim.closed


def test_restart_refuses_what_the_cli_refuses(tmp_path):
    out = str(tmp_path / "r.h5")
    with av.Simulation(av.Scene.load(QUICK, set=SHORT), output=out) as sim:
        sim.run(steps=100)
    with pytest.raises(av.SceneError, match="cannot change when restarting") as err:
        av.Simulation.restart(out, set={"contact.mu": 0.2})
    assert err.value.key == "contact.mu"
    with pytest.raises(av.SceneError, match="checkpoint is at step 100"):
        av.Simulation.restart(out, set={"shear.steps": 50})
    with pytest.raises(RuntimeError, match="no such run file"):
        av.Simulation.restart(str(tmp_path / "missing.h5"))


def test_blow_up_raises_with_the_last_good_state(tmp_path):
    # dt just below the validated stability limit with a stiff contact: unstable in practice
    # is hard to reach from a valid scene, so break the state by hand instead.
    out = str(tmp_path / "b.h5")
    with av.Simulation(av.Scene.load(QUICK, set=SHORT), output=out) as sim:
        sim.run(steps=600)  # a health check (every 500 steps) has passed
        sim.particles.vx[0] = float("nan")
        with pytest.raises(av.BlowUp, match="numerical blow-up at step") as err:
            sim.run()
        assert isinstance(err.value, RuntimeError) and err.value.step == 1000
        assert "last good state (step 500)" in str(err.value)
        with pytest.raises(RuntimeError, match="stopped for good"):
            sim.run()
    run = av.RunFile(out)
    assert not run.complete and "failure" in run.attrs


def test_unreadable_run_files(tmp_path):
    bad = tmp_path / "bad.h5"
    bad.write_text("not hdf5")
    with pytest.raises(RuntimeError, match="bad.h5"):
        av.RunFile(str(bad))
    with pytest.raises(RuntimeError):
        av.RunFile(str(tmp_path / "missing.h5"))
    with pytest.raises(RuntimeError):
        av.analyze([str(bad)])


def test_a_running_simulation_is_busy_for_other_threads(tmp_path):
    import threading
    with av.Simulation(av.Scene.load(QUICK, set=SHORT), output=tmp_path / "busy.h5") as sim:
        p = sim.particles
        worker = threading.Thread(target=sim.run, kwargs={"steps": 1000})
        worker.start()
        errors = set()
        while worker.is_alive():  # the engine runs without the GIL; this thread asks meanwhile
            for ask in (lambda: sim.step, lambda: p.x):
                try:
                    ask()
                except RuntimeError as e:
                    errors.add(str(e).split(":")[0])
        worker.join()
        assert "the simulation is busy (a run, system or save in another thread)" in errors
        assert errors <= {"the simulation is busy (a run, system or save in another thread)",
                          "stale views"}
        assert sim.step == 1000
