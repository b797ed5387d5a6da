#pragma once
/// \file power_law.hpp
/// Log-binned PDFs and power-law exponent fits on a window [x_lo, x_hi]: least squares on the
/// binned PDF (the paper's method) and the maximum-likelihood truncated power law with a
/// bootstrap interval, KS distance, Clauset x_lo scan and Vuong likelihood-ratio tests.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "analysis/regression.hpp"

namespace av::analysis {

/// A PDF normalized over all positive, finite samples, on decade-aligned logarithmic bins.
struct LogPdf {
  std::vector<double> edges;   ///< bins+1 edges, 10^(k/bins_per_decade)
  std::vector<double> centers; ///< geometric bin centers
  std::vector<double> density; ///< count / (total * width)
  std::vector<double> counts;
  std::size_t total = 0; ///< positive finite samples (the normalization)
};

/// Histogram on edges 10^(k / bins_per_decade) covering the positive samples; empty if none.
LogPdf log_pdf(std::span<const double> samples, int bins_per_decade = 10);

/// Power-law exponent tau of P(x) ~ x^-tau from a log-log line through the PDF.
struct LsqExponent {
  double tau = 0;
  double ci_lo = 0, ci_hi = 0; ///< Student-t 95% interval
  double se = 0;
  std::size_t bins = 0; ///< bins used: inside the window, non-empty
  bool ok = false;
};

/// Least squares of log10 density on log10 center over bins lying fully in [lo, hi], count > 0.
LsqExponent fit_pdf_lsq(const LogPdf& pdf, double lo, double hi);

/// Log-likelihood per sample of a truncated power law on [lo, hi] given mean(ln x).
double truncated_power_law_loglik(double tau, double mean_log, double lo, double hi);
/// CDF of the truncated power law on [lo, hi] (log form at tau = 1).
double truncated_power_law_cdf(double x, double tau, double lo, double hi);
/// The MLE tau from mean(ln x) of samples in [lo, hi] (Brent on the concave log-likelihood).
double truncated_power_law_mle(double mean_log, double lo, double hi);
/// Kolmogorov-Smirnov distance between sorted samples in [lo, hi] and the fitted CDF.
double ks_distance(std::span<const double> sorted, double tau, double lo, double hi);
/// Two-sample Kolmogorov-Smirnov distance sup |F_a - F_b| of two samples (any order); NaN if
/// either is empty.
double ks_two_sample(std::span<const double> a, std::span<const double> b);

/// Vuong normalized log-likelihood ratio power law vs an alternative on the same window.
struct VuongTest {
  std::string alternative;
  double log_ratio = 0; ///< R = sum_i [ln p_pl(x_i) - ln p_alt(x_i)]; > 0 favours the power law
  double z = 0;         ///< R / (sqrt(n) sd(l_i))
  double p_value = 1;   ///< two-sided, 2 Phi(-|z|)
  std::vector<double> alt_params; ///< exponential: {lambda}; lognormal: {mu, sigma} (of ln x)
  std::string favoured; ///< "power_law", the alternative's name, or "inconclusive" (p >= 0.1)
};

/// Options of the MLE fit.
struct MleOptions {
  std::size_t bootstrap = 1000;
  std::uint64_t seed = 20240601;
  bool scan_xlo = true;       ///< Clauset-Shalizi-Newman x_lo by minimum KS
  std::size_t min_tail = 100; ///< fewest samples a scanned window may keep
  std::size_t max_candidates = 200;
};

/// The truncated power-law fit on [lo, hi] with its diagnostics.
struct MleExponent {
  double tau = 0;
  double ci_lo = 0, ci_hi = 0; ///< bootstrap percentile 95% interval
  double ks = 0;
  std::size_t n = 0; ///< samples in the window
  std::vector<VuongTest> tests;
  // Clauset scan (x_hi fixed, x_lo free): the x_lo of minimum KS, and the fit there.
  bool scanned = false;
  double scan_xlo = 0, scan_tau = 0, scan_ks = 0;
  std::size_t scan_n = 0;
  /// false when fewer than 10 samples fall in the window, or the likelihood has no maximum
  /// inside [-10, 10] (samples piled at one end of the window)
  bool ok = false;
};

MleExponent fit_power_law_mle(std::span<const double> samples, double lo, double hi,
                              const MleOptions& opt = {});

/// Vuong tests against a truncated exponential and a truncated lognormal on [lo, hi].
std::vector<VuongTest> vuong_tests(std::span<const double> in_window, double tau, double lo,
                                   double hi);

} // namespace av::analysis
