// Head-on binary collision: restitution and contact time against the analytic linear
// spring-dashpot (SPEC "Contact law"), and energy conservation without damping.
#include <cmath>

#include <doctest/doctest.h>

#include "support/tiny_world.hpp"

using namespace av;

namespace {

struct Outcome {
  double restitution;
  double contact_time;
  double energy_ratio;
};

Outcome collide(const Derived& d, double dt, double v0) {
  World w = test::tiny_world(20.0, {{-0.6, 0.0, 0.5, v0, 0.0}, {0.6, 0.0, 0.5, -v0, 0.0}}, 0.3, dt);
  const auto st = test::stepper(d, 0.0);
  st.forces(w, false);
  const double ke0 = 0.5 * (2 * v0 * v0);
  std::int64_t touching = 0;
  bool was_touching = false, done = false;
  for (int s = 0; s < 200000 && !done; ++s) {
    st.step(w);
    const bool t = w.contacts.size() > 0 && w.contacts.overlap[0] > 0;
    touching += t;
    if (was_touching && !t)
      done = true;
    was_touching = was_touching || t;
  }
  REQUIRE(done);
  const ParticleStore& p = w.particles;
  const double v_rel_after = p.vx[1] - p.vx[0];
  const double ke1 = 0.5 * (p.vx[0] * p.vx[0] + p.vx[1] * p.vx[1]);
  return {v_rel_after / (2 * v0), static_cast<double>(touching) * dt, ke1 / ke0};
}

} // namespace

// The dashpot force jumps at first touch and at release (f = -eta_n v_n at zero overlap), so
// the restitution carries a first-order error in dt whose size depends on where in a step the
// touch falls: 3e-3 at the paper's dt = 0.1 t0 for this approach, 1.4e-4 at dt = 0.01 t0.
TEST_CASE("head-on collision: restitution 0.7 and contact time 14.01 t0") {
  const Derived d = test::paper_constants();
  CHECK(d.collision_time == doctest::Approx(14.014).epsilon(1e-4));
  SUBCASE("dt = 0.01 t0") {
    const Outcome o = collide(d, 0.01, 0.01);
    INFO("restitution " << o.restitution << " contact time " << o.contact_time);
    CHECK(std::abs(o.restitution - 0.7) < 1e-3);
    CHECK(std::abs(o.contact_time - 14.01) < 0.01 * 14.01);
  }
  SUBCASE("the paper's dt = 0.1 t0") {
    const Outcome o = collide(d, 0.1, 0.01);
    INFO("restitution " << o.restitution << " contact time " << o.contact_time);
    CHECK(std::abs(o.restitution - 0.7) < 5e-3);
    CHECK(std::abs(o.contact_time - 14.01) < 0.01 * 14.01);
  }
}

// Without damping, velocity Verlet's energy error after a collision is second order in dt
// (9e-5 at dt = 0.1 t0, 1.3e-6 at 0.01 t0 for this approach); at dt = 0.005 t0 it is 1e-7.
TEST_CASE("head-on collision without damping conserves kinetic energy") {
  Derived d = test::paper_constants();
  d.eta_n = 0;
  const Outcome fine = collide(d, 0.005, 0.01);
  INFO("KE after / before - 1 = " << fine.energy_ratio - 1);
  CHECK(std::abs(fine.energy_ratio - 1) < 1e-6);
  CHECK(std::abs(fine.restitution - 1) < 1e-6);
  const Outcome coarse = collide(d, 0.1, 0.01);
  CHECK(std::abs(coarse.energy_ratio - 1) < 2e-4);
}
