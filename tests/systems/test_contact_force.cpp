// The fused contact_force equals the chain contact_update -> normal_force -> tangential_force
// on a sheared packing; the skinned, re-sorted neighbor list never misses a contact along a
// sheared run and carries every history through the re-sort.
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include <doctest/doctest.h>

#include "kernels/dispatch.hpp"
#include "support/scene_runner.hpp"
#include "support/tiny_world.hpp"
#include "systems/contact_force.hpp"
#include "systems/contact_update.hpp"
#include "systems/force_accumulate.hpp"
#include "systems/normal_force.hpp"
#include "systems/plan.hpp"
#include "systems/tangential_force.hpp"

using namespace av;

namespace {

/// A sheared packing (N = 400) a few hundred steps into the shear, so that histories, sliding
/// contacts and spins are all present.
World sheared(double mu) {
  SceneConfig s = test::small_scene(400, mu, 1e-4);
  validate(s);
  World w = test::packed(s);
  w.neighbor.reorder = true;
  test::advance(s, w, 300);
  return w;
}

void compare(const ContactStore& a, const ContactStore& b, bool frictional) {
  REQUIRE(a.size() == b.size());
  std::size_t touching = 0, sliding = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    CAPTURE(k);
    REQUIRE(b.nx[k] == doctest::Approx(a.nx[k]).epsilon(1e-14).scale(1e-300));
    REQUIRE(b.ny[k] == doctest::Approx(a.ny[k]).epsilon(1e-14).scale(1e-300));
    REQUIRE(b.dist[k] == doctest::Approx(a.dist[k]).epsilon(1e-14));
    REQUIRE(b.overlap[k] == doctest::Approx(a.overlap[k]).epsilon(1e-14).scale(1e-300));
    REQUIRE(b.fn[k] == doctest::Approx(a.fn[k]).epsilon(1e-14).scale(1e-300));
    if (frictional) {
      REQUIRE(b.xi_t[k] == doctest::Approx(a.xi_t[k]).epsilon(1e-14).scale(1e-300));
      REQUIRE(b.ft[k] == doctest::Approx(a.ft[k]).epsilon(1e-14).scale(1e-300));
      REQUIRE(b.sliding[k] == a.sliding[k]);
    }
    touching += a.overlap[k] > 0;
    sliding += a.sliding[k];
  }
  CHECK(touching > a.size() / 4);
  if (frictional)
    CHECK(sliding > 0);
}

} // namespace

TEST_CASE("the fused contact_force equals the chain of separate systems") {
  const Derived d = test::paper_constants();
  for (double mu : {0.0, 0.1}) {
    CAPTURE(mu);
    const World base = sheared(mu);
    const bool fr = mu > 0;
    World chain = base;
    sys::contact_update({.frictional = fr, .advance_history = true}, chain);
    sys::normal_force({.k_n = d.k_n, .eta_n = d.eta_n}, chain);
    if (fr)
      sys::tangential_force({.k_t = d.k_t, .eta_t = d.eta_t, .mu = mu}, chain);

    const auto mode = fr ? kern::TangentialMode::history : kern::TangentialMode::none;
    World fused = base;
    sys::contact_force({.k_n = d.k_n, .eta_n = d.eta_n, .tangential = mode}, fused);
    if (fr)
      sys::tangential_force({.k_t = d.k_t, .eta_t = d.eta_t, .mu = mu}, fused);
    compare(chain.contacts, fused.contacts, fr);
    CHECK(fused.contacts.vn.empty()); // the fused pass keeps no intermediate normal velocity

    if (fr) { // the cap inside the pass as well
      World capped = base;
      sys::contact_force({.k_n = d.k_n,
                          .eta_n = d.eta_n,
                          .tangential = kern::TangentialMode::capped,
                          .k_t = d.k_t,
                          .eta_t = d.eta_t,
                          .mu = mu},
                         capped);
      compare(chain.contacts, capped.contacts, true);
      CHECK(capped.contacts.vt.empty());
    }
    // The scalar reference of the fused pass gives the same.
    kern::set_simd(kern::Simd::scalar);
    World scalar = base;
    sys::contact_force({.k_n = d.k_n, .eta_n = d.eta_n, .tangential = mode}, scalar);
    if (fr)
      sys::tangential_force({.k_t = d.k_t, .eta_t = d.eta_t, .mu = mu}, scalar);
    kern::set_simd(kern::Simd::automatic);
    compare(chain.contacts, scalar.contacts, fr);
  }
}

TEST_CASE("with a variant law, the fused pass and the chain advance the history once, alike") {
  // A variant law advances the history in the friction projection: contact_force and
  // contact_update then leave it as it was (zeroing separated pairs) and write vt.
  const Derived d = test::paper_constants();
  const double mu = 0.1;
  const World base = sheared(mu);
  using Law = kern::FrictionLaw;
  std::vector<Law> laws(3);
  laws[0].velocity = Law::Velocity::peculiar; // the standard projection, peculiar vt
  laws[1].history = Law::History::freeze;
  laws[1].direction = Law::Direction::velocity;
  laws[2].velocity = Law::Velocity::peculiar;
  laws[2].slip_test = Law::SlipTest::elastic;
  laws[2].cap = Law::Cap::elastic;
  for (const Law& law : laws) {
    const ContactModel m = test::model(d, mu, law);
    CAPTURE(m.describe());
    const bool deferred = m.needs_any(need_history_in_projection);
    const bool peculiar = law.velocity == Law::Velocity::peculiar;
    const sys::TangentialForceParams fp{
        .k_t = d.k_t, .eta_t = d.eta_t, .mu = mu, .law = law, .k_n = d.k_n};
    World chain = base;
    sys::contact_update(
        {.frictional = true, .advance_history = !deferred, .peculiar_tangential = peculiar}, chain);
    sys::normal_force({.k_n = d.k_n, .eta_n = d.eta_n}, chain);
    sys::tangential_force(fp, chain);
    World fused = base;
    sys::contact_force({.k_n = d.k_n,
                        .eta_n = d.eta_n,
                        .tangential = test::model(d, mu, law).tangential_mode(true),
                        .advance_history = !deferred},
                       fused);
    sys::tangential_force(fp, fused);
    compare(chain.contacts, fused.contacts, true);
    // The variant differs from the standard law on this state.
    World standard = base;
    sys::contact_force(
        {.k_n = d.k_n, .eta_n = d.eta_n, .tangential = kern::TangentialMode::history}, standard);
    sys::tangential_force({.k_t = d.k_t, .eta_t = d.eta_t, .mu = mu}, standard);
    std::size_t differ = 0;
    for (std::size_t k = 0; k < base.contacts.size(); ++k)
      differ += standard.contacts.ft[k] != fused.contacts.ft[k] ||
                standard.contacts.xi_t[k] != fused.contacts.xi_t[k];
    CHECK(differ > 0);
  }
}

TEST_CASE("the skinned, re-sorted neighbor list never misses a contact along a sheared run") {
  // A fast shear (strain step 1e-3) so that the list is rebuilt (and re-sorted) often.
  SceneConfig s = test::small_scene(300, 0.1, 1e-3);
  validate(s);
  World w = test::packed(s);
  w.neighbor.reorder = true;
  const std::int64_t rebuilds0 = w.neighbor.rebuilds;
  std::size_t checked = 0, missed = 0, lost_history = 0;
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> history; // by tags
  test::advance(s, w, 1500, [&](const World& v) {
    const ParticleStore& p = v.particles;
    const ContactStore& c = v.contacts;
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> listed;
    for (std::size_t k = 0; k < c.size(); ++k)
      listed[{std::min(c.i[k], c.j[k]), std::max(c.i[k], c.j[k])}] = k;
    for (std::uint32_t i = 0; i < p.size(); ++i)
      for (std::uint32_t j = i + 1; j < p.size(); ++j) {
        double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
        v.box.minimum_image(dx, dy);
        const double reach = p.radius[i] + p.radius[j];
        if (dx * dx + dy * dy < reach * reach) {
          ++checked;
          const auto it = listed.find({i, j});
          if (it == listed.end()) {
            ++missed;
            continue;
          }
          // The pair's slot is the minimum image, and its history continued from the
          // previous step (keyed by tags: indices move at every re-sort).
          const std::size_t k = it->second;
          const auto key = std::minmax(p.tag[i], p.tag[j]);
          const auto h = history.find(key);
          if (h != history.end() && c.xi_t[k] == 0.0 && h->second != 0.0)
            ++lost_history;
        }
      }
    history.clear();
    for (std::size_t k = 0; k < c.size(); ++k)
      if (c.overlap[k] > 0)
        history[std::minmax(p.tag[c.i[k]], p.tag[c.j[k]])] = c.xi_t[k];
  });
  CHECK(w.neighbor.rebuilds - rebuilds0 > 5);
  CHECK(checked > 1000);
  CHECK(missed == 0);
  CHECK(lost_history == 0);
}

TEST_CASE("re-sorting at a rebuild permutes particles and carries every history by identity") {
  SceneConfig s = test::small_scene(400, 0.1, 1e-4);
  validate(s);
  World w = test::packed(s);
  test::advance(s, w, 200);
  std::map<std::uint32_t, std::pair<double, double>> where; // tag -> position
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> xi;
  for (std::size_t q = 0; q < w.particles.size(); ++q)
    where[w.particles.tag[q]] = {w.particles.x[q], w.particles.y[q]};
  const ContactStore& c = w.contacts;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c.overlap[k] > 0)
      xi[std::minmax(w.particles.tag[c.i[k]], w.particles.tag[c.j[k]])] = c.xi_t[k];
  w.neighbor.reorder = true;
  sys::neighbor_rebuild(w);
  bool moved = false;
  for (std::size_t q = 0; q < w.particles.size(); ++q)
    moved = moved || w.particles.tag[q] != q;
  CHECK(moved);
  std::size_t found = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const auto key = std::minmax(w.particles.tag[c.i[k]], w.particles.tag[c.j[k]]);
    const auto it = xi.find(key);
    if (it != xi.end()) {
      CHECK(c.xi_t[k] == it->second);
      ++found;
    }
    CHECK(c.i[k] < c.j[k]);
    if (k > 0)
      CHECK((c.i[k - 1] < c.i[k] || (c.i[k - 1] == c.i[k] && c.j[k - 1] < c.j[k])));
  }
  CHECK(found == xi.size());
  CHECK(xi.size() > 100);
  // Positions moved with their particles (wrapping aside, which the rebuild does).
  for (std::size_t q = 0; q < w.particles.size(); ++q) {
    double dx = w.particles.x[q] - where[w.particles.tag[q]].first;
    double dy = w.particles.y[q] - where[w.particles.tag[q]].second;
    w.box.minimum_image(dx, dy);
    CHECK(std::abs(dx) + std::abs(dy) < 1e-9);
  }
}

TEST_CASE("the plan's one contact pass (tangential law and stress sums) gives the separate "
          "passes' bits") {
  // The plan runs the standard law as one pass (TangentialMode::capped) that also leaves the
  // stress sums; a variant law runs contact_force (history) + tangential_force, and stress
  // sums the stored slots. Forces, histories and observables must be the same bits either way,
  // on every instruction set and in the scalar reference, or trajectories would move.
  const Derived d = test::paper_constants();
  for (double mu : {0.0, 0.1}) {
    CAPTURE(mu);
    const World base = sheared(mu);
    const bool fr = mu > 0;
    World separate = base;
    sys::contact_force(
        {.k_n = d.k_n,
         .eta_n = d.eta_n,
         .tangential = fr ? kern::TangentialMode::history : kern::TangentialMode::none},
        separate);
    if (fr)
      sys::tangential_force({.k_t = d.k_t, .eta_t = d.eta_t, .mu = mu}, separate);
    sys::stress({.frictional = fr}, separate);

    // The reference sums in plain slot order (another order of the same terms: round-off).
    double sxy = 0, syx = 0, sn = 0, st = 0;
    std::int64_t contacts = 0, sliding = 0;
    const ContactStore& c = separate.contacts;
    for (std::size_t k = 0; k < c.size(); ++k) {
      const double ft = fr ? c.ft[k] : 0.0;
      const double fx = c.fn[k] * c.nx[k] - ft * c.ny[k], fy = c.fn[k] * c.ny[k] + ft * c.nx[k];
      sxy += fx * c.dist[k] * c.ny[k];
      syx += fy * c.dist[k] * c.nx[k];
      sn += c.fn[k] * c.dist[k] * c.nx[k] * c.ny[k];
      st += ft * c.dist[k] * 0.5 * (c.nx[k] * c.nx[k] - c.ny[k] * c.ny[k]);
      contacts += c.overlap[k] > 0;
      sliding += fr ? c.sliding[k] : 0;
    }
    const double a = -1.0 / (base.box.length * base.box.length);
    CHECK(separate.obs.sigma == doctest::Approx(0.5 * a * (sxy + syx)).scale(0).epsilon(1e-12));
    CHECK(separate.obs.sigma_n == doctest::Approx(a * sn).scale(0).epsilon(1e-12));
    if (fr)
      CHECK(separate.obs.sigma_t == doctest::Approx(a * st).scale(0).epsilon(1e-11));
    CHECK(separate.obs.contacts == contacts);
    CHECK(separate.obs.sliding == sliding);
    CHECK(contacts > 0);
    if (fr)
      CHECK(sliding > 0);

    // The standard law's one pass, with its stress sums, and its forces to pair_force or not.
    auto capped_pass = [&](World& w, sys::StressPartials& sums, bool pair_forces) {
      sys::contact_force({.k_n = d.k_n,
                          .eta_n = d.eta_n,
                          .tangential = test::model(d, mu).tangential_mode(fr),
                          .k_t = d.k_t,
                          .eta_t = d.eta_t,
                          .mu = mu,
                          .stress = &sums,
                          .pair_forces = pair_forces},
                         w);
    };
    // The separate systems' observables, bit for bit.
    auto same_stress = [&](const Observables& o) {
      CHECK(o.sxx == separate.obs.sxx);
      CHECK(o.sxy == separate.obs.sxy);
      CHECK(o.syx == separate.obs.syx);
      CHECK(o.syy == separate.obs.syy);
      CHECK(o.sigma_n == separate.obs.sigma_n);
      CHECK(o.sigma_t == separate.obs.sigma_t);
      CHECK(o.contacts == separate.obs.contacts);
      CHECK(o.sliding == separate.obs.sliding);
    };
    for (const auto simd : {kern::Simd::automatic, kern::Simd::scalar}) {
      kern::set_simd(simd);
      CAPTURE(kern::simd_name());
      sys::StressPartials partials;
      World one = base;
      capped_pass(one, partials, false);
      sys::stress({.frictional = fr, .partials = &partials}, one);
      const ContactStore& o = one.contacts;
      bool same = o.size() == c.size();
      for (std::size_t k = 0; same && k < o.size(); ++k)
        same =
            o.fn[k] == c.fn[k] && o.nx[k] == c.nx[k] && o.ny[k] == c.ny[k] &&
            o.dist[k] == c.dist[k] && o.overlap[k] == c.overlap[k] &&
            (!fr || (o.ft[k] == c.ft[k] && o.xi_t[k] == c.xi_t[k] && o.sliding[k] == c.sliding[k]));
      CHECK(same);
      same_stress(one.obs);
      // Stale sums (another pair list) are not used: the stress system sums the slots.
      partials.rebuilds = -7;
      World stale = one;
      sys::stress({.frictional = fr, .partials = &partials}, stale);
      CHECK(stale.obs.sigma == separate.obs.sigma);

      // The plan's pass (forces to pair_force) stores no nx, ny, dist; the stress over the
      // slots then forms them from the positions (slot_geometry), and so does store_geometry:
      // the pass's bits either way.
      World fused = base;
      sys::StressPartials none;
      capped_pass(fused, none, true);
      CHECK_FALSE(sys::geometry_stored(fused.contacts));
      CHECK(fused.contacts.nx.capacity() == 0);
      { // a gather over the columns has nothing to read: refused, not read out of bounds
        World copy = fused;
        CHECK_THROWS_AS(sys::force_accumulate({.frictional = fr}, copy), std::logic_error);
      }
      none.rebuilds = -7;
      sys::stress({.frictional = fr, .partials = &none}, fused);
      same_stress(fused.obs);
      sys::store_geometry(fused);
      REQUIRE(sys::geometry_stored(fused.contacts));
      CHECK(fused.contacts.nx == c.nx);
      CHECK(fused.contacts.ny == c.ny);
      CHECK(fused.contacts.dist == c.dist);
      CHECK(fused.contacts.overlap == c.overlap);
    }
    kern::set_simd(kern::Simd::automatic);
  }
}
