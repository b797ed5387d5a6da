// An isolated frictional cluster conserves linear and angular momentum to round-off.
#include <cmath>
#include <random>

#include <doctest/doctest.h>

#include "support/tiny_world.hpp"

using namespace av;

namespace {
struct Momenta {
  double px, py, lz;
};
Momenta momenta(const World& w) {
  const ParticleStore& p = w.particles;
  Momenta m{0, 0, 0};
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double mass = 1.0 / p.inv_mass[k];
    m.px += mass * p.vx[k];
    m.py += mass * p.vy[k];
    m.lz += mass * (p.x[k] * p.vy[k] - p.y[k] * p.vx[k]) + p.omega[k] / p.inv_inertia[k];
  }
  return m;
}
} // namespace

TEST_CASE("an isolated frictional cluster conserves linear and angular momentum") {
  // Eight disks jostling in a pile, far from every boundary, with random velocities and spins.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<test::Disk> disks;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 2; ++b)
      disks.push_back({0.9 * a + 0.05 * u(rng), 0.9 * b + 0.05 * u(rng), 0.5 + 0.1 * u(rng),
                       0.01 * u(rng), 0.01 * u(rng), 0.02 * u(rng)});
  World w = test::tiny_world(40.0, disks);
  const auto st = test::stepper(test::paper_constants(), 0.3);
  st.forces(w, false);
  const Momenta m0 = momenta(w);
  std::int64_t sliding_seen = 0, contacts_seen = 0;
  for (int s = 0; s < 2000; ++s) {
    st.step(w);
    for (std::size_t k = 0; k < w.contacts.size(); ++k) {
      contacts_seen += w.contacts.overlap[k] > 0;
      sliding_seen += w.contacts.sliding[k];
    }
  }
  const Momenta m1 = momenta(w);
  CHECK(contacts_seen > 0);
  CHECK(sliding_seen > 0); // the Coulomb cap was exercised
  CHECK(std::abs(m1.px - m0.px) < 1e-15);
  CHECK(std::abs(m1.py - m0.py) < 1e-15);
  INFO("L before " << m0.lz << " after " << m1.lz);
  CHECK(std::abs(m1.lz - m0.lz) < 1e-13);
}
