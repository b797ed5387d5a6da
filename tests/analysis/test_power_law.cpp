#include <doctest/doctest.h>

#include "analysis/power_law.hpp"
#include "synthetic_run.hpp"

#include <cmath>
#include <random>

using namespace av::analysis;
using av::analysis::testing::sample_truncated_power_law;

TEST_CASE("MLE and LSQ recover tau = 1.33 of a truncated power law on [1e-4, 1]") {
  const auto x = sample_truncated_power_law(100000, 1.33, 1e-4, 1.0, 12345);
  MleOptions opt;
  opt.bootstrap = 400;
  const MleExponent mle = fit_power_law_mle(x, 1e-4, 1.0, opt);
  REQUIRE(mle.ok);
  MESSAGE("MLE tau = " << mle.tau << " [" << mle.ci_lo << ", " << mle.ci_hi << "], KS = " << mle.ks
                       << ", Clauset x_lo = " << mle.scan_xlo << " tau = " << mle.scan_tau);
  CHECK(mle.n == x.size());
  CHECK(std::abs(mle.tau - 1.33) < 0.02);
  CHECK(mle.ci_lo < 1.33);
  CHECK(mle.ci_hi > 1.33);
  CHECK(mle.ci_hi - mle.ci_lo < 0.05); // an interval, not a shrug
  // KS of a correct model: of order 1/sqrt(n).
  CHECK(mle.ks < 5.0 / std::sqrt(static_cast<double>(x.size())));

  const LogPdf pdf = log_pdf(x, 10);
  const LsqExponent lsq = fit_pdf_lsq(pdf, 1e-4, 1.0);
  REQUIRE(lsq.ok);
  MESSAGE("LSQ tau = " << lsq.tau << " [" << lsq.ci_lo << ", " << lsq.ci_hi << "] on " << lsq.bins
                       << " bins");
  CHECK(lsq.bins == 40);
  CHECK(std::abs(lsq.tau - 1.33) < 0.05);

  // Power law against its alternatives on its own data: the exponential loses clearly; the
  // lognormal nests the power law as sigma -> infinity, so at best it ties (Clauset et al.).
  REQUIRE(mle.tests.size() == 2);
  for (const auto& t : mle.tests)
    MESSAGE(t.alternative << ": R = " << t.log_ratio << " z = " << t.z << " p = " << t.p_value);
  CHECK(mle.tests[0].log_ratio > 0);
  CHECK(mle.tests[0].favoured == "power_law");
  CHECK(mle.tests[1].favoured != "truncated_lognormal");
  CHECK(std::isfinite(mle.tests[1].log_ratio));
}

TEST_CASE("the PDF is normalized and its bins are decade aligned") {
  const auto x = sample_truncated_power_law(20000, 1.5, 1e-3, 10.0, 7);
  const LogPdf pdf = log_pdf(x, 5);
  double integral = 0;
  for (std::size_t i = 0; i < pdf.density.size(); ++i)
    integral += pdf.density[i] * (pdf.edges[i + 1] - pdf.edges[i]);
  CHECK(integral == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(pdf.edges.front() == doctest::Approx(1e-3).epsilon(1e-12).scale(0));
  CHECK(pdf.total == x.size());
}

TEST_CASE("tau = 1 uses the logarithmic normalization") {
  const auto x = sample_truncated_power_law(50000, 1.0, 1e-3, 1.0, 99);
  MleOptions opt;
  opt.bootstrap = 100;
  opt.scan_xlo = false;
  const MleExponent mle = fit_power_law_mle(x, 1e-3, 1.0, opt);
  CHECK(std::abs(mle.tau - 1.0) < 0.02);
  CHECK(truncated_power_law_cdf(std::sqrt(1e-3), 1.0, 1e-3, 1.0) == doctest::Approx(0.5));
  // The log-likelihood is continuous through tau = 1.
  const double m = -3.0;
  CHECK(truncated_power_law_loglik(1.0, m, 1e-3, 1.0) ==
        doctest::Approx(truncated_power_law_loglik(1.0 + 1e-7, m, 1e-3, 1.0)).epsilon(1e-6));
}

TEST_CASE("the bootstrap is reproducible with a fixed seed") {
  const auto x = sample_truncated_power_law(5000, 1.2, 1e-4, 1.0, 3);
  MleOptions opt;
  opt.bootstrap = 200;
  opt.scan_xlo = false;
  const auto a = fit_power_law_mle(x, 1e-4, 1.0, opt);
  const auto b = fit_power_law_mle(x, 1e-4, 1.0, opt);
  CHECK(a.ci_lo == b.ci_lo);
  CHECK(a.ci_hi == b.ci_hi);
}

TEST_CASE("exponential data: the likelihood ratio favours the truncated exponential") {
  std::mt19937_64 rng(5);
  std::exponential_distribution<double> e(8.0);
  std::vector<double> x;
  while (x.size() < 20000) {
    const double v = 0.01 + e(rng);
    if (v <= 1.0)
      x.push_back(v);
  }
  MleOptions opt;
  opt.bootstrap = 50;
  opt.scan_xlo = false;
  const auto mle = fit_power_law_mle(x, 0.01, 1.0, opt);
  REQUIRE(mle.tests.size() == 2);
  CHECK(mle.tests[0].alternative == "truncated_exponential");
  CHECK(mle.tests[0].log_ratio < 0);
  CHECK(mle.tests[0].favoured == "truncated_exponential");
  // Relative: the rate of 2e4 exponential samples is known to 1/sqrt(2e4) = 0.7%; 3% is 4 of those.
  CHECK(mle.tests[0].alt_params[0] == doctest::Approx(8.0).epsilon(0.03).scale(0));
}

TEST_CASE("lognormal data: the likelihood ratio favours the truncated lognormal") {
  std::mt19937_64 rng(6);
  std::lognormal_distribution<double> ln(std::log(0.01), 1.0);
  std::vector<double> x;
  while (x.size() < 20000) {
    const double v = ln(rng);
    if (v >= 1e-4 && v <= 1.0)
      x.push_back(v);
  }
  MleOptions opt;
  opt.bootstrap = 50;
  opt.scan_xlo = false;
  const auto mle = fit_power_law_mle(x, 1e-4, 1.0, opt);
  REQUIRE(mle.tests.size() == 2);
  CHECK(mle.tests[1].alternative == "truncated_lognormal");
  CHECK(mle.tests[1].favoured == "truncated_lognormal");
  // Relative: 2e4 samples of a lognormal truncated at about +-2.3 sigma fix its location to
  // ~0.01 (0.2% of ln 0.01) and its width to ~0.75%; the bounds are ~4 of those.
  CHECK(mle.tests[1].alt_params[0] == doctest::Approx(std::log(0.01)).epsilon(0.01).scale(0));
  CHECK(mle.tests[1].alt_params[1] == doctest::Approx(1.0).epsilon(0.03).scale(0));
}

TEST_CASE("the Clauset scan finds the start of the power law") {
  // A flat plateau on [1e-4, 1e-2] under a power law on [1e-2, 1] (the paper's small-S plateau).
  auto x = sample_truncated_power_law(30000, 1.5, 1e-2, 1.0, 11);
  const auto flat = sample_truncated_power_law(3000, 0.0, 1e-4, 1e-2, 12);
  x.insert(x.end(), flat.begin(), flat.end());
  MleOptions opt;
  opt.bootstrap = 0;
  const auto mle = fit_power_law_mle(x, 1e-4, 1.0, opt);
  REQUIRE(mle.scanned);
  MESSAGE("x_lo = " << mle.scan_xlo << " tau = " << mle.scan_tau << " KS = " << mle.scan_ks);
  CHECK(mle.scan_xlo > 0.5e-2);
  CHECK(mle.scan_xlo < 2e-2);
  CHECK(std::abs(mle.scan_tau - 1.5) < 0.05);
}

TEST_CASE("samples piled at one end of the window have no power-law MLE") {
  // A few discrete durations at the top of the window (T at a coarse strain step): the
  // likelihood grows towards tau -> -infinity, and the fit says it has no maximum.
  std::vector<double> x(200, 9.5e-5);
  for (std::size_t i = 0; i < 20; ++i)
    x.push_back(1e-4);
  const MleExponent e = fit_power_law_mle(x, 1e-6, 1e-4, {.bootstrap = 10});
  CHECK(e.n == x.size());
  CHECK_FALSE(e.ok);
}
