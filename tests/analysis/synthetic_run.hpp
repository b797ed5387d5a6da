#pragma once
/// \file synthetic_run.hpp
/// Writes run files in the layout of docs/HDF5_LAYOUT.md with known statistics, so that the
/// analysis can be tested before (and independently of) the engine.

#include <cstdint>
#include <string>
#include <vector>

namespace av::analysis::testing {

struct SyntheticRun {
  double mu = 0.1;
  std::int64_t n = 1024;
  std::int64_t seed = 1;
  std::size_t events = 20000;
  double tau = 1.33; ///< P(S) ~ S^-tau on [s_lo, s_hi]
  double s_lo = 1e-5, s_hi = 10.0;
  /// > 0: S is lognormal instead, ln S ~ Normal(size_log_mean, size_log_sd^2), so that
  /// <S> = exp(m + s^2/2) and S_c = <S^2>/<S> = exp(m + 3 s^2/2) are known exactly.
  double size_log_sd = 0;
  double size_log_mean = 0;
  double t_prefactor = 1e-4;    ///< T = c S^1/2 (times lognormal noise)
  double mean_interval = 1e-4;  ///< exponential intervals (strain)
  bool tangential = true;       ///< false: empty /avalanches/tangential (mu = 0)
  bool spectrum = true;         ///< write /spectrum (telegraph noise, rate below)
  double telegraph_rate = 0.05; ///< switches per t0
  bool snapshots = true;
  bool series = true;               ///< write /series
  std::size_t series_points = 4000; ///< strain 0..2
};

/// Writes the run; returns the path.
std::string write_synthetic_run(const std::string& path, const SyntheticRun& cfg);

/// n samples of a truncated power law x^-tau on [lo, hi] by inverse CDF.
std::vector<double> sample_truncated_power_law(std::size_t n, double tau, double lo, double hi,
                                               std::uint64_t seed);

} // namespace av::analysis::testing
