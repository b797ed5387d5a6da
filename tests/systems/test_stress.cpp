// The stress of a hand-built three-disk configuration, the mu = 0 split, and the block tree's
// sums against one plain sum over the slots.
#include <cmath>
#include <random>

#include <doctest/doctest.h>

#include "engine/parallel.hpp"
#include "support/tiny_world.hpp"
#include "systems/stress.hpp"

using namespace av;

namespace {

// Disks A(0,0), B(0.9,0), C(0,0.95), radius 0.5, rotated by theta about the origin. A-B overlap
// 0.1, A-C overlap 0.05, B-C apart. k_n = k_t = 1, no damping, histories 0.01 and -0.02.
Observables three_disks(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  auto at = [&](double x, double y) { return std::pair{c * x - s * y, s * x + c * y}; };
  const auto [ax, ay] = at(0, 0);
  const auto [bx, by] = at(0.9, 0);
  const auto [cx, cy] = at(0, 0.95);
  World w = test::tiny_world(10.0, {{ax, ay, 0.5}, {bx, by, 0.5}, {cx, cy, 0.5}});
  REQUIRE(w.contacts.size() == 2); // B-C is 1.31 apart: beyond r_B + r_C + skin
  for (std::size_t k = 0; k < 2; ++k) {
    if (w.contacts.j[k] == 1)
      w.contacts.xi_t[k] = 0.01;
    if (w.contacts.j[k] == 2 && w.contacts.i[k] == 0)
      w.contacts.xi_t[k] = -0.02;
  }
  sys::contact_update({.frictional = true, .advance_history = false}, w);
  sys::normal_force({.k_n = 1.0, .eta_n = 0.0}, w);
  sys::tangential_force({.k_t = 1.0, .eta_t = 0.0, .mu = 1.0}, w);
  sys::stress({.frictional = true}, w);
  return w.obs;
}

} // namespace

TEST_CASE("three-disk stress equals the hand-computed tensor") {
  // By hand (f on i, r = r_i - r_j, n = r/|r|, t = (-n_y, n_x)):
  //   A-B: r = (-0.9, 0), n = (-1, 0), t = (0, -1), f = 0.1 n - 0.01 t = (-0.1, 0.01)
  //   A-C: r = (0, -0.95), n = (0, -1), t = (1, 0), f = 0.05 n + 0.02 t = (0.02, -0.05)
  //   sum f_a r_b: xx = 0.09, xy = -0.019, yx = -0.009, yy = 0.0475;  sigma = -sum / L^2.
  const Observables o = three_disks(0.0);
  CHECK(o.sxx == doctest::Approx(-9e-4).epsilon(1e-12).scale(0));
  CHECK(o.sxy == doctest::Approx(1.9e-4).epsilon(1e-12).scale(0));
  CHECK(o.syx == doctest::Approx(9e-5).epsilon(1e-12).scale(0));
  CHECK(o.syy == doctest::Approx(-4.75e-4).epsilon(1e-12).scale(0));
  CHECK(o.sigma == doctest::Approx(1.4e-4).epsilon(1e-12).scale(0));
  CHECK(o.pressure == doctest::Approx(6.875e-4).epsilon(1e-12).scale(0));
  CHECK(std::abs(o.sigma_n) < 1e-18); // both normals lie on the axes
  CHECK(o.sigma_t == doctest::Approx(1.4e-4).epsilon(1e-12).scale(0));
  CHECK(o.contacts == 2);
  CHECK(o.sliding == 0);

  // Rotating the configuration rotates the tensor: sigma' = R sigma R^T.
  const double th = 0.5236, c = std::cos(th), s = std::sin(th);
  const Observables r = three_disks(th);
  const double xx = -9e-4, xy = 1.9e-4, yx = 9e-5, yy = -4.75e-4;
  CHECK(r.sxx ==
        doctest::Approx(c * c * xx - c * s * (xy + yx) + s * s * yy).epsilon(1e-10).scale(0));
  CHECK(r.sxy ==
        doctest::Approx(c * s * (xx - yy) + c * c * xy - s * s * yx).epsilon(1e-10).scale(0));
  CHECK(r.syx ==
        doctest::Approx(c * s * (xx - yy) + c * c * yx - s * s * xy).epsilon(1e-10).scale(0));
  CHECK(r.syy ==
        doctest::Approx(s * s * xx + c * s * (xy + yx) + c * c * yy).epsilon(1e-10).scale(0));
  CHECK(r.sigma == doctest::Approx(r.sigma_n + r.sigma_t).epsilon(1e-12).scale(0));
  CHECK(r.pressure == doctest::Approx(6.875e-4).epsilon(1e-12).scale(0));
}

TEST_CASE("the stress of many blocks equals one plain sum over the slots within round-off") {
  // A jittered lattice of 48 x 48 disks with overlaps and histories: several particle blocks
  // and slot blocks, so the stress is block lanes added in block order (engine/parallel.hpp's
  // block_size fixes that tree; changing it moved the sums by ~1e-15 of their size). The same
  // sum in long double, slot after slot, must agree to round-off.
  constexpr int side = 48;
  const double L = side * 0.92;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.04, 0.04), size(0.45, 0.52);
  std::vector<test::Disk> disks;
  for (int a = 0; a < side; ++a)
    for (int b = 0; b < side; ++b)
      disks.push_back({(a + 0.5) * 0.92 + jitter(rng), (b + 0.5) * 0.92 + jitter(rng), size(rng)});
  World w = test::tiny_world(L, disks);
  REQUIRE(w.particles.size() > 4 * block_size);
  REQUIRE(w.contacts.size() > 8 * block_size);
  std::uniform_real_distribution<double> history(-0.01, 0.01);
  for (std::size_t k = 0; k < w.contacts.size(); ++k)
    w.contacts.xi_t[k] = history(rng);
  sys::contact_update({.frictional = true, .advance_history = false}, w);
  sys::normal_force({.k_n = 1.0, .eta_n = 0.0}, w);
  sys::tangential_force({.k_t = 1.0, .eta_t = 0.0, .mu = 0.5}, w);
  sys::stress({.frictional = true}, w);
  const ContactStore& c = w.contacts;
  long double xx = 0, xy = 0, yx = 0, yy = 0, scale = 0;
  int touching = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (!(c.overlap[k] > 0))
      continue;
    ++touching;
    const long double nx = c.nx[k], ny = c.ny[k], d = c.dist[k];
    const long double fx = c.fn[k] * nx - c.ft[k] * ny, fy = c.fn[k] * ny + c.ft[k] * nx;
    xx += fx * d * nx;
    xy += fx * d * ny;
    yx += fy * d * nx;
    yy += fy * d * ny;
    scale += std::fabs(static_cast<double>(fx * d)) + std::fabs(static_cast<double>(fy * d));
  }
  REQUIRE(touching > 1000);
  const long double area = static_cast<long double>(L) * L;
  // Each of ~1e4 terms rounds at ~1e-16 of its size: the sums agree to well within 1e-13 of the
  // sum of the terms' sizes.
  const double tol = 1e-13 * static_cast<double>(scale / area);
  CHECK(std::abs(w.obs.sxx - static_cast<double>(-xx / area)) < tol);
  CHECK(std::abs(w.obs.sxy - static_cast<double>(-xy / area)) < tol);
  CHECK(std::abs(w.obs.syx - static_cast<double>(-yx / area)) < tol);
  CHECK(std::abs(w.obs.syy - static_cast<double>(-yy / area)) < tol);
  CHECK(w.obs.contacts == touching);
}
