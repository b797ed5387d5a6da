// The avalanche tracker on synthetic series finds exactly the expected events.
#include <cmath>
#include <vector>

#include <doctest/doctest.h>

#include "systems/avalanche_tracker.hpp"

using namespace av;

namespace {

/// The records are sums, differences and quotients of a few doubles: they agree to round-off.
doctest::Approx exact(double v) {
  return doctest::Approx(v).epsilon(1e-12).scale(0);
}

const std::vector<double> kSeries = {1.0, 1.1, 1.2, 1.0,  0.9, 0.95, 1.0,
                                     1.0, 0.7, 0.8, 0.75, 0.9, 0.6};

} // namespace

TEST_CASE("avalanche tracker finds exactly the expected events") {
  // Strain step 0.1, dt 1, area 4 (L = 2). Values after each step:
  //  k:     0    1    2    3    4    5     6    7    8    9    10   11   12
  //  v:    1.0  1.1  1.2  1.0  0.9  0.95  1.0  1.0  0.7  0.8  0.75 0.9  0.6
  // drop 1: k=3..4 from 1.2 (strain 0.2): S = 4*0.3, T = 0.2, M = 0.2, no earlier drop.
  // drop 2: k=8 from 1.0 (strain 0.7): S = 4*0.3, T = 0.1, M = 0.3, interval 0.7-0.4 = 0.3
  //         (k=7 has zero change: loading).
  // drop 3: k=10 from 0.8 (strain 0.9): S = 4*0.05, T = 0.1, M = 0.05, interval 0.9-0.8 = 0.1
  // drop 4: k=12 still running at the end: not reported.
  const std::vector<double>& v = kSeries;
  auto run = [&](double steady_from) {
    sys::AvalancheTracker t(4.0, 0.1, 1.0, steady_from);
    for (std::size_t k = 0; k < v.size(); ++k)
      t.push(0.1 * static_cast<double>(k), v[k]);
    return t.take();
  };
  const auto all = run(0.0);
  REQUIRE(all.size() == 3);
  CHECK(all[0].start_strain == exact(0.2));
  CHECK(all[0].size == exact(1.2));
  CHECK(all[0].duration == exact(0.2));
  CHECK(all[0].max_drop_rate == exact(0.2));
  CHECK(std::isnan(all[0].interval));
  CHECK(all[1].start_strain == exact(0.7));
  CHECK(all[1].size == exact(1.2));
  CHECK(all[1].duration == exact(0.1));
  CHECK(all[1].max_drop_rate == exact(0.3));
  CHECK(all[1].interval == exact(0.3));
  CHECK(all[2].start_strain == exact(0.9));
  CHECK(all[2].size == exact(0.2));
  CHECK(all[2].max_drop_rate == exact(0.05));
  CHECK(all[2].interval == exact(0.1));

  // Steady state from strain 0.5: the first drop is not counted, but it still ends the
  // loading stretch measured by the second one's interval.
  const auto steady = run(0.5);
  REQUIRE(steady.size() == 2);
  CHECK(steady[0].start_strain == exact(0.7));
  CHECK(steady[0].interval == exact(0.3));

  // A monotonic series has no avalanche.
  sys::AvalancheTracker t(1.0, 0.1, 1.0, 0.0);
  for (int k = 0; k < 100; ++k)
    t.push(0.1 * k, 0.01 * k);
  CHECK(t.take().empty());
}

TEST_CASE("the tracker's M is a rate per time (1/dt) and T counts strain steps") {
  // The series above at the paper's clock (dt = 0.1, strain step 1e-7) and at another one: S
  // does not depend on the clock, T = (drop steps) x strain step, M = (largest one-step drop)/dt
  // and the interval is a strain span.
  for (const auto& [strain_step, dt] : {std::pair{1e-7, 0.1}, std::pair{1e-3, 0.25}}) {
    CAPTURE(strain_step);
    CAPTURE(dt);
    sys::AvalancheTracker t(4.0, strain_step, dt, 0.0);
    for (std::size_t k = 0; k < kSeries.size(); ++k)
      t.push(strain_step * static_cast<double>(k), kSeries[k]);
    const auto all = t.take();
    REQUIRE(all.size() == 3);
    CHECK(all[0].start_strain == exact(2 * strain_step));
    CHECK(all[0].size == exact(4 * 0.3));
    CHECK(all[0].duration == exact(2 * strain_step));
    CHECK(all[0].max_drop_rate == exact(0.2 / dt));
    CHECK(all[1].size == exact(4 * 0.3));
    CHECK(all[1].duration == exact(strain_step));
    CHECK(all[1].max_drop_rate == exact(0.3 / dt));
    CHECK(all[1].interval == exact(3 * strain_step));
    CHECK(all[2].size == exact(4 * 0.05));
    CHECK(all[2].max_drop_rate == exact(0.05 / dt));
    CHECK(all[2].interval == exact(strain_step));
  }
}
