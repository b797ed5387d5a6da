#pragma once
/// \file
/// Systems as plain callables with declared data access, and a scheduler that derives a
/// dependency graph from those declarations (EnTT-organizer style). A step runs the systems in
/// order on the calling thread; each system's own parallel loops use the threads (the plan is a
/// chain, see schedule.cpp). The scheduler knows no system by name.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/world.hpp"

namespace av {

/// Data a system can read or write; one bit each.
enum class Data : std::uint32_t {
  positions = 1u << 0,
  velocities = 1u << 1,
  spins = 1u << 2,
  forces = 1u << 3,
  torques = 1u << 4,
  box = 1u << 5,
  pairs = 1u << 6,    ///< pair list, image shifts, incidence
  geometry = 1u << 7, ///< contact normal, overlap, relative velocities
  history = 1u << 8,  ///< tangential spring history
  normal_force = 1u << 9,
  tangential_force = 1u << 10,
  observables = 1u << 11, ///< stress, counts, kinetic energy
  avalanches = 1u << 12,  ///< avalanche catalogues
  spectrum = 1u << 13,
  run_file = 1u << 14,
  static_props = 1u << 15, ///< radius, inverse mass and inertia
  last_good = 1u << 16,    ///< the health check's copy of the last good state
  pair_forces = 1u << 17,  ///< per slot: the force on i and both torques (the contact pass's)
  events = 1u << 18,       ///< the event capture's frames
  // Not a bit: one past the last bit's value. Keep it last and without a value, so that a bit
  // added above moves it and engine/schedule.cpp's names table no longer compiles without the
  // new bit's name.
  end_of_bits
};
inline constexpr std::uint32_t operator|(Data a, Data b) {
  return static_cast<std::uint32_t>(a) | static_cast<std::uint32_t>(b);
}
inline constexpr std::uint32_t operator|(std::uint32_t a, Data b) {
  return a | static_cast<std::uint32_t>(b);
}
inline constexpr std::uint32_t operator|(Data a, std::uint32_t b) {
  return static_cast<std::uint32_t>(a) | b;
}
inline constexpr std::uint32_t bits(Data d) {
  return static_cast<std::uint32_t>(d);
}
/// What a system reads and writes (Data bits). Each system declares its own next to its
/// function (`<system>_access(params)`), and the plan schedules it with that declaration.
struct Access {
  std::uint32_t reads = 0;
  std::uint32_t writes = 0;
};

/// Names of the bits set in `mask`, comma separated.
std::string describe(std::uint32_t mask);

/// One scheduled system.
struct SystemEntry {
  std::string name;
  std::uint32_t reads = 0;
  std::uint32_t writes = 0;
  std::function<void(World&)> run;
  /// When set, the system runs only on steps where this returns true (e.g. output cadence).
  std::function<bool(const World&)> when;
  std::string note; ///< cadence or condition, for `avalanche plan`
};

/// The ordered list of systems for a step. Order is the sequential meaning; the scheduler may
/// run two systems concurrently only when neither writes what the other touches.
class Schedule {
public:
  explicit Schedule(std::vector<SystemEntry> systems);
  ~Schedule();
  Schedule(Schedule&&) noexcept;
  Schedule& operator=(Schedule&&) noexcept;

  /// Runs one step: every system whose `when` allows it, in order (systems parallelize inside).
  void run_step(World& w);
  /// Runs the systems strictly in order, one at a time (reference for tests).
  void run_step_sequential(World& w);

  const std::vector<SystemEntry>& systems() const;
  /// For each system, the indices of the earlier systems it must wait for.
  const std::vector<std::vector<std::size_t>>& dependencies() const;
  /// Systems grouped by dependency depth: level L waits only for levels < L; the systems of one
  /// level may run concurrently.
  const std::vector<std::vector<std::size_t>>& levels() const;

private:
  struct Graph; // heap-allocated: the schedule moves cheaply
  std::unique_ptr<Graph> graph_;
};

} // namespace av
