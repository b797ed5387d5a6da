// The packing generator reaches the target area fraction sanely and reproducibly.
#include <cmath>
#include <numbers>

#include <doctest/doctest.h>

#include "systems/packing.hpp"

using namespace av;

TEST_CASE("packing reaches phi = 0.9 without pass-through, reproducibly") {
  SceneConfig s;
  s.particles.n = 256;
  s.packing.grow_steps = 4000;
  s.packing.relax_steps = 4000;
  validate(s);
  const Derived d = derive(s);
  World a, b, c;
  const sys::PackingReport ra = sys::make_packing(s, d, a);
  sys::make_packing(s, d, b);
  s.particles.seed = 2;
  sys::make_packing(s, d, c);
  double area = 0;
  int large = 0;
  for (std::size_t k = 0; k < a.particles.size(); ++k) {
    area += std::numbers::pi * a.particles.radius[k] * a.particles.radius[k];
    large += a.particles.species[k];
  }
  CHECK(area / (d.box_length * d.box_length) == doctest::Approx(0.9).epsilon(1e-12));
  CHECK(large == 128);
  INFO("max overlap " << ra.max_overlap_ratio << " d, final " << ra.final_overlap_ratio);
  CHECK(ra.max_overlap_ratio < 0.25); // nowhere near passing through (overlap ~ d)
  CHECK(ra.final_overlap_ratio < 0.2);
  bool same = true, differs = false;
  for (std::size_t k = 0; k < a.particles.size(); ++k) {
    same = same && a.particles.x[k] == b.particles.x[k] && a.particles.y[k] == b.particles.y[k];
    differs = differs || a.particles.x[k] != c.particles.x[k];
  }
  CHECK(same);
  CHECK(differs);
  for (std::size_t k = 0; k < a.particles.size(); ++k)
    REQUIRE((a.particles.vx[k] == 0.0 && a.particles.omega[k] == 0.0));
}
