#include <doctest/doctest.h>

#include "analysis/scaling.hpp"

#include <cmath>
#include <random>

using namespace av::analysis;

TEST_CASE("binned averages of T = c S^0.5 recover the exponent 0.5") {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> logs(-5.0, 3.0);
  std::lognormal_distribution<double> noise(0.0, 0.3);
  std::vector<double> s(200000), t(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    s[i] = std::pow(10.0, logs(rng));
    t[i] = 2e-4 * std::sqrt(s[i]) * noise(rng);
  }
  const BinnedAverage b = binned_average(s, t, 5);
  const PowerFit f = fit_binned(b, 1e-2, 1e2);
  REQUIRE(f.ok);
  MESSAGE("T ~ S^" << f.exponent << " [" << f.ci_lo << ", " << f.ci_hi << "] on " << f.points
                   << " bins");
  CHECK(f.points == 20);
  CHECK(std::abs(f.exponent - 0.5) < 0.01);
  CHECK(f.ci_lo < 0.5);
  CHECK(f.ci_hi > 0.5);
  // <lognormal(0, 0.3)> = exp(0.045): the prefactor is the mean, not the median.
  // 1e5 points in the window with 30% noise: the prefactor (the mean at S = 1, the window's
  // middle in log S) is known to ~0.1%; 1% is relative (the prefactor is 2e-4).
  CHECK(f.prefactor == doctest::Approx(2e-4 * std::exp(0.045)).epsilon(0.01).scale(0));
}

TEST_CASE("finite-size scaling fits recover alpha, chi and d_f from synthetic means") {
  const double alpha = 0.31, chi = 0.62, df_over_d = 0.29;
  std::mt19937_64 rng(2);
  std::normal_distribution<double> z(0.0, 1.0);
  std::vector<double> n{1024, 2048, 4096, 8192, 16384, 32768, 65536};
  std::vector<double> s, se_s, dg, se_dg, sc, se_sc;
  for (double v : n) {
    const double rel = 0.01; // 1% standard error per point, with matching scatter
    const double ms = 0.5 * std::pow(v, alpha), md = 3e-3 * std::pow(v, -chi),
                 mc = 2.0 * std::pow(v, df_over_d);
    s.push_back(ms * (1 + rel * z(rng)));
    se_s.push_back(rel * ms);
    dg.push_back(md * (1 + rel * z(rng)));
    se_dg.push_back(rel * md);
    sc.push_back(mc * (1 + rel * z(rng)));
    se_sc.push_back(rel * mc);
  }
  const PowerFit fa = fit_power_means(n, s, se_s);
  const PowerFit fc = fit_power_means(n, dg, se_dg);
  const PowerFit fd = fit_power_means(n, sc, se_sc);
  MESSAGE("alpha = " << fa.exponent << " [" << fa.ci_lo << ", " << fa.ci_hi
                     << "]  chi = " << -fc.exponent << "  d_f = " << 2 * fd.exponent);
  // Exponents are compared absolutely: 1% errors on 7 points spread over ln N in [6.9, 11.1]
  // (standard deviation 1.39) give a slope error of 0.01 / (1.39 sqrt 7) = 0.0027; 0.01 is
  // 3.7 of those (d_f = 2 x slope: twice that).
  CHECK(std::abs(fa.exponent - alpha) < 0.01);
  CHECK(std::abs(-fc.exponent - chi) < 0.01);
  CHECK(std::abs(2 * fd.exponent - 2 * df_over_d) < 0.02);
  CHECK(fa.ci_lo < alpha);
  CHECK(fa.ci_hi > alpha);
  CHECK(-fc.ci_hi < chi);
  CHECK(-fc.ci_lo > chi);
}

TEST_CASE("S_c and its delta-method error agree with a direct resampling") {
  std::mt19937_64 rng(3);
  std::exponential_distribution<double> e(1.0);
  std::vector<double> s(20000);
  for (auto& v : s)
    v = e(rng);
  const MeanSe sc = cutoff_size(s);
  // <S^2>/<S> = 2 for Exp(1); the spread below is 0.02 (1%): 4% is 4 of those.
  CHECK(sc.mean == doctest::Approx(2.0).epsilon(0.04).scale(0));
  // Spread of S_c over independent samples of the same size.
  std::vector<double> reps;
  for (int r = 0; r < 200; ++r) {
    for (auto& v : s)
      v = e(rng);
    reps.push_back(cutoff_size(s).mean);
  }
  const MeanSe spread = mean_se(reps);
  const double sd = spread.se * std::sqrt(static_cast<double>(reps.size()));
  // Relative: a standard deviation from 200 samples scatters by 1/sqrt(2 x 199) = 5%.
  CHECK(sc.se == doctest::Approx(sd).epsilon(0.2).scale(0));
  const MeanSe m = mean_se(std::vector<double>{1.0, 2.0, 3.0, std::nan("")});
  CHECK(m.n == 3);
  CHECK(m.mean == doctest::Approx(2.0));
  CHECK(m.se == doctest::Approx(1.0 / std::sqrt(3.0)));
}
