#include "engine/schedule.hpp"

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <utility>

namespace av {

namespace {

// Each bit's name for describe(), in bit order (the bit of row k is 1 << k).
constexpr std::pair<Data, const char*> data_names[] = {
    {Data::positions, "positions"},
    {Data::velocities, "velocities"},
    {Data::spins, "spins"},
    {Data::forces, "forces"},
    {Data::torques, "torques"},
    {Data::box, "box"},
    {Data::pairs, "pairs"},
    {Data::geometry, "geometry"},
    {Data::history, "history"},
    {Data::normal_force, "normal_force"},
    {Data::tangential_force, "tangential_force"},
    {Data::observables, "observables"},
    {Data::avalanches, "avalanches"},
    {Data::spectrum, "spectrum"},
    {Data::run_file, "run_file"},
    {Data::static_props, "static_props"},
    {Data::last_good, "last_good"},
    {Data::pair_forces, "pair_forces"},
    {Data::events, "events"},
};

// Every row k names bit 1 << k, and the last row is the last bit (Data::end_of_bits is one past
// it): every bit has a name, in order, none missing.
constexpr bool names_every_bit_in_order() {
  constexpr std::size_t rows = std::size(data_names);
  for (std::size_t k = 0; k < rows; ++k)
    if (static_cast<std::uint32_t>(data_names[k].first) != 1u << k)
      return false;
  return (1u << (rows - 1)) + 1 == static_cast<std::uint32_t>(Data::end_of_bits);
}
static_assert(names_every_bit_in_order(),
              "engine/schedule.cpp: data_names must name every Data bit, in bit order");

} // namespace

std::string describe(std::uint32_t mask) {
  std::string out;
  for (std::uint32_t b = 0; b < std::size(data_names); ++b)
    if (mask & (1u << b)) {
      if (!out.empty())
        out += ", ";
      out += data_names[b].second;
    }
  return out.empty() ? "-" : out;
}

// Why no flow graph per step: the plan's systems form a chain through the contact pipeline
// (each reads what the previous one wrote), and what is independent of it (the clock, the
// trackers, the spectrum, the health check) costs well under a microsecond per step. A flow
// graph bought no concurrency there and cost a task spawn and a join per node per step; the
// levelled version that replaced it still ran e.g. advance_clock beside tangential_force as
// two tasks every step. So a step runs the systems in plan order on the calling thread and
// each system's own parallel loops (engine/parallel.hpp) use the threads; results are those of
// run_step_sequential bit for bit. The dependency levels are still derived (levels()) for
// `avalanche plan`-style descriptions and tests.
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
  run_step_sequential(w);
}

void Schedule::run_step_sequential(World& w) {
  for (std::size_t k = 0; k < graph_->systems.size(); ++k)
    graph_->run(k, w);
}

} // namespace av
