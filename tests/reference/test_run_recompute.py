"""What the engine detected online, recomputed in numpy from the stress it wrote after every step.

The avalanche catalogues (SPEC "Avalanches": S, T, M, interval for sigma, sigma_n and sigma_t)
are found here as runs of negative one-step changes of the series, not by a transliteration of
the engine's state machine; the drop-rate spectrum is numpy's Welch estimate of -d sigma/dt
over the steady state with the conventions docs/HDF5_LAYOUT.md states (periodic Hann window of
unit mean square, 50% overlap, segment mean removed, |FFT|^2 dt^2 averaged over segments).
"""
import h5py
import numpy as np
import pytest

CATALOGUES = {"total": "sigma", "normal": "sigma_n", "tangential": "sigma_t"}


def series(path):
    with h5py.File(path, "r") as f:
        s = {k: f["series"][k][...] for k in ("step", "strain", "sigma", "sigma_n", "sigma_t")}
        attrs = dict(f.attrs)
    return s, attrs


def drops(strain, value, area, strain_step, dt, steady_from):
    """Avalanches of one observable sampled after every step, as numpy arrays.

    A drop is a maximal run of consecutive negative one-step changes; it counts once a later
    step's change is >= 0 (one still running at the end is not complete), and in the steady
    state when the strain at its first sample (the value before the run) is past steady_from.
    """
    change = np.diff(value)
    neg = (change < 0).astype(np.int8)
    edges = np.diff(np.concatenate(([0], neg, [0])))
    first = np.flatnonzero(edges == 1)  # change index where a run starts
    stop = np.flatnonzero(edges == -1)  # one past its last change index
    closed = stop < len(change)  # a non-negative change follows the run
    first, stop = first[closed], stop[closed]
    # Row r holds the state after change r - 1: the run from change a to b - 1 starts at row a
    # and ends at row b.
    size = area * (value[first] - value[stop])
    duration = (stop - first) * strain_step
    rate = np.array([np.max(-change[a:b]) for a, b in zip(first, stop)]) / dt
    # The loading stretch before a drop runs from the end of the previous drop (or from the
    # first sample: then no drop preceded it and there is no interval).
    interval = np.full(len(first), np.nan)
    interval[1:] = strain[first[1:]] - strain[stop[:-1]]
    keep = strain[first] > steady_from
    return {"start_strain": strain[first][keep], "size": size[keep], "duration": duration[keep],
            "max_drop_rate": rate[keep], "interval": interval[keep]}


def welch(signal, n, dt):
    """Averaged periodogram of `signal` in segments of n samples overlapping by n/2."""
    j = np.arange(n)
    w = 0.5 * (1 - np.cos(2 * np.pi * j / n))
    w /= np.sqrt(np.mean(w * w))
    starts = range(0, len(signal) - n + 1, n // 2)
    power = np.zeros(n // 2 + 1)
    for s in starts:
        seg = signal[s:s + n]
        power += dt * dt * np.abs(np.fft.rfft(w * (seg - seg.mean()))) ** 2
    return 2 * np.pi * np.arange(n // 2 + 1) / (n * dt), power / len(starts), len(starts)


def test_the_series_holds_every_step(every_step_run):
    s, attrs = series(every_step_run)
    assert attrs["output.series_every"] == 1
    assert attrs["shear.dt"] == 0.1
    assert np.array_equal(np.diff(s["step"]), np.ones(len(s["step"]) - 1, dtype=np.int64))
    assert s["step"][-1] == 8000


@pytest.mark.parametrize("part", CATALOGUES)
def test_avalanche_catalogue_recomputed_from_the_series(every_step_run, part):
    s, attrs = series(every_step_run)
    # The trackers see the stress after each shear step: the rows from step 1 on.
    rows = s["step"] >= 1
    with h5py.File(every_step_run, "r") as f:
        g = f["avalanches"][part]
        assert g.attrs["observable"].decode() == CATALOGUES[part]  # fixed-length string
        got = {k: g[k][...] for k in ("start_strain", "size", "duration", "max_drop_rate",
                                      "interval")}
        area = g.attrs["box_length"] ** 2
        assert g.attrs["box_length"] == attrs["derived.box_length"]
        assert g.attrs["dt"] == 0.1
        assert g.attrs["count"] == len(got["size"])
    want = drops(s["strain"][rows], s[CATALOGUES[part]][rows], area, attrs["shear.strain_step"],
                 attrs["shear.dt"], attrs["shear.steady_from"])
    assert len(want["size"]) > 50, "too few events to pin anything"
    assert len(got["size"]) == len(want["size"])
    # The same doubles through the same one-step arithmetic (a difference, a product with L^2,
    # a quotient by dt): equal to the last bit, except the durations, which the engine counts
    # as steps x strain_step and numpy too.
    for k in ("start_strain", "size", "duration", "max_drop_rate"):
        np.testing.assert_array_equal(got[k], want[k], err_msg=k)
    np.testing.assert_array_equal(np.isnan(got["interval"]), np.isnan(want["interval"]))
    # Intervals are differences of accumulated strains: the two sides subtract the same two
    # stored strains, so they agree exactly too.
    np.testing.assert_array_equal(got["interval"], want["interval"])
    # M is a rate per time: the largest drop of one step divided by dt = 0.1.
    assert np.all(got["max_drop_rate"] * 0.1 * area <= got["size"] * (1 + 1e-12))


def test_drop_rate_spectrum_recomputed_from_the_series(every_step_run):
    s, attrs = series(every_step_run)
    rows = s["step"] >= 1
    strain, sigma = s["strain"][rows], s["sigma"][rows]
    steady = strain > attrs["shear.steady_from"]
    dt = attrs["shear.dt"]
    # -d sigma/dt between consecutive steady-state steps (the first has no predecessor there).
    rate = -np.diff(sigma[steady]) / dt
    with h5py.File(every_step_run, "r") as f:
        g = f["spectrum"]
        omega, power = g["omega"][...], g["power"][...]
        n = int(g.attrs["segment_length"])
        assert n == attrs["analysis.spectrum_segment"]
        assert g.attrs["sample_dt"] == dt
        segments = int(g.attrs["segments"])
    want_omega, want_power, want_segments = welch(rate, n, dt)
    assert want_segments >= 20
    assert segments == want_segments
    np.testing.assert_allclose(omega, want_omega, rtol=1e-15, atol=0)
    # FFTW and numpy's pocketfft sum in different orders: each bin agrees to a few ulps of the
    # largest term that enters it, so the tolerance is relative to the spectrum's maximum
    # (1e-12 of it) rather than to each bin (a bin near zero has no relative precision).
    np.testing.assert_allclose(power, want_power, rtol=0, atol=1e-12 * want_power.max())
