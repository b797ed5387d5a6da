"""RunFile and analyze(): the analysis side's reader and statistics, as the CLI's."""
import json
import subprocess

import h5py
import numpy as np
import pytest

import avalanche as av
from conftest import QUICK, SHORT


def test_run_file_holds_what_h5py_reads(cli_run):
    run = av.RunFile(cli_run)
    assert run.complete and run.n == 512 and run.mu == 0.1
    assert run.attrs["contact.mu"] == 0.1 and run.attrs["format"] == "avalanche-run"
    assert run.scene == av.Scene.load(QUICK, set={**SHORT, "output.path": cli_run})
    with h5py.File(cli_run, "r") as f:
        # Every column the file has, with the file's types (steps and counts are integers).
        assert set(run.series) == set(f["series"]) >= {"step", "kinetic_energy", "strain"}
        for name, values in run.series.items():
            assert np.array_equal(values, f["series/" + name][()]), name
            assert values.dtype == f["series/" + name].dtype, name
        assert run.series["step"].dtype == np.int64 and run.series["step"][-1] == 3000
        for part in ("total", "normal", "tangential"):
            events = run.avalanches(part)
            assert events["present"] and events["steady_from"] == 0.1
            for name in ("start_strain", "size", "duration", "max_drop_rate", "interval"):
                assert np.array_equal(events[name], f[f"avalanches/{part}/{name}"][()],
                                      equal_nan=True)
        assert run.snapshots == sorted(f["snapshots"], key=int)
        last = run.snapshot(-1)
        g = f["snapshots/" + run.snapshots[-1]]
        assert last["step"] == 3000 and isinstance(last["step"], int)
        assert last["name"] == run.snapshots[-1]
        for name in ("x", "y", "vx", "vy", "omega", "radius", "species"):
            assert np.array_equal(last[name], g[name][()]), name
        for name in ("i", "j", "fn", "ft", "sliding"):
            assert np.array_equal(last["contacts"][name], g["contacts/" + name][()]), name
        assert run.snapshot(0)["step"] == run.snapshot("0")["step"] == 1000  # strain 0.1
        assert np.array_equal(run.spectrum["power"], f["spectrum/power"][()])
    with pytest.raises(IndexError, match="no snapshot 99"):
        run.snapshot(99)


def test_analyze_gives_the_cli_statistics(avalanche_bin, cli_run, tmp_path):
    stats, summary = str(tmp_path / "cli_stats.h5"), str(tmp_path / "cli.json")
    subprocess.run([avalanche_bin, "analyze", cli_run, "-o", stats, "--json", summary, "-q",
                    "--bootstrap", "200"], check=True)
    with open(summary) as f:
        expected = json.load(f)
    got = av.analyze([cli_run], bootstrap=200, stats=str(tmp_path / "py_stats.h5"))
    # The JSON carries the PDFs as lists; the module gives them as numpy, with edges and total.
    pdfs = [g.pop("pdfs") for g in got["groups"]]
    listed = [g.pop("pdfs") for g in expected["groups"]]
    assert got == expected
    for name in ("centers", "density", "counts"):
        assert np.array_equal(pdfs[0]["S"][name], np.array(listed[0]["S"][name])), name
    group = expected["groups"][0]
    assert group["events"]["total"] > 50 and group["fits"]["S"]["exponent_mle"] is not None
    with h5py.File(stats, "r") as f:
        h = f["groups/" + group["id"] + "/pdf/S"]
        for name in ("edges", "centers", "density", "counts"):
            assert np.array_equal(pdfs[0]["S"][name], h[name][()]), name
        assert pdfs[0]["S"]["total"] == group["events"]["total"]
    # Options change what they should (and the same as on the command line).
    narrow = av.analyze(cli_run, s_window=(1e-3, 1.0), bootstrap=200)
    assert narrow["groups"][0]["fits"]["S"]["window"] == [1e-3, 1.0]
    with pytest.raises(ValueError, match=r"s_window needs two values 0 < lo < hi, got \(1.0"):
        av.analyze(cli_run, s_window=(1.0, 1e-3))  # named as in Python, not --s-window
