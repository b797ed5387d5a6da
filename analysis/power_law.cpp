#include "analysis/power_law.hpp"

#include <boost/math/tools/minima.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace av::analysis {

namespace {

constexpr int kBrentBits = 40;

/// ln(expm1(s)/s), stable for all s (the normalization of exponential-family truncations).
double log_expm1_over(double s) {
  if (std::abs(s) < 1e-8)
    return 0.5 * s;
  if (s > 0)
    return s + std::log(-std::expm1(-s)) - std::log(s);
  return std::log(std::expm1(s) / s);
}

/// expm1(c u)/c with its c -> 0 limit u.
double expm1_over(double c, double u) {
  return std::abs(c * u) < 1e-12 ? u : std::expm1(c * u) / c;
}

template <class F> std::pair<double, double> brent_max(F f, double lo, double hi) {
  auto r =
      boost::math::tools::brent_find_minima([&](double t) { return -f(t); }, lo, hi, kBrentBits);
  return {r.first, -r.second};
}

struct LognormalFit {
  double m = 0, s = 0; ///< of ln x
  double log_norm = 0; ///< ln of int_lo^hi exp(-(ln x - m)^2 / 2 s^2) dx / x
  bool finite_sigma = false;
};

/// Moments E[u^k], k = 0..4 of exp(t1 u + t2 u^2) on [-1, 1] (trapezoid, log-sum-exp shift).
struct FamilyMoments {
  double log_z = 0, e1 = 0, e2 = 0, e3 = 0, e4 = 0;
};

FamilyMoments family_moments(double t1, double t2) {
  constexpr int kGrid = 4096;
  const double h = 2.0 / kGrid;
  double shift = -std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kGrid; ++i) {
    const double u = -1.0 + h * i;
    shift = std::max(shift, t1 * u + t2 * u * u);
  }
  double z = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  for (int i = 0; i <= kGrid; ++i) {
    const double u = -1.0 + h * i;
    const double w = (i == 0 || i == kGrid ? 0.5 : 1.0) * std::exp(t1 * u + t2 * u * u - shift);
    z += w;
    s1 += w * u;
    s2 += w * u * u;
    s3 += w * u * u * u;
    s4 += w * u * u * u * u;
  }
  return {std::log(z * h) + shift, s1 / z, s2 / z, s3 / z, s4 / z};
}

LognormalFit fit_truncated_lognormal(double mean_l, double mean_l2, double lo, double hi) {
  const double c = 0.5 * (std::log(lo) + std::log(hi)), half = 0.5 * std::log(hi / lo);
  // Sufficient statistics in u.
  const double mu1 = (mean_l - c) / half;
  const double mu2 = (mean_l2 - 2 * c * mean_l + c * c) / (half * half);
  auto ll = [&](double t1, double t2) {
    return t1 * mu1 + t2 * mu2 - family_moments(t1, t2).log_z;
  };
  double t1 = 0, t2 = 0;
  for (int it = 0; it < 200; ++it) {
    const FamilyMoments f = family_moments(t1, t2);
    const double g1 = mu1 - f.e1, g2 = mu2 - f.e2;
    // Newton: the Hessian is minus the covariance of (u, u^2).
    const double c11 = f.e2 - f.e1 * f.e1, c12 = f.e3 - f.e1 * f.e2, c22 = f.e4 - f.e2 * f.e2;
    const double det = c11 * c22 - c12 * c12;
    if (!(det > 0))
      break;
    double d1 = (c22 * g1 - c12 * g2) / det, d2 = (c11 * g2 - c12 * g1) / det;
    const double base = ll(t1, t2);
    double step = 1.0;
    while (step > 1e-6 && !(ll(t1 + step * d1, t2 + step * d2) >= base))
      step *= 0.5;
    t1 += step * d1;
    t2 += step * d2;
    if (std::abs(step * d1) + std::abs(step * d2) < 1e-10)
      break;
  }
  LognormalFit r;
  if (!(t2 < 0))
    return r; // the best "lognormal" is the power law (sigma -> infinity)
  r.finite_sigma = true;
  const double su = std::sqrt(-0.5 / t2), um = -t1 / (2 * t2);
  r.m = c + half * um;
  r.s = half * su;
  // ln int exp(-(l - m)^2 / 2 s^2) dl over [ln lo, ln hi] = ln(half) + log_z - t2 um^2 (completing
  // the square: t1 u + t2 u^2 = t2 (u - um)^2 - t2 um^2).
  r.log_norm = std::log(half) + family_moments(t1, t2).log_z + t2 * um * um;
  return r;
}

} // namespace

LogPdf log_pdf(std::span<const double> samples, int bins_per_decade) {
  LogPdf pdf;
  double mn = std::numeric_limits<double>::infinity(), mx = 0;
  for (double x : samples)
    if (x > 0 && std::isfinite(x)) {
      mn = std::min(mn, x);
      mx = std::max(mx, x);
      ++pdf.total;
    }
  if (pdf.total == 0)
    return pdf;
  const double b = bins_per_decade;
  const auto k0 = static_cast<long>(std::floor(std::log10(mn) * b));
  const auto k1 = static_cast<long>(std::floor(std::log10(mx) * b)) + 1;
  const auto nb = static_cast<std::size_t>(k1 - k0);
  pdf.edges.resize(nb + 1);
  for (std::size_t i = 0; i <= nb; ++i)
    pdf.edges[i] = std::pow(10.0, static_cast<double>(k0 + static_cast<long>(i)) / b);
  pdf.counts.assign(nb, 0.0);
  for (double x : samples) {
    if (!(x > 0 && std::isfinite(x)))
      continue;
    auto i = static_cast<long>(std::floor(std::log10(x) * b)) - k0;
    i = std::clamp(i, 0L, static_cast<long>(nb) - 1);
    // guard the rounding of log10 at the edges
    while (i > 0 && x < pdf.edges[static_cast<std::size_t>(i)])
      --i;
    while (i + 1 < static_cast<long>(nb) && x >= pdf.edges[static_cast<std::size_t>(i) + 1])
      ++i;
    pdf.counts[static_cast<std::size_t>(i)] += 1;
  }
  pdf.centers.resize(nb);
  pdf.density.resize(nb);
  for (std::size_t i = 0; i < nb; ++i) {
    pdf.centers[i] = std::sqrt(pdf.edges[i] * pdf.edges[i + 1]);
    pdf.density[i] =
        pdf.counts[i] / (static_cast<double>(pdf.total) * (pdf.edges[i + 1] - pdf.edges[i]));
  }
  return pdf;
}

LsqExponent fit_pdf_lsq(const LogPdf& pdf, double lo, double hi) {
  LsqExponent e;
  std::vector<double> x, y;
  const double tol = 1e-9; // edges computed by pow() may miss a decade boundary by an ulp
  for (std::size_t i = 0; i < pdf.counts.size(); ++i) {
    if (pdf.counts[i] <= 0)
      continue;
    if (pdf.edges[i] < lo * (1 - tol) || pdf.edges[i + 1] > hi * (1 + tol))
      continue;
    x.push_back(std::log10(pdf.centers[i]));
    y.push_back(std::log10(pdf.density[i]));
  }
  e.bins = x.size();
  if (x.size() < 3)
    return e;
  const LineFit f = fit_line(x, y);
  if (!f.ok)
    return e;
  e.tau = -f.slope;
  e.se = f.slope_se;
  e.ci_lo = -f.ci_hi;
  e.ci_hi = -f.ci_lo;
  e.ok = true;
  return e;
}

double truncated_power_law_loglik(double tau, double mean_log, double lo, double hi) {
  const double c = 1.0 - tau;
  const double r = std::log(hi / lo);
  // Z = int_lo^hi x^-tau dx = lo^c * r * expm1(c r)/(c r)
  const double log_z = c * std::log(lo) + std::log(r) + log_expm1_over(c * r);
  return -tau * mean_log - log_z;
}

double truncated_power_law_cdf(double x, double tau, double lo, double hi) {
  if (x <= lo)
    return 0;
  if (x >= hi)
    return 1;
  const double c = 1.0 - tau;
  return expm1_over(c, std::log(x / lo)) / expm1_over(c, std::log(hi / lo));
}

double truncated_power_law_mle(double mean_log, double lo, double hi) {
  // The log-likelihood is concave in tau; [-10, 10] brackets every exponent of interest.
  return brent_max([&](double t) { return truncated_power_law_loglik(t, mean_log, lo, hi); }, -10.0,
                   10.0)
      .first;
}

double ks_distance(std::span<const double> sorted, double tau, double lo, double hi) {
  const double n = static_cast<double>(sorted.size());
  double d = 0;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const double f = truncated_power_law_cdf(sorted[i], tau, lo, hi);
    d = std::max({d, static_cast<double>(i + 1) / n - f, f - static_cast<double>(i) / n});
  }
  return d;
}

std::vector<VuongTest> vuong_tests(std::span<const double> x, double tau, double lo, double hi) {
  std::vector<VuongTest> out;
  const std::size_t n = x.size();
  if (n < 10)
    return out;
  double mean_x = 0, mean_l = 0, mean_l2 = 0;
  for (double v : x) {
    const double l = std::log(v);
    mean_x += v;
    mean_l += l;
    mean_l2 += l * l;
  }
  mean_x /= static_cast<double>(n);
  mean_l /= static_cast<double>(n);
  mean_l2 /= static_cast<double>(n);
  const double w = hi - lo;
  const double c = 1.0 - tau;
  const double log_z_pl =
      c * std::log(lo) + std::log(std::log(hi / lo)) + log_expm1_over(c * std::log(hi / lo));
  auto ln_pl = [&](double v) { return -tau * std::log(v) - log_z_pl; };

  // Truncated exponential p = exp(-lambda (x - lo)) / h, h = w * expm1(-q)/(-q), q = lambda w.
  auto exp_ll = [&](double q) {
    const double lambda = q / w;
    return -lambda * (mean_x - lo) - (std::log(w) + log_expm1_over(-q));
  };
  const double q = brent_max(exp_ll, -700.0, 700.0).first;
  const double lambda = q / w;
  const double log_h = std::log(w) + log_expm1_over(-q);
  auto ln_exp = [&](double v) { return -lambda * (v - lo) - log_h; };

  // Truncated lognormal, fitted as the exponential family exp(t1 u + t2 u^2) in
  // u = (ln x - centre)/half on [-1, 1]: its log-likelihood is concave, so Newton converges.
  // t2 <= 0 keeps it a lognormal (t2 = 0 is the power law itself, which then ties).
  const LognormalFit ln_fit = fit_truncated_lognormal(mean_l, mean_l2, lo, hi);
  auto ln_logn = [&](double v) {
    const double z = (std::log(v) - ln_fit.m) / ln_fit.s;
    return ln_fit.finite_sigma ? -std::log(v) - 0.5 * z * z - ln_fit.log_norm
                               : ln_pl(v); // the sigma -> infinity limit is the power law
  };

  auto vuong = [&](const std::string& name, auto&& ln_alt, std::vector<double> params) {
    VuongTest t;
    t.alternative = name;
    t.alt_params = std::move(params);
    double sum = 0, sum2 = 0;
    for (double v : x) {
      const double d = ln_pl(v) - ln_alt(v);
      sum += d;
      sum2 += d * d;
    }
    const double nn = static_cast<double>(n);
    const double var = std::max(0.0, sum2 / nn - (sum / nn) * (sum / nn));
    t.log_ratio = sum;
    t.z = var > 0 ? sum / std::sqrt(nn * var) : 0.0;
    t.p_value = std::erfc(std::abs(t.z) / std::numbers::sqrt2);
    t.favoured = t.p_value >= 0.1 ? "inconclusive" : (sum > 0 ? "power_law" : name);
    out.push_back(std::move(t));
  };
  vuong("truncated_exponential", ln_exp, {lambda});
  vuong("truncated_lognormal", ln_logn, {ln_fit.m, ln_fit.s});
  return out;
}

MleExponent fit_power_law_mle(std::span<const double> samples, double lo, double hi,
                              const MleOptions& opt) {
  MleExponent e;
  std::vector<double> x;
  for (double v : samples)
    if (v >= lo && v <= hi && std::isfinite(v))
      x.push_back(v);
  std::sort(x.begin(), x.end());
  e.n = x.size();
  if (x.size() < 10)
    return e;
  std::vector<double> logs(x.size());
  std::transform(x.begin(), x.end(), logs.begin(), [](double v) { return std::log(v); });
  double sum_log = 0;
  for (double l : logs)
    sum_log += l;
  const double nn = static_cast<double>(x.size());
  e.tau = truncated_power_law_mle(sum_log / nn, lo, hi);
  // A maximum on the bracket's edge is no maximum: the samples pile up at one end of the window
  // (a few discrete durations, say), and no power law fits them.
  if (std::abs(e.tau) > 9.99)
    return e;
  e.ks = ks_distance(x, e.tau, lo, hi);

  // Bootstrap: mean(ln x) is sufficient, so each resample costs n draws and one Brent search.
  // Replicate r draws from its own engine seeded by (seed, r): reproducible for any thread count.
  if (opt.bootstrap > 0) {
    std::vector<double> taus(opt.bootstrap);
    tbb::parallel_for(std::size_t{0}, opt.bootstrap, [&](std::size_t r) {
      std::seed_seq sq{static_cast<std::uint32_t>(opt.seed),
                       static_cast<std::uint32_t>(opt.seed >> 32), static_cast<std::uint32_t>(r)};
      std::mt19937_64 rng(sq);
      std::uniform_int_distribution<std::size_t> pick(0, x.size() - 1);
      double s = 0;
      for (std::size_t i = 0; i < x.size(); ++i)
        s += logs[pick(rng)];
      taus[r] = truncated_power_law_mle(s / nn, lo, hi);
    });
    std::sort(taus.begin(), taus.end());
    auto q = [&](double p) {
      const double pos = p * static_cast<double>(taus.size() - 1);
      const auto i = static_cast<std::size_t>(pos);
      const double f = pos - static_cast<double>(i);
      return i + 1 < taus.size() ? taus[i] * (1 - f) + taus[i + 1] * f : taus[i];
    };
    e.ci_lo = q(0.025);
    e.ci_hi = q(0.975);
  } else {
    e.ci_lo = e.ci_hi = e.tau;
  }
  e.tests = vuong_tests(x, e.tau, lo, hi);

  if (opt.scan_xlo && x.size() > opt.min_tail) {
    // Suffix sums of ln x give each candidate window's MLE in O(1); KS costs O(tail).
    std::vector<double> suffix(x.size() + 1, 0.0);
    for (std::size_t i = x.size(); i-- > 0;)
      suffix[i] = suffix[i + 1] + logs[i];
    const std::size_t last = x.size() - opt.min_tail;
    const std::size_t step = std::max<std::size_t>(1, (last + 1) / opt.max_candidates);
    e.scan_ks = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i <= last; i += step) {
      if (i > 0 && x[i] == x[i - 1])
        continue;
      const double a = x[i];
      if (!(a < hi))
        break;
      const std::size_t m = x.size() - i;
      const double t = truncated_power_law_mle(suffix[i] / static_cast<double>(m), a, hi);
      const double d = ks_distance(std::span(x).subspan(i), t, a, hi);
      if (d < e.scan_ks) {
        e.scan_ks = d;
        e.scan_xlo = a;
        e.scan_tau = t;
        e.scan_n = m;
      }
    }
    e.scanned = std::isfinite(e.scan_ks);
  }
  e.ok = std::isfinite(e.tau);
  return e;
}

} // namespace av::analysis

namespace av::analysis {

double ks_two_sample(std::span<const double> a_in, std::span<const double> b_in) {
  if (a_in.empty() || b_in.empty())
    return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> a(a_in.begin(), a_in.end()), b(b_in.begin(), b_in.end());
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  std::size_t i = 0, j = 0;
  double d = 0;
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  while (i < a.size() && j < b.size()) {
    const double x = std::min(a[i], b[j]);
    while (i < a.size() && a[i] <= x)
      ++i;
    while (j < b.size() && b[j] <= x)
      ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / na - static_cast<double>(j) / nb));
  }
  return d;
}

} // namespace av::analysis
