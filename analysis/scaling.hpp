#pragma once
/// \file scaling.hpp
/// Binned averages (T and M against S), means with standard errors, the cutoff size
/// S_c = <S^2>/<S>, and weighted power-law fits of means against N (finite-size scaling).

#include <cstddef>
#include <span>
#include <vector>

namespace av::analysis {

/// Averages of y in decade-aligned logarithmic bins of x.
struct BinnedAverage {
  std::vector<double> edges, centers; ///< centers are geometric
  std::vector<double> mean_y, se_y;   ///< arithmetic mean and its standard error (NaN if n < 2)
  std::vector<double> count;
};

/// Bins pairs (x_i, y_i) with x_i > 0 and finite y_i; empty bins are kept with count 0.
BinnedAverage binned_average(std::span<const double> x, std::span<const double> y,
                             int bins_per_decade = 5);

/// y ~ x^exponent from a fit in log-log space.
struct PowerFit {
  double exponent = 0, prefactor = 0;
  double se = 0, ci_lo = 0, ci_hi = 0; ///< 95% interval
  std::size_t points = 0;
  double chi2_reduced = 0;
  bool ok = false;
};

/// Weighted fit of log10 mean_y on log10 center over bins lying fully in [lo, hi] with at least
/// two events; the weights come from the standard errors (relative error / ln 10).
PowerFit fit_binned(const BinnedAverage& b, double lo, double hi);

/// A mean with its standard error of the mean.
struct MeanSe {
  double mean = 0, se = 0;
  std::size_t n = 0;
};

/// Mean and standard error over the finite values of x (NaN mean if none).
MeanSe mean_se(std::span<const double> x);

/// S_c = <S^2>/<S>, its standard error by the delta method on the two sample moments:
/// var(S_c) = S_c^2 [var(S^2)/<S^2>^2 + var(S)/<S>^2 - 2 cov(S, S^2)/(<S><S^2>)] / n.
MeanSe cutoff_size(std::span<const double> s);

/// Weighted fit of log10 y on log10 x with errors se (points with y <= 0 or se <= 0 dropped).
PowerFit fit_power_means(std::span<const double> x, std::span<const double> y,
                         std::span<const double> se);

} // namespace av::analysis
