#include "app/run_command.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <unistd.h>

#include <tbb/global_control.h>
#include <tbb/info.h>

#include "engine/blow_up.hpp"
#include "engine/run_file.hpp"
#include "engine/schedule.hpp"
#include "systems/avalanche_tracker.hpp"
#include "systems/health_check.hpp"
#include "systems/neighbor_rebuild.hpp"
#include "systems/packing.hpp"
#include "systems/plan.hpp"
#include "systems/stress.hpp"

namespace av::app {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void print_progress(const World& w, std::int64_t done, std::int64_t total, double elapsed,
                    std::size_t n) {
  const double sps = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = sps > 0 ? static_cast<double>(total - done) / sps : 0.0;
  std::fprintf(stderr, "\rstrain %.6f  step %lld/%lld  %.3g steps/s  %.3g particle-steps/s  ETA %.0f s   ",
               w.box.strain, static_cast<long long>(done), static_cast<long long>(total), sps,
               sps * static_cast<double>(n), eta);
  std::fflush(stderr);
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
    add("snapshot_output", "positions, velocities, spins, static_props, box, pairs, geometry, "
                           "normal_force, tangential_force",
        "every " + std::to_string(scene.output.snapshot_every) + " strain");
  return text;
}

RunSummary run(const RunOptions& opt) {
  SceneConfig scene = load_scene(opt.scene_path, opt.overrides);
  return run_scene(scene, opt);
}

RunSummary run_scene(const SceneConfig& scene_in, const RunOptions& opt) {
  SceneConfig scene = scene_in;
  if (!opt.output.empty())
    scene.output.path = opt.output;
  validate(scene);
  const int threads = opt.threads > 0 ? opt.threads : tbb::info::default_concurrency();
  tbb::global_control threads_ctl(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
  const Derived d = derive(scene);
  RunFile out(scene.output.path, opt.overwrite);
  out.write_header(scene, d);
  const bool tty = opt.progress && isatty(STDERR_FILENO);

  World w;
  const auto t_pack = Clock::now();
  const sys::PackingReport pack = sys::make_packing(scene, d, w);
  RunSummary sum;
  sum.packing_seconds = seconds_since(t_pack);
  if (!opt.quiet)
    std::fprintf(stderr,
                 "packing: N=%lld phi=%.4f L=%.4f, %lld steps in %.2f s, max overlap %.3g d "
                 "(final %.3g d)\n",
                 static_cast<long long>(scene.particles.n), scene.particles.phi, d.box_length,
                 static_cast<long long>(pack.steps), sum.packing_seconds, pack.max_overlap_ratio,
                 pack.final_overlap_ratio);

  w.dt = scene.shear.dt;
  w.strain_step = scene.shear.strain_step;
  w.box.shear_rate = scene.shear.strain_step / scene.shear.dt;
  sys::neighbor_configure(w, scene.neighbor.skin);
  sys::initial_forces(scene, d, w);

  sys::Plan plan = sys::make_plan(scene, d, &out);
  Schedule schedule(plan.systems);
  // Step 0: the observables of the sheared-from state, the trackers' reference value.
  sys::stress({.frictional = plan.effects.friction}, w);
  if (plan.state->trackers)
    sys::track_avalanches(*plan.state->trackers, w);
  if (plan.effects.series)
    out.append_series(w.box, w.obs);
  sys::health_check(sys::HealthParams{}, w, plan.state->last_good); // the start is good

  const std::int64_t steps = total_steps(scene);
  const bool use_graph = threads > 1;
  const auto t0 = Clock::now();
  auto last_flush = t0, last_print = t0;
  const std::int64_t rebuilds0 = w.neighbor.rebuilds;
  try {
  for (std::int64_t s = 0; s < steps; ++s) {
    if (use_graph)
      schedule.run_step(w);
    else
      schedule.run_step_sequential(w);
    if ((s & 255) == 255) {
      const auto now = Clock::now();
      if (std::chrono::duration<double>(now - last_flush).count() > scene.output.flush_seconds) {
        out.flush(w.box.strain);
        last_flush = now;
      }
      if (tty && std::chrono::duration<double>(now - last_print).count() > 0.5) {
        print_progress(w, s + 1, steps, seconds_since(t0), w.particles.size());
        last_print = now;
      }
    }
  }
  } catch (const BlowUp& e) {
    if (tty)
      std::fprintf(stderr, "\n");
    // Keep what is trustworthy: the events so far, and the state at the last passing check.
    sys::flush_events(*plan.state, out);
    std::string where = "no good state was recorded";
    if (plan.state->last_good.valid) {
      World good;
      good.particles = plan.state->last_good.particles;
      good.box = plan.state->last_good.box;
      out.write_snapshot(good);
      out.label_last_snapshot("last good state before a blow-up");
      where = "last good state (step " + std::to_string(good.box.step) + ") written to /snapshots/" +
              std::to_string(out.snapshots_written() - 1);
    }
    out.mark_failed(w.box.strain, e.what());
    throw BlowUp(e.cause() + "; " + where + " of " + scene.output.path, e.step());
  }
  sum.seconds = seconds_since(t0);
  if (tty)
    std::fprintf(stderr, "\n");
  // Final state: observables, a snapshot, events, complete.
  sys::stress({.frictional = plan.effects.friction}, w);
  sys::flush_events(*plan.state, out);
  out.write_snapshot(w);
  out.mark_complete(w.box.strain);

  sum.steps = steps;
  sum.particle_steps_per_second =
      sum.seconds > 0 ? static_cast<double>(steps) * static_cast<double>(w.particles.size()) /
                            sum.seconds
                      : 0.0;
  sum.rebuilds = w.neighbor.rebuilds - rebuilds0;
  sum.output = scene.output.path;
  if (!opt.quiet)
    std::fprintf(stderr,
                 "run: %lld steps in %.2f s (%.3g particle-steps/s, %d threads), %lld rebuilds, "
                 "strain %.6g -> %s\n",
                 static_cast<long long>(steps), sum.seconds, sum.particle_steps_per_second,
                 threads, static_cast<long long>(sum.rebuilds), w.box.strain,
                 scene.output.path.c_str());
  return sum;
}

} // namespace av::app
