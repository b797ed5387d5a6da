"""Arrays handed to Python never point at memory the engine has freed (issue 18, item 1).

A plain numpy read of freed memory is invisible to ASan (numpy is not instrumented), so the
check runs in a subprocess where freed memory is filled with a known byte: glibc's
MALLOC_PERTURB_ (and, under the sanitizer build, ASan's own free fill, which replaces glibc's
allocator). An array that still pointed into a freed column would show the fill pattern, or
values other than those it had when it went stale.
"""
import os
import subprocess
import sys

import numpy as np
import pytest

import avalanche as av
from conftest import QUICK, SHORT

FILL = 0xA5  # the byte freed memory is filled with

# Takes every column's array, runs 2000 steps (several neighbor rebuilds: the pair list is
# reallocated and the particles re-sorted), then reads the arrays taken before.
CHILD = r"""
import sys
import numpy as np
import avalanche as av
scene = av.Scene.load(sys.argv[1], set={"shear.strain_step": 1e-4, "shear.strain_end": 0.3})
with av.Simulation(scene, output=sys.argv[2], threads=1) as sim:
    sim.run(steps=10)
    p, c = sim.particles, sim.contacts
    arrays = {"p." + n: getattr(p, n) for n in p.columns}
    arrays.update({"c." + n: getattr(c, n) for n in c.columns})
    before = {n: a.copy() for n, a in arrays.items()}
    rebuilds = sim.run(steps=2000)["rebuilds"]
    assert rebuilds >= 3, rebuilds
    filled, changed = [], []
    for n, a in arrays.items():
        raw = a.view(np.uint8)
        words = raw[: len(raw) // 8 * 8].reshape(-1, 8)
        if np.all(words == %d, axis=1).any():
            filled.append(n)
        if not np.array_equal(a, before[n]):
            changed.append(n)
    print("rebuilds", rebuilds, "filled", filled, "changed", changed)
    assert not filled and not changed
    assert not any(a.flags.writeable for a in arrays.values())
""" % FILL


def test_stale_arrays_never_show_freed_memory(tmp_path):
    env = {**os.environ, "MALLOC_PERTURB_": str(FILL),
           "PYTHONPATH": os.path.dirname(av.__file__)}
    if os.environ.get("AVALANCHE_SANITIZED") == "1":
        # ASan's allocator: fill what is freed (and keep it in quarantine, its default).
        env["ASAN_OPTIONS"] = (env.get("ASAN_OPTIONS", "") +
                               f":max_free_fill_size=1073741824:free_fill_byte={FILL}")
    done = subprocess.run([sys.executable, "-c", CHILD, QUICK, str(tmp_path / "m.h5")],
                          env=env, capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stdout + done.stderr


def test_a_stale_array_keeps_its_values_and_refuses_writes(tmp_path):
    with av.Simulation(av.Scene.load(QUICK, set=SHORT), output=tmp_path / "s.h5") as sim:
        sim.run(steps=10)
        p = sim.particles
        x, tag = p.x, p.tag
        assert x.flags.writeable and x.ctypes.data == p.address("x")  # live: the engine's own
        by_tag = dict(zip(tag.tolist(), x.tolist()))
        sim.run(steps=1000)
        assert not p.valid and not x.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            x[0] = 1.0
        # It holds the values of step 10, in the order of step 10, in memory of its own.
        assert dict(zip(tag.tolist(), x.tolist())) == by_tag
        assert x.ctypes.data != sim.particles.address("x")
        # The engine went on with a copy: the fresh views show the sheared state.
        assert not np.array_equal(np.sort(sim.particles.x), np.sort(x))
        # The arrays outlive the simulation object.
        del sim, p
    assert len(x) == 512 and np.isfinite(x).all()


def test_arrays_taken_in_one_epoch_share_their_lease(tmp_path):
    # Two arrays of one column point at one buffer; both survive the run with the same values.
    with av.Simulation(av.Scene.load(QUICK, set=SHORT), output=tmp_path / "l.h5") as sim:
        a, b = sim.contacts.fn, sim.contacts.fn
        assert a.ctypes.data == b.ctypes.data
        sim.run(steps=1000)
        assert a.ctypes.data == b.ctypes.data and np.array_equal(a, b)
