#pragma once
/// \file
/// The run loop as an object: a run that packs (or restarts from a checkpoint), shears step by
/// step under the caller's control, checkpoints and ends its run file. `avalanche run`
/// (app/run_command.cpp) runs one to its end; the Python module drives one in pieces. Both go
/// through the same loop (Simulation::advance), so a run cut into pieces writes the same run
/// file as one that ran at once: flushes and checkpoints change no dataset.
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <string>

#include "app/run_failure.hpp"
#include "engine/run_file.hpp"
#include "engine/scene.hpp"
#include "engine/world.hpp"
#include "systems/packing.hpp"
#include "systems/plan.hpp"

namespace av::app {

/// What one stretch of shearing did (returned by `avalanche run` and Simulation::advance).
struct RunSummary {
  std::int64_t steps = 0;
  double seconds = 0;
  double particle_steps_per_second = 0;
  std::int64_t rebuilds = 0;
  std::int64_t avalanches = 0;
  double packing_seconds = 0;
  std::string output;
  int stopped_by_signal = 0;   ///< SIGINT/SIGTERM number if the run stopped early (checkpointed)
  std::int64_t first_step = 0; ///< step this session started from (0, or the checkpoint's)
};

/// How a Simulation is set up (the run-independent part of `avalanche run`'s options).
struct SimulationOptions {
  std::string output;     ///< replaces output.path when set
  bool overwrite = false; ///< replace an existing run file
  int threads = 0;        ///< 0 = all cores
  bool quiet = false;     ///< no packing/restart line on stderr
  /// Whose words the messages of a failed run use to say how to go on (app/run_failure.hpp).
  Frontend frontend = Frontend::cli;
};

/// Where advance() stops: the first of a step and a strain (both capped by the run's end). The
/// strain is met at step_at_strain(scene, strain), the step shear.strain_end = strain runs to.
struct Target {
  std::int64_t step = std::numeric_limits<std::int64_t>::max();
  double strain = std::numeric_limits<double>::infinity();
};

/// What the caller sees while advance() runs.
struct Control {
  /// A progress line on stderr every half second when stderr is a terminal (the CLI's).
  bool progress = false;
  /// Called after every step; a non-zero return stops the run like that signal would (a
  /// checkpoint is written). The Python module polls Ctrl-C and prints progress through it.
  std::function<int(const World&)> poll;
};

/// A run: its scene, world, plan and run file.
class Simulation {
public:
  /// A fresh run, as `avalanche run`: validates the scene, creates the run file (refusing an
  /// existing one unless `opt.overwrite`) and writes its header, packs, readies the shear and
  /// records step 0. Throws SceneError / std::runtime_error.
  Simulation(const SceneConfig& scene, const SimulationOptions& opt);
  /// Continues run file `path` from its checkpoint, as `avalanche run --restart`: the scene is
  /// its `scene_toml` with `overrides` applied, of which only restart_keys() may change a value
  /// (`opt.output` and `opt.overwrite` do not apply).
  static Simulation restart(const std::string& path, std::span<const std::string> overrides,
                            const SimulationOptions& opt);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  /// Shears until `target` or the end of the run, whichever comes first, or until a stop signal
  /// or `control.poll` asks to stop. At the end of the run it writes the final checkpoint and
  /// snapshot and marks the file complete; when stopped, it writes a checkpoint; when the
  /// target is reached first, it flushes the run file (readable, restartable from its last
  /// checkpoint). A blow-up writes the last good state, marks the file failed and throws
  /// BlowUp. Throws std::runtime_error once the run is finished.
  RunSummary advance(const Target& target, const Control& control = {});

  /// Writes a checkpoint of the current step into the run file (and flushes it). A storage
  /// failure stops the run for good as in advance(): h5::IoError says where the last good
  /// checkpoint is and how to continue.
  void checkpoint();
  /// Moves completed events and the spectrum into the run file and flushes it (storage
  /// failures as checkpoint()).
  void flush();

  /// Ends the session: writes a checkpoint if the run is neither finished nor failed, then
  /// closes the run file. The world stays readable; advancing, systems and file access throw.
  void close();
  bool closed() const;

  /// Runs the plan's system `name` once on the current state, ignoring its cadence, with the
  /// simulation's threads. Throws std::invalid_argument for a name the plan does not hold, and
  /// std::runtime_error, running nothing, when the system reads the pair list or the contact
  /// geometry while the pair list is stale (particles were moved by hand further than the skin
  /// allows since the last rebuild): its contacts would not be the current state's.
  void run_system(const std::string& name);

  /// After positions were written by hand: rebuilds the neighbor list (re-sorting the
  /// particles), evaluates the contact forces without advancing the tangential histories (as
  /// the packing's end does), and the stress. Pairs still in range keep their histories; pairs
  /// moved out of range lose theirs. The state is then the one a step would start from.
  void refresh();

  const SceneConfig& scene() const;
  const Derived& derived() const;
  World& world();
  const World& world() const;
  const sys::Plan& plan() const;
  RunFile& file();
  const sys::PackingReport& packing() const; ///< zeros for a restart
  double packing_seconds() const;            ///< wall time of the packing (0 for a restart)
  std::int64_t end_step() const;             ///< total_steps(scene())
  bool finished() const;                     ///< the end was reached and the file completed
  bool failed() const;                       ///< a blow-up stopped the run for good
  int threads() const;                       ///< the thread count in use

private:
  struct State;
  explicit Simulation(std::unique_ptr<State> s);
  void start(const SimulationOptions& opt); ///< a fresh run's header, packing and step 0
  RunSummary advance_steps(const Target& target, const Control& control);
  void write_checkpoint(); ///< checkpoint() without the storage-failure handling
  void flush_file();       ///< flush() without it
  /// A storage failure: the run stops for good, h5::IoError says what the file keeps.
  [[noreturn]] void stop_on(const h5::IoError& e);
  std::unique_ptr<State> s_;
};

/// Throws std::invalid_argument when a position, velocity or spin is not finite, naming the
/// column and the particle (its tag and index): a run starts only from a finite state, and
/// advance() checks it first whatever the health check's cadence.
void check_finite_state(const World& w);

/// The keys `--restart --set` may change (run length and output cadences of wall time).
std::span<const char* const> restart_keys();

/// SIGINT and SIGTERM then only set a flag the run loop polls after each step: the run writes a
/// checkpoint and stops cleanly (RunSummary::stopped_by_signal). A second signal of the same
/// kind terminates at once. The CLI calls this; library users may.
void install_stop_handlers();

/// Test hook: when the environment variable AVALANCHE_TEST_SIGKILL_AT_STEP is set to S, the run
/// loop sends itself SIGKILL right after step S, between two write bursts (crash tests need a
/// kill that is not left to timing).
inline constexpr const char* sigkill_at_step_env = "AVALANCHE_TEST_SIGKILL_AT_STEP";
/// Test hook: AVALANCHE_TEST_SIGSTOP_AT_STEP=S stops the run (SIGSTOP) right after step S, so a
/// test can fill its disk before letting it continue (SIGCONT).
inline constexpr const char* sigstop_at_step_env = "AVALANCHE_TEST_SIGSTOP_AT_STEP";

/// The progress line: strain, step done/total, steps/s, particle-steps/s, ETA.
std::string progress_line(const World& w, std::int64_t done, std::int64_t total, double elapsed);

} // namespace av::app
