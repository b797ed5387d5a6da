#include "analysis/power_law.hpp"

#include <boost/math/tools/minima.hpp>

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

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }

/// ln(Phi(b) - Phi(a)) for a < b, using the upper tail when both are positive.
double log_normal_mass(double a, double b) {
  double m = 0;
  if (a > 0)
    m = normal_cdf(-a) - normal_cdf(-b);
  else
    m = normal_cdf(b) - normal_cdf(a);
  return m > 0 ? std::log(m) : -std::numeric_limits<double>::infinity();
}

template <class F> std::pair<double, double> brent_max(F f, double lo, double hi) {
  auto r = boost::math::tools::brent_find_minima([&](double t) { return -f(t); }, lo, hi,
                                                 kBrentBits);
  return {r.first, -r.second};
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
  return brent_max([&](double t) { return truncated_power_law_loglik(t, mean_log, lo, hi); },
                   -10.0, 10.0)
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

  // Truncated lognormal in ln x: profile over s (outer) and m (inner), both by Brent.
  const double la = std::log(lo), lb = std::log(hi), range = lb - la;
  auto ln_ll = [&](double m, double s) {
    const double quad = (mean_l2 - 2 * m * mean_l + m * m) / (2 * s * s);
    return -mean_l - std::log(s) - 0.5 * std::log(2 * std::numbers::pi) - quad -
           log_normal_mass((la - m) / s, (lb - m) / s);
  };
  auto best_m = [&](double s) {
    return brent_max([&](double m) { return ln_ll(m, s); }, la - 5 * range, lb + 5 * range);
  };
  const auto [log_s, ll_s] =
      brent_max([&](double ls) { return best_m(std::exp(ls)).second; },
                std::log(range * 1e-3), std::log(range * 1e2));
  (void)ll_s;
  const double s = std::exp(log_s);
  const double m = best_m(s).first;
  const double log_mass = log_normal_mass((la - m) / s, (lb - m) / s);
  auto ln_logn = [&](double v) {
    const double z = (std::log(v) - m) / s;
    return -std::log(v) - std::log(s) - 0.5 * std::log(2 * std::numbers::pi) - 0.5 * z * z -
           log_mass;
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
  vuong("truncated_lognormal", ln_logn, {m, s});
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
  e.ks = ks_distance(x, e.tau, lo, hi);

  // Bootstrap: mean(ln x) is sufficient, so each resample costs n draws and one Brent search.
  if (opt.bootstrap > 0) {
    std::mt19937_64 rng(opt.seed);
    std::uniform_int_distribution<std::size_t> pick(0, x.size() - 1);
    std::vector<double> taus(opt.bootstrap);
    for (auto& t : taus) {
      double s = 0;
      for (std::size_t i = 0; i < x.size(); ++i)
        s += logs[pick(rng)];
      t = truncated_power_law_mle(s / nn, lo, hi);
    }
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
