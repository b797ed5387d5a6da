"""RunFile and analyze(): the analysis side's reader and statistics, as the CLI's."""
import gzip
import importlib.util
import json
import os
import shutil
import subprocess

import h5py
import numpy as np
import pytest

import avalanche as av
from conftest import QUICK, SHORT, SOURCE_DIR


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


def leaves(tree, at=""):
    """Every leaf of a result dict (or JSON document) by path: lists of dicts by index."""
    out = {}
    items = (tree.items() if isinstance(tree, dict)
             else enumerate(tree) if isinstance(tree, list) and tree and isinstance(tree[0], dict)
             else None)
    if items is None or not tree:  # a value, or an empty object or list
        return {at: tree if tree or not isinstance(tree, (dict, list)) else []}
    for k, v in items:
        out.update(leaves(v, f"{at}/{k}") if isinstance(v, (dict, list)) else {f"{at}/{k}": v})
    return out


def h5_leaves(f, node, at=""):
    """Every attribute and dataset of STATS.h5 by the dict's path (groups of lists by index)."""
    out = {}
    for k, v in node.attrs.items():
        if k != "units":
            out[f"{at}/{k}"] = v
    for i, (k, v) in enumerate(node.items()):
        key = str(i) if at in ("/groups", "/across") else k
        if isinstance(v, h5py.Group):
            out.update(h5_leaves(f, v, f"{at}/{key}"))
        else:
            out[f"{at}/{key}"] = v[()]
    return out or {at: []}  # an empty group


# The parts analysis/result_fields.hpp declares optional: absent from STATS.h5, None here.
OPTIONAL = {"clauset_xlo", "fluctuations", "spectrum", "snapshot"}


def canonical(v):
    """A value as the three outputs can agree on it: NaN and JSON null are None (so is a pair
    of them: a null interval), a bool is 0/1, arrays and lists are lists of numbers, a list of
    strings is one string a line (STATS.h5's attribute), none an empty list."""
    if isinstance(v, bytes):
        v = v.decode()
    if isinstance(v, str) and not v:  # no strings: STATS.h5's empty attribute
        return []
    if isinstance(v, (np.ndarray, list, tuple)):
        if len(v) and all(isinstance(x, (str, bytes)) for x in v):
            return "\n".join(canonical(x) for x in v)
        v = [canonical(x) for x in np.asarray(v, dtype=object).tolist()]
        return None if len(v) and all(x is None for x in v) else v
    if isinstance(v, (bool, np.bool_)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return None if np.isnan(v) else float(v)
    if isinstance(v, np.integer):
        return int(v)
    return v


def test_analyze_gives_the_cli_statistics_under_one_name(avalanche_bin, cli_run, tmp_path):
    stats, summary = str(tmp_path / "cli_stats.h5"), str(tmp_path / "cli.json")
    subprocess.run([avalanche_bin, "analyze", cli_run, "-o", stats, "--json", summary, "-q",
                    "--bootstrap", "200"], check=True)
    with open(summary) as f:
        expected = json.load(f)
    py_stats = str(tmp_path / "py_stats.h5")
    got = av.analyze([cli_run], bootstrap=200, stats=py_stats)
    group = got["groups"][0]
    assert group["events"]["total"] > 50 and group["fits"]["S"]["exponent_mle"] is not None
    assert isinstance(group["pdfs"]["S"]["edges"], np.ndarray)
    assert group["pdfs"]["S"]["total"] == group["events"]["total"]
    # The dict is the JSON summary, its arrays numpy, plus the bulk arrays the JSON leaves out
    # (scatter, series windows, raw spectrum, snapshot); STATS.h5 holds every field of the
    # dict under the same path, and nothing else. The paths are analysis/result_fields.hpp's.
    ours, theirs = leaves(got), leaves(expected)
    bulk = set(ours) - set(theirs)
    assert not set(theirs) - set(ours), sorted(set(theirs) - set(ours))
    assert bulk and all(isinstance(ours[k], np.ndarray) for k in bulk)
    assert {k.rsplit("/", 1)[0] for k in bulk} >= {"/groups/0/scatter", "/groups/0/snapshot"}
    for k, v in theirs.items():
        assert canonical(ours[k]) == canonical(v), k
    for path in (stats, py_stats):
        with h5py.File(path, "r") as f:
            written = h5_leaves(f, f)
        # Only the optional parts that are absent (None in the dict) are not in the file.
        absent = set(ours) - set(written)
        assert set(written) - set(ours) == set(), path
        assert all(ours[k] is None and k.rsplit("/", 1)[1] in OPTIONAL for k in absent), path
        for k, v in ours.items():
            if k not in ("/format", "/format_version") and k not in absent:
                assert canonical(v) == canonical(written[k]), (path, k)
    assert (canonical(written["/format"]), written["/format_version"]) == ("avalanche-stats", 2)
    assert (ours["/format"], ours["/format_version"]) == ("avalanche-summary", 1)
    # Options change what they should (and the same as on the command line).
    narrow = av.analyze(cli_run, s_window=(1e-3, 1.0), bootstrap=200)
    assert narrow["groups"][0]["fits"]["S"]["window"] == [1e-3, 1.0]
    with pytest.raises(ValueError, match=r"s_window needs two values 0 < lo < hi, got \(1.0"):
        av.analyze(cli_run, s_window=(1.0, 1e-3))  # named as in Python, not --s-window


OLD_STATS = os.path.join(SOURCE_DIR, "tests", "data", "old-format-stats.h5.gz")
OLD_SCENE = os.path.join(SOURCE_DIR, "tests", "data", "old-format-run.toml")


def figures_module():
    spec = importlib.util.spec_from_file_location(
        "figures", os.path.join(SOURCE_DIR, "analysis", "figures.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def tree_paths(tree, at=""):
    """Every attribute ("@name", `units` left out), dataset and group of a figures.py tree."""
    out = set()
    for k, v in tree.items():
        if k == "attrs":
            out |= {f"{at}/@{a}" for a in v if a != "units"}
        else:
            out.add(f"{at}/{k}")
            if isinstance(v, dict):
                out |= tree_paths(v, f"{at}/{k}")
    return out


def test_figures_reads_version_1_stats_under_the_version_2_names(avalanche_bin, tmp_path):
    # The fixture: `avalanche analyze n32.h5 n64.h5 --bootstrap 50` by the binary before the
    # result fields (tests/data/README.md); the same analysis now, of the same scene's runs.
    old = str(tmp_path / "old-stats.h5")
    with gzip.open(OLD_STATS, "rb") as src, open(old, "wb") as dst:
        shutil.copyfileobj(src, dst)
    runs = []
    for n in (32, 64):
        runs.append(str(tmp_path / f"n{n}.h5"))
        subprocess.run([avalanche_bin, "run", OLD_SCENE, "--set", f"particles.n={n}", "-o",
                        runs[-1], "--quiet"], check=True)
    new = str(tmp_path / "new-stats.h5")
    subprocess.run([avalanche_bin, "analyze", *runs, "-o", new, "--bootstrap", "50", "-q"],
                   check=True)
    figures = figures_module()
    with h5py.File(old, "r") as f:
        assert f.attrs["format_version"] == 1 and "tau_mle" in f["groups/g000/fits/S"].attrs
    upgraded, current = figures.read_stats(old), figures.read_stats(new)
    # Every name of the old file is one the new file has (V1_ALIASES left no old name over),
    # and the parts figures.py draws from are all there.
    assert tree_paths(upgraded) - tree_paths(current) == set()
    for path in ("/groups/g000/fits/S/@exponent_mle", "/groups/g000/fits/spectrum/@exponent_lsq",
                 "/groups/g000/fits/T_vs_S/@prefactor", "/groups/g000/binned/T_vs_S/mean",
                 "/groups/g000/scatter/S", "/groups/g000/means/S/@mean",
                 "/across/f000/alpha/@prefactor", "/across/f000/tau_fit/@exponent_mle"):
        assert path in tree_paths(upgraded), path
    # The renamed values where they belong: an exponent is there exactly when its fit says ok,
    # inside its own interval (the fixture has LSQ fits that worked and MLE fits that did not,
    # so a swap of the two names, or of an exponent and an interval, fails here).
    def bracketed(x, ci):
        return ci[0] <= x <= ci[1]

    checked = 0
    for _, g in figures.children(upgraded["groups"]):
        for name, fit in figures.children(g["fits"]):
            a = fit["attrs"]
            if name in ("S", "T", "S_n", "S_t"):
                assert bool(a["lsq_ok"]) == np.isfinite(a["exponent_lsq"]), name
                assert bool(a["mle_ok"]) == np.isfinite(a["exponent_mle"]), name
                if a["lsq_ok"]:
                    assert bracketed(a["exponent_lsq"], a["ci95_lsq"]), name
                    checked += 1
            else:
                assert bool(a["fit_ok"]) == np.isfinite(a["exponent_lsq"]), name
    assert checked >= 3
    for _, f in figures.children(upgraded["across"]):
        for name in ("alpha", "chi", "d_f"):
            assert bracketed(f[name]["attrs"]["exponent_lsq"], f[name]["attrs"]["ci95"]), name
        assert bracketed(f["tau_pred"]["attrs"]["value"], f["tau_pred"]["attrs"]["ci95"])
    out = tmp_path / "figures"
    figures.main([old, "-o", str(out)])
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["fig1_stress.png", "fig2_pdf_spectrum.png", "fig3_scaling.png", "fig4_fss.png",
         "fig5_mean_vs_mu.png", "fig6_pdf_parts.png", "fig7_mean_vs_mu_n.png", "snapshot.png"])
