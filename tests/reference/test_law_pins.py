"""Every contact-law option's run file on the quick scene, pinned bit for bit.

Each case runs `avalanche run scenes/quick.toml` to strain 0.02 (2000 steps after the packing)
with one option changed, and digests every dataset of the run file (names, shapes, dtypes and
bytes, in name order; attributes are left out: they hold the output path and the version). The
digests in tests/data/law-pins.json were written by main before the contact model became a
registry of named parts (issue 19), the Hertz cases when those parts were added; a refactor of
the contact code must leave every one of them unchanged. Re-pinned twice since, each time with
every other dataset compared equal, byte for byte, against the build before (issue 22): when
the fused pass stopped storing nx, ny and dist (the seven cases that run it changed only in
checkpoint/contacts/{nx, ny, dist}, now empty), and when the pair images became bytes (every
case changed only in checkpoint/contacts/shift_x, whose zeros were -0.0 and are now +0.0), and
when the reduction blocks went from 2048 to 512 elements (every case, full and short, changed
only in series/{sigma, sigma_n, sigma_t, pressure}, by at most 1.9e-15 of each series' largest
value: the slot sums' tree, not a trajectory). A change of a trajectory on purpose re-pins them,
in its own commit, with

    /usr/bin/python3 tests/reference/test_law_pins.py --update

The engine gives the same bits on every instruction set and thread count, so the digests hold on
any machine that runs the kernels (the kernels' own tests check that).

Each case is pinned twice: the full run above and a short one (SHORT and SHORT_STRAIN: 3000
packing steps instead of 10000, strain 0.01 instead of 0.02), digested the same way. The release
suite checks both. The sanitizer suite (the asan preset, AVALANCHE_SANITIZED=1) checks the short
one only: it runs every option's code through the same packing, shear, neighbor rebuilds and
run-file writers in a third of the steps, still bit for bit against the same digests.
"""
import hashlib
import json
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
from conftest import program  # noqa: E402  (the one place that finds the program)

SOURCE_DIR = os.environ.get("AVALANCHE_SOURCE_DIR",
                            os.path.join(os.path.dirname(__file__), "..", ".."))
PINS = os.path.join(SOURCE_DIR, "tests", "data", "law-pins.json")
QUICK = os.path.join(SOURCE_DIR, "scenes", "quick.toml")
STRAIN = "0.02"
SHORT, SHORT_STRAIN = ["packing.grow_steps=2000", "packing.relax_steps=1000"], "0.01"
SANITIZED = os.environ.get("AVALANCHE_SANITIZED") == "1"

# One case per option value that is not the default, plus the default and mu = 0.
CASES = {
    "standard": [],
    "frictionless": ["contact.mu=0"],
    "clamp_attractive": ["contact.clamp_attractive=true"],
    "mass_area": ["particles.mass=area"],
    "tangential_velocity_peculiar": ["contact.tangential_velocity=peculiar"],
    "slip_test_elastic": ["contact.slip_test=elastic"],
    "cap_elastic": ["contact.cap=elastic"],
    "slide_direction_velocity": ["contact.slide_direction=velocity"],
    "slide_history_freeze": ["contact.slide_history=freeze"],
    "slide_history_grow": ["contact.slide_history=grow"],
    "slide_dashpot_false": ["contact.slide_dashpot=false"],
    "stiff_undamped_tangential": ["contact.kt_over_kn=0.5", "contact.etat_over_etan=0"],
    # The Hertz parts (pinned when they were added, 5442288's successor): k_n and eta_n set
    # so that the stiffness at the quick scene's overlaps is near the linear law's.
    "hertz": ["contact.normal_law=hertz", "contact.k_n=0.5", "contact.eta_n=0.5"],
    "hertz_mindlin": ["contact.normal_law=hertz", "contact.tangential_stiffness=mindlin",
                      "contact.k_n=0.5", "contact.eta_n=0.5"],
    "hertz_dynamic_friction": ["contact.normal_law=hertz", "contact.k_n=0.5",
                               "contact.eta_n=0.5", "contact.slide_direction=velocity"],
}


def digest(path):
    """sha256 over every dataset: its name, shape, dtype and bytes, in name order."""
    h = hashlib.sha256()
    with h5py.File(path, "r") as f:
        names = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        for n in sorted(names):
            a = np.ascontiguousarray(f[n][()])
            h.update(f"{n} {a.shape} {a.dtype.str}\n".encode())
            h.update(a.tobytes())
    return h.hexdigest()


def run_case(sets, folder, strain=STRAIN):
    out = os.path.join(folder, "run.h5")
    args = [program(), "run", QUICK, "-o", out, "--quiet", "--overwrite", "--threads", "1",
            "--set", f"shear.strain_end={strain}"]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True)
    return digest(out)


def load_pins():
    with open(PINS) as f:
        pins = json.load(f)
    assert set(pins["cases"]) == set(CASES), "tests/data/law-pins.json and CASES list other cases"
    assert pins["short"]["set"] == SHORT and pins["short"]["strain_end"] == SHORT_STRAIN
    assert set(pins["short"]["cases"]) == set(CASES)
    return pins


@pytest.mark.skipif(SANITIZED, reason="sanitizer build: the short run of the same case "
                    "(test_the_short_run_file_is_pinned) runs its code under the sanitizers")
@pytest.mark.parametrize("case", sorted(CASES))
def test_the_run_file_is_pinned(case, tmp_path):
    pins = load_pins()
    assert pins["cases"][case]["set"] == CASES[case]
    assert run_case(CASES[case], str(tmp_path)) == pins["cases"][case]["sha256"], (
        f"{case}: the run file's datasets changed; if on purpose, re-pin (see this file's doc)")


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_short_run_file_is_pinned(case, tmp_path):
    pins = load_pins()
    got = run_case(CASES[case] + SHORT, str(tmp_path), SHORT_STRAIN)
    assert got == pins["short"]["cases"][case], (
        f"{case}: the short run file's datasets changed; if on purpose, re-pin (this file's doc)")


def update():
    cases, short = {}, {}
    with tempfile.TemporaryDirectory() as d:
        for name in sorted(CASES):
            cases[name] = {"set": CASES[name], "sha256": run_case(CASES[name], d)}
            short[name] = run_case(CASES[name] + SHORT, d, SHORT_STRAIN)
            print(name, cases[name]["sha256"], short[name])
    commit = subprocess.run(["git", "-C", SOURCE_DIR, "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    with open(PINS, "w") as f:
        short = {"set": SHORT, "strain_end": SHORT_STRAIN, "cases": short}
        json.dump({"scene": "scenes/quick.toml", "strain_end": STRAIN, "written_at": commit,
                   "cases": cases, "short": short}, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    if sys.argv[1:] != ["--update"]:
        sys.exit("usage: test_law_pins.py --update  (rewrites tests/data/law-pins.json)")
    update()
