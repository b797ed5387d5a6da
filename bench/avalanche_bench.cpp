// avalanche-bench: particle-steps per second of the whole step on named cases, in the sheared
// state, one JSON line per case. Examples:
//   avalanche-bench --n 8192 --mu 0.1 --threads 2 --simd auto --steps 20000
//   avalanche-bench --n 8192 --threads 1,2 --simd auto,scalar --repeat 3   (packs once)
// bench/run_table.py runs the README matrix and prints the Markdown table of medians.
// The step is the plan `avalanche run` schedules for the scene (avalanche tracking on, no run
// file), run by Schedule::run_step like the run loop. --profile adds the time of every system
// (run one after the other, each timed) to the JSON line as ns per particle-step.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <sched.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bench/core_round_trip.hpp"
#include "bench/cpu_speed.hpp"
#include "engine/parallel.hpp"
#include "engine/schedule.hpp"
#include "kernels/dispatch.hpp"
#include "systems/contact_force.hpp"
#include "systems/neighbor_rebuild.hpp"
#include "systems/packing.hpp"
#include "systems/plan.hpp"

namespace {

using Clock = std::chrono::steady_clock;

/// How long each speed probe around a case runs (bench/cpu_speed.hpp), seconds.
constexpr double probe_seconds = 0.05;

/// CPU seconds used by the process (all threads): with other jobs on the machine, wall time
/// stretches while CPU time per step barely moves, so both are reported.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Busy CPU seconds of the whole machine, every core (user, nice, system, irq, softirq, steal
/// of /proc/stat's first line); 0 where /proc/stat is not readable.
double machine_busy_seconds() {
  std::ifstream in("/proc/stat");
  std::string cpu;
  double user = 0, nice = 0, sys = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
  if (!(in >> cpu >> user >> nice >> sys >> idle >> iowait >> irq >> softirq >> steal))
    return 0.0;
  return (user + nice + sys + irq + softirq + steal) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

/// Other processes of this project that may compete for the cores: the CLI, the benches, the
/// test executables and compilers (a build), by their command names in /proc. Those stopped
/// (state T, e.g. a build paused with SIGSTOP for the measurement) use no CPU: they are listed
/// in `paused`, not as competing.
struct ProjectProcesses {
  std::vector<std::string> competing, paused;
};
ProjectProcesses project_processes() {
  ProjectProcesses out;
  const std::string self = std::to_string(getpid());
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string pid = e.path().filename().string();
    if (pid == self || pid.find_first_not_of("0123456789") != std::string::npos)
      continue;
    std::ifstream in(e.path() / "comm");
    std::string name;
    if (!std::getline(in, name))
      continue;
    // /proc/PID/stat: "pid (comm) state ...": the state follows the last ')'.
    std::ifstream st(e.path() / "stat");
    const std::string stat((std::istreambuf_iterator<char>(st)), std::istreambuf_iterator<char>());
    const std::size_t close = stat.rfind(')');
    const bool stopped = close != std::string::npos && close + 2 < stat.size() &&
                         (stat[close + 2] == 'T' || stat[close + 2] == 't');
    for (const char* prefix : {"avalanche", "test_", "cc1plus", "ninja", "snakemake", "ctest"})
      if (name.rfind(prefix, 0) == 0)
        (stopped ? out.paused : out.competing).push_back(name + "[" + pid + "]");
  }
  return out;
}

/// Sorted union without repeats.
std::vector<std::string> merged(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  std::sort(a.begin(), a.end());
  a.erase(std::unique(a.begin(), a.end()), a.end());
  return a;
}

/// Heap bytes of the world's columns (capacities) per particle: particles, pairs, incidence and
/// the neighbor reference positions.
std::size_t bytes_per_particle(const av::World& w) {
  std::size_t b = w.particles.bytes() + w.contacts.bytes() + av::bytes_of(w.neighbor.x_ref) +
                  av::bytes_of(w.neighbor.y_ref);
  return b / std::max<std::size_t>(1, w.particles.size());
}

struct Case {
  int threads;
  std::string simd;
};

/// Runs one case from a copy of the packed, sheared world and prints its JSON line.
void run_case(const av::sys::Plan& plan, const av::World& start, const Case& c, std::int64_t n,
              double mu, std::int64_t warmup, std::int64_t steps, double strain_step, bool profile,
              std::int64_t isolate) {
  av::kern::set_simd(c.simd == "scalar" ? av::kern::Simd::scalar : av::kern::Simd::automatic);
  const av::ThreadScope scope(c.threads);
  av::World w = start;
  av::Schedule sched(plan.systems);
  av::sys::CaptureState* capture = plan.state->capture.get();
  for (std::int64_t k = 0; k < warmup; ++k)
    sched.run_step(w);
  const std::int64_t rebuilds0 = w.neighbor.rebuilds;
  if (capture)
    capture->ready.clear();
  // Before the clock: where the hypervisor has the two CPUs now (bench/core_round_trip.hpp).
  const double round_trip = av::bench::core_round_trip_ns();
  // ... and how fast the calling thread's CPU is just before and just after (bench/cpu_speed.hpp):
  // a tenant beside the vCPU slows it without showing in the load check below.
  double sink = 0;
  const double gflops_before = av::bench::cpu_gflops(probe_seconds, sink);
  const ProjectProcesses before = project_processes();
  const double busy0 = machine_busy_seconds();
  const double c0 = cpu_seconds();
  const auto t0 = Clock::now();
  std::set<int> cpus; // where the calling thread ran the timed steps, sampled every 64 steps
  for (std::int64_t k = 0; k < steps; ++k) {
    sched.run_step(w);
    if (k % 64 == 0)
      cpus.insert(sched_getcpu());
  }
  const double sec = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu = cpu_seconds() - c0;
  const double gflops_after = av::bench::cpu_gflops(probe_seconds, sink);
  const double others = std::max(0.0, machine_busy_seconds() - busy0 - cpu) / sec;
  const ProjectProcesses after = project_processes();
  const std::vector<std::string> competing = merged(after.competing, before.competing);
  const std::vector<std::string> paused = merged(after.paused, before.paused);
  const std::int64_t rebuilds = w.neighbor.rebuilds - rebuilds0;

  nlohmann::json j;
  j["scene"] = "sheared-steady";
  j["n"] = n;
  j["mu"] = mu;
  j["threads"] = c.threads;
  j["simd"] = av::kern::simd_name();
  j["steps"] = steps;
  j["seconds"] = sec;
  j["particle_steps_per_second"] = static_cast<double>(n) * static_cast<double>(steps) / sec;
  j["bytes_per_particle"] = bytes_per_particle(w);
  j["cpu_seconds"] = cpu;
  j["particle_steps_per_cpu_second"] = static_cast<double>(n) * static_cast<double>(steps) / cpu;
  j["rebuilds"] = rebuilds;
  // A virtual machine's CPUs need not be alike (avalanche-machine-bench --per-cpu): a one-thread
  // figure is the CPU's it ran on.
  j["cpus"] = std::vector<int>(cpus.begin(), cpus.end());
  // How far apart two threads' cores were just before the case (0: one CPU); a two-thread
  // figure is that placement's.
  j["core_round_trip_ns"] = round_trip;
  // The calling thread's arithmetic rate just before and just after the timed steps (GFlop/s):
  // set against the sitting's median (bench/run_table.py), it says whether the CPU ran slowed by
  // what /proc cannot see.
  j["cpu_gflops_before"] = gflops_before;
  j["cpu_gflops_after"] = gflops_after;
  j["cpu_probe_checksum"] = sink;
  j["pairs_per_particle"] = static_cast<double>(w.contacts.size()) / static_cast<double>(n);
  j["strain_step"] = strain_step;
  j["skin"] = w.neighbor.skin;
  if (capture) { // the timed steps' captures (the profiled steps' are counted below)
    double bytes = 0;
    for (const av::CapturedEvent& e : capture->ready)
      bytes += static_cast<double>(av::event_bytes(e));
    j["capture_min_size"] = capture->params.min_size;
    j["captured_events"] = capture->ready.size();
    j["captured_raw_bytes_per_event"] =
        capture->ready.empty() ? 0.0 : bytes / static_cast<double>(capture->ready.size());
  }
  std::vector<std::string> systems;
  for (const av::SystemEntry& e : plan.systems)
    systems.push_back(e.name);
  j["systems"] = systems;
  // What else used the cores while the case ran (machine busy CPU time minus this process's, in
  // cores), and the project's processes seen then: a result taken while anything else ran is
  // not a measurement of this code, and says so.
  j["other_cpu_cores"] = others;
  j["competing_processes"] = competing;
  j["paused_processes"] = paused;
  j["loaded"] = others > 0.05 || !competing.empty();
  if (profile) {
    if (capture)
      capture->ready.clear();
    std::vector<double> t(plan.systems.size(), 0.0);
    for (std::int64_t k = 0; k < steps; ++k)
      for (std::size_t q = 0; q < plan.systems.size(); ++q) {
        const av::SystemEntry& e = plan.systems[q];
        if (e.when && !e.when(w))
          continue;
        const auto a = Clock::now();
        e.run(w);
        t[q] += std::chrono::duration<double>(Clock::now() - a).count();
      }
    nlohmann::json prof = nlohmann::json::object();
    for (std::size_t q = 0; q < plan.systems.size(); ++q)
      prof[plan.systems[q].name] = 1e9 * t[q] / static_cast<double>(steps * n);
    j["profile_ns_per_particle_step"] = prof;
    if (capture) // the events the profiled steps kept: event_capture's time covers them
      j["profile_captured_events"] = capture->ready.size();
  }
  if (isolate > 0) {
    // Each system alone, `isolate` times in a row: its data stays where its own previous run
    // left it (cache, core), unlike in the step, where the other systems ran in between. Against
    // the profile above, the difference is what the step's other passes cost this one (its data
    // evicted, or left in the other core's cache). Each system runs on its own copy of the world
    // (a drift repeated without new forces would move the pairs apart), copied before the clock.
    nlohmann::json iso = nlohmann::json::object();
    for (const av::SystemEntry& e : plan.systems) {
      if (e.when && !e.when(w))
        continue;
      av::World alone = w;
      e.run(alone);
      const auto a = Clock::now();
      for (std::int64_t k = 0; k < isolate; ++k)
        e.run(alone);
      iso[e.name] = 1e9 * std::chrono::duration<double>(Clock::now() - a).count() /
                    static_cast<double>(isolate * n);
    }
    j["isolated_runs"] = isolate;
    j["isolated_ns_per_particle_step"] = iso;
  }
  std::printf("%s\n", j.dump().c_str());
  std::fflush(stdout);
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"avalanche-bench: whole-step throughput in the sheared state"};
  std::int64_t n = 8192, steps = 20000, warmup = 5000, grow = 5000, relax = 2000, repeat = 1;
  double mu = 0.1, strain_step = 1e-7;
  std::vector<int> threads{1};
  std::vector<std::string> simd{"auto"};
  bool profile = false;
  std::int64_t isolate = 0;
  app.add_option("--n", n, "particles")->check(CLI::Range(16, 1 << 24));
  app.add_option("--mu", mu, "friction coefficient")->check(CLI::NonNegativeNumber);
  app.add_option("--threads", threads, "worker threads (a list runs one case each: 1,2)")
      ->delimiter(',')
      ->check(CLI::Range(1, 256));
  app.add_option("--simd", simd, "kernel: auto (widest available) or scalar (a list: auto,scalar)")
      ->delimiter(',')
      ->check(CLI::IsMember({"auto", "scalar"}));
  app.add_option("--steps", steps, "timed steps")->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup,
                 "sheared steps after packing, and again (a tenth) before each case");
  app.add_option("--strain-step", strain_step, "strain per step (the paper: 1e-7)");
  app.add_option("--grow-steps", grow, "packing: growth steps");
  app.add_option("--relax-steps", relax, "packing: relaxation steps");
  app.add_option("--repeat", repeat, "runs of every case (one JSON line each)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--profile", profile, "also time every system (ns per particle-step)");
  app.add_option("--isolate", isolate,
                 "after the case, time every system run this many times in a row alone, on its own "
                 "copy of the world (ns per particle-step; 0 = off): against --profile, what the "
                 "other passes cost it")
      ->check(CLI::NonNegativeNumber);
  double skin = av::SceneConfig{}.neighbor.skin;
  app.add_option("--skin", skin,
                 "neighbor.skin (d0): the Verlet skin, pairs listed within r_i + r_j + skin")
      ->check(CLI::PositiveNumber);
  double capture = 0;
  app.add_option("--capture-min-size", capture,
                 "capture events with S >= this (analysis.capture_min_size; 0 = off): the "
                 "event_capture system's time shows in --profile, its events and bytes in the line")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);

  av::SceneConfig s;
  s.particles.n = n;
  s.contact.mu = mu;
  s.shear.strain_step = strain_step;
  s.neighbor.skin = skin;
  s.shear.steps = warmup + steps;
  s.shear.steady_from = 0.0;
  s.output.series_every = 0;
  s.analysis.capture_min_size = capture;
  s.analysis.capture_events_per_strain = 0; // no caps: every event of the size is captured
  s.analysis.capture_mib_per_strain = 0;
  s.packing.grow_steps = grow;
  s.packing.relax_steps = relax;
  av::validate(s);
  const av::Derived d = av::derive(s);
  av::World w;
  {
    const av::ThreadScope scope(*std::max_element(threads.begin(), threads.end()));
    av::sys::make_packing(s, d, w);
    w.dt = s.shear.dt;
    w.strain_step = s.shear.strain_step;
    w.box.shear_rate = s.shear.strain_step / s.shear.dt;
    av::sys::neighbor_configure(w, s.neighbor.skin, av::sys::ParticleOrder::cells);
    av::sys::initial_forces(s, w);
    av::sys::Plan plan = av::sys::make_plan(s, d, nullptr);
    av::Schedule sched(plan.systems);
    for (std::int64_t k = 0; k < warmup; ++k)
      sched.run_step(w);
  }
  // Every case starts from this sheared state; the plan's trackers carry on across cases,
  // which only shifts their catalogues.
  av::sys::Plan plan = av::sys::make_plan(s, d, nullptr);
  for (std::int64_t r = 0; r < repeat; ++r)
    for (int t : threads)
      for (const std::string& m : simd)
        run_case(plan, w, {t, m}, n, mu, warmup / 10, steps, strain_step, profile, isolate);
  return 0;
}
