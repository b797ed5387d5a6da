#include "engine/schedule.hpp"

#include <algorithm>

#include <tbb/task_arena.h>
#include <tbb/task_group.h>

namespace av {

std::string describe(std::uint32_t mask) {
  static const char* names[] = {
      "positions",  "velocities", "spins",    "forces",       "torques",          "box",
      "pairs",      "geometry",   "history",  "normal_force", "tangential_force", "observables",
      "avalanches", "spectrum",   "run_file", "static_props", "last_good"};
  std::string out;
  for (std::uint32_t b = 0; b < std::size(names); ++b)
    if (mask & (1u << b)) {
      if (!out.empty())
        out += ", ";
      out += names[b];
    }
  return out.empty() ? "-" : out;
}

// The plan's systems form (nearly) a chain: each one reads what the previous wrote, so a flow
// graph per step bought no concurrency and cost a task per system per step (measured with 2
// threads at N = 1024: about 1 us per node, ~10% of the step). Instead the dependencies are
// layered once: level(b) = 1 + max level of the systems b waits for. A step runs the levels in
// order; a level of one system runs inline on the calling thread (its parallel loops still use
// every thread), and only several independent systems due in the same step become concurrent
// tasks.
struct Schedule::Graph {
  std::vector<SystemEntry> systems;
  std::vector<std::vector<std::size_t>> deps;
  std::vector<std::vector<std::size_t>> levels;

  void run(std::size_t k, World& w) const {
    const SystemEntry& s = systems[k];
    if (!s.when || s.when(w))
      s.run(w);
  }
};

Schedule::Schedule(std::vector<SystemEntry> systems) : graph_(std::make_unique<Graph>()) {
  Graph& G = *graph_;
  G.systems = std::move(systems);
  const std::size_t n = G.systems.size();
  G.deps.resize(n);
  // B depends on an earlier A if one writes what the other reads or writes (RO/RW rule).
  for (std::size_t b = 0; b < n; ++b)
    for (std::size_t a = 0; a < b; ++a) {
      const auto& A = G.systems[a];
      const auto& B = G.systems[b];
      if ((A.writes & (B.reads | B.writes)) || (A.reads & B.writes))
        G.deps[b].push_back(a);
    }
  std::vector<std::size_t> level(n, 0);
  for (std::size_t b = 0; b < n; ++b) {
    for (std::size_t a : G.deps[b])
      level[b] = std::max(level[b], level[a] + 1);
    if (level[b] >= G.levels.size())
      G.levels.resize(level[b] + 1);
    G.levels[level[b]].push_back(b);
  }
}

Schedule::~Schedule() = default;
Schedule::Schedule(Schedule&&) noexcept = default;
Schedule& Schedule::operator=(Schedule&&) noexcept = default;

const std::vector<SystemEntry>& Schedule::systems() const {
  return graph_->systems;
}
const std::vector<std::vector<std::size_t>>& Schedule::dependencies() const {
  return graph_->deps;
}
const std::vector<std::vector<std::size_t>>& Schedule::levels() const {
  return graph_->levels;
}

void Schedule::run_step(World& w) {
  const Graph& G = *graph_;
  const bool threads = tbb::this_task_arena::max_concurrency() > 1;
  std::vector<std::size_t>& active = active_;
  for (const std::vector<std::size_t>& level : G.levels) {
    if (level.size() == 1 || !threads) {
      for (std::size_t k : level)
        G.run(k, w);
      continue;
    }
    // Conditions first (they read only what the level's systems do not write): a level with a
    // single system due this step runs inline; tasks only when several are.
    active.clear();
    for (std::size_t k : level)
      if (!G.systems[k].when || G.systems[k].when(w))
        active.push_back(k);
    if (active.size() == 1) {
      G.systems[active.front()].run(w);
      continue;
    }
    tbb::task_group tg;
    for (std::size_t k : active)
      tg.run([&G, &w, k] { G.systems[k].run(w); });
    tg.wait();
  }
}

void Schedule::run_step_sequential(World& w) {
  for (std::size_t k = 0; k < graph_->systems.size(); ++k)
    graph_->run(k, w);
}

} // namespace av
