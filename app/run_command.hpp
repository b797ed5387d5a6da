#pragma once
/// \file
/// `avalanche run` and `avalanche plan` as library functions (the CLI and tests call them).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/scene.hpp"

namespace av::app {

struct RunOptions {
  std::string scene_path;
  std::string restart;                ///< run file to continue from its checkpoint (--restart)
  std::vector<std::string> overrides; ///< section.key=value
  std::string output;                 ///< replaces output.path when set
  bool overwrite = false;
  int threads = 0;      ///< 0 = all cores
  bool progress = true; ///< a progress line when stderr is a terminal
  bool quiet = false;   ///< no summary on stderr
};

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

/// Loads the scene, packs, shears, writes the run file; with `opt.restart` set, continues that
/// run file from its checkpoint instead. Throws SceneError / runtime_error.
RunSummary run(const RunOptions& opt);
/// Runs an already-loaded scene (tests).
RunSummary run_scene(const SceneConfig& scene, const RunOptions& opt);
/// Continues `opt.restart` from its checkpoint: the scene is its `scene_toml` with
/// `opt.overrides` applied; only the keys restart_keys() lists may change.
RunSummary restart_run(const RunOptions& opt);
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

/// The plan of a scene as text.
std::string plan_text(const SceneConfig& scene);

} // namespace av::app
