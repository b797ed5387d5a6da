// Hard cases: each finishes without NaN or silent garbage, or stops with a clear diagnostic.
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <set>

#include <doctest/doctest.h>

#include <unistd.h>

#include "app/run_command.hpp"
#include "engine/blow_up.hpp"
#include "engine/run_reader.hpp"
#include "support/sanitized.hpp"
#include "support/scene_runner.hpp"
#include "support/tiny_world.hpp"

using namespace av;

namespace {

bool all_finite(const World& w) {
  const ParticleStore& p = w.particles;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (!std::isfinite(p.x[k]) || !std::isfinite(p.y[k]) || !std::isfinite(p.vx[k]) ||
        !std::isfinite(p.vy[k]) || !std::isfinite(p.omega[k]) || !std::isfinite(p.fx[k]))
      return false;
  return std::isfinite(w.obs.sigma) && std::isfinite(w.obs.pressure);
}

std::string temp_path(const std::string& name) {
  // Per process: suites of several build trees may run at once on one machine.
  const auto dir =
      std::filesystem::temp_directory_path() / ("avalanche-tests-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::filesystem::remove(p);
  return p.string();
}

// Total energy of a frictionless world: kinetic + 1/2 k_n xi^2 over touching pairs.
double total_energy(const World& w, double k_n) {
  double e = 0;
  const ParticleStore& p = w.particles;
  for (std::size_t k = 0; k < p.size(); ++k)
    e += 0.5 * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]) / p.inv_mass[k];
  const ContactStore& c = w.contacts;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c.overlap[k] > 0)
      e += 0.5 * k_n * c.overlap[k] * c.overlap[k];
  return e;
}

// Pairs closer than r_i + r_j by brute force must all be in the list.
bool list_covers_contacts(const World& w) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
  for (std::size_t k = 0; k < w.contacts.size(); ++k)
    listed.insert({w.contacts.i[k], w.contacts.j[k]});
  const ParticleStore& p = w.particles;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
      w.box.minimum_image(dx, dy);
      const double r = p.radius[i] + p.radius[j];
      if (dx * dx + dy * dy < r * r && !listed.count({i, j}))
        return false;
    }
  return true;
}

// Shears `w` for `steps`, checking every `every` steps that the list holds every touching pair.
bool covered_along_run(const SceneConfig& s, World& w, std::int64_t steps, std::int64_t every) {
  bool covered = true;
  std::int64_t k = 0;
  test::advance(s, w, steps, [&](const World& x) {
    if (++k % every == 0)
      covered = covered && list_covers_contacts(x);
  });
  return covered;
}

} // namespace

TEST_CASE("time step beyond the stability limit: blow-up detected, named, last good state kept") {
  SceneConfig s = test::small_scene(128, 0.1);
  s.shear.dt = 5.5; // below the two-body limit 2/sqrt(2 k_n) = 8.86, beyond the packing's
  s.shear.strain_step = 1e-4 * 5.5;
  s.shear.steps = 2000;
  s.output.path = temp_path("blowup.h5");
  app::RunOptions opt;
  opt.quiet = true;
  opt.progress = false;
  std::string message;
  try {
    app::run_scene(s, opt);
  } catch (const BlowUp& e) {
    message = e.what();
  }
  INFO(message);
  REQUIRE_FALSE(message.empty());
  CHECK(message.find("step") != std::string::npos);
  CHECK(message.find("last good state") != std::string::npos);
  const Run run = read_run(s.output.path);
  CHECK_FALSE(run.complete);
  CHECK(run.attrs.count("failure") == 1);
  REQUIRE(!run.snapshots.empty());
  H5Fclose(H5Fopen(s.output.path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  const hid_t f = H5Fopen(s.output.path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const Snapshot good = read_snapshot(f, run.snapshots.back());
  H5Fclose(f);
  bool finite = !good.x.empty();
  for (std::size_t k = 0; k < good.x.size(); ++k)
    finite = finite && std::isfinite(good.x[k]) && std::isfinite(good.vx[k]);
  CHECK(finite);

  // At 20 times the paper's step the same scene is stable.
  SceneConfig ok = test::small_scene(128, 0.1);
  ok.shear.dt = 2.0;
  ok.shear.strain_step = 2e-4;
  validate(ok);
  World w = test::packed(ok);
  CHECK_NOTHROW(test::advance(ok, w, 2000));
  CHECK(all_finite(w));
}

TEST_CASE("mu over decades runs clean and approaches the frictionless path continuously") {
  const std::int64_t steps = 3000;
  std::vector<double> mean_sigma, sliding;
  for (double mu : {0.0, 1e-7, 1e-3, 0.1, 1.0, 10.0}) {
    CAPTURE(mu);
    SceneConfig s = test::small_scene(128, mu);
    validate(s);
    World w = test::packed(s);
    double m = 0, sl = 0;
    test::advance(s, w, steps, [&](const World& x) {
      m += x.obs.sigma / steps;
      if (x.obs.contacts > 0)
        sl += static_cast<double>(x.obs.sliding) / static_cast<double>(x.obs.contacts) / steps;
    });
    CHECK(all_finite(w));
    mean_sigma.push_back(m);
    sliding.push_back(sl);
  }
  const double d7 = std::abs(mean_sigma[1] - mean_sigma[0]) / std::abs(mean_sigma[0]);
  const double d3 = std::abs(mean_sigma[2] - mean_sigma[0]) / std::abs(mean_sigma[0]);
  INFO("relative distance to mu = 0: mu=1e-7 " << d7 << ", mu=1e-3 " << d3);
  CHECK(d7 < 1e-4);
  CHECK(d7 < d3);
  CHECK(sliding[1] > 0.9);  // at mu = 1e-7 nearly every contact slides
  CHECK(sliding[5] < 0.02); // at mu = 10 nearly none does
  CHECK(sliding[1] >= sliding[3]);
}

TEST_CASE("no damping: an unsheared packing conserves energy over 10^6 steps") {
  SceneConfig s = test::small_scene(64, 0.0, 0.0);
  // Under the sanitizers 10^5 steps: every step runs the same undamped contact and Verlet code,
  // so the length checks the physics (the release suite's 10^6), not the memory.
  s.shear.steps = test::sanitized ? 100000 : 1000000;
  const std::int64_t tenth = s.shear.steps / 10; // the first and last tenth are compared
  validate(s);
  World w = test::packed(s);
  // Undamped from here on, with a little kinetic energy to make the test non-trivial.
  const Derived d = derive(s);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1e-3);
  for (std::size_t k = 0; k < w.particles.size(); ++k) {
    w.particles.vx[k] = g(rng);
    w.particles.vy[k] = g(rng);
  }
  SceneConfig undamped = s;
  undamped.contact.k_n = d.k_n;
  undamped.contact.eta_n = 0.0;
  validate(undamped);
  sys::initial_forces(undamped, w);
  const double e0 = total_energy(w, d.k_n);
  double worst = 0, first = 0, last = 0;
  std::int64_t k = 0;
  test::advance(undamped, w, s.shear.steps, [&](const World& x) {
    if (++k % 1000 == 0) {
      const double e = total_energy(x, d.k_n);
      worst = std::max(worst, std::abs(e - e0) / e0);
      if (k <= tenth)
        first += e / static_cast<double>(tenth / 1000);
      if (k > s.shear.steps - tenth)
        last += e / static_cast<double>(tenth / 1000);
    }
  });
  INFO("largest relative energy error " << worst << ", drift " << (last - first) / e0);
  // Velocity Verlet conserves a shadow energy: the error stays bounded and does not drift.
  CHECK(worst < 1e-2);
  CHECK(std::abs(last - first) / e0 < 2e-3);
}

TEST_CASE("strongly overdamped contacts (restitution 0.01) stay stable") {
  SceneConfig s = test::small_scene(128, 0.1);
  s.contact.restitution = 0.01;
  validate(s);
  World w = test::packed(s);
  CHECK_NOTHROW(test::advance(s, w, 3000));
  CHECK(all_finite(w));
  CHECK(w.obs.pressure > 0);
}

TEST_CASE("packing near jamming (0.845) and very dense (0.95)") {
  for (double phi : {0.845, 0.95}) {
    CAPTURE(phi);
    SceneConfig s = test::small_scene(256, 0.1);
    s.particles.phi = phi;
    s.packing.grow_steps = 4000;
    s.packing.relax_steps = 4000;
    validate(s);
    const Derived d = derive(s);
    World w;
    const sys::PackingReport r = sys::make_packing(s, d, w);
    double area = 0;
    for (double rad : w.particles.radius)
      area += std::numbers::pi * rad * rad;
    CHECK(area / (d.box_length * d.box_length) == doctest::Approx(phi).epsilon(1e-12));
    INFO("max overlap " << r.max_overlap_ratio);
    CHECK(r.max_overlap_ratio < 0.3);
    w.dt = s.shear.dt;
    w.strain_step = s.shear.strain_step;
    w.box.shear_rate = s.shear.strain_step / s.shear.dt;
    sys::initial_forces(s, w);
    CHECK_NOTHROW(test::advance(s, w, 1000));
    CHECK(all_finite(w));
    if (phi < 0.85) { // near jamming some disks carry no load: rattlers
      std::vector<int> z(w.particles.size(), 0);
      for (std::size_t k = 0; k < w.contacts.size(); ++k)
        if (w.contacts.overlap[k] > 0)
          ++z[w.contacts.i[k]], ++z[w.contacts.j[k]];
      const auto rattlers = std::count(z.begin(), z.end(), 0);
      CHECK(rattlers > 0);
      for (std::size_t k = 0; k < z.size(); ++k)
        if (z[k] == 0)
          REQUIRE((w.particles.fx[k] == 0.0 && w.particles.fy[k] == 0.0));
    }
  }
}

TEST_CASE("long strain: 100 units at a large strain step, no drift") {
  SceneConfig s = test::small_scene(64, 0.3, 1e-3);
  s.shear.strain_end = 100;
  validate(s);
  World w = test::packed(s);
  const double L = w.box.length;
  double m1 = 0, m2 = 0, worst_history = 0, max_offset = 0, max_coord = 0;
  std::int64_t n1 = 0, n2 = 0, k = 0;
  test::advance(s, w, total_steps(s), [&](const World& x) {
    ++k;
    if (x.box.strain > 10 && x.box.strain <= 55)
      m1 += x.obs.sigma, ++n1;
    else if (x.box.strain > 55)
      m2 += x.obs.sigma, ++n2;
    max_offset = std::max(max_offset, std::abs(x.box.offset));
    if (k % 100 == 0) {
      for (std::size_t c = 0; c < x.contacts.size(); ++c) {
        // The projection keeps |f_t| = |k_t xi + eta_t v_t| <= mu |f_n| on every contact;
        // pairs apart carry no history.
        const double xi = x.contacts.xi_t[c];
        if (!(x.contacts.overlap[c] > 0)) {
          worst_history = std::max(worst_history, std::abs(xi));
          continue;
        }
        const double f = std::abs(x.contacts.ft[c]);
        worst_history = std::max(worst_history, f - s.contact.mu * std::abs(x.contacts.fn[c]) -
                                                    1e-15 * std::abs(x.contacts.fn[c]));
      }
      for (std::size_t p = 0; p < x.particles.size(); ++p)
        max_coord = std::max({max_coord, std::abs(x.particles.x[p]), std::abs(x.particles.y[p])});
    }
  });
  CHECK(w.box.strain == strain_at_step(s, total_steps(s))); // the clock's product, not a sum
  CHECK(w.box.strain == doctest::Approx(100.0).scale(0).epsilon(1e-15));
  CHECK(all_finite(w));
  CHECK(max_offset < 1.1 * L);      // kept modulo L
  CHECK(max_coord < 0.5 * L + 1.0); // positions stay in the box (plus drift between rebuilds)
  CHECK(worst_history < 1e-12);
  m1 /= static_cast<double>(n1);
  m2 /= static_cast<double>(n2);
  INFO("mean sigma over strain 10-55: " << m1 << ", 55-100: " << m2);
  CHECK(m1 > 0);
  CHECK(std::abs(m2 - m1) < 0.15 * m1); // no systematic drift with strain
}

TEST_CASE("tiny boxes: refused clearly below two interaction ranges, correct just above") {
  for (std::int64_t n : {2, 4, 8}) {
    SceneConfig s = test::small_scene(n, 0.1);
    CHECK_THROWS_WITH_AS(validate(s), doctest::Contains("two interaction ranges"), SceneError);
  }
  SceneConfig s = test::small_scene(10, 0.1); // L = 2.99, just above 2 (d_large + skin)
  validate(s);
  World w = test::packed(s);
  CHECK(covered_along_run(s, w, 3000, 1));
  CHECK(all_finite(w));
}

TEST_CASE("extreme size ratio 1:10: the neighbor grid stays correct along a sheared run") {
  // Equal masses and one stiffness for all sizes (the paper's model) make a dense 1:10 packing
  // crush its small disks, so this case is a sheared dense gas: it exercises the grid (cells
  // sized by the large disks, many small ones per cell) rather than the contact law.
  SceneConfig s = test::small_scene(256, 0.1, 1e-4);
  s.particles.diameter_ratio = 10.0;
  s.particles.phi = 0.6;
  s.packing.phi_start = 0.3;
  validate(s);
  World w = test::packed(s);
  CHECK(covered_along_run(s, w, 2000, 50));
  CHECK(all_finite(w));
}

TEST_CASE("zero contacts, pairs exactly touching") {
  // A dilute gas at rest, sheared so slowly that no pair meets: the stress is exactly zero at
  // every step and no avalanche is found.
  SceneConfig s = test::small_scene(128, 0.1, 1e-7);
  s.particles.phi = 0.2;
  s.packing.phi_start = 0.1;
  validate(s);
  World w = test::packed(s);
  for (std::size_t k = 0; k < w.particles.size(); ++k)
    w.particles.vx[k] = w.particles.vy[k] = 0.0;
  bool zero = true;
  const sys::Plan plan = test::advance(s, w, 2000, [&](const World& x) {
    zero = zero && x.obs.contacts == 0 && x.obs.sigma == 0.0 && x.obs.pressure == 0.0 &&
           x.obs.kinetic_energy == 0.0;
  });
  CHECK(zero);
  CHECK(plan.state->trackers->total.pending().empty());

  // Two disks at exactly r_i + r_j: no contact, no force, no history.
  World t = test::tiny_world(10.0, {{0.0, 0.0, 0.5}, {1.0, 0.0, 0.5}});
  test::stepper(test::paper_constants(), 0.5).forces(t, true);
  CHECK(t.contacts.overlap[0] == 0.0);
  CHECK(t.contacts.fn[0] == 0.0);
  CHECK(t.contacts.ft[0] == 0.0);
  CHECK(t.contacts.xi_t[0] == 0.0);
  CHECK(t.particles.fx[0] == 0.0);
}
