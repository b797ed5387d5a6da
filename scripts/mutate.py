#!/usr/bin/python3
"""Plants small faults in the engine one at a time and checks that the test suite catches each.

    /usr/bin/python3 scripts/mutate.py [--work build/mutate] [--only ID,...] [--list] [--jobs 2]

Each fault of FAULTS below (a sign flip, an off-by-one, a wrong factor, a dropped term) is a
textual change of one line of kernels/, systems/ or analysis/. The script copies the source tree
(without build/ and .git) to WORK/src, configures WORK/src/build/release (the release preset's
relative layout, so ccache serves the unchanged objects from any release build), builds and runs
the whole suite once unchanged (it must pass), then for each fault: writes the fault into the
copy, builds (under nice), runs the tests named in the fault's `first` regex and then the whole
suite, each stopping at the first failure, and writes the file back whatever happened. The
working tree itself is never modified. A fault is "caught" when a test fails (a timeout counts)
and "SURVIVED" when the whole suite passes; the summary lists both, and the exit status is 1 if
any fault survived or did not apply. Slow (a build and a suite per fault): not part of ctest/CI.
"""
import argparse
import dataclasses
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@dataclasses.dataclass
class Fault:
    id: str
    path: str  # relative to the source root
    old: str  # must occur exactly once in the file
    new: str
    what: str
    first: str = ""  # ctest -R regex of the tests run first (a speed-up; the suite follows)


# In order of rebuild cost (analysis, systems, then the kernels' headers that most files include),
# so that a run cut short has covered the most.
FAULTS = [
    # --- analysis: statistics and the finite-size combination ---------------------------------
    Fault("se-n-minus-one", "analysis/scaling.cpp",
          "(s2 - n * r.mean * r.mean) / (n - 1)) / n)", "(s2 - n * r.mean * r.mean) / n) / n)",
          "standard error with the biased variance", "analysis"),
    Fault("cutoff-size-covariance-sign", "analysis/scaling.cpp",
          "v11 / (m1 * m1) - 2 * v12 / (m1 * m2);", "v11 / (m1 * m1) + 2 * v12 / (m1 * m2);",
          "S_c's delta-method error with the covariance term's sign flipped", "analysis"),
    Fault("block-se-factor", "analysis/block_average.cpp",
          "r.se = std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));",
          "r.se = std::sqrt(ss / static_cast<double>(v.size() - 1));",
          "block standard error without the 1/n of the mean", "analysis"),
    Fault("fss-d-f-factor", "analysis/analyze.cpp",
          "interval_from(f.sc_fit, 2.0, f.d_f, f.d_f_lo, f.d_f_hi);",
          "interval_from(f.sc_fit, 1.0, f.d_f, f.d_f_lo, f.d_f_hi);",
          "d_f taken as the S_c slope (the factor d = 2 dropped)", "analysis"),
    Fault("fss-chi-sign", "analysis/analyze.cpp",
          "interval_from(f.dg_fit, -1.0, f.chi, f.chi_lo, f.chi_hi);",
          "interval_from(f.dg_fit, 1.0, f.chi, f.chi_lo, f.chi_hi);",
          "chi with the wrong sign", "analysis"),
    Fault("fss-tau-pred", "analysis/analyze.cpp",
          "f.tau_pred = 2.0 - a / bb;", "f.tau_pred = 2.0 - 2.0 * a / bb;",
          "tau = 2 - alpha d/d_f with d/d_f counted twice", "analysis"),
    Fault("means-interval-column", "analysis/analyze.cpp",
          'g.means["dgamma"] = mean_se(tot.interval);', 'g.means["dgamma"] = mean_se(nor.interval);',
          "<dgamma> read from the normal catalogue", "analysis|python|reference"),
    Fault("mle-normalisation", "analysis/power_law.cpp",
          "return -tau * mean_log - log_z;", "return -tau * mean_log + log_z;",
          "truncated power law's normalisation with the wrong sign", "analysis"),
    # --- systems: integration, shear, forces, stress ------------------------------------------
    Fault("second-half-spin-kick", "systems/force_accumulate.cpp",
          "      if constexpr (Rotation)\n        p.omega[q] += h * p.torque[q] * p.inv_inertia[q];\n",
          "",
          "the second half kick of the spins (fused into force_accumulate) dropped",
          "reference|engine"),
    Fault("affine-sign", "systems/integrate.cpp",
          "      p.x[k] += dg * p.y[k];\n      if (measure) {",
          "      p.x[k] -= dg * p.y[k];\n      if (measure) {",
          "the affine step of kick_drift_shear shears the wrong way", "engine|reference"),
    Fault("torque-j-sign", "systems/force_accumulate.cpp",
          "        fy -= fn[k] * ny[k] + ft[k] * nx[k];\n        tq -= ft[k] * (r - 0.5 * ov[k]);",
          "        fy -= fn[k] * ny[k] + ft[k] * nx[k];\n        tq += ft[k] * (r - 0.5 * ov[k]);",
          "tangential torque on j with the wrong sign", "engine|reference"),
    # --- systems: the online statistics (trackers, spectrum) ----------------------------------
    Fault("tracker-rate-per-strain", "systems/avalanche_tracker.cpp",
          "s_.max_rate = std::max(s_.max_rate, -change / dt_);",
          "s_.max_rate = std::max(s_.max_rate, -change);",
          "M per step instead of per time (1/dt dropped)", "engine|reference"),
    Fault("tracker-duration-off-by-one", "systems/avalanche_tracker.cpp",
          "static_cast<double>(s_.drop_steps) * strain_step_",
          "static_cast<double>(s_.drop_steps + 1) * strain_step_",
          "T counts one drop step too many", "engine|reference"),
    Fault("tracker-interval-end", "systems/avalanche_tracker.cpp",
          "    s_.load_start = s_.prev_strain;\n  }",
          "    s_.load_start = strain;\n  }",
          "the loading stretch starts one step late (interval one step short)", "engine|reference"),
    Fault("spectrum-rate-per-step", "systems/plan.cpp",
          "s.accumulator.push(-(w.obs.sigma - s.prev_sigma) / w.dt);",
          "s.accumulator.push(-(w.obs.sigma - s.prev_sigma));",
          "the spectrum's signal per step instead of per time", "engine|reference"),
    Fault("spectrum-steady-cut", "systems/plan.cpp",
          "  if (w.box.strain <= steady_from)\n    return;",
          "  if (w.box.strain < steady_from)\n    return;",
          "the spectrum takes the step that ends at steady_from", "engine|reference"),
    Fault("spectrum-sample-time", "systems/plan.cpp",
          "std::make_unique<SpectrumState>(seg + seg % 2, scene.shear.dt);",
          "std::make_unique<SpectrumState>(seg + seg % 2, 0.1);",
          "the spectrum's sample time hard-wired to the default dt", "engine|reference"),
    Fault("welch-scale", "systems/spectrum_accumulator.cpp",
          "const double scale = sample_dt_ * sample_dt_;", "const double scale = sample_dt_;",
          "periodogram scaled by dt instead of dt^2", "analysis.spectrum|reference"),
    Fault("welch-mean-kept", "systems/spectrum_accumulator.cpp",
          "fft_->in[j] = window_[j] * (buffer_[j] - mean);", "fft_->in[j] = window_[j] * buffer_[j];",
          "segment mean not removed before the FFT", "analysis.spectrum|reference"),
    # --- kernels: the contact law -------------------------------------------------------------
    Fault("dashpot-sign", "kernels/contact_law.hpp",
          "const T f = k_n * overlap - eta_n * vn;", "const T f = k_n * overlap + eta_n * vn;",
          "normal dashpot pushes with the approach instead of against it", "engine|reference"),
    Fault("lever-arm", "kernels/contact_law.hpp",
          "((ri - half_overlap) * wi + (rj - half_overlap) * wj)",
          "((ri + half_overlap) * wi + (rj - half_overlap) * wj)",
          "contact point of i placed outside the overlap (lever arm R + xi/2)", "reference|engine"),
    Fault("streaming-dropped", "kernels/contact_law.hpp",
          "const T ux = dvx + shear_rate * dy;", "const T ux = dvx;",
          "streaming velocity left out of the relative velocity", "engine|reference"),
    Fault("rescale-dashpot-sign", "kernels/contact_law.hpp",
          "r.xi = choose(touching, choose(slide, -(capped + eta_t * vt) / k_t, xi), T(0.0));",
          "r.xi = choose(touching, choose(slide, -(capped - eta_t * vt) / k_t, xi), T(0.0));",
          "sliding history rescaled with the dashpot's sign flipped", "engine|reference"),
    Fault("dynamic-friction-direction", "kernels/contact_law.hpp",
          "const T sense = choose(m.dir_velocity, choose(vt != T(0.0), -vt, tested), tested);",
          "const T sense = choose(m.dir_velocity, choose(vt != T(0.0), vt, tested), tested);",
          "dynamic friction (paper.toml's law) pulls along the sliding velocity",
          "engine|reference"),
    Fault("predicted-velocity-factor", "kernels/contact_kernels_impl.hpp",
          "const T h(0.5 * k.dt);", "const T h(k.dt);",
          "contact velocities predicted a whole step ahead instead of half", "reference|engine"),
]

EXCLUDE = {"build", ".git", "out", "__pycache__", ".snakemake"}


def sync_tree(src: Path, dst: Path) -> None:
    """Makes dst a copy of src's sources; files that did not change keep their mtime."""
    dst.mkdir(parents=True, exist_ok=True)
    seen = set()
    for dirpath, dirnames, filenames in os.walk(src):
        dirnames[:] = [d for d in dirnames if d not in EXCLUDE]
        rel = Path(dirpath).relative_to(src)
        (dst / rel).mkdir(parents=True, exist_ok=True)
        for name in filenames:
            a, b = Path(dirpath) / name, dst / rel / name
            seen.add(b)
            if not b.exists() or a.read_bytes() != b.read_bytes():
                # A new mtime (not copy2's old one): a file a killed run left mutated must be
                # rebuilt, and ninja goes by mtimes.
                shutil.copyfile(a, b)
                shutil.copymode(a, b)
    for dirpath, dirnames, filenames in os.walk(dst):
        if Path(dirpath) == dst:
            dirnames[:] = [d for d in dirnames if d not in EXCLUDE]
        for name in filenames:
            if Path(dirpath) / name not in seen:
                (Path(dirpath) / name).unlink()


def run(cmd, cwd, log, timeout=None) -> int:
    env = dict(os.environ, CMAKE_CXX_COMPILER_LAUNCHER="ccache",
               CMAKE_C_COMPILER_LAUNCHER="ccache")
    with open(log, "a") as out:
        out.write(f"\n$ {' '.join(map(str, cmd))}\n")
        out.flush()
        try:
            return subprocess.run(["nice", "-n", "10", *map(str, cmd)], cwd=cwd, stdout=out,
                                  stderr=subprocess.STDOUT, env=env, timeout=timeout).returncode
        except subprocess.TimeoutExpired:
            out.write("timed out\n")
            return 124


def failed_tests(build: Path) -> str:
    f = build / "Testing" / "Temporary" / "LastTestsFailed.log"
    if not f.exists():
        return "?"
    names = [line.split(":", 1)[-1].strip() for line in f.read_text().splitlines() if line]
    return ",".join(names) or "?"


def suite(build: Path, log: Path, regex: str, jobs: int) -> tuple[bool, str]:
    """Runs the tests matching regex (all if empty), stopping at the first failure."""
    f = build / "Testing" / "Temporary" / "LastTestsFailed.log"
    if f.exists():
        f.unlink()
    cmd = ["ctest", "--test-dir", build, "--stop-on-failure", "-j", str(jobs), "--timeout", "600"]
    if regex:
        cmd += ["-R", regex]
    rc = run(cmd, build, log)
    return rc == 0, "" if rc == 0 else failed_tests(build)


def stop(signum, frame):
    raise SystemExit(f"stopped by signal {signum}")  # runs the finally that restores the file


def main() -> int:
    signal.signal(signal.SIGTERM, stop)
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--work", default=str(ROOT / "build" / "mutate"))
    ap.add_argument("--only", default="", help="comma-separated fault ids")
    ap.add_argument("--list", action="store_true", help="list the faults and exit")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--no-baseline", action="store_true",
                    help="skip the unchanged suite (only to resume a run whose baseline passed)")
    args = ap.parse_args()
    faults = FAULTS
    if args.only:
        want = set(args.only.split(","))
        unknown = want - {f.id for f in FAULTS}
        if unknown:
            sys.exit(f"unknown fault ids: {', '.join(sorted(unknown))}")
        faults = [f for f in FAULTS if f.id in want]
    if args.list:
        for f in faults:
            print(f"{f.id:32s} {f.path:36s} {f.what}")
        return 0
    # Every fault must apply to today's source before anything is built.
    for f in faults:
        n = (ROOT / f.path).read_text().count(f.old)
        if n != 1:
            sys.exit(f"{f.id}: the text to change occurs {n} times in {f.path}")

    work = Path(args.work).resolve()
    src = work / "src"
    build = src / "build" / "release"
    log = work / "mutate.log"
    work.mkdir(parents=True, exist_ok=True)
    log.write_text("")
    print(f"copy {ROOT} -> {src}; log {log}", flush=True)
    sync_tree(ROOT, src)
    if run(["cmake", "--preset", "release", "-DAVALANCHE_BUILD_BENCH=OFF"], src, log) != 0:
        sys.exit(f"configure failed (see {log})")
    t0 = time.time()
    if run(["cmake", "--build", build], src, log) != 0:
        sys.exit(f"the unchanged source does not build (see {log})")
    if not args.no_baseline:
        ok, which = suite(build, log, "", args.jobs)
        if not ok:
            sys.exit(f"the unchanged suite fails ({which}; see {log}): nothing to learn from faults")
        print(f"baseline: builds and passes ({time.time() - t0:.0f} s)", flush=True)

    results = []
    for f in faults:
        path = src / f.path
        original = path.read_text()
        t0 = time.time()
        try:
            path.write_text(original.replace(f.old, f.new, 1))
            if run(["cmake", "--build", build], src, log) != 0:
                status, by = "BUILD FAILED", ""
            else:
                ok, by = suite(build, log, f.first, args.jobs) if f.first else (True, "")
                if ok:
                    ok, by = suite(build, log, "", args.jobs)
                status = "SURVIVED" if ok else "caught"
        finally:
            path.write_text(original)  # a new mtime: the next build recompiles the original
        results.append((f, status, by, time.time() - t0))
        print(f"{f.id:32s} {status:12s} {by:28s} {time.time() - t0:5.0f} s  ({f.what})", flush=True)
    run(["cmake", "--build", build], src, log)  # leave the copy's build unmutated

    survived = [r for r in results if r[1] != "caught"]
    print(f"\n{len(results) - len(survived)} of {len(results)} faults caught")
    for f, status, _, _ in survived:
        print(f"  {status}: {f.id} ({f.path}: {f.what})")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
