// One contact driven tangentially at constant speed: the Coulomb cap and the history.
#include <cmath>

#include <doctest/doctest.h>

#include "support/tiny_world.hpp"

using namespace av;

TEST_CASE("a tangentially driven contact sticks, then slides at exactly mu f_n") {
  // j at the origin, i above it with overlap 0.02: n = (0, 1), t = (-1, 0).
  World w = test::tiny_world(10.0, {{0.0, 0.98, 0.5}, {0.0, 0.0, 0.5}});
  const double k = 0.02, mu = 0.3, v = 1e-3;
  const sys::NormalForceParams nf{.k_n = k, .eta_n = 0.0};
  const sys::TangentialForceParams fp{.k_t = k, .eta_t = 0.0, .mu = mu};
  w.particles.vx[0] = v; // i moves in +x, so vt = v.t = -v
  bool slid = false;
  int stick_steps = 0;
  for (int s = 0; s < 500; ++s) {
    w.particles.x[0] += v * w.dt;
    sys::contact_update({.frictional = true, .advance_history = true}, w);
    sys::normal_force(nf, w);
    sys::tangential_force(fp, w);
    const ContactStore& c = w.contacts;
    REQUIRE(c.size() == 1);
    const double fn = c.fn[0], ft = c.ft[0];
    if (!c.sliding[0]) {
      REQUIRE_FALSE(slid); // once sliding at constant drive, it keeps sliding
      CHECK(ft == doctest::Approx(-k * c.xi_t[0]).epsilon(1e-14).scale(0));
      CHECK(std::abs(ft) <= mu * fn);
      ++stick_steps;
    } else {
      slid = true;
      CHECK(std::abs(ft) == doctest::Approx(mu * fn).epsilon(1e-14).scale(0));
      CHECK(ft > 0); // opposes the motion of i's contact point (along -t)
      // The history is rescaled to agree with the capped force.
      CHECK(-k * c.xi_t[0] == doctest::Approx(ft).epsilon(1e-14).scale(0));
    }
  }
  CHECK(slid);
  // Sticking lasts until k |xi| reaches mu f_n: xi grows by about v dt per step (the normal
  // turns slowly as i moves, so f_n drifts by well under a percent meanwhile).
  const double expected = mu * (k * 0.02) / k / (v * w.dt);
  CHECK(std::abs(stick_steps - expected) <= 1.0);

  // Separate the pair: the history is erased.
  w.particles.y[0] = 1.2;
  sys::contact_update({.frictional = true, .advance_history = true}, w);
  sys::normal_force(nf, w);
  sys::tangential_force(fp, w);
  CHECK(w.contacts.overlap[0] < 0);
  CHECK(w.contacts.xi_t[0] == 0.0);
  CHECK(w.contacts.ft[0] == 0.0);
  CHECK(w.contacts.fn[0] == 0.0);
  CHECK(w.contacts.sliding[0] == 0);
}

TEST_CASE("a stuck contact under pure affine shear gains d * strain_step per step") {
  // i straight above j, touching: under shear u_x = rate * y, i's contact point moves in +x
  // relative to j's at rate * d; t = (-1, 0), so xi_t decreases by d * strain_step per step.
  const double d = 0.98, strain_step = 1e-5;
  World w = test::tiny_world(10.0, {{0.0, d, 0.5}, {0.0, 0.0, 0.5}});
  w.strain_step = strain_step;
  w.box.shear_rate = strain_step / w.dt;
  const sys::NormalForceParams nf{.k_n = 0.02, .eta_n = 0.02};
  const sys::TangentialForceParams fp{.k_t = 0.02, .eta_t = 0.02, .mu = 10.0};
  double prev = 0;
  for (int s = 0; s < 5; ++s) {
    sys::contact_update({.frictional = true, .advance_history = true}, w);
    sys::normal_force(nf, w);
    sys::tangential_force(fp, w);
    const double gained = w.contacts.xi_t[0] - prev;
    CHECK(gained == doctest::Approx(-d * strain_step).epsilon(1e-12).scale(0));
    CHECK(w.contacts.sliding[0] == 0);
    prev = w.contacts.xi_t[0];
  }
}
