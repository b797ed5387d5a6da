"""Captured events from Python: RunFile.events as the file holds them, and analyze_events() as
`avalanche events --json` reports, with D2_min recomputed here in numpy for a few disks."""
import json
import subprocess

import h5py
import numpy as np
import pytest

import avalanche as av
from conftest import QUICK, SHORT, cli_sets


@pytest.fixture(scope="module")
def captured(avalanche_bin, tmp_path_factory):
    out = str(tmp_path_factory.mktemp("events") / "events.h5")
    subprocess.run([avalanche_bin, "run", QUICK, "-o", out, "--threads", "2", "--quiet",
                    *cli_sets({**SHORT, "analysis.capture_min_size": 1e-4})], check=True)
    return out


def test_run_file_events_are_the_file_s_arrays(captured):
    run = av.RunFile(captured)
    assert len(run.event_names) > 0
    events = run.events
    assert len(events) == len(run.event_names)
    with h5py.File(captured, "r") as f:
        assert run.event_names == sorted((k for k in f["events"] if k.isdigit()), key=int)
        sizes = f["avalanches/total/size"][()]
        assert len(events) == int(np.sum(sizes >= 1e-4))
        for e in events:
            g = f["events/" + e["name"]]
            assert e["size"] >= 1e-4 and e["size"] == g.attrs["size"]
            assert e["size"] in sizes
            for part in ("start", "end"):
                for name in ("x", "y", "vx", "vy", "omega"):
                    assert np.array_equal(e[part][name], g[f"{part}/{name}"][()]), name
                for name in ("i", "j", "sliding"):
                    assert np.array_equal(e[part]["contacts"][name],
                                          g[f"{part}/contacts/{name}"][()]), name
                assert e[part]["step"] == g[part].attrs["step"]
            assert e["end"]["step"] - e["start"]["step"] == round(e["duration"] / 1e-4)
            assert np.array_equal(e["radius"], f["events/radius"][()])
            # Pairs by tag with i < j, in order.
            c = e["start"]["contacts"]
            assert np.all(c["i"] < c["j"])
            assert np.all(np.diff(c["i"] * 10**6 + c["j"]) > 0)
            slid = list(zip(e["slid"]["i"], e["slid"]["j"]))
            assert len(slid) == len(set(slid)) and all(i < j for i, j in slid)
    with pytest.raises(IndexError, match="no captured event 999"):
        run.event(999)


def d2min_numpy(event, k, radius):
    """Falk and Langer's D2_min of disk k, from the frames alone: its neighbours within
    `radius` at the start over every periodic and Lees-Edwards image, their separations at
    the end through the same images (the image one box up shifted by the offset then)."""
    s, t, L = event["start"], event["end"], event["box_length"]
    best = {}
    for ky in (-1, 0, 1):
        for kx in (-2, -1, 0, 1, 2):
            dx = s["x"] + kx * L + ky * s["box_offset"] - s["x"][k]
            dy = s["y"] + ky * L - s["y"][k]
            r = np.hypot(dx, dy)
            for j in np.nonzero(r < radius)[0]:
                if j != k:
                    best[j] = (kx, ky)
    d0, d = [], []
    dgamma = t["strain"] - s["strain"]
    for j, (kx, ky) in best.items():
        d0.append((s["x"][j] + kx * L + ky * s["box_offset"] - s["x"][k],
                   s["y"][j] + ky * L - s["y"][k]))
        # The end frame's positions are the images nearest the start, so the same image of j
        # has moved with the offset's growth dgamma L (unreduced).
        d.append((t["x"][j] + kx * L + ky * (s["box_offset"] + dgamma * L) - t["x"][k],
                  t["y"][j] + ky * L - t["y"][k]))
    d0, d = np.array(d0), np.array(d)
    X, Y = d.T @ d0, d0.T @ d0
    J = X @ np.linalg.inv(Y)
    return float(np.sum((d - d0 @ J.T) ** 2))


def test_analyze_events_is_the_cli_s_report(avalanche_bin, captured, tmp_path):
    report = av.analyze_events(captured)
    out = tmp_path / "events.json"
    subprocess.run([avalanche_bin, "events", captured, "--json", str(out)], check=True,
                   stdout=subprocess.DEVNULL)
    cli = json.loads(out.read_text())
    assert report["radius"] == cli["radius"] == 2.5
    assert report["threshold"] == cli["threshold"] > 0
    assert "smallest" in report["threshold_rule"]
    assert len(report["events"]) == len(cli["events"]) > 0
    for a, b in zip(report["events"], cli["events"]):
        for key in ("size", "participating", "rg", "opened", "closed", "slid"):
            assert a[key] == b[key], key
        assert int(a["is_participating"].sum()) == a["participating"]
        assert np.array_equal(a["is_participating"] == 1, a["d2min"] > report["threshold"])
    # The largest event: D2_min of its most and its least strained disks and of one in
    # between, recomputed from the frames here (the numpy fit's round-off: 1e-9 relative).
    run = av.RunFile(captured)
    k = int(np.argmax([e["size"] for e in report["events"]]))
    e, event = report["events"][k], run.event(k)
    d2 = e["d2min"]
    finite = np.nonzero(np.isfinite(d2))[0]
    order = finite[np.argsort(d2[finite])]
    for disk in (order[-1], order[len(order) // 2], order[0]):
        want = d2min_numpy(event, int(disk), 2.5)
        assert d2[disk] == pytest.approx(want, rel=1e-9, abs=1e-24)
    # The non-affine displacement: the displacement less the box's shear dgamma y.
    dgamma = event["end"]["strain"] - event["start"]["strain"]
    ux = event["end"]["x"] - event["start"]["x"] - dgamma * event["start"]["y"]
    assert np.allclose(e["ux"], ux, rtol=0, atol=1e-12)


def test_analyze_events_refuses_a_run_without_events(cli_run):
    with pytest.raises(RuntimeError, match="no captured events"):
        av.analyze_events(cli_run)
    with pytest.raises(ValueError, match="threshold"):
        av.analyze_events(cli_run, threshold=-1.0)
