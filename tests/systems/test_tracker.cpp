// The avalanche tracker on synthetic series finds exactly the expected events.
#include <cmath>
#include <vector>

#include <doctest/doctest.h>

#include "systems/avalanche_tracker.hpp"

using namespace av;

TEST_CASE("avalanche tracker finds exactly the expected events") {
  // Strain step 0.1, dt 1, area 4 (L = 2). Values after each step:
  //  k:     0    1    2    3    4    5     6    7    8    9    10   11   12
  //  v:    1.0  1.1  1.2  1.0  0.9  0.95  1.0  1.0  0.7  0.8  0.75 0.9  0.6
  // drop 1: k=3..4 from 1.2 (strain 0.2): S = 4*0.3, T = 0.2, M = 0.2, no earlier drop.
  // drop 2: k=8 from 1.0 (strain 0.7): S = 4*0.3, T = 0.1, M = 0.3, interval 0.7-0.4 = 0.3
  //         (k=7 has zero change: loading).
  // drop 3: k=10 from 0.8 (strain 0.9): S = 4*0.05, T = 0.1, M = 0.05, interval 0.9-0.8 = 0.1
  // drop 4: k=12 still running at the end: not reported.
  const std::vector<double> v = {1.0, 1.1, 1.2, 1.0, 0.9, 0.95, 1.0, 1.0, 0.7, 0.8, 0.75, 0.9, 0.6};
  auto run = [&](double steady_from) {
    sys::AvalancheTracker t(4.0, 0.1, 1.0, steady_from);
    for (std::size_t k = 0; k < v.size(); ++k)
      t.push(0.1 * static_cast<double>(k), v[k]);
    return t.take();
  };
  const auto all = run(0.0);
  REQUIRE(all.size() == 3);
  CHECK(all[0].start_strain == doctest::Approx(0.2));
  CHECK(all[0].size == doctest::Approx(1.2));
  CHECK(all[0].duration == doctest::Approx(0.2));
  CHECK(all[0].max_drop_rate == doctest::Approx(0.2));
  CHECK(std::isnan(all[0].interval));
  CHECK(all[1].start_strain == doctest::Approx(0.7));
  CHECK(all[1].size == doctest::Approx(1.2));
  CHECK(all[1].duration == doctest::Approx(0.1));
  CHECK(all[1].max_drop_rate == doctest::Approx(0.3));
  CHECK(all[1].interval == doctest::Approx(0.3));
  CHECK(all[2].start_strain == doctest::Approx(0.9));
  CHECK(all[2].size == doctest::Approx(0.2));
  CHECK(all[2].max_drop_rate == doctest::Approx(0.05));
  CHECK(all[2].interval == doctest::Approx(0.1));

  // Steady state from strain 0.5: the first drop is not counted, but it still ends the
  // loading stretch measured by the second one's interval.
  const auto steady = run(0.5);
  REQUIRE(steady.size() == 2);
  CHECK(steady[0].start_strain == doctest::Approx(0.7));
  CHECK(steady[0].interval == doctest::Approx(0.3));

  // A monotonic series has no avalanche.
  sys::AvalancheTracker t(1.0, 0.1, 1.0, 0.0);
  for (int k = 0; k < 100; ++k)
    t.push(0.1 * k, 0.01 * k);
  CHECK(t.take().empty());
}
