// Block averages: the error bar of a correlated series is its true standard error.
#include <cmath>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include "analysis/block_average.hpp"

using namespace av::analysis;

TEST_CASE("block averages of an AR(1) series give its true standard error") {
  // x_k = a x_{k-1} + noise: correlation time 1/(1-a); var of the mean ~ s^2 (1+a)/(1-a) / n.
  const double a = 0.95, s = 1.0;
  const std::size_t n = 200000;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, s);
  int covered = 0;
  double ratio_sum = 0;
  const int trials = 40;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> x(n);
    double v = 0;
    for (auto& e : x)
      e = v = a * v + g(rng);
    const BlockMean m = pool_blocks(block_means(x, default_blocks));
    const double var_x = s * s / (1 - a * a);
    const double se_true = std::sqrt(var_x * (1 + a) / (1 - a) / static_cast<double>(n));
    CHECK(m.blocks == default_blocks);
    // Relative: a 20-block estimate scatters by 1/sqrt(2 x 19) = 16%; 50% is 3 of those.
    CHECK(m.se == doctest::Approx(se_true).epsilon(0.5).scale(0));
    ratio_sum += m.se / se_true;
    covered += std::abs(m.mean) < 2.09 * m.se; // t(19) 95% quantile
  }
  CHECK(covered >= 33); // 95% intervals cover the true mean 0 in most trials
  // The average over the trials is unbiased: 16% / sqrt(40) = 2.5% of scatter, plus the blocks'
  // own bias (a correlation time of 20 steps against blocks of 10^4: 0.4%); 8% is 3 of those.
  CHECK(ratio_sum / trials == doctest::Approx(1.0).epsilon(0.08).scale(0));
}

TEST_CASE("block averages handle short and constant series") {
  CHECK(block_means(std::vector<double>(5, 1.0), 20).empty());
  const BlockMean c = pool_blocks(block_means(std::vector<double>(100, 2.5), 20));
  CHECK(c.mean == 2.5);
  CHECK(c.se == 0.0);
  CHECK(std::isnan(pool_blocks(std::vector<double>{}).mean));
}
