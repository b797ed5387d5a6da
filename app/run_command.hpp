#pragma once
/// \file
/// `avalanche run` and `avalanche plan` as library functions (the CLI and tests call them).
/// The run loop itself is app/simulation.hpp's Simulation; RunSummary, restart_keys(),
/// install_stop_handlers() and sigkill_at_step_env come from there.
#include <string>
#include <vector>

#include "app/simulation.hpp"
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

/// Loads the scene, packs, shears, writes the run file; with `opt.restart` set, continues that
/// run file from its checkpoint instead. Throws SceneError / runtime_error.
RunSummary run(const RunOptions& opt);
/// Runs an already-loaded scene (tests).
RunSummary run_scene(const SceneConfig& scene, const RunOptions& opt);
/// Continues `opt.restart` from its checkpoint: the scene is its `scene_toml` with
/// `opt.overrides` applied; only the keys restart_keys() lists may change.
RunSummary restart_run(const RunOptions& opt);
/// The plan of a scene as text, then the memory and run-file bytes it needs (resources_text).
std::string plan_text(const SceneConfig& scene);

} // namespace av::app
