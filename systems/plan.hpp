#pragma once
/// \file
/// Scene -> plan: the systems a scene needs, in order, with their parameters and declared data
/// access. Only effects the scene calls for are scheduled: mu = 0 drops the friction projection
/// and rotation, no shear drops the affine step and the trackers, no output drops the writers.
#include <memory>
#include <string>
#include <vector>

#include "engine/run_file.hpp"
#include "engine/scene.hpp"
#include "engine/schedule.hpp"
#include "kernels/contact_kernels.hpp"
#include "systems/avalanche_tracker.hpp"
#include "systems/event_capture.hpp"
#include "systems/health_check.hpp"
#include "systems/spectrum_accumulator.hpp"
#include "systems/stress.hpp"

namespace av::sys {

/// What the scene asks for, decided once.
struct Effects {
  bool friction = false; ///< tangential history, friction projection
  bool rotation = false; ///< spin integration and torques
  bool shear = false;    ///< affine step, Lees-Edwards drift
  bool avalanches = false;
  bool spectrum = false;
  bool series = false;
  bool snapshots = false;
  bool stress_every_step = false; ///< needed by trackers or the spectrum
  bool capture = false;           ///< event capture (analysis.capture_min_size > 0, trackers)
};
Effects effects_of(const SceneConfig& scene);

/// The online spectrum of the drop rate -d sigma/dt over the steady state.
struct SpectrumState {
  SpectrumAccumulator accumulator;
  double prev_sigma = 0; ///< sigma after the previous step
  bool have_prev = false;
  SpectrumState(std::size_t segment, double dt) : accumulator(segment, dt) {}
};

/// Online state owned by the plan (trackers, spectrum), shared with the run loop for flushing.
struct PlanState {
  std::unique_ptr<SpectrumState> spectrum;
  std::unique_ptr<AvalancheTrackers> trackers;
  std::unique_ptr<CaptureState> capture; ///< only when the scene captures events
  double next_snapshot_strain = 0;
  LastGood last_good; ///< written by the health check
  /// The contact pass's stress sums for the stress system (the fused pipeline)
  StressPartials stress_partials;
  /// kick_drift_shear's displacement measure for this step's neighbor_rebuild (-1: none)
  double displacement2 = -1.0;
  /// NeighborState::rebuilds when kick_drift_shear wrote the particle records (-1: not this
  /// step): the contact pass reuses them unless a rebuild came in between
  std::int64_t records_rebuilds = -1;
  /// The force gather's kinetic energy lanes for the stress system (when stress runs every step)
  KineticPartials kinetic;
};

struct Plan {
  Effects effects;
  std::string law;    ///< the contact model (ContactModel::describe)
  std::string masses; ///< particles.mass
  std::vector<SystemEntry> systems;
  std::shared_ptr<PlanState> state;
};

/// Builds the plan. `out` may be null (no output systems, e.g. in tests or `avalanche plan`
/// dry runs it is still listed when the scene asks for output, with `out` then required to run).
Plan make_plan(const SceneConfig& scene, const Derived& d, RunFile* out);

/// Human-readable plan: one line per system with its reads, writes and cadence.
std::string describe_plan(const Plan& plan);

/// Readies a packed world for the scene's shear: time step, strain step of the current phase
/// and streaming rate (set_shear_rate), the
/// neighbor list at the scene's skin, and the forces of the current state.
void prepare_shear(const SceneConfig& scene, World& w);

/// A force evaluation without advancing the history: call once before the first step.
void initial_forces(const SceneConfig& scene, World& w);

/// Moves the trackers' completed events into the run file (cheap: called as events complete).
void flush_events(PlanState& st, RunFile& out);
/// flush_events, and rewrites /spectrum (its size is the segment length: call at flushes,
/// checkpoints and the end only).
void flush_online(PlanState& st, RunFile& out);

/// Sets the strain step of the phase the world's next step belongs to (the two-rate protocol:
/// shear.transient_strain_step until shear.transient_strain, then shear.strain_step).
void set_shear_rate(const SceneConfig& scene, World& w);

/// Feeds the spectrum with this step's drop rate once the steady state is reached.
/// Reads observables and box; writes the spectrum state.
void accumulate_spectrum(SpectrumState& s, double steady_from, const World& w);

} // namespace av::sys
