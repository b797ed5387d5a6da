#include <doctest/doctest.h>

#include "analysis/spectrum_fit.hpp"
#include "systems/spectrum_accumulator.hpp"

#include <cmath>
#include <numbers>
#include <random>

using namespace av::analysis;

TEST_CASE("white noise of variance s^2 gives the flat level s^2 n dt^2") {
  const std::size_t n = 256;
  const double dt = 0.1, s = 2.0;
  av::SpectrumAccumulator acc(n, dt);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> z(0.0, s);
  for (std::size_t i = 0; i < 400 * n; ++i)
    acc.push(z(rng));
  CHECK(acc.segments() == 799);
  const auto p = acc.power();
  double mean = 0;
  for (std::size_t k = 2; k + 2 < p.size(); ++k)
    mean += p[k];
  mean /= static_cast<double>(p.size() - 4);
  MESSAGE("level = " << mean << " expected " << s * s * n * dt * dt);
  // ~530 independent segments x 124 bins of exponentially distributed periodogram values: the
  // level is known to 0.4%; 1.5% is ~4 of those.
  CHECK(mean == doctest::Approx(s * s * static_cast<double>(n) * dt * dt).epsilon(0.015).scale(0));
  const auto w = acc.omega();
  CHECK(w[1] == doctest::Approx(2 * std::numbers::pi / (n * dt)).epsilon(1e-14).scale(0));
  CHECK(w.back() == doctest::Approx(std::numbers::pi / dt).epsilon(1e-14).scale(0)); // Nyquist
}

TEST_CASE("random telegraph signal: slope -2 above the corner 2 r") {
  const double r = 0.02; // switch probability per step, dt = 1
  av::SpectrumAccumulator acc(4096, 1.0);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double x = 1;
  for (std::size_t i = 0; i < 300 * 4096; ++i) {
    if (u(rng) < r)
      x = -x;
    acc.push(x);
  }
  const auto b = bin_spectrum(acc.omega(), acc.power(), 20);
  const auto f = fit_spectrum(b, 0.3, 1.0);
  // Discrete-time telegraph: corrcoef (1-2r)^k, corner -ln(1-2r) ~ 2r.
  const double corner = -std::log(1 - 2 * r);
  MESSAGE("beta = " << f.beta << " [" << f.ci_lo << ", " << f.ci_hi << "], corner = " << f.corner
                    << " expected " << corner);
  REQUIRE(f.ok);
  CHECK(std::abs(f.beta - 2.0) < 0.15);
  REQUIRE(f.corner_ok);
  // Relative (the corner is 0.04): the fit lands 2% off; 6% is three times that.
  CHECK(f.corner == doctest::Approx(corner).epsilon(0.06).scale(0));
  // Plateau: 2 * var * tau_c * T_seg / T_seg...: S(0) = dt^2 n (1+a)/(1-a) with a = 1-2r.
  const double a = 1 - 2 * r;
  CHECK(f.plateau == doctest::Approx(4096.0 * (1 + a) / (1 - a)).epsilon(0.15));
}

TEST_CASE("Brownian path: slope -2") {
  av::SpectrumAccumulator acc(2048, 0.5);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> z(0.0, 1.0);
  double x = 0;
  for (std::size_t i = 0; i < 200 * 2048; ++i) {
    x += z(rng);
    acc.push(x);
  }
  const auto f = fit_spectrum(bin_spectrum(acc.omega(), acc.power(), 10), 0.05, 1.0);
  MESSAGE("Brownian beta = " << f.beta << " [" << f.ci_lo << ", " << f.ci_hi << "]");
  CHECK(std::abs(f.beta - 2.0) < 0.1);
}

TEST_CASE("restore() reproduces the accumulator bitwise") {
  av::SpectrumAccumulator a(64, 0.1), b(64, 0.1);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> z(0.0, 1.0);
  std::vector<double> xs(1000);
  for (auto& v : xs)
    v = z(rng);
  for (std::size_t i = 0; i < 517; ++i)
    a.push(xs[i]);
  b.restore(a.partial_buffer(), a.power_sum(), a.segments(), a.pushed());
  for (std::size_t i = 517; i < xs.size(); ++i) {
    a.push(xs[i]);
    b.push(xs[i]);
  }
  CHECK(a.segments() == b.segments());
  CHECK(a.pushed() == b.pushed());
  CHECK(a.power() == b.power()); // exact equality
  CHECK_THROWS(b.restore(std::vector<double>(64), a.power_sum(), 1, 1));
  CHECK_THROWS(av::SpectrumAccumulator(63, 0.1));
}
