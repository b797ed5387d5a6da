#pragma once
/// \file
/// The calling thread's arithmetic rate right now: how fast the CPU it runs on is at this moment.
/// A virtual machine's vCPU may share its physical core with another tenant's, whose load the
/// guest cannot see: bench/ab/cpu-probe-same-binary.md ran one binary 16 times with /proc idle
/// but for one run, and its rates followed this probe taken around each run. The load check
/// reports such a sitting as idle; this rate shows it.
#include <chrono>
#include <cstddef>

namespace av::bench {

/// 16 independent chains x = x * m + c, `rounds` times 1024 steps each (2 flops a step, no
/// memory traffic); returns their sum so that the work is not optimised away. Not inlined, so
/// that every binary runs the same code: inlined into avalanche-bench's case loop, the chains
/// lived on the stack and the rate came out at half of avalanche-machine-bench's.
[[gnu::noinline]] inline double arith(std::size_t rounds) {
  double x[16];
  for (int q = 0; q < 16; ++q)
    x[q] = 1.0 + 1e-3 * q;
  const double m = 0.9999999, c = 1e-9;
  for (std::size_t r = 0; r < rounds; ++r)
    for (int s = 0; s < 1024; ++s)
      for (double& v : x)
        v = v * m + c;
  double t = 0;
  for (double v : x)
    t += v;
  return t;
}

/// Flops of one round of arith().
inline constexpr double arith_flops_per_round = 16.0 * 1024.0 * 2.0;

/// arith()'s rate on the calling thread (GFlop/s), its rounds doubled until one call took at
/// least `min_seconds`. `sink` receives the result so that the work is kept.
inline double cpu_gflops(double min_seconds, double& sink) {
  using Clock = std::chrono::steady_clock;
  for (std::size_t rounds = 16;; rounds *= 2) {
    const auto t0 = Clock::now();
    sink += arith(rounds);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (s >= min_seconds)
      return 1e-9 * arith_flops_per_round * static_cast<double>(rounds) / s;
  }
}

} // namespace av::bench
