// 1 and 2 threads give bitwise identical trajectories on both executors of engine/parallel.hpp
// (the BlockTeam and TBB alone): positions, the stress series and the avalanche catalogues over
// 10^4 steps, on a scene whose parallel loops really split (N = 4608: nine particle blocks of 512,
// and pair loops of more than 4 x 2048 slots, which the team splits), with the particles re-sorted
// at every rebuild. Under the sanitizers (the asan preset) both scenes run 10^3 steps: the same
// scene, executors, split loops and re-sorting rebuilds (about ten of them) and catalogues (over a
// hundred events each), and the same checks, in a tenth of the steps at mu = 0.1 and a third at mu
// = 0; the release suite runs the full length.
#include <optional>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include "engine/parallel.hpp"
#include "support/sanitized.hpp"
#include "support/scene_runner.hpp"

using namespace av;

namespace {

struct Trace {
  World w;
  std::vector<double> sigma, sigma_n, sigma_t, pressure;
  std::vector<AvalancheRecord> total, normal, tangential;
  std::int64_t rebuilds = 0;
};

/// On a BlockTeam (a ThreadScope, as the step loops run) or, with team = false, on TBB's
/// parallel_for alone (as a system driven outside any scope runs).
Trace run(const SceneConfig& s, const World& start, int threads, std::int64_t steps,
          bool team = true) {
  std::optional<ThreadScope> scope;
  std::optional<tbb::global_control> limit;
  if (team)
    scope.emplace(threads);
  else
    limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  Trace t;
  t.w = start;
  const std::int64_t r0 = t.w.neighbor.rebuilds;
  sys::Plan plan = test::advance(s, t.w, steps, [&](const World& w) {
    t.sigma.push_back(w.obs.sigma);
    t.sigma_n.push_back(w.obs.sigma_n);
    t.sigma_t.push_back(w.obs.sigma_t);
    t.pressure.push_back(w.obs.pressure);
  });
  t.total = plan.state->trackers->total.take();
  t.normal = plan.state->trackers->normal.take();
  t.tangential = plan.state->trackers->tangential.take();
  t.rebuilds = t.w.neighbor.rebuilds - r0;
  return t;
}

bool same(const std::vector<AvalancheRecord>& a, const std::vector<AvalancheRecord>& b) {
  if (a.size() != b.size())
    return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const AvalancheRecord &x = a[k], &y = b[k];
    // interval is NaN for the first event: compare bits of everything else, NaN-ness of it.
    if (x.start_strain != y.start_strain || x.size != y.size || x.duration != y.duration ||
        x.max_drop_rate != y.max_drop_rate ||
        !(x.interval == y.interval || (x.interval != x.interval && y.interval != y.interval)))
      return false;
  }
  return true;
}

} // namespace

TEST_CASE("1 and 2 threads give bitwise identical positions, stress series and avalanches") {
  for (double mu : {0.1, 0.0}) {
    CAPTURE(mu);
    SceneConfig s = test::small_scene(4608, mu, 1e-5);
    s.packing.grow_steps = 600;
    s.packing.relax_steps = 300;
    validate(s);
    World start = test::packed(s);
    start.neighbor.reorder = true;
    start.neighbor.valid = false; // the first step rebuilds and re-sorts
    const std::int64_t steps = test::sanitized ? 1000 : mu > 0 ? 10000 : 3000;
    // Both executors of engine/parallel.hpp: the team at mu = 0.1, TBB alone at mu = 0.
    const Trace one = run(s, start, 1, steps), two = run(s, start, 2, steps, mu > 0);
    REQUIRE(one.w.particles.size() > 2 * block_size);
    REQUIRE(one.w.contacts.size() > 4 * team_grain); // the team's, not the calling thread's
    CHECK(one.rebuilds >= 2);
    CHECK(one.rebuilds == two.rebuilds);
    const ParticleStore &a = one.w.particles, &b = two.w.particles;
    bool positions = true;
    for (std::size_t k = 0; k < a.size(); ++k)
      positions = positions && a.x[k] == b.x[k] && a.y[k] == b.y[k] && a.vx[k] == b.vx[k] &&
                  a.vy[k] == b.vy[k] && a.omega[k] == b.omega[k] && a.tag[k] == b.tag[k];
    CHECK(positions);
    CHECK(one.sigma == two.sigma);
    CHECK(one.sigma_n == two.sigma_n);
    CHECK(one.sigma_t == two.sigma_t);
    CHECK(one.pressure == two.pressure);
    CHECK(one.total.size() > 10);
    CHECK(same(one.total, two.total));
    CHECK(same(one.normal, two.normal));
    CHECK(same(one.tangential, two.tangential));
  }
}

TEST_CASE("the schedule's levels: the contact pipeline is a chain; run_step == sequential") {
  SceneConfig s = test::small_scene(300, 0.1, 1e-4);
  s.analysis.spectrum = true; // tracker and spectrum both read observables: one level of two
  validate(s);
  const sys::Plan plan = sys::make_plan(s, derive(s), nullptr);
  Schedule sched(plan.systems);
  std::size_t multi = 0;
  for (const auto& level : sched.levels()) {
    multi += level.size() > 1;
    for (std::size_t k : level)
      for (std::size_t a : sched.dependencies()[k]) // every dependency sits in an earlier level
        for (const auto& same : level)
          CHECK(same != a);
  }
  CHECK(multi >= 1);
  // The contact pipeline is a chain: each of its systems in a level after the previous one.
  std::vector<std::size_t> level_of(plan.systems.size());
  for (std::size_t l = 0; l < sched.levels().size(); ++l)
    for (std::size_t k : sched.levels()[l])
      level_of[k] = l;
  std::vector<std::size_t> chain;
  for (std::size_t k = 0; k < plan.systems.size(); ++k)
    for (const char* name : {"neighbor_rebuild", "contact_force", "force_accumulate"})
      if (plan.systems[k].name == name)
        chain.push_back(level_of[k]);
  REQUIRE(chain.size() == 3);
  CHECK(chain[0] < chain[1]);
  CHECK(chain[1] < chain[2]);
  const ThreadScope scope(2);
  World a = test::packed(s), b = a;
  sys::Plan pa = sys::make_plan(s, derive(s), nullptr), pb = sys::make_plan(s, derive(s), nullptr);
  Schedule sa(pa.systems), sb(pb.systems);
  for (int k = 0; k < 300; ++k) {
    sa.run_step(a);
    sb.run_step_sequential(b);
  }
  bool same = a.obs.sigma == b.obs.sigma;
  for (std::size_t k = 0; k < a.particles.size(); ++k)
    same = same && a.particles.x[k] == b.particles.x[k] && a.particles.vy[k] == b.particles.vy[k];
  CHECK(same);
}
