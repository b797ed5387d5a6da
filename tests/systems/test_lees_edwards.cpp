// Pairs across the Lees-Edwards boundary feel what the unwrapped pair feels, and contact
// histories survive boundary crossings and neighbor rebuilds.
#include <cmath>

#include <doctest/doctest.h>

#include "support/tiny_world.hpp"
#include "systems/affine_shear.hpp"

using namespace av;

namespace {

struct PairForce {
  double fx, fy, torque_i, torque_j, xi, fn, ft;
};

// Forces of a pair after one force evaluation with history xi0, velocities included.
PairForce pair_force(World w, double xi0) {
  const Derived d = test::paper_constants();
  sys::neighbor_rebuild(w);
  REQUIRE(w.contacts.size() == 1);
  w.contacts.xi_t[0] = xi0;
  test::stepper(d, 0.5).forces(w, true);
  const auto& p = w.particles;
  return {p.fx[0],          p.fy[0],         p.torque[0], p.torque[1], w.contacts.xi_t[0],
          w.contacts.fn[0], w.contacts.ft[0]};
}

} // namespace

TEST_CASE("a pair straddling the Lees-Edwards boundary feels the unwrapped pair's force") {
  const double L = 10.0, rate = 1e-3;
  for (double offset : {0.0, 0.37, 2.5, 5.0, 7.9, 9.99}) {
    CAPTURE(offset);
    // i just below the top edge; j just above the bottom edge, whose upper image sits at
    // (x_j + offset, y_j + L), right next to i.
    const double xi_ = 0.3, yi = 0.5 * L - 0.2;
    const double xj_img = xi_ + 0.35, yj_img = 0.5 * L + 0.6;
    double xj = xj_img - offset, yj = yj_img - L;
    xj -= std::floor(xj / L + 0.5) * L;
    World wrapped = test::tiny_world(
        L, {{xi_, yi, 0.5, 1e-3, -2e-3, 0.01}, {xj, yj, 0.45, -1e-3, 3e-3, -0.02}});
    wrapped.box.offset = offset;
    wrapped.box.shear_rate = rate;
    // The same pair in a box big enough that no image is involved.
    World open = test::tiny_world(
        4 * L, {{xi_, yi, 0.5, 1e-3, -2e-3, 0.01}, {xj_img, yj_img, 0.45, -1e-3, 3e-3, -0.02}});
    open.box.shear_rate = rate;
    // The peculiar velocity of an image equals the particle's: the streaming part is added
    // from the image separation, the same in both worlds.
    const PairForce a = pair_force(wrapped, 1e-3), b = pair_force(open, 1e-3);
    // Relative: the wrapped pair's separation is a difference of coordinates of size L/2,
    // rounded at ~1e-15, so the overlap (0.05) and every force are known to ~1e-13 of
    // themselves; 1e-11 is room for the few operations that follow.
    CHECK(a.fn == doctest::Approx(b.fn).epsilon(1e-11).scale(0));
    CHECK(a.ft == doctest::Approx(b.ft).epsilon(1e-11).scale(0));
    CHECK(a.fx == doctest::Approx(b.fx).epsilon(1e-11).scale(0));
    CHECK(a.fy == doctest::Approx(b.fy).epsilon(1e-11).scale(0));
    CHECK(a.torque_i == doctest::Approx(b.torque_i).epsilon(1e-11).scale(0));
    CHECK(a.torque_j == doctest::Approx(b.torque_j).epsilon(1e-11).scale(0));
    CHECK(a.xi == doctest::Approx(b.xi).epsilon(1e-11).scale(0));
  }
}

TEST_CASE("contact history survives Lees-Edwards crossings and neighbor rebuilds") {
  // A colliding pair drifts down through the bottom edge of a fast-sheared box during its
  // contact; one copy is rebuilt every step (wrapping positions, reducing the offset), the
  // other sits in a big box and never meets a boundary. Their histories must agree.
  const double L = 8.0, dg = 2e-3;
  const Derived d = test::paper_constants();
  auto make = [&](double box, double y0) {
    World w =
        test::tiny_world(box, {{0.0, y0, 0.5, 0.0, -0.105}, {0.2, y0 - 0.979, 0.5, 0.0, -0.095}});
    w.strain_step = dg;
    w.box.shear_rate = dg / w.dt;
    return w;
  };
  World crossing = make(L, -0.5 * L + 1.4);
  World reference = make(8 * L, 0.0);
  const auto st = test::stepper(d, 0.5);
  st.forces(crossing, false);
  st.forces(reference, false);
  double max_rel = 0;
  bool crossed_in_contact = false;
  int touching_steps = 0;
  for (int s = 0; s < 400; ++s) {
    for (World* w : {&crossing, &reference}) {
      sys::integrate_first_half({.rotation = true}, *w);
      sys::affine_shear(*w);
    }
    const double y_before = crossing.particles.y[1];
    sys::neighbor_rebuild(crossing); // forced every step
    sys::neighbor_update(reference);
    for (World* w : {&crossing, &reference}) {
      st.forces(*w, true);
      sys::integrate_second_half({.rotation = true}, *w);
      ++w->box.step; // the clock: affine_shear's strain is that of the next step
    }
    REQUIRE(crossing.contacts.size() == 1);
    REQUIRE(reference.contacts.size() == 1);
    const bool touching = reference.contacts.overlap[0] > 0;
    CHECK((crossing.contacts.overlap[0] > 0) == touching);
    if (touching) {
      ++touching_steps;
      crossed_in_contact = crossed_in_contact || crossing.particles.y[1] > y_before + 0.5 * L;
    }
    const double a = crossing.contacts.xi_t[0], b = reference.contacts.xi_t[0];
    if (b != 0)
      max_rel = std::max(max_rel, std::abs(a - b) / std::abs(b));
    else
      CHECK(a == 0.0);
  }
  CHECK(touching_steps > 100);
  CHECK(crossed_in_contact);
  CHECK(crossing.neighbor.rebuilds >= 400);
  INFO("largest relative history difference " << max_rel);
  CHECK(max_rel < 1e-8);
}
