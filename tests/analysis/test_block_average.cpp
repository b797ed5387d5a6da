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
    CHECK(m.se == doctest::Approx(se_true).epsilon(0.5)); // a 20-block estimate scatters ~16%
    covered += std::abs(m.mean) < 2.09 * m.se;            // t(19) 95% quantile
  }
  CHECK(covered >= 33); // 95% intervals cover the true mean 0 in most trials
}

TEST_CASE("block averages handle short and constant series") {
  CHECK(block_means(std::vector<double>(5, 1.0), 20).empty());
  const BlockMean c = pool_blocks(block_means(std::vector<double>(100, 2.5), 20));
  CHECK(c.mean == 2.5);
  CHECK(c.se == 0.0);
  CHECK(std::isnan(pool_blocks(std::vector<double>{}).mean));
}
