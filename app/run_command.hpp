#pragma once
/// \file
/// `avalanche run` and `avalanche plan` as library functions (the CLI and tests call them).
#include <cstdint>
#include <string>
#include <vector>

#include "engine/scene.hpp"

namespace av::app {

struct RunOptions {
  std::string scene_path;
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
};

/// Loads the scene, packs, shears, writes the run file. Throws SceneError / runtime_error.
RunSummary run(const RunOptions& opt);
/// Runs an already-loaded scene (tests).
RunSummary run_scene(const SceneConfig& scene, const RunOptions& opt);

/// The plan of a scene as text.
std::string plan_text(const SceneConfig& scene);

} // namespace av::app
