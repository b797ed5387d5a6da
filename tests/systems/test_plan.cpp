// The plan schedules only what a scene needs; forcing everything on changes nothing.
#include <algorithm>
#include <cmath>
#include <string>

#include <doctest/doctest.h>

#include "support/scene_runner.hpp"
#include "systems/affine_shear.hpp"
#include "systems/contact_force.hpp"
#include "systems/force_accumulate.hpp"
#include "systems/integrate.hpp"
#include "systems/neighbor_rebuild.hpp"
#include "systems/spectrum_accumulator.hpp"
#include "systems/stress.hpp"
#include "systems/tangential_force.hpp"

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
  CHECK_FALSE(has(p0, "tangential_force"));
  CHECK_FALSE(p0.effects.rotation);
  CHECK((get(p0, "kick_drift_shear").writes & static_cast<std::uint32_t>(Data::spins)) == 0);
  CHECK((get(p0, "force_accumulate").writes & static_cast<std::uint32_t>(Data::torques)) == 0);
  CHECK((get(p0, "force_accumulate").writes & static_cast<std::uint32_t>(Data::velocities)) != 0);
  CHECK(has(p0, "kick_drift_shear")); // the half kick, drift and affine step in one sweep
  CHECK_FALSE(has(p0, "affine_shear"));
  CHECK_FALSE(has(p0, "integrate_second_half")); // the kick is in force_accumulate's sweep
  CHECK(has(p0, "avalanche_tracker"));

  // Under the standard law the contact pass computes the whole tangential law (and the stress
  // sums); a variant law keeps its friction projection as a system of its own.
  const SceneConfig s1 = small_scene(0.1);
  const sys::Plan p1 = sys::make_plan(s1, derive(s1), nullptr);
  CHECK_FALSE(has(p1, "tangential_force"));
  CHECK((get(p1, "contact_force").writes & static_cast<std::uint32_t>(Data::tangential_force)) !=
        0);
  CHECK(p1.effects.rotation);
  SceneConfig variant = s1;
  variant.contact.slide_direction = "velocity";
  const sys::Plan pv = sys::make_plan(variant, derive(variant), nullptr);
  CHECK(has(pv, "tangential_force"));
  CHECK((get(pv, "contact_force").writes & static_cast<std::uint32_t>(Data::tangential_force)) ==
        0);

  SceneConfig still = s0;
  still.shear.strain_step = 0;
  still.shear.steps = 10;
  const sys::Plan ps = sys::make_plan(still, derive(still), nullptr);
  CHECK_FALSE(has(ps, "kick_drift_shear"));
  CHECK(has(ps, "integrate_first_half"));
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
  CHECK((get(sys::make_plan(full, derive(full), nullptr), "contact_force").writes &
         static_cast<std::uint32_t>(Data::tangential_force)) != 0);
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

TEST_CASE("the plan's fused sweeps follow the separate systems' trajectory bit for bit") {
  // The plan runs kick_drift_shear (integrate_first_half + affine_shear + the rebuild measure),
  // one contact pass (contact_force capped + tangential_force, with the stress sums) and
  // force_accumulate with the second half kick. The separate systems, stepped in the order the
  // plan had before, must give the same bits: positions, velocities, spins, histories, stress.
  for (double mu : {0.0, 0.1}) {
    CAPTURE(mu);
    SceneConfig s = test::small_scene(400, mu, 1e-4);
    validate(s);
    const Derived d = derive(s);
    World fused = test::packed(s);
    fused.neighbor.reorder = true;
    World separate = fused;
    test::advance(s, fused, 400);

    const bool fr = mu > 0;
    for (int k = 0; k < 400; ++k) {
      sys::integrate_first_half({.rotation = fr}, separate);
      sys::affine_shear(separate);
      sys::neighbor_update(separate);
      sys::contact_force(
          {.k_n = d.k_n,
           .eta_n = d.eta_n,
           .tangential = fr ? kern::TangentialMode::history : kern::TangentialMode::none},
          separate);
      if (fr)
        sys::tangential_force({.k_t = d.k_t, .eta_t = d.eta_t, .mu = mu}, separate);
      sys::force_accumulate({.frictional = fr}, separate);
      sys::integrate_second_half({.rotation = fr}, separate);
      ++separate.box.step;
      separate.box.time = separate.time_at(separate.box.step);
      sys::stress({.frictional = fr}, separate);
    }
    CHECK(fused.neighbor.rebuilds == separate.neighbor.rebuilds);
    CHECK(fused.neighbor.rebuilds > 1);
    const ParticleStore &a = fused.particles, &b = separate.particles;
    bool same = a.size() == b.size();
    for (std::size_t k = 0; same && k < a.size(); ++k)
      same = a.x[k] == b.x[k] && a.y[k] == b.y[k] && a.vx[k] == b.vx[k] && a.vy[k] == b.vy[k] &&
             a.omega[k] == b.omega[k] && a.fx[k] == b.fx[k] && a.tag[k] == b.tag[k];
    CHECK(same);
    bool history = fused.contacts.size() == separate.contacts.size();
    for (std::size_t k = 0; history && k < fused.contacts.size(); ++k)
      history = fused.contacts.xi_t[k] == separate.contacts.xi_t[k];
    CHECK(history);
    CHECK(fused.box.strain == separate.box.strain);
    CHECK(fused.box.offset == separate.box.offset);
    CHECK(fused.obs.sigma == separate.obs.sigma);
    CHECK(fused.obs.sigma_n == separate.obs.sigma_n);
    CHECK(fused.obs.kinetic_energy == separate.obs.kinetic_energy);
  }
}
