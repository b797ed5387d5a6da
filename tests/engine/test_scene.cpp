// Scene parsing: defaults, overrides, and one clear message per bad input.
#include <string>

#include <doctest/doctest.h>

#include "engine/scene.hpp"

using namespace av;

namespace {

const char* good = R"(
[particles]
n = 256
phi = 0.9
[contact]
mu = 0.2
[shear]
strain_step = 1e-6
strain_end = 0.5
)";

// The SceneError thrown for `text` with `overrides`, or a failure.
std::string error_key(const std::string& text, std::vector<std::string> overrides = {}) {
  try {
    parse_scene(text, overrides, "test.toml");
  } catch (const SceneError& e) {
    return e.key();
  }
  FAIL("no error");
  return {};
}

} // namespace

TEST_CASE("a good scene parses, with defaults and overrides") {
  const SceneConfig s = parse_scene(good);
  CHECK(s.particles.n == 256);
  CHECK(s.contact.mu == 0.2);
  CHECK(s.contact.restitution == 0.7);
  CHECK(s.shear.dt == 0.1);
  CHECK(total_steps(s) == 500000);
  const std::vector<std::string> ov = {"contact.mu=0.05", "output.path=out/run.h5",
                                       "particles.seed=9", "analysis.spectrum=true"};
  const SceneConfig o = parse_scene(good, ov);
  CHECK(o.contact.mu == 0.05);
  CHECK(o.output.path == "out/run.h5");
  CHECK(o.particles.seed == 9);
  CHECK(o.analysis.spectrum);
  // The resolved scene round-trips through TOML.
  const SceneConfig r = parse_scene(to_toml(o));
  CHECK(r.contact.mu == 0.05);
  CHECK(r.output.path == "out/run.h5");
  CHECK(r.analysis.spectrum);
}

TEST_CASE("paper constants follow from restitution 0.7") {
  const Derived d = derive(parse_scene(good));
  CHECK(d.k_n == doctest::Approx(0.0254515).epsilon(4e-6).scale(0));
  CHECK(d.eta_n == d.k_n);
  CHECK(d.d_small == doctest::Approx(0.833333).epsilon(1e-6));
  CHECK(d.d_large == doctest::Approx(1.166667).epsilon(1e-6));
  SceneConfig s;
  s.particles.n = 1024;
  CHECK(derive(s).box_length == doctest::Approx(30.3056).epsilon(1e-5));
  s.particles.n = 8192;
  CHECK(derive(s).box_length == doctest::Approx(85.7173).epsilon(1e-5));
}

TEST_CASE("bad scenes name the key and the problem") {
  const std::string base = good;
  CHECK(error_key(base + "[output]\nwhatever = 1\n") == "output.whatever");
  CHECK(error_key(base + "[nonsense]\nx = 1\n") == "nonsense");
  CHECK(error_key(base, {"particles.n=-5"}) == "particles.n");
  CHECK(error_key(base, {"particles.n=1"}) == "particles.n");
  CHECK(error_key(base, {"particles.phi=1.0"}) == "particles.phi");
  CHECK(error_key(base, {"particles.phi=0"}) == "particles.phi");
  CHECK(error_key(base, {"shear.dt=0"}) == "shear.dt");
  CHECK(error_key(base, {"contact.mu=-0.1"}) == "contact.mu");
  CHECK(error_key(base, {"contact.restitution=1.5"}) == "contact.restitution");
  CHECK(error_key(base, {"contact.restitution=0"}) == "contact.restitution");
  CHECK(error_key(base, {"contact.mu=nan"}) == "contact.mu");
  CHECK(error_key(base, {"shear.dt=inf"}) == "shear.dt");
  CHECK(error_key(base, {"particles.n=\"many\""}) == "particles.n");
  CHECK(error_key(base, {"particles.n=2.5"}) == "particles.n");
  CHECK(error_key(base, {"contact.mu"}) == "contact.mu");
  CHECK(error_key(base, {"contact.friction=0.1"}) == "contact.friction");
  CHECK(error_key("[particles]\nn = 10\n[shear]\ndt = 0.1\n") == "contact");
  CHECK(error_key("[particles\nn = 10\n") == "test.toml");
  CHECK(error_key(base, {"shear.dt=20"}) == "shear.dt");      // beyond the stability limit
  CHECK(error_key(base, {"particles.n=4"}) == "particles.n"); // box under two ranges
}
