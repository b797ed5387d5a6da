#pragma once
/// \file
/// Online avalanche detection at the resolution of one step (SPEC "Avalanches"): a step whose
/// stress change is negative belongs to a drop, zero or positive to loading.
#include <cstdint>
#include <vector>

#include "engine/run_file.hpp"
#include "engine/schedule.hpp"
#include "engine/world.hpp"

namespace av::sys {

/// Tracks one observable. Plain state, so a checkpoint can copy it.
class AvalancheTracker {
public:
  /// area = L^2 (S = L^2 Delta sigma); events count when they start at strain > steady_from.
  AvalancheTracker(double area, double strain_step, double dt, double steady_from);

  /// The observable's value after a step that ended at `strain`.
  void push(double strain, double value);
  /// Completed steady-state events since the last take.
  std::vector<AvalancheRecord> take();
  const std::vector<AvalancheRecord>& pending() const { return done_; }

  struct State {
    bool have_prev = false, in_drop = false, had_drop = false;
    double prev_value = 0, prev_strain = 0;
    double start_strain = 0, start_value = 0, max_rate = 0, interval = 0, load_start = 0;
    std::int64_t drop_steps = 0;
  };
  const State& state() const { return s_; }
  void restore(const State& s) { s_ = s; }

private:
  double area_, strain_step_, dt_, steady_from_;
  State s_;
  std::vector<AvalancheRecord> done_;
};

/// The three trackers of sigma, sigma_n, sigma_t.
struct AvalancheTrackers {
  AvalancheTracker total, normal, tangential;
  AvalancheTrackers(double area, double strain_step, double dt, double steady_from)
      : total(area, strain_step, dt, steady_from), normal(area, strain_step, dt, steady_from),
        tangential(area, strain_step, dt, steady_from) {}
};

/// Reads observables, box. Writes avalanches (the trackers' state).
void track_avalanches(AvalancheTrackers& t, const World& w);
inline Access track_avalanches_access() {
  return {Data::observables | Data::box, bits(Data::avalanches)};
}

} // namespace av::sys
