// The plan schedules only what a scene needs; forcing everything on changes nothing.
#include <algorithm>
#include <cmath>
#include <string>

#include <doctest/doctest.h>

#include "support/scene_runner.hpp"
#include "systems/spectrum_accumulator.hpp"

using namespace av;

namespace {

SceneConfig small_scene(double mu) {
  SceneConfig s = test::small_scene(64, mu);
  s.shear.strain_end = 0.05;
  validate(s);
  return s;
}

bool has(const sys::Plan& p, const std::string& name) {
  return std::any_of(p.systems.begin(), p.systems.end(),
                     [&](const SystemEntry& e) { return e.name == name; });
}

const SystemEntry& get(const sys::Plan& p, const std::string& name) {
  return *std::find_if(p.systems.begin(), p.systems.end(),
                       [&](const SystemEntry& e) { return e.name == name; });
}

World run(const SceneConfig& s, int steps) {
  World w = test::packed(s);
  test::advance(s, w, steps);
  return w;
}

} // namespace

TEST_CASE("the plan for mu = 0 has no friction projection and no rotation") {
  const SceneConfig s0 = small_scene(0.0);
  const sys::Plan p0 = sys::make_plan(s0, derive(s0), nullptr);
  CHECK_FALSE(has(p0, "friction_projection"));
  CHECK_FALSE(p0.effects.rotation);
  CHECK((get(p0, "integrate_first_half").writes & static_cast<std::uint32_t>(Data::spins)) == 0);
  CHECK((get(p0, "force_accumulate").writes & static_cast<std::uint32_t>(Data::torques)) == 0);
  CHECK(has(p0, "affine_shear"));
  CHECK(has(p0, "avalanche_tracker"));

  const SceneConfig s1 = small_scene(0.1);
  const sys::Plan p1 = sys::make_plan(s1, derive(s1), nullptr);
  CHECK(has(p1, "friction_projection"));
  CHECK(p1.effects.rotation);

  SceneConfig still = s0;
  still.shear.strain_step = 0;
  still.shear.steps = 10;
  const sys::Plan ps = sys::make_plan(still, derive(still), nullptr);
  CHECK_FALSE(has(ps, "affine_shear"));
  CHECK_FALSE(has(ps, "avalanche_tracker"));
  SceneConfig quiet = s0;
  quiet.analysis.avalanches = false;
  quiet.output.series_every = 0;
  const sys::Plan pq = sys::make_plan(quiet, derive(quiet), nullptr);
  CHECK_FALSE(has(pq, "avalanche_tracker"));
  CHECK(get(pq, "stress").when); // only at output steps
}

TEST_CASE("a frictionless scene with every system forced on follows the same trajectory") {
  const SceneConfig lean = small_scene(0.0);
  SceneConfig full = lean;
  full.effects.force_all = true;
  CHECK(has(sys::make_plan(full, derive(full), nullptr), "friction_projection"));
  const World a = run(lean, 300), b = run(full, 300);
  REQUIRE(a.particles.size() == b.particles.size());
  bool same = true;
  for (std::size_t k = 0; k < a.particles.size(); ++k)
    same = same && a.particles.x[k] == b.particles.x[k] && a.particles.y[k] == b.particles.y[k] &&
           a.particles.vx[k] == b.particles.vx[k] && b.particles.omega[k] == 0.0;
  CHECK(same);
  CHECK(a.obs.sigma == b.obs.sigma);
  CHECK(b.obs.sigma_t == 0.0);
}

TEST_CASE("mu = 0 gives sigma_t == 0 exactly; sigma == sigma_n + sigma_t") {
  for (double mu : {0.0, 0.5}) {
    CAPTURE(mu);
    const SceneConfig s = small_scene(mu);
    World w = test::packed(s);
    double worst = 0;
    bool exact_zero = true;
    test::advance(s, w, 400, [&](const World& x) {
      worst = std::max(worst, std::abs(x.obs.sigma - (x.obs.sigma_n + x.obs.sigma_t)) /
                                  std::abs(x.obs.pressure));
      exact_zero = exact_zero && x.obs.sigma_t == 0.0;
    });
    CHECK(worst < 1e-13);
    CHECK(exact_zero == (mu == 0.0));
    CHECK(w.obs.pressure > 0);
  }
}

TEST_CASE("positive strain rate gives a positive mean shear stress") {
  SceneConfig s = test::small_scene(128, 0.1);
  s.shear.strain_end = 0.3;
  validate(s);
  World w = test::packed(s);
  double mean = 0;
  const std::int64_t steps = total_steps(s);
  std::int64_t k = 0;
  test::advance(s, w, steps, [&](const World& x) {
    if (k++ >= steps / 2)
      mean += x.obs.sigma / static_cast<double>(steps - steps / 2);
  });
  CHECK(mean > 0);
  CHECK(w.obs.pressure > 0);
}

TEST_CASE("the online spectrum takes -d sigma/dt per step over the steady state, at dt") {
  // Wiring of systems/plan.cpp: the signal is the stress drop rate -(sigma_k - sigma_{k-1})/dt
  // (SPEC "Avalanches", per time, not per strain), only steps that end past steady_from count
  // (the first of them gives no rate: it has no predecessor in the steady state), the segment
  // is spectrum_segment rounded up to even, and the sample time is the scene's dt. A reference
  // accumulator fed that signal must equal the plan's bit for bit.
  SceneConfig s = small_scene(0.1);
  s.shear.dt = 0.05; // not the default, so a hard-wired 0.1 or a missing 1/dt shows
  // A binary strain step (2^-13): every strain is exact, and step 100 ends at steady_from
  // itself, which is not "past" it.
  s.shear.strain_step = std::ldexp(1.0, -13);
  s.shear.steady_from = 100 * s.shear.strain_step;
  s.analysis.spectrum = true;
  s.analysis.spectrum_segment = 63; // odd: the plan makes it 64
  validate(s);
  World w = test::packed(s);
  std::vector<double> sigma, strain;
  const sys::Plan plan = test::advance(s, w, 400, [&](const World& x) {
    sigma.push_back(x.obs.sigma);
    strain.push_back(x.box.strain);
  });
  REQUIRE(plan.state->spectrum);
  const SpectrumAccumulator& got = plan.state->spectrum->accumulator;
  CHECK(got.segment_length() == 64);
  CHECK(got.sample_dt() == 0.05);
  SpectrumAccumulator want(64, 0.05);
  bool have = false;
  std::size_t steady = 0;
  for (std::size_t k = 0; k < sigma.size(); ++k) {
    if (strain[k] <= s.shear.steady_from)
      continue;
    ++steady;
    if (have)
      want.push(-(sigma[k] - sigma[k - 1]) / 0.05);
    have = true;
  }
  CHECK(steady == 300);
  CHECK(got.pushed() == steady - 1);
  CHECK(got.segments() == want.segments());
  REQUIRE(got.segments() >= 8);
  CHECK(got.power() == want.power());
}
