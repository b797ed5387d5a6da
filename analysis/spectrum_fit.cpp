#include "analysis/spectrum_fit.hpp"

#include "analysis/regression.hpp"

#include <boost/math/tools/minima.hpp>

#include <algorithm>
#include <cmath>
#include <map>

namespace av::analysis {

BinnedSpectrum bin_spectrum(std::span<const double> omega, std::span<const double> power,
                            int bins_per_decade) {
  std::map<long, std::pair<double, double>> acc; // bin -> (sum log omega, sum power)
  std::map<long, double> count;
  for (std::size_t k = 0; k < omega.size(); ++k) {
    if (!(omega[k] > 0) || !std::isfinite(power[k]))
      continue;
    const auto b = static_cast<long>(std::floor(std::log10(omega[k]) * bins_per_decade));
    acc[b].first += std::log(omega[k]);
    acc[b].second += power[k];
    count[b] += 1;
  }
  BinnedSpectrum s;
  for (const auto& [b, v] : acc) {
    const double n = count[b];
    s.omega.push_back(std::exp(v.first / n));
    s.power.push_back(v.second / n);
  }
  return s;
}

SpectrumFit fit_spectrum(const BinnedSpectrum& s, double w_lo, double w_hi) {
  SpectrumFit f;
  std::vector<double> x, y, lx, ly;
  for (std::size_t i = 0; i < s.omega.size(); ++i) {
    if (!(s.power[i] > 0))
      continue;
    const double a = std::log10(s.omega[i]), b = std::log10(s.power[i]);
    if (s.omega[i] >= w_lo && s.omega[i] <= w_hi) {
      x.push_back(a);
      y.push_back(b);
    }
    if (s.omega[i] <= w_hi) {
      lx.push_back(a);
      ly.push_back(b);
    }
  }
  const LineFit l = fit_line(x, y);
  f.points = l.points;
  if (l.ok && l.points >= 3) {
    f.beta = -l.slope;
    f.se = l.slope_se;
    f.ci_lo = -l.ci_hi;
    f.ci_hi = -l.ci_lo;
    f.ok = true;
  }
  if (lx.size() < 4)
    return f;
  // Residual sum of squares with log10 A profiled out (its optimum is the mean offset).
  auto rss = [&](double lwc) {
    double mean = 0;
    std::vector<double> g(lx.size());
    for (std::size_t i = 0; i < lx.size(); ++i) {
      g[i] = std::log10(1.0 + std::pow(10.0, 2.0 * (lx[i] - lwc)));
      mean += ly[i] + g[i];
    }
    mean /= static_cast<double>(lx.size());
    double r = 0;
    for (std::size_t i = 0; i < lx.size(); ++i) {
      const double d = ly[i] + g[i] - mean;
      r += d * d;
    }
    return std::make_pair(r, mean);
  };
  const double lo = lx.front() - 1.0, hi = lx.back() + 1.0;
  const auto best =
      boost::math::tools::brent_find_minima([&](double t) { return rss(t).first; }, lo, hi, 40);
  f.corner = std::pow(10.0, best.first);
  f.plateau = std::pow(10.0, rss(best.first).second);
  // A corner outside the fitted frequencies is not resolved by the data.
  f.corner_ok = best.first > lx.front() && best.first < lx.back();
  return f;
}

} // namespace av::analysis
