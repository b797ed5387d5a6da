#include "analysis/scaling.hpp"

#include "analysis/regression.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace av::analysis {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

PowerFit from_line(const LineFit& f) {
  PowerFit p;
  p.points = f.points;
  if (!f.ok)
    return p;
  p.exponent = f.slope;
  p.prefactor = std::pow(10.0, f.intercept);
  p.se = f.slope_se;
  p.ci_lo = f.ci_lo;
  p.ci_hi = f.ci_hi;
  p.chi2_reduced = f.chi2_reduced;
  p.ok = true;
  return p;
}
} // namespace

BinnedAverage binned_average(std::span<const double> x, std::span<const double> y,
                             int bins_per_decade) {
  BinnedAverage b;
  double mn = std::numeric_limits<double>::infinity(), mx = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x[i] > 0 && std::isfinite(x[i]) && std::isfinite(y[i])) {
      mn = std::min(mn, x[i]);
      mx = std::max(mx, x[i]);
    }
  if (!(mx > 0))
    return b;
  const double bpd = bins_per_decade;
  const auto k0 = static_cast<long>(std::floor(std::log10(mn) * bpd));
  const auto k1 = static_cast<long>(std::floor(std::log10(mx) * bpd)) + 1;
  const auto nb = static_cast<std::size_t>(k1 - k0);
  b.edges.resize(nb + 1);
  for (std::size_t i = 0; i <= nb; ++i)
    b.edges[i] = std::pow(10.0, static_cast<double>(k0 + static_cast<long>(i)) / bpd);
  std::vector<double> s1(nb, 0.0), s2(nb, 0.0);
  b.count.assign(nb, 0.0);
  for (std::size_t j = 0; j < x.size(); ++j) {
    if (!(x[j] > 0 && std::isfinite(x[j]) && std::isfinite(y[j])))
      continue;
    auto i = std::clamp(static_cast<long>(std::floor(std::log10(x[j]) * bpd)) - k0, 0L,
                        static_cast<long>(nb) - 1);
    while (i > 0 && x[j] < b.edges[static_cast<std::size_t>(i)])
      --i;
    while (i + 1 < static_cast<long>(nb) && x[j] >= b.edges[static_cast<std::size_t>(i) + 1])
      ++i;
    const auto u = static_cast<std::size_t>(i);
    b.count[u] += 1;
    s1[u] += y[j];
    s2[u] += y[j] * y[j];
  }
  b.centers.resize(nb);
  b.mean_y.assign(nb, kNaN);
  b.se_y.assign(nb, kNaN);
  for (std::size_t i = 0; i < nb; ++i) {
    b.centers[i] = std::sqrt(b.edges[i] * b.edges[i + 1]);
    const double n = b.count[i];
    if (n < 1)
      continue;
    const double m = s1[i] / n;
    b.mean_y[i] = m;
    if (n >= 2) {
      const double var = std::max(0.0, (s2[i] - n * m * m) / (n - 1));
      b.se_y[i] = std::sqrt(var / n);
    }
  }
  return b;
}

PowerFit fit_binned(const BinnedAverage& b, double lo, double hi) {
  std::vector<double> x, y, sy;
  const double tol = 1e-9;
  for (std::size_t i = 0; i < b.count.size(); ++i) {
    if (b.count[i] < 2 || !(b.mean_y[i] > 0) || !(b.se_y[i] >= 0))
      continue;
    if (b.edges[i] < lo * (1 - tol) || b.edges[i + 1] > hi * (1 + tol))
      continue;
    x.push_back(b.centers[i]);
    y.push_back(b.mean_y[i]);
    sy.push_back(b.se_y[i]);
  }
  return fit_power_means(x, y, sy);
}

MeanSe mean_se(std::span<const double> x) {
  MeanSe r;
  double s1 = 0, s2 = 0;
  for (double v : x)
    if (std::isfinite(v)) {
      s1 += v;
      s2 += v * v;
      ++r.n;
    }
  if (r.n == 0) {
    r.mean = r.se = kNaN;
    return r;
  }
  const double n = static_cast<double>(r.n);
  r.mean = s1 / n;
  r.se = r.n > 1 ? std::sqrt(std::max(0.0, (s2 - n * r.mean * r.mean) / (n - 1)) / n) : kNaN;
  return r;
}

MeanSe cutoff_size(std::span<const double> s) {
  MeanSe r;
  double m1 = 0, m2 = 0;
  for (double v : s)
    if (std::isfinite(v)) {
      m1 += v;
      m2 += v * v;
      ++r.n;
    }
  if (r.n < 2 || m1 <= 0) {
    r.mean = r.se = kNaN;
    return r;
  }
  const double n = static_cast<double>(r.n);
  m1 /= n;
  m2 /= n;
  double v11 = 0, v22 = 0, v12 = 0;
  for (double v : s)
    if (std::isfinite(v)) {
      const double a = v - m1, c = v * v - m2;
      v11 += a * a;
      v22 += c * c;
      v12 += a * c;
    }
  v11 /= n - 1;
  v22 /= n - 1;
  v12 /= n - 1;
  r.mean = m2 / m1;
  const double rel = v22 / (m2 * m2) + v11 / (m1 * m1) - 2 * v12 / (m1 * m2);
  r.se = r.mean * std::sqrt(std::max(0.0, rel) / n);
  return r;
}

PowerFit fit_power_means(std::span<const double> x, std::span<const double> y,
                         std::span<const double> se) {
  std::vector<double> lx, ly, ls;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] > 0 && y[i] > 0 && se[i] > 0 && std::isfinite(se[i])))
      continue;
    lx.push_back(std::log10(x[i]));
    ly.push_back(std::log10(y[i]));
    ls.push_back(se[i] / (y[i] * std::numbers::ln10)); // error of log10 y
  }
  return from_line(fit_line_weighted(lx, ly, ls));
}

} // namespace av::analysis
