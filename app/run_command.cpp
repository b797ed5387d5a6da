#include "app/run_command.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <signal.h>
#include <unistd.h>

#include <tbb/global_control.h>
#include <tbb/info.h>

#include "app/resources.hpp"
#include "app/run_failure.hpp"
#include "engine/blow_up.hpp"
#include "engine/checkpoint.hpp"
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

// ---- stop requests ----------------------------------------------------------------------
static_assert(std::atomic<int>::is_always_lock_free, "the signal flag must be lock-free");
std::atomic<int> stop_signal{0};

extern "C" void on_stop_signal(int sig) {
  if (stop_signal.load(std::memory_order_relaxed) == sig) {
    // Asked twice: stop now, without a checkpoint (signal and raise are async-signal-safe).
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  stop_signal.store(sig, std::memory_order_relaxed);
}

const char* signal_name(int sig) {
  return sig == SIGINT ? "SIGINT" : "SIGTERM";
}

// ---- plan state <-> checkpoint data -------------------------------------------------------
// The tracker's State is mirrored field by field in TrackerData (engine/checkpoint.hpp), which
// may not include systems/; this trips when State changes so the mirror is updated with it.
static_assert(aggregate_fields<sys::AvalancheTracker::State>() == 11,
              "AvalancheTracker::State changed: update to_data/from_data and TrackerData");

TrackerData to_data(const sys::AvalancheTracker& t) {
  const auto& s = t.state();
  TrackerData d;
  d.have_prev = s.have_prev, d.in_drop = s.in_drop, d.had_drop = s.had_drop;
  d.prev_value = s.prev_value, d.prev_strain = s.prev_strain;
  d.start_strain = s.start_strain, d.start_value = s.start_value;
  d.max_rate = s.max_rate, d.interval = s.interval, d.load_start = s.load_start;
  d.drop_steps = s.drop_steps;
  d.pending = t.pending();
  return d;
}

sys::AvalancheTracker::State from_data(const TrackerData& d) {
  sys::AvalancheTracker::State s;
  s.have_prev = d.have_prev != 0, s.in_drop = d.in_drop != 0, s.had_drop = d.had_drop != 0;
  s.prev_value = d.prev_value, s.prev_strain = d.prev_strain;
  s.start_strain = d.start_strain, s.start_value = d.start_value;
  s.max_rate = d.max_rate, s.interval = d.interval, s.load_start = d.load_start;
  s.drop_steps = d.drop_steps;
  return s;
}

// The online spectrum (PlanState::spectrum): the accumulator's raw state and the previous sigma.
static_assert(sizeof(sys::SpectrumState) == sizeof(SpectrumAccumulator) + 2 * sizeof(double),
              "SpectrumState changed: update capture_spectrum/restore_spectrum and SpectrumData");
void capture_spectrum(const sys::PlanState& st, CheckpointExtras& x) {
  if (!st.spectrum)
    return;
  const SpectrumAccumulator& a = st.spectrum->accumulator;
  SpectrumData s;
  s.partial = a.partial_buffer();
  s.power_sum = a.power_sum();
  s.segments = static_cast<std::int64_t>(a.segments());
  s.pushed = static_cast<std::int64_t>(a.pushed());
  s.prev_sigma = st.spectrum->prev_sigma;
  s.have_prev = st.spectrum->have_prev ? 1 : 0;
  x.spectrum = std::move(s);
}

void restore_spectrum(sys::PlanState& st, const CheckpointExtras& x) {
  if (static_cast<bool>(st.spectrum) != x.spectrum.has_value())
    throw std::runtime_error("checkpoint and scene disagree on the online spectrum");
  if (!st.spectrum)
    return;
  const SpectrumData& s = *x.spectrum;
  st.spectrum->accumulator.restore(s.partial, s.power_sum, static_cast<std::size_t>(s.segments),
                                   static_cast<std::uint64_t>(s.pushed));
  st.spectrum->prev_sigma = s.prev_sigma;
  st.spectrum->have_prev = s.have_prev != 0;
}

CheckpointExtras capture(const sys::PlanState& st) {
  CheckpointExtras x;
  if (st.trackers)
    x.trackers =
        std::array<TrackerData, 3>{to_data(st.trackers->total), to_data(st.trackers->normal),
                                   to_data(st.trackers->tangential)};
  capture_spectrum(st, x);
  x.next_snapshot_strain = st.next_snapshot_strain;
  x.has_last_good = st.last_good.valid;
  if (st.last_good.valid) {
    x.last_good_particles = st.last_good.particles;
    x.last_good_box = st.last_good.box;
  }
  return x;
}

void restore(sys::PlanState& st, const CheckpointExtras& x, RunFile& out) {
  if (static_cast<bool>(st.trackers) != x.trackers.has_value())
    throw std::runtime_error("checkpoint and scene disagree on avalanche tracking");
  if (st.trackers) {
    sys::AvalancheTracker* t[3] = {&st.trackers->total, &st.trackers->normal,
                                   &st.trackers->tangential};
    for (int k = 0; k < 3; ++k) {
      t[k]->restore(from_data((*x.trackers)[k]));
      // Completed but unwritten events go straight to the file's buffer, where take() would
      // have moved them.
      out.append_avalanches(static_cast<Observable>(k), (*x.trackers)[k].pending);
    }
  }
  restore_spectrum(st, x);
  st.next_snapshot_strain = x.next_snapshot_strain;
  st.last_good.valid = x.has_last_good;
  st.last_good.particles = x.last_good_particles;
  st.last_good.box = x.last_good_box;
}

void print_progress(const World& w, std::int64_t done, std::int64_t total, double elapsed,
                    std::size_t n) {
  const double sps = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = sps > 0 ? static_cast<double>(total - done) / sps : 0.0;
  std::fprintf(stderr,
               "\rstrain %.6f  step %lld/%lld  %.3g steps/s  %.3g particle-steps/s  ETA %.0f s   ",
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
    add("snapshot_output",
        "positions, velocities, spins, static_props, box, pairs, geometry, "
        "normal_force, tangential_force",
        "every " + std::to_string(scene.output.snapshot_every) + " strain");
  return text;
}

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART; // interrupted system calls (HDF5 writes, waits) resume
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

std::span<const char* const> restart_keys() {
  static constexpr const char* keys[] = {"shear.strain_end", "shear.steps", "output.flush_seconds",
                                         "output.checkpoint_every", "output.checkpoint_seconds"};
  return keys;
}

RunSummary run(const RunOptions& opt) {
  if (!opt.restart.empty())
    return restart_run(opt);
  SceneConfig scene = load_scene(opt.scene_path, opt.overrides);
  return run_scene(scene, opt);
}

namespace {

/// Shears from the world's current step to the scene's end (or a stop request), then writes the
/// end of the run: the shared tail of a fresh run and a restart.
RunSummary shear(const SceneConfig& scene, RunFile& out, World& w, sys::Plan& plan,
                 const RunOptions& opt, RunSummary sum, int threads) {
  Schedule schedule(plan.systems);
  const bool tty = opt.progress && isatty(STDERR_FILENO);
  const std::int64_t steps = total_steps(scene);
  const std::int64_t fast = transient_steps(scene);
  const std::int64_t ckpt_every = scene.output.checkpoint_every;
  const double ckpt_seconds = scene.output.checkpoint_seconds;
  std::int64_t kill_at = -1, pause_at = -1;
  if (const char* env = std::getenv(sigkill_at_step_env))
    kill_at = std::atoll(env);
  if (const char* env = std::getenv(sigstop_at_step_env))
    pause_at = std::atoll(env);
  const bool use_graph = threads > 1;
  const auto t0 = Clock::now();
  auto last_flush = t0, last_print = t0, last_ckpt = t0;
  const std::int64_t first = w.box.step, rebuilds0 = w.neighbor.rebuilds;
  sum.first_step = first;

  auto checkpoint = [&] {
    sys::flush_online(*plan.state, out);
    CheckpointExtras x = capture(*plan.state);
    out.write_checkpoint(w, x);
    last_ckpt = last_flush = Clock::now();
  };

  int stopped = 0;
  try {
    for (std::int64_t s = first; s < steps; ++s) {
      if (s == fast && fast > 0)
        sys::set_shear_rate(scene, w); // the fast start is over
      if (use_graph)
        schedule.run_step(w);
      else
        schedule.run_step_sequential(w);
      if (const int sig = stop_signal.load(std::memory_order_relaxed)) {
        stopped = sig;
        break;
      }
      if (ckpt_every > 0 && w.box.step % ckpt_every == 0 && w.box.step < steps)
        checkpoint();
      if ((s & 255) == 255) {
        const auto now = Clock::now();
        if (ckpt_seconds > 0 &&
            std::chrono::duration<double>(now - last_ckpt).count() > ckpt_seconds) {
          checkpoint();
        } else if (std::chrono::duration<double>(now - last_flush).count() >
                   scene.output.flush_seconds) {
          sys::flush_online(*plan.state, out);
          out.flush(w.box.strain);
          last_flush = now;
        }
        if (tty && std::chrono::duration<double>(now - last_print).count() > 0.5) {
          print_progress(w, s + 1 - first, steps - first, seconds_since(t0), w.particles.size());
          last_print = now;
        }
      }
      if (w.box.step == kill_at)
        std::raise(SIGKILL);
      if (w.box.step == pause_at)
        std::raise(SIGSTOP);
    }
  } catch (const BlowUp& e) {
    if (tty)
      std::fprintf(stderr, "\n");
    // Keep what is trustworthy: the events so far, and the state at the last passing check.
    sys::flush_online(*plan.state, out);
    std::string where = "no good state was recorded";
    if (plan.state->last_good.valid) {
      World good;
      good.particles = plan.state->last_good.particles;
      good.box = plan.state->last_good.box;
      out.write_snapshot(good);
      out.label_last_snapshot("last good state before a blow-up");
      where = "last good state (step " + std::to_string(good.box.step) +
              ") written to /snapshots/" + std::to_string(out.snapshots_written() - 1);
    }
    out.mark_failed(w.box.strain, e.what());
    throw BlowUp(e.cause() + "; " + where + " of " + scene.output.path, e.step());
  }
  sum.seconds = seconds_since(t0);
  if (tty)
    std::fprintf(stderr, "\n");
  // The checkpoint comes before the final snapshot, so a restart drops that snapshot and an
  // extended run holds the same snapshots as one that ran to the new end at once.
  checkpoint();
  if (!stopped) {
    sys::stress({.frictional = plan.effects.friction}, w);
    sys::flush_online(*plan.state, out);
    out.write_snapshot(w);
    out.mark_complete(w.box.strain);
  }

  const std::int64_t done = w.box.step - first;
  sum.steps = done;
  sum.stopped_by_signal = stopped;
  sum.particle_steps_per_second =
      sum.seconds > 0
          ? static_cast<double>(done) * static_cast<double>(w.particles.size()) / sum.seconds
          : 0.0;
  sum.rebuilds = w.neighbor.rebuilds - rebuilds0;
  sum.output = scene.output.path;
  if (!opt.quiet) {
    if (stopped)
      std::fprintf(stderr,
                   "run: stopped by %s at step %lld of %lld (strain %.6g); checkpoint written, "
                   "continue with: avalanche run --restart %s\n",
                   signal_name(stopped), static_cast<long long>(w.box.step),
                   static_cast<long long>(steps), w.box.strain, scene.output.path.c_str());
    else
      std::fprintf(stderr,
                   "run: %lld steps in %.2f s (%.3g particle-steps/s, %d threads), %lld rebuilds, "
                   "strain %.6g -> %s\n",
                   static_cast<long long>(done), sum.seconds, sum.particle_steps_per_second,
                   threads, static_cast<long long>(sum.rebuilds), w.box.strain,
                   scene.output.path.c_str());
  }
  return sum;
}

int thread_count(const RunOptions& opt) {
  return opt.threads > 0 ? opt.threads : tbb::info::default_concurrency();
}

/// Packs, prepares the shear and shears: the part of a fresh run after its header.
RunSummary pack_and_shear(const SceneConfig& scene, const Derived& d, RunFile& out, World& w,
                          const RunOptions& opt, int threads) {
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

  sys::prepare_shear(scene, d, w);

  sys::Plan plan = sys::make_plan(scene, d, &out);
  // Step 0: the observables of the sheared-from state, the trackers' reference value.
  sys::stress({.frictional = plan.effects.friction}, w);
  if (plan.state->trackers)
    sys::track_avalanches(*plan.state->trackers, w);
  if (plan.effects.series)
    out.append_series(w.box, w.obs);
  sys::health_check(sys::HealthParams{}, w, plan.state->last_good); // the start is good
  return shear(scene, out, w, plan, opt, sum, threads);
}

} // namespace

RunSummary run_scene(const SceneConfig& scene_in, const RunOptions& opt) {
  SceneConfig scene = scene_in;
  if (!opt.output.empty())
    scene.output.path = opt.output;
  validate(scene);
  const int threads = thread_count(opt);
  tbb::global_control threads_ctl(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
  const Derived d = derive(scene);
  check_resources(scene, d, machine_resources(scene.output.path)); // before anything is written
  RunFile out(scene.output.path, opt.overwrite);
  const DiscardOnFailedStart guard(out); // a start that fails leaves no file
  World w;
  try {
    out.write_header(scene, d);
    return pack_and_shear(scene, d, out, w, opt, threads);
  } catch (const h5::IoError& e) {
    stop_on_io_error(out, e, w.box.step);
  }
}

RunSummary restart_run(const RunOptions& opt) {
  RunFile out(opt.restart, Reopen{});
  if (!out.has_checkpoint())
    throw std::runtime_error(opt.restart + ": no checkpoint to restart from (written by "
                                           "avalanche run every output.checkpoint_every steps)");
  const std::string toml = out.header().scene_toml;
  const std::string source = opt.restart + " (scene_toml)";
  const SceneConfig before = parse_scene(toml, {}, source);
  SceneConfig scene = parse_scene(toml, opt.overrides, source);
  // Only the run's length and wall-clock cadences may change: anything else would make the
  // continued run a different experiment from the one its first part belongs to.
  const auto old_values = scene_values(before);
  const auto new_values = scene_values(scene);
  for (std::size_t k = 0; k < new_values.size(); ++k) {
    if (old_values[k].second == new_values[k].second)
      continue;
    const std::string key =
        std::string(new_values[k].first.section) + "." + new_values[k].first.key;
    bool allowed = false;
    for (const char* ok : restart_keys())
      allowed = allowed || key == ok;
    if (!allowed)
      throw SceneError(key, "cannot change when restarting (only shear.strain_end, shear.steps "
                            "and the output.flush/checkpoint cadences can)");
  }
  scene.output.path = opt.restart; // the file may have been moved since
  validate(scene);
  const int threads = thread_count(opt);
  tbb::global_control threads_ctl(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
  const Derived d = derive(scene);

  const std::int64_t at = out.checkpoint_step();
  if (at > total_steps(scene))
    throw SceneError(scene.shear.steps > 0 ? "shear.steps" : "shear.strain_end",
                     "the run would be " + std::to_string(total_steps(scene)) +
                         " steps long, but its checkpoint is at step " + std::to_string(at));
  check_resources(
      scene, d,
      machine_resources(opt.restart, static_cast<double>(std::filesystem::file_size(opt.restart))),
      at);
  World w;
  CheckpointExtras x;
  out.restore_checkpoint(w, x); // verifies first: a damaged checkpoint leaves the file as it was
  try {
    out.write_header(scene, d);
    sys::Plan plan = sys::make_plan(scene, d, &out);
    restore(*plan.state, x, out);
    sys::set_shear_rate(scene, w);
    if (!opt.quiet)
      std::fprintf(stderr, "restart: %s from step %lld (strain %.6g) to step %lld\n",
                   opt.restart.c_str(), static_cast<long long>(w.box.step), w.box.strain,
                   static_cast<long long>(total_steps(scene)));
    return shear(scene, out, w, plan, opt, RunSummary{}, threads);
  } catch (const h5::IoError& e) {
    stop_on_io_error(out, e, w.box.step);
  }
}

} // namespace av::app
