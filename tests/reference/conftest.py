"""Fixtures of the reference tests: the built program, and a short run of it (tests/CMakeLists.txt
sets AVALANCHE_BIN and AVALANCHE_SOURCE_DIR; run by hand, the release build's paths are used).
A missing program is a failure, never a skip: these tests must not vanish."""
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("AVALANCHE_SOURCE_DIR",
                            os.path.join(os.path.dirname(__file__), "..", ".."))
QUICK = os.path.join(SOURCE_DIR, "scenes", "quick.toml")


def program():
    """The avalanche program: AVALANCHE_BIN, or the release build's."""
    path = os.environ.get("AVALANCHE_BIN",
                          os.path.join(SOURCE_DIR, "build", "release", "app", "avalanche"))
    assert os.path.exists(path), f"{path}: the avalanche program is not built (AVALANCHE_BIN)"
    return path


@pytest.fixture(scope="session")
def avalanche_bin():
    return program()


def cli_sets(values):
    """The --set arguments of `avalanche run` for a dict of scene values."""
    args = []
    for k, v in values.items():
        args += ["--set", f"{k}={v!r}" if isinstance(v, float) else f"{k}={v}"]
    return args


# The quick scene cut to a few seconds, every step in /series, at the paper's dt = 0.1 (so a
# lost 1/dt is a factor of 10): 8000 steps at strain step 1e-4 hold a few hundred events in each
# catalogue and a few dozen spectrum segments.
RECOMPUTE = {
    "particles.n": 128,
    "packing.grow_steps": 3000,
    "packing.relax_steps": 3000,
    "shear.dt": 0.1,
    "shear.strain_step": 1e-4,
    "shear.strain_end": 0.8,
    "shear.steady_from": 0.2,
    "output.series_every": 1,
    "output.snapshot_every": 0.0,
    "analysis.spectrum_segment": 512,
}


@pytest.fixture(scope="session")
def every_step_run(avalanche_bin, tmp_path_factory):
    """A CLI run that wrote sigma, sigma_n and sigma_t after every step."""
    out = str(tmp_path_factory.mktemp("recompute") / "run.h5")
    subprocess.run([avalanche_bin, "run", QUICK, "-o", out, "--threads", "2",
                    *cli_sets(RECOMPUTE)], check=True)
    return out
