#include "engine/schedule.hpp"

#include <tbb/flow_graph.h>

namespace av {

std::string describe(std::uint32_t mask) {
  static const char* names[] = {"positions",    "velocities",       "spins",       "forces",
                                "torques",      "box",              "pairs",       "geometry",
                                "history",      "normal_force",     "tangential_force",
                                "observables",  "avalanches",       "spectrum",    "run_file",
                                "static_props", "last_good"};
  std::string out;
  for (std::uint32_t b = 0; b < std::size(names); ++b)
    if (mask & (1u << b)) {
      if (!out.empty())
        out += ", ";
      out += names[b];
    }
  return out.empty() ? "-" : out;
}

struct Schedule::Graph {
  std::vector<SystemEntry> systems;
  std::vector<std::vector<std::size_t>> deps;
  World* current = nullptr;
  tbb::flow::graph g;
  tbb::flow::broadcast_node<tbb::flow::continue_msg> start{g};
  std::vector<std::unique_ptr<tbb::flow::continue_node<tbb::flow::continue_msg>>> nodes;

  void run(std::size_t k) {
    const SystemEntry& s = systems[k];
    if (!s.when || s.when(*current))
      s.run(*current);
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
  Graph* gp = graph_.get();
  for (std::size_t k = 0; k < n; ++k)
    G.nodes.push_back(std::make_unique<tbb::flow::continue_node<tbb::flow::continue_msg>>(
        G.g, [gp, k](const tbb::flow::continue_msg&) { gp->run(k); }));
  for (std::size_t b = 0; b < n; ++b) {
    if (G.deps[b].empty())
      tbb::flow::make_edge(G.start, *G.nodes[b]);
    for (std::size_t a : G.deps[b])
      tbb::flow::make_edge(*G.nodes[a], *G.nodes[b]);
  }
}

Schedule::~Schedule() = default;
Schedule::Schedule(Schedule&&) noexcept = default;
Schedule& Schedule::operator=(Schedule&&) noexcept = default;

const std::vector<SystemEntry>& Schedule::systems() const { return graph_->systems; }
const std::vector<std::vector<std::size_t>>& Schedule::dependencies() const {
  return graph_->deps;
}

void Schedule::run_step(World& w) {
  graph_->current = &w;
  graph_->start.try_put(tbb::flow::continue_msg());
  try {
    graph_->g.wait_for_all();
  } catch (...) {
    graph_->g.reset(); // a cancelled graph must be reset before it can run again
    throw;
  }
}

void Schedule::run_step_sequential(World& w) {
  graph_->current = &w;
  for (std::size_t k = 0; k < graph_->systems.size(); ++k)
    graph_->run(k);
}

} // namespace av
