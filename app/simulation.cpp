#include "app/simulation.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <signal.h>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <utility>

#include <tbb/info.h>

#include "app/resources.hpp"
#include "app/run_failure.hpp"
#include "engine/blow_up.hpp"
#include "engine/checkpoint.hpp"
#include "engine/parallel.hpp"
#include "engine/schedule.hpp"
#include "systems/avalanche_tracker.hpp"
#include "systems/contact_force.hpp"
#include "systems/health_check.hpp"
#include "systems/neighbor_rebuild.hpp"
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

// ---- finite state ---------------------------------------------------------------------

struct NamedColumn {
  const char* name;
  const Column<double>* values;
};

/// "vx = nan for the particle of tag 17 (index 3)" for the first non-finite value of `cols`, in
/// column order; empty when every value is finite.
std::string first_non_finite(const World& w, std::initializer_list<NamedColumn> cols) {
  const ParticleStore& p = w.particles;
  for (const NamedColumn& c : cols)
    for (std::size_t k = 0; k < c.values->size(); ++k)
      if (!std::isfinite((*c.values)[k])) {
        char value[32];
        std::snprintf(value, sizeof value, "%g", (*c.values)[k]);
        return std::string(c.name) + " = " + value + " for the particle of tag " +
               std::to_string(p.tag[k]) + " (index " + std::to_string(k) + ")";
      }
  return {};
}

/// At the end of a stretch of steps: the observables, and the particle columns they come from.
void check_finite_end(const World& w) {
  const Observables& o = w.obs;
  const std::pair<const char*, double> obs[] = {
      {"sigma", o.sigma}, {"sigma_n", o.sigma_n},   {"sigma_t", o.sigma_t},
      {"sxx", o.sxx},     {"sxy", o.sxy},           {"syx", o.syx},
      {"syy", o.syy},     {"pressure", o.pressure}, {"kinetic_energy", o.kinetic_energy}};
  std::string bad;
  for (const auto& [name, v] : obs)
    if (!std::isfinite(v)) {
      char value[32];
      std::snprintf(value, sizeof value, "%g", v);
      bad = std::string("non-finite observable ") + name + " = " + value;
      break;
    }
  const ParticleStore& p = w.particles;
  const std::string where = first_non_finite(w, {{"x", &p.x},
                                                 {"y", &p.y},
                                                 {"vx", &p.vx},
                                                 {"vy", &p.vy},
                                                 {"omega", &p.omega},
                                                 {"fx", &p.fx},
                                                 {"fy", &p.fy},
                                                 {"torque", &p.torque}});
  if (bad.empty() && where.empty())
    return;
  if (!bad.empty() && where.empty() && p.size() > 0) {
    // A finite state whose sums overflow: name the particle that carries the most energy.
    std::size_t top = 0;
    double most = -1;
    for (std::size_t k = 0; k < p.size(); ++k) {
      const double e = (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]) / p.inv_mass[k] +
                       (p.inv_inertia[k] > 0 ? p.omega[k] * p.omega[k] / p.inv_inertia[k] : 0.0);
      if (!(e <= most)) { // NaN and inf included
        most = e;
        top = k;
      }
    }
    char values[96];
    std::snprintf(values, sizeof values, "vx = %g, vy = %g, omega = %g", p.vx[top], p.vy[top],
                  p.omega[top]);
    throw BlowUp(bad + "; the particle of tag " + std::to_string(p.tag[top]) + " (index " +
                     std::to_string(top) + ") carries the most kinetic energy (" + values + ")",
                 w.box.step);
  }
  throw BlowUp(bad.empty() ? "non-finite state: " + where
                           : bad + (where.empty() ? "" : "; " + where),
               w.box.step);
}

int thread_count(int threads) {
  return threads > 0 ? threads : tbb::info::default_concurrency();
}

} // namespace

std::string progress_line(const World& w, std::int64_t done, std::int64_t total, double elapsed) {
  const double sps = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = sps > 0 ? static_cast<double>(total - done) / sps : 0.0;
  char line[256];
  std::snprintf(line, sizeof line,
                "strain %.6f  step %lld/%lld  %.3g steps/s  %.3g particle-steps/s  ETA %.0f s",
                w.box.strain, static_cast<long long>(done), static_cast<long long>(total), sps,
                sps * static_cast<double>(w.particles.size()), eta);
  return line;
}

void check_finite_state(const World& w) {
  const ParticleStore& p = w.particles;
  const std::string where = first_non_finite(
      w, {{"x", &p.x}, {"y", &p.y}, {"vx", &p.vx}, {"vy", &p.vy}, {"omega", &p.omega}});
  if (!where.empty())
    throw std::invalid_argument("non-finite state at step " + std::to_string(w.box.step) + ": " +
                                where +
                                "; a run starts only from finite positions, velocities and spins");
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

// The plan's systems point into the run file and the plan state: members are destroyed in
// reverse order, the plan and schedule before the file.
struct Simulation::State {
  std::unique_ptr<RunFile> out; ///< null once closed
  SceneConfig scene;
  Derived d{};
  int threads = 1;
  World w;
  sys::PackingReport pack;
  double packing_seconds = 0;
  sys::Plan plan;
  std::unique_ptr<Schedule> schedule;
  bool finished = false;
  std::string failed; ///< why the run stopped for good (a blow-up, a storage failure)
  Frontend frontend = Frontend::cli;

  State(const std::string& path, bool overwrite)
      : out(std::make_unique<RunFile>(path, overwrite)) {}
  State(const std::string& path, Reopen) : out(std::make_unique<RunFile>(path, Reopen{})) {}

  RunFile& file() {
    if (!out)
      throw std::runtime_error(scene.output.path + ": the simulation is closed");
    return *out;
  }
};

Simulation::Simulation(std::unique_ptr<State> s) : s_(std::move(s)) {}
Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

Simulation::Simulation(const SceneConfig& scene_in, const SimulationOptions& opt) {
  SceneConfig scene = scene_in;
  if (!opt.output.empty())
    scene.output.path = opt.output;
  validate(scene);
  const int threads = thread_count(opt.threads);
  const ThreadScope threads_scope(threads);
  const Derived d = derive(scene);
  check_resources(scene, d, machine_resources(scene.output.path)); // before anything is written
  s_ = std::make_unique<State>(scene.output.path, opt.overwrite);
  State& st = *s_;
  st.scene = scene;
  st.d = d;
  st.threads = threads;
  st.frontend = opt.frontend;
  RunFile& out = *st.out;
  const DiscardOnFailedStart guard(out); // a start that fails leaves no file
  World& w = st.w;
  try {
    start(opt);
  } catch (const h5::IoError& e) {
    stop_on_io_error(out, e, w.box.step, opt.frontend); // throws: the Simulation is never made
  }
}

void Simulation::start(const SimulationOptions& opt) {
  State& st = *s_;
  const SceneConfig& scene = st.scene;
  const Derived& d = st.d;
  RunFile& out = *st.out;
  World& w = st.w;
  out.write_header(scene, d);
  const auto t_pack = Clock::now();
  st.pack = sys::make_packing(scene, d, w);
  st.packing_seconds = seconds_since(t_pack);
  if (!opt.quiet)
    std::fprintf(stderr,
                 "packing: N=%lld phi=%.4f L=%.4f, %lld steps in %.2f s, max overlap %.3g d "
                 "(final %.3g d)\n",
                 static_cast<long long>(scene.particles.n), scene.particles.phi, d.box_length,
                 static_cast<long long>(st.pack.steps), st.packing_seconds,
                 st.pack.max_overlap_ratio, st.pack.final_overlap_ratio);

  sys::prepare_shear(scene, w);

  st.plan = sys::make_plan(scene, d, &out);
  sys::Plan& plan = st.plan;
  // Step 0: the observables of the sheared-from state, the trackers' reference value.
  sys::stress({.frictional = plan.effects.friction}, w);
  if (plan.state->trackers)
    sys::track_avalanches(*plan.state->trackers, w);
  if (plan.effects.series)
    out.append_series(w.box, w.obs);
  sys::health_check(sys::HealthParams{}, w, plan.state->last_good); // the start is good
  st.schedule = std::make_unique<Schedule>(plan.systems);
}

Simulation Simulation::restart(const std::string& path, std::span<const std::string> overrides,
                               const SimulationOptions& opt) {
  auto s = std::make_unique<State>(path, Reopen{});
  State& st = *s;
  RunFile& out = *st.out;
  if (!out.has_checkpoint())
    throw std::runtime_error(path + ": no checkpoint to restart from (written by "
                                    "avalanche run every output.checkpoint_every steps)");
  const std::string toml = out.header().scene_toml;
  const std::string source = path + " (scene_toml)";
  const SceneConfig before = parse_scene(toml, {}, source);
  SceneConfig scene = parse_scene(toml, overrides, source);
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
  scene.output.path = path; // the file may have been moved since
  validate(scene);
  const int threads = thread_count(opt.threads);
  const ThreadScope threads_scope(threads);
  const Derived d = derive(scene);

  const std::int64_t at = out.checkpoint_step();
  if (at > total_steps(scene))
    throw SceneError(scene.shear.steps > 0 ? "shear.steps" : "shear.strain_end",
                     "the run would be " + std::to_string(total_steps(scene)) +
                         " steps long, but its checkpoint is at step " + std::to_string(at));
  check_resources(
      scene, d, machine_resources(path, static_cast<double>(std::filesystem::file_size(path))), at);
  st.scene = scene;
  st.d = d;
  st.threads = threads;
  st.frontend = opt.frontend;
  World& w = st.w;
  CheckpointExtras x;
  out.restore_checkpoint(w, x); // verifies first: a damaged checkpoint leaves the file as it was
  try {
    out.write_header(scene, d);
    st.plan = sys::make_plan(scene, d, &out);
    restore(*st.plan.state, x, out);
    if (st.plan.state->capture) // the restored state may start the next drop
      sys::prime_capture(*st.plan.state->capture, st.plan.state->trackers->total, w);
    sys::set_shear_rate(scene, w);
    if (!opt.quiet)
      std::fprintf(stderr, "restart: %s from step %lld (strain %.6g) to step %lld\n", path.c_str(),
                   static_cast<long long>(w.box.step), w.box.strain,
                   static_cast<long long>(total_steps(scene)));
    st.schedule = std::make_unique<Schedule>(st.plan.systems);
  } catch (const h5::IoError& e) {
    stop_on_io_error(out, e, w.box.step, opt.frontend); // throws: the Simulation is never made
  }
  return Simulation(std::move(s));
}

void Simulation::write_checkpoint() {
  RunFile& out = s_->file();
  sys::flush_online(*s_->plan.state, out);
  CheckpointExtras x = capture(*s_->plan.state);
  out.write_checkpoint(s_->w, x);
}

void Simulation::flush_file() {
  RunFile& out = s_->file();
  sys::flush_online(*s_->plan.state, out);
  out.flush(s_->w.box.strain);
}

void Simulation::stop_on(const h5::IoError& e) {
  // The file keeps its last flush; say where its last good checkpoint is.
  s_->failed = "I/O error";
  stop_on_io_error(s_->file(), e, s_->w.box.step, s_->frontend);
}

void Simulation::checkpoint() {
  try {
    write_checkpoint();
  } catch (const h5::IoError& e) {
    stop_on(e);
  }
}

void Simulation::flush() {
  try {
    flush_file();
  } catch (const h5::IoError& e) {
    stop_on(e);
  }
}

void Simulation::close() {
  if (!s_->out)
    return;
  // An unfinished, healthy run leaves a checkpoint to be continued from.
  if (!s_->finished && s_->failed.empty())
    checkpoint();
  s_->schedule.reset();
  s_->plan = sys::Plan{};
  s_->out.reset();
}

bool Simulation::closed() const {
  return !s_->out;
}

RunSummary Simulation::advance(const Target& target, const Control& control) {
  try {
    return advance_steps(target, control);
  } catch (const h5::IoError& e) {
    stop_on(e);
  }
}

RunSummary Simulation::advance_steps(const Target& target, const Control& control) {
  State& st = *s_;
  if (!st.failed.empty())
    throw std::runtime_error(st.scene.output.path + ": the run stopped for good (" + st.failed +
                             "); restart it from its checkpoint");
  if (st.finished)
    throw std::runtime_error(st.scene.output.path + ": the run is complete at step " +
                             std::to_string(st.w.box.step) +
                             "; a restart with a larger shear.strain_end or shear.steps "
                             "continues it");
  const SceneConfig& scene = st.scene;
  RunFile& out = st.file();
  World& w = st.w;
  sys::Plan& plan = st.plan;
  Schedule& schedule = *st.schedule;
  const int threads = st.threads;
  const ThreadScope threads_scope(threads);
  RunSummary sum;

  const bool tty = control.progress && isatty(STDERR_FILENO);
  const std::int64_t steps = total_steps(scene);
  // A strain target is a step of the clock (the one shear.strain_end = strain would run to).
  const std::int64_t until = std::min({steps, target.step, step_at_strain(scene, target.strain)});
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
    write_checkpoint();
    last_ckpt = last_flush = Clock::now();
  };
  check_finite_state(w); // hand-written columns, whatever the health check's cadence

  int stopped = 0;
  try {
    for (std::int64_t s = first; s < until; ++s) {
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
      if (control.poll)
        if (const int sig = control.poll(w)) {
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
          std::fprintf(stderr, "\r%s   ",
                       progress_line(w, s + 1 - first, steps - first, seconds_since(t0)).c_str());
          std::fflush(stderr);
          last_print = now;
        }
      }
      if (w.box.step == kill_at)
        std::raise(SIGKILL);
      if (w.box.step == pause_at)
        std::raise(SIGSTOP);
    }
    check_finite_end(w); // a blow-up since the last health check must not end the run quietly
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
    st.failed = e.what();
    throw BlowUp(e.cause() + "; " + where + " of " + scene.output.path, e.step());
  }
  sum.seconds = seconds_since(t0);
  if (tty)
    std::fprintf(stderr, "\n");
  const bool at_end = w.box.step >= steps;
  if (stopped || at_end) {
    // The checkpoint comes before the final snapshot, so a restart drops that snapshot and an
    // extended run holds the same snapshots as one that ran to the new end at once.
    checkpoint();
    if (!stopped) {
      sys::stress({.frictional = plan.effects.friction}, w);
      sys::flush_online(*plan.state, out);
      out.write_snapshot(w);
      out.mark_complete(w.box.strain);
      st.finished = true;
    }
  } else {
    flush_file(); // a piece of the run: the file is readable as of now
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
  return sum;
}

void Simulation::run_system(const std::string& name) {
  s_->file(); // the output systems write to it
  const ThreadScope threads_scope(s_->threads);
  World& w = s_->w;
  for (const SystemEntry& e : s_->plan.systems)
    if (e.name == name) {
      const bool reads_contacts = (e.reads & (Data::pairs | Data::geometry)) != 0;
      const bool rebuilds = (e.writes & static_cast<std::uint32_t>(Data::pairs)) != 0;
      if (reads_contacts && !rebuilds && (!w.neighbor.valid || sys::neighbor_needs_rebuild(w)))
        throw std::runtime_error(
            name + " reads the contacts, but the pair list is stale: particles moved further "
                   "than neighbor.skin allows since the last neighbor rebuild, so the listed "
                   "pairs are not the current state's; refresh() first (a rebuild, the forces "
                   "and the observables), or run neighbor_rebuild and contact_force");
      e.run(w);
      return;
    }
  std::string names;
  for (const SystemEntry& e : s_->plan.systems)
    names += (names.empty() ? "" : ", ") + e.name;
  throw std::invalid_argument("no system '" + name + "' in this scene's plan (" + names + ")");
}

void Simulation::refresh() {
  s_->file();
  const ThreadScope threads_scope(s_->threads);
  World& w = s_->w;
  // Pairs the hand moved out of listing range lose their contact and its history (a rebuild
  // would take a touching pair gone from the list for a blow-up: in a step it cannot leave).
  const ParticleStore& p = w.particles;
  ContactStore& c = w.contacts;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::uint32_t i = c.i[k], j = c.j[k];
    const auto [dx, dy] = sys::slot_separation(w, k);
    if (std::hypot(dx, dy) > p.radius[i] + p.radius[j] + w.neighbor.skin)
      c.xi_t[k] = c.overlap[k] = 0.0;
  }
  w.neighbor.valid = false; // a rebuild whatever the displacements
  sys::initial_forces(s_->scene, w);
  sys::stress({.frictional = s_->plan.effects.friction}, w);
}

const SceneConfig& Simulation::scene() const {
  return s_->scene;
}
const Derived& Simulation::derived() const {
  return s_->d;
}
World& Simulation::world() {
  return s_->w;
}
const World& Simulation::world() const {
  return s_->w;
}
const sys::Plan& Simulation::plan() const {
  return s_->plan;
}
RunFile& Simulation::file() {
  return s_->file();
}
const sys::PackingReport& Simulation::packing() const {
  return s_->pack;
}
double Simulation::packing_seconds() const {
  return s_->packing_seconds;
}
std::int64_t Simulation::end_step() const {
  return total_steps(s_->scene);
}
bool Simulation::finished() const {
  return s_->finished;
}
bool Simulation::failed() const {
  return !s_->failed.empty();
}
int Simulation::threads() const {
  return s_->threads;
}

} // namespace av::app
