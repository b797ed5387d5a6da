"""Fixtures of the Python module's tests (run by ctest: tests/CMakeLists.txt sets the paths)."""
import math
import os
import subprocess

import h5py
import numpy as np
import pytest

import avalanche as av

SOURCE_DIR = os.environ.get("AVALANCHE_SOURCE_DIR",
                            os.path.join(os.path.dirname(__file__), "..", ".."))
QUICK = os.path.join(SOURCE_DIR, "scenes", "quick.toml")

# The quick scene, shortened to a few seconds: 3000 steps at strain step 1e-4 hold rebuilds,
# about a hundred avalanches in the steady state, spectrum segments, snapshots and checkpoints.
SHORT = {
    "shear.strain_step": 1e-4,
    "shear.strain_end": 0.3,
    "shear.steady_from": 0.1,
    "output.snapshot_every": 0.1,
    "output.checkpoint_every": 1000,
    "analysis.spectrum_segment": 256,
}


def few_disks(n, box, **more):
    """n equal disks (diameter 1) in a box of side about `box`, no shear, no output but the
    final snapshot: a scene to place disks by hand in."""
    phi = n * math.pi * 2 / (8 * box * box)  # L^2 = N pi (d_s^2 + d_l^2) / (8 phi)
    values = {
        "particles": {"n": n, "phi": phi, "diameter_ratio": 1.0},
        "contact": {"mu": 0.0},
        "packing": {"phi_start": phi / 3, "grow_steps": 10, "relax_steps": 0},
        "shear": {"strain_step": 0.0, "steps": 1},
        "output": {"series_every": 0},
    }
    for k, v in more.items():
        values[k.split(".")[0]][k.split(".")[1]] = v
    return av.Scene(values)


def cli_sets(values):
    """The --set arguments of `avalanche run` for a dict of scene values."""
    args = []
    for k, v in values.items():
        args += ["--set", f"{k}={v!r}" if isinstance(v, float) else f"{k}={v}"]
    return args


@pytest.fixture(scope="session")
def avalanche_bin():
    path = os.environ.get("AVALANCHE_BIN")
    if not path or not os.path.exists(path):
        pytest.skip("AVALANCHE_BIN (the built avalanche program) is not set")
    return path


@pytest.fixture(scope="session")
def cli_run(avalanche_bin, tmp_path_factory):
    """The short quick scene run by `avalanche run` (the reference file)."""
    out = str(tmp_path_factory.mktemp("cli") / "cli.h5")
    subprocess.run([avalanche_bin, "run", QUICK, "-o", out, "--threads", "2", "--quiet",
                    *cli_sets(SHORT)], check=True)
    return out


def contents(path, skip=("output.path", "scene_toml", "run.restarts")):
    """Every object of a run file: dataset bytes and attribute values, keyed by path."""
    out = {}

    def attrs(obj, name):
        for k, v in obj.attrs.items():
            if k not in skip:
                out[f"{name}@{k}"] = v if isinstance(v, (str, bytes)) else np.asarray(v).tobytes()

    with h5py.File(path, "r") as f:
        attrs(f, "")

        def visit(name, obj):
            attrs(obj, name)
            out[name] = obj[()].tobytes() if isinstance(obj, h5py.Dataset) else b"group"

        f.visititems(visit)
    return out


def assert_identical(a, b):
    ca, cb = contents(a), contents(b)
    assert sorted(set(ca) - set(cb)) == []
    assert sorted(set(cb) - set(ca)) == []
    assert [k for k in ca if ca[k] != cb[k]] == []
    assert len(ca) > 100  # the walk saw series, events, snapshots and the checkpoint
