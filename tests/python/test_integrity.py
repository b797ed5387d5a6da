"""Run-file integrity from Python (issue 21): a damaged chunk is refused by RunFile with the
dataset's name, files written before the checksums still read, compression does not change
what is read, and `avalanche verify --json` says all of it."""
import gzip
import json
import os
import shutil
import subprocess

import h5py
import numpy as np
import pytest

import avalanche as av
from conftest import QUICK, SHORT, SOURCE_DIR

OLD_FIXTURE = os.path.join(SOURCE_DIR, "tests", "data", "old-format-run.h5.gz")


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("integrity") / "run.h5")
    with av.Simulation(av.Scene.load(QUICK, set=SHORT), output=out) as sim:
        sim.run()
    return out


def flip_byte(path, dataset):
    """Flips one byte in the middle of the dataset's first chunk, where HDF5 says it lies."""
    with h5py.File(path, "r") as f:
        chunk = f[dataset].id.get_chunk_info(0)
    with open(path, "r+b") as fh:
        fh.seek(chunk.byte_offset + chunk.size // 2)
        b = fh.read(1)
        fh.seek(chunk.byte_offset + chunk.size // 2)
        fh.write(bytes([b[0] ^ 0x5A]))


def verify(avalanche_bin, *paths):
    p = subprocess.run([avalanche_bin, "verify", "--json", *paths], capture_output=True,
                       text=True)
    return p.returncode, json.loads(p.stdout)


def test_every_chunked_dataset_carries_a_checksum(run_file):
    with h5py.File(run_file, "r") as f:
        assert f.attrs["format_version"] == 2
        found = []
        f.visititems(lambda name, o: found.append(o) if isinstance(o, h5py.Dataset) else None)
        chunked = [d for d in found if d.chunks]
        assert chunked and all(d.fletcher32 for d in chunked)
        # Only the checkpoint (its own CRC-32s) and empty datasets are contiguous.
        assert all(d.size == 0 or d.name.startswith("/checkpoint/") for d in found
                   if not d.chunks)
        assert f["series/sigma"].compression == "gzip" and f["series/sigma"].shuffle
        assert f["snapshots/0/x"].compression is None


@pytest.mark.parametrize("dataset", ["/series/sigma", "/avalanches/total/size",
                                     "/avalanches/tangential/interval", "/spectrum/power"])
def test_a_damaged_chunk_is_refused_with_its_name(run_file, tmp_path, avalanche_bin, dataset):
    bad = str(tmp_path / "bad.h5")
    shutil.copy(run_file, bad)
    flip_byte(bad, dataset)
    with pytest.raises(OSError, match="damaged data") as err:
        av.RunFile(bad)
    assert dataset in str(err.value) and bad in str(err.value)
    with pytest.raises(OSError, match=dataset):
        av.analyze([bad], bootstrap=10)
    status, report = verify(avalanche_bin, bad)
    assert status == 4 and not report["sound"]
    damaged = [d for d in report["files"][0]["datasets"] if not d["ok"]]
    assert [d["path"] for d in damaged] == [dataset]


def test_a_damaged_snapshot_is_refused_when_read(run_file, tmp_path):
    bad = str(tmp_path / "bad.h5")
    shutil.copy(run_file, bad)
    flip_byte(bad, "/snapshots/0/contacts/fn")
    run = av.RunFile(bad)  # the snapshots are read on demand
    run.snapshot(1)
    with pytest.raises(OSError, match="/snapshots/0/contacts/fn"):
        run.snapshot(0)


def strip_filters(path, groups=("series", "avalanches", "spectrum")):
    """Rewrites the groups' datasets as files before the checksums held them (no filter)."""
    with h5py.File(path, "r+") as f:
        for group in groups:
            names = []
            f[group].visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset)
                                else None)
            for name in names:
                path_in = f"{group}/{name}"
                data, attrs = f[path_in][()], dict(f[path_in].attrs)
                del f[path_in]
                d = f.create_dataset(path_in, data=data, maxshape=(None,), chunks=(4096,))
                d.attrs.update(attrs)


def test_compressed_and_uncompressed_files_read_and_analyse_alike(run_file, tmp_path,
                                                                  avalanche_bin):
    # One path for both (analyze's summary names its inputs): analysed, then stripped in place.
    path = str(tmp_path / "run.h5")
    shutil.copy(run_file, path)
    packed = av.RunFile(path)
    # Every array in full (str() of a numpy array elides the middle of a long one).
    summary = json.dumps(av.analyze([path], bootstrap=20)["groups"], default=np.ndarray.tolist,
                         sort_keys=True)
    strip_filters(path)
    with h5py.File(path, "r") as f:
        assert not f["series/sigma"].fletcher32 and f["series/sigma"].compression is None
    plain = av.RunFile(path)
    for k in packed.series:
        np.testing.assert_array_equal(packed.series[k], plain.series[k])
    for part in ("total", "normal", "tangential"):
        for k, v in packed.avalanches(part).items():
            if isinstance(v, np.ndarray):
                np.testing.assert_array_equal(v, plain.avalanches(part)[k])
    assert json.dumps(av.analyze([path], bootstrap=20)["groups"], default=np.ndarray.tolist,
                      sort_keys=True) == summary
    status, report = verify(avalanche_bin, path)
    assert status == 0
    assert any("Fletcher32 checksums" in x for x in report["files"][0]["lacks"])


def test_a_file_written_before_the_checksums_still_reads(tmp_path, avalanche_bin):
    old = str(tmp_path / "old.h5")
    with gzip.open(OLD_FIXTURE, "rb") as src, open(old, "wb") as dst:
        shutil.copyfileobj(src, dst)
    run = av.RunFile(old)
    assert run.complete and run.n == 32
    with h5py.File(old, "r") as f:
        assert f.attrs["format_version"] == 1
        assert not f["series/sigma"].fletcher32
        np.testing.assert_array_equal(run.series["sigma"], f["series/sigma"][()])
        np.testing.assert_array_equal(run.avalanches("total")["size"],
                                      f["avalanches/total/size"][()])
    assert len(run.snapshot(0)["x"]) == 32
    status, report = verify(avalanche_bin, old)
    assert status == 0 and report["sound"]
    entry = report["files"][0]
    assert entry["checkpoint"]["restartable"] and entry["unchecked"] > 0
    assert "written before run-file format 2" in entry["lacks"][0]
