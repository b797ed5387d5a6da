#pragma once
/// \file regression.hpp
/// Straight-line fits in log-log space with standard errors and 95% intervals.

#include <cstddef>
#include <span>

namespace av::analysis {

/// y = intercept + slope x, with the slope's standard error and its 95% interval.
struct LineFit {
  double slope = 0, intercept = 0;
  double slope_se = 0, intercept_se = 0;
  double ci_lo = 0, ci_hi = 0; ///< 95% interval of the slope
  std::size_t points = 0;
  double chi2_reduced = 0; ///< weighted fits: chi^2 / (points - 2); unweighted: residual variance
  bool ok = false;         ///< false with fewer than 2 usable points
};

/// Ordinary least squares. The 95% interval uses Student's t with points-2 degrees of freedom
/// (1.96 sigma cannot be justified on the ~10-40 points of a log-binned PDF).
LineFit fit_line(std::span<const double> x, std::span<const double> y);

/// Weighted least squares with known errors `sy` on y (weights 1/sy^2). The parameter covariance
/// (X^T W X)^-1 is inflated by max(1, chi^2_reduced) so that under-estimated errors do not give
/// over-confident intervals; the interval uses t with points-2 dof, or 1.96 with two points.
LineFit fit_line_weighted(std::span<const double> x, std::span<const double> y,
                          std::span<const double> sy);

/// Two-sided 95% quantile of Student's t with `dof` degrees of freedom (1.96 for dof = 0).
double t_quantile_975(std::size_t dof);

} // namespace av::analysis
