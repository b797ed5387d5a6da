// contact_gather (the pass and the gather block by block) equals contact_force then
// force_accumulate: forces, torques, velocities, histories, records and kinetic lanes bit for bit
// whatever order its blocks come in and on any thread count; its stress sums (per particle
// block) equal the slot blocks' within round-off.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <doctest/doctest.h>

#include "engine/parallel.hpp"
#include "support/scene_runner.hpp"
#include "systems/contact_gather.hpp"
#include "systems/plan.hpp"

using namespace av;

namespace {

World sheared(std::int64_t n, double mu) {
  SceneConfig s = test::small_scene(n, mu, 1e-4);
  validate(s);
  World w = test::packed(s);
  w.neighbor.reorder = true;
  test::advance(s, w, 100);
  sys::neighbor_update(w); // the pair list the plan's pass would see
  return w;
}

struct Setup {
  sys::ContactGatherParams prm;
  sys::StressPartials stress;
  sys::KineticPartials kinetic;
};

// The plan's parameters for the standard law (capped, or none at mu = 0), with its hand-overs.
void configure(Setup& u, const World& w, double mu) {
  const bool fr = mu > 0;
  SceneConfig s = test::small_scene(static_cast<std::int64_t>(w.particles.size()), mu, 1e-4);
  validate(s);
  const Derived d = derive(s);
  u.prm.force = {.k_n = d.k_n,
                 .eta_n = d.eta_n,
                 .tangential = fr ? kern::TangentialMode::capped : kern::TangentialMode::none,
                 .k_t = d.k_t,
                 .eta_t = d.eta_t,
                 .mu = mu,
                 .stress = &u.stress,
                 .pair_forces = true};
  u.prm.gather = {.frictional = fr,
                  .kick = true,
                  .rotation = fr,
                  .pair_forces = true,
                  .kinetic = &u.kinetic};
}

// Every per-particle and per-slot result of a against b, bit for bit.
void same_state(const World& a, const World& b) {
  const ParticleStore &p = a.particles, &q = b.particles;
  REQUIRE(p.size() == q.size());
  bool same = true;
  for (std::size_t k = 0; k < p.size(); ++k)
    same = same && p.fx[k] == q.fx[k] && p.fy[k] == q.fy[k] && p.torque[k] == q.torque[k] &&
           p.vx[k] == q.vx[k] && p.vy[k] == q.vy[k] && p.omega[k] == q.omega[k];
  CHECK(same);
  const ContactStore &c = a.contacts, &d = b.contacts;
  REQUIRE(c.size() == d.size());
  bool slots = c.pair_force.size() == d.pair_force.size();
  for (std::size_t k = 0; slots && k < c.size(); ++k)
    slots = c.fn[k] == d.fn[k] && c.ft[k] == d.ft[k] && c.xi_t[k] == d.xi_t[k] &&
            c.overlap[k] == d.overlap[k] && c.sliding[k] == d.sliding[k];
  for (std::size_t k = 0; slots && k < c.pair_force.size(); ++k)
    slots = c.pair_force[k] == d.pair_force[k];
  CHECK(slots);
}

bool same_lanes(const sys::KineticPartials& a, const sys::KineticPartials& b) {
  if (a.blocks.size() != b.blocks.size() || !a.fresh || !b.fresh)
    return false;
  for (std::size_t k = 0; k < a.blocks.size(); ++k)
    for (std::size_t l = 0; l < kern::stress_lanes; ++l)
      if (a.blocks[k].lane[l] != b.blocks[k].lane[l])
        return false;
  return true;
}

double total(const sys::StressPartials& s, std::size_t q) {
  double t = 0;
  for (const kern::StressLanes& b : s.blocks)
    t += b.total(q);
  return t;
}

} // namespace

TEST_CASE("contact_gather equals contact_force then force_accumulate, in any block order") {
  for (const double mu : {0.0, 0.1}) {
    CAPTURE(mu);
    const World start = sheared(2048, mu); // 4 particle blocks, about 12 slot blocks
    const std::size_t blocks = block_count(start.particles.size());
    REQUIRE(blocks == 4);

    Setup ref;
    configure(ref, start, mu);
    World separate = start;
    {
      const ThreadScope one(1);
      sys::contact_force(ref.prm.force, separate);
      sys::force_accumulate(ref.prm.gather, separate);
    }
    CHECK(ref.stress.particles == 0); // per slot block
    CHECK(ref.stress.blocks.size() == block_count(separate.contacts.size()));

    std::vector<std::vector<std::size_t>> orders = {{0, 1, 2, 3}, {3, 2, 1, 0}, {2, 0, 3, 1}};
    for (const auto& order : orders) {
      CAPTURE(order[0]);
      Setup u;
      configure(u, start, mu);
      World fused = start;
      sys::contact_gather_in_order(u.prm, fused, order);
      same_state(fused, separate);
      CHECK(same_lanes(u.kinetic, ref.kinetic));
      // In order, every block finds the ones before it done; otherwise some particles wait.
      if (order.front() == 0 && order[1] == 1)
        CHECK(sys::contact_gather_deferred() == 0);
      else
        CHECK(sys::contact_gather_deferred() > 0);
      // The stress sums: one block per particle block, equal to the slot blocks' in round-off.
      CHECK(u.stress.particles == fused.particles.size());
      CHECK(u.stress.blocks.size() == blocks);
      for (std::size_t q = 0; q < kern::StressLanes::count; ++q) {
        const double a = total(u.stress, q), b = total(ref.stress, q);
        CHECK(std::abs(a - b) <= 1e-13 * std::max(1e-300, std::abs(b)));
      }
      // Touching and sliding counts are exact.
      CHECK(total(u.stress, kern::StressLanes::contacts) ==
            total(ref.stress, kern::StressLanes::contacts));
    }

    // On TBB's executor (no scope: blocks in any order on any thread) and on a team of two.
    for (const int threads : {0, 2}) {
      CAPTURE(threads);
      Setup u;
      configure(u, start, mu);
      World fused = start;
      if (threads) {
        const ThreadScope scope(threads);
        sys::contact_gather(u.prm, fused);
      } else {
        sys::contact_gather(u.prm, fused);
      }
      same_state(fused, separate);
      CHECK(same_lanes(u.kinetic, ref.kinetic));
    }
  }
}

TEST_CASE("contact_gather on one thread defers nothing, and refuses a law it cannot gather") {
  World w = sheared(1024, 0.1);
  Setup u;
  configure(u, w, 0.1);
  {
    const ThreadScope one(1);
    sys::contact_gather(u.prm, w);
  }
  CHECK(sys::contact_gather_deferred() == 0);
  CHECK(u.kinetic.fresh);

  Setup bad = u;
  bad.prm.force.tangential = kern::TangentialMode::history; // a projection runs after the pass
  CHECK_THROWS_AS(sys::contact_gather(bad.prm, w), std::invalid_argument);
  bad = u;
  bad.prm.gather.pair_forces = false;
  CHECK_THROWS_AS(sys::contact_gather(bad.prm, w), std::invalid_argument);
  CHECK_THROWS_AS(sys::contact_gather_in_order(u.prm, w, {0}), std::invalid_argument);
  CHECK_THROWS_AS(sys::contact_gather_in_order(u.prm, w, {0, 0}), std::invalid_argument);
}
