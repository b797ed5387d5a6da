#include "app/run_command.hpp"

#include <csignal>
#include <cstdio>

#include "app/resources.hpp"
#include "systems/plan.hpp"

namespace av::app {
namespace {

const char* signal_name(int sig) {
  return sig == SIGINT ? "SIGINT" : "SIGTERM";
}

SimulationOptions simulation_options(const RunOptions& opt) {
  return {
      .output = opt.output, .overwrite = opt.overwrite, .threads = opt.threads, .quiet = opt.quiet};
}

/// Shears from the world's current step to the scene's end (or a stop request) and reports:
/// the shared tail of a fresh run and a restart.
RunSummary shear(Simulation& sim, const RunOptions& opt) {
  Control control;
  control.progress = opt.progress;
  RunSummary sum = sim.advance(Target{}, control);
  sum.packing_seconds = sim.packing_seconds();
  const World& w = sim.world();
  const std::string& path = sim.scene().output.path;
  if (!opt.quiet) {
    if (sum.stopped_by_signal)
      std::fprintf(stderr,
                   "run: stopped by %s at step %lld of %lld (strain %.6g); checkpoint written, "
                   "continue with: avalanche run --restart %s\n",
                   signal_name(sum.stopped_by_signal), static_cast<long long>(w.box.step),
                   static_cast<long long>(sim.end_step()), w.box.strain, path.c_str());
    else
      std::fprintf(stderr,
                   "run: %lld steps in %.2f s (%.3g particle-steps/s, %d threads), %lld rebuilds, "
                   "strain %.6g -> %s\n",
                   static_cast<long long>(sum.steps), sum.seconds, sum.particle_steps_per_second,
                   sim.threads(), static_cast<long long>(sum.rebuilds), w.box.strain, path.c_str());
  }
  return sum;
}

} // namespace

std::string plan_text(const SceneConfig& scene) {
  const Derived d = derive(scene);
  // Describe with output systems included: a throwaway run file is not needed for the text,
  // so list the plan with a null sink and append the output systems the run would add.
  const sys::Plan plan = sys::make_plan(scene, d, nullptr);
  std::string text = sys::describe_plan(plan);
  const sys::Effects& e = plan.effects;
  int k = static_cast<int>(plan.systems.size()) + 1;
  auto add = [&](const std::string& name, const std::string& reads, const std::string& note) {
    text += std::to_string(k++) + ". " + name + "  [" + note + "]\n     reads:  " + reads +
            "\n     writes: run_file\n";
  };
  if (e.series)
    add("series_output", "observables, box",
        "every " + std::to_string(scene.output.series_every) + " steps");
  if (e.avalanches)
    add("avalanche_output", "avalanches", "when events complete");
  if (scene.output.snapshot_every > 0)
    add("snapshot_output",
        "positions, velocities, spins, static_props, box, pairs, geometry, "
        "normal_force, tangential_force",
        "every " + std::to_string(scene.output.snapshot_every) + " strain");
  return text + resources_text(scene, d); // memory and the run file's bytes
}

RunSummary run(const RunOptions& opt) {
  if (!opt.restart.empty())
    return restart_run(opt);
  SceneConfig scene = load_scene(opt.scene_path, opt.overrides);
  return run_scene(scene, opt);
}

RunSummary run_scene(const SceneConfig& scene, const RunOptions& opt) {
  Simulation sim(scene, simulation_options(opt));
  return shear(sim, opt);
}

RunSummary restart_run(const RunOptions& opt) {
  Simulation sim = Simulation::restart(opt.restart, opt.overrides, simulation_options(opt));
  return shear(sim, opt);
}

} // namespace av::app
