"""Bad input raises Python exceptions carrying the engine's one-line messages."""
import os

import pytest

import avalanche as av
from conftest import QUICK, SHORT


def test_simulation_refuses_bad_output_and_arguments(tmp_path):
    existing = tmp_path / "exists.h5"
    existing.write_bytes(b"")
    scene = av.Scene.load(QUICK, set=SHORT)
    # Python's exceptions for paths, messages in Python's words (overwrite=True).
    with pytest.raises(FileExistsError, match=r"output file exists \(pass overwrite=True") as err:
        av.Simulation(scene, output=str(existing))
    assert err.value.filename == str(existing)
    with pytest.raises(FileNotFoundError, match="output directory .* does not exist"):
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
        sim.run(steps=20)
        with pytest.raises(ValueError, match=r"run\(strain=0.001\): the simulation is at strain "
                           r"0.002\d* already \(step 20\)"):
            sim.run(strain=0.001)  # the strain to reach, not how far to go
        assert sim.run(strain=sim.strain)["steps"] == 0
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
    with pytest.raises(FileNotFoundError, match="no such run file"):
        av.Simulation.restart(str(tmp_path / "missing.h5"))


def test_blow_up_raises_with_the_last_good_state(tmp_path):
    # dt just below the validated stability limit with a stiff contact: unstable in practice
    # is hard to reach from a valid scene, so break the state by hand instead: a disk thrown
    # at 5 d0/t0 (finite, so the run starts) tears its contacts apart at once.
    out = str(tmp_path / "b.h5")
    with av.Simulation(av.Scene.load(QUICK, set=SHORT), output=out) as sim:
        sim.run(steps=600)  # a health check (every 500 steps) has passed
        sim.particles.vx[0] = 5.0
        with pytest.raises(av.BlowUp, match="numerical blow-up at step") as err:
            sim.run()
        assert isinstance(err.value, RuntimeError) and err.value.step >= 600
        assert "last good state (step 500)" in str(err.value)
        with pytest.raises(RuntimeError, match="stopped for good"):
            sim.run()
    run = av.RunFile(out)
    assert not run.complete and "failure" in run.attrs


def test_non_finite_input_is_refused_before_the_run_naming_column_and_tag(tmp_path):
    out = str(tmp_path / "nan.h5")
    with av.Simulation(av.Scene.load(QUICK, set=SHORT), output=out) as sim:
        sim.run(steps=100)
        for column in ("x", "y", "vx", "vy", "omega"):
            p = sim.particles
            was = getattr(p, column)[3]
            getattr(p, column)[3] = float("nan")
            tag = p.tag[3]
            # Whatever the health check's cadence (every 500 steps): a 50-step run is refused.
            with pytest.raises(ValueError, match=rf"non-finite state at step 100: {column} = nan "
                               rf"for the particle of tag {tag} \(index 3\)"):
                sim.run(steps=50)
            assert p.valid  # nothing ran: the views are the same, the value can be repaired
            getattr(p, column)[3] = was
        assert sim.run(steps=50)["step"] == 150
    assert "failure" not in av.RunFile(out).attrs


def test_non_finite_observables_end_the_run_as_a_blow_up(tmp_path):
    # A finite state whose kinetic energy overflows: a spin of 1e200 (the Coulomb cap keeps
    # the forces finite, the health check sees no jump); the run must not end quietly.
    out = str(tmp_path / "inf.h5")
    with av.Simulation(av.Scene.load(QUICK, set=SHORT), output=out) as sim:
        sim.run(steps=600)
        p = sim.particles
        p.omega[0] = 1e200
        with pytest.raises(av.BlowUp, match=rf"non-finite observable kinetic_energy = inf; the "
                           rf"particle of tag {p.tag[0]} \(index \d+\) carries the most kinetic "
                           rf"energy \(vx = .*, omega = 1e\+200\)") as err:
            sim.run(steps=50)
        assert err.value.step == 650 and "last good state (step 500)" in str(err.value)
    assert not av.RunFile(out).complete


def test_a_storage_failure_in_save_says_where_the_last_good_checkpoint_is(tmp_path):
    # The kernel's file-size limit (ulimit -f) makes the explicit checkpoint fail: the message
    # is run()'s (app/run_failure.cpp), spelled for Python, and the checkpoint at step 500
    # (output.checkpoint_every) restarts.
    import resource
    import signal
    out = str(tmp_path / "io.h5")
    sim = av.Simulation(av.Scene.load(QUICK, set={**SHORT, "output.checkpoint_every": 500}),
                        output=out)
    sim.run(steps=700)
    sim.flush()
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    old = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (os.path.getsize(out), hard))
    try:
        with pytest.raises(OSError, match="File too large") as err:
            sim.save()
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
        signal.signal(signal.SIGXFSZ, old)
    message = str(err.value)
    assert "the run stopped at step 700" in message
    assert "a verified checkpoint at step 500" in message
    assert f"continue with: avalanche.Simulation.restart('{out}')" in message
    assert "--restart" not in message
    with pytest.raises(RuntimeError, match="stopped for good"):
        sim.run(steps=1)
    sim.close()
    with av.Simulation.restart(out) as again:
        assert again.step == 500


def test_unreadable_run_files(tmp_path):
    bad = tmp_path / "bad.h5"
    bad.write_text("not hdf5")
    with pytest.raises(RuntimeError, match="bad.h5"):
        av.RunFile(str(bad))
    with pytest.raises(FileNotFoundError, match="no such run file"):
        av.RunFile(str(tmp_path / "missing.h5"))
    with pytest.raises(FileNotFoundError, match="no such run file"):
        av.analyze([str(tmp_path / "missing.h5")])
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
