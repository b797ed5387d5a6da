// The neighbor list equals a brute-force O(N^2) search with Lees-Edwards images, with the
// particles kept in their order and re-sorted into cell order (the pair search then walks each
// cell's index range and skips the particles below i).
#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include <doctest/doctest.h>

#include "support/tiny_world.hpp"
#include "systems/contact_force.hpp"

using namespace av;

namespace {

/// Pairs by the particles' tags (smaller first): the same pairs before and after a re-sort.
using PairSet = std::set<std::pair<std::uint32_t, std::uint32_t>>;

std::pair<std::uint32_t, std::uint32_t> tags_of(const ParticleStore& p, std::uint32_t i,
                                                std::uint32_t j) {
  return std::minmax(p.tag[i], p.tag[j]);
}

PairSet brute_force(const World& w) {
  PairSet out;
  const ParticleStore& p = w.particles;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
      w.box.minimum_image(dx, dy);
      const double cut = p.radius[i] + p.radius[j] + w.neighbor.skin;
      if (dx * dx + dy * dy < cut * cut)
        out.insert(tags_of(p, i, j));
    }
  return out;
}

void check_against_brute_force(World& w) {
  const PairSet expected = brute_force(w);
  sys::neighbor_rebuild(w);
  const PairSet truth = brute_force(w); // positions were wrapped (and re-sorted): same pairs
  CHECK(truth == expected);
  PairSet got;
  const ContactStore& c = w.contacts;
  const ParticleStore& p = w.particles;
  for (std::size_t k = 0; k < c.size(); ++k) {
    REQUIRE(c.i[k] < c.j[k]);
    if (k > 0) // ordered by (i, j): the history search and the force gather rely on it
      CHECK((c.i[k - 1] < c.i[k] || (c.i[k - 1] == c.i[k] && c.j[k - 1] < c.j[k])));
    got.insert(tags_of(p, c.i[k], c.j[k]));
    // The stored image is the minimum image.
    const auto [dx, dy] = sys::slot_separation(w, k);
    double mx = p.x[c.i[k]] - p.x[c.j[k]], my = p.y[c.i[k]] - p.y[c.j[k]];
    w.box.minimum_image(mx, my);
    // Absolute, in units of the box: both are sums of coordinates of size L, rounded at ~1e-16 L.
    CHECK(dx == doctest::Approx(mx).epsilon(1e-13).scale(w.box.length));
    CHECK(dy == doctest::Approx(my).epsilon(1e-13).scale(w.box.length));
  }
  CHECK(got.size() == c.size()); // no duplicates
  CHECK(got == expected);
}

} // namespace

TEST_CASE("neighbor list equals brute force, Lees-Edwards images included") {
  std::mt19937_64 rng(42);
  for (const auto order : {sys::ParticleOrder::keep, sys::ParticleOrder::cells})
    for (double offset : {0.0, 3.3, 12.5, 24.999, -24.999}) {
      CAPTURE(offset);
      CAPTURE(order == sys::ParticleOrder::cells);
      const double L = 25.0;
      std::uniform_real_distribution<double> pos(-0.5 * L, 0.5 * L), rad(0.4, 0.6);
      std::vector<test::Disk> disks;
      for (int k = 0; k < 500; ++k)
        disks.push_back({pos(rng), pos(rng), rad(rng)});
      World w = test::tiny_world(L, disks);
      sys::neighbor_configure(w, w.neighbor.skin, order);
      w.box.offset = offset;
      // Unwrapped positions, as between rebuilds.
      for (std::size_t k = 0; k < w.particles.size(); k += 7)
        w.particles.x[k] += 0.4 * L;
      check_against_brute_force(w);
    }
}

TEST_CASE("neighbor list with an extreme size ratio 1:10 and a tiny grid") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> pos(-10.0, 10.0), u(0.0, 1.0);
  std::vector<test::Disk> disks;
  for (int k = 0; k < 300; ++k)
    disks.push_back({pos(rng), pos(rng), u(rng) < 0.05 ? 2.0 : 0.2});
  for (const auto order : {sys::ParticleOrder::keep, sys::ParticleOrder::cells}) {
    CAPTURE(order == sys::ParticleOrder::cells);
    World w = test::tiny_world(20.0, disks);
    sys::neighbor_configure(w, w.neighbor.skin, order);
    w.box.offset = 6.1;
    check_against_brute_force(w);
  }
  // A box of barely two interaction ranges uses the O(N^2) fallback.
  World small = test::tiny_world(3.0, {{0.0, 0.0, 0.5}, {1.1, 0.2, 0.5}, {0.3, 1.4, 0.5}});
  small.box.offset = 1.7;
  check_against_brute_force(small);
}
