#include "analysis/regression.hpp"

#include <Eigen/Dense>
#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace av::analysis {

double t_quantile_975(std::size_t dof) {
  if (dof == 0)
    return 1.959963984540054;
  boost::math::students_t dist(static_cast<double>(dof));
  return boost::math::quantile(dist, 0.975);
}

namespace {

LineFit solve(std::span<const double> x, std::span<const double> y, std::span<const double> w,
              bool known_errors) {
  LineFit f;
  const auto n = static_cast<Eigen::Index>(x.size());
  f.points = x.size();
  if (n < 2)
    return f;
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double sw = std::sqrt(w[static_cast<std::size_t>(i)]);
    a(i, 0) = sw;
    a(i, 1) = sw * x[static_cast<std::size_t>(i)];
    b(i) = sw * y[static_cast<std::size_t>(i)];
  }
  const Eigen::Matrix2d ata = a.transpose() * a;
  if (std::abs(ata.determinant()) < 1e-300)
    return f;
  const Eigen::Vector2d p = ata.ldlt().solve(a.transpose() * b);
  const double rss = (a * p - b).squaredNorm();
  const std::size_t dof = x.size() - 2;
  Eigen::Matrix2d cov = ata.inverse();
  if (known_errors) {
    f.chi2_reduced = dof > 0 ? rss / static_cast<double>(dof) : 0.0;
    cov *= std::max(1.0, f.chi2_reduced);
  } else {
    f.chi2_reduced = dof > 0 ? rss / static_cast<double>(dof) : 0.0;
    cov *= f.chi2_reduced;
  }
  f.intercept = p(0);
  f.slope = p(1);
  f.intercept_se = std::sqrt(std::max(0.0, cov(0, 0)));
  f.slope_se = std::sqrt(std::max(0.0, cov(1, 1)));
  const double t = t_quantile_975(dof);
  f.ci_lo = f.slope - t * f.slope_se;
  f.ci_hi = f.slope + t * f.slope_se;
  f.ok = std::isfinite(f.slope);
  return f;
}

} // namespace

LineFit fit_line(std::span<const double> x, std::span<const double> y) {
  std::vector<double> w(x.size(), 1.0);
  return solve(x, y, w, false);
}

LineFit fit_line_weighted(std::span<const double> x, std::span<const double> y,
                          std::span<const double> sy) {
  std::vector<double> w(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    w[i] = sy[i] > 0 ? 1.0 / (sy[i] * sy[i]) : 0.0;
  return solve(x, y, w, true);
}

} // namespace av::analysis
