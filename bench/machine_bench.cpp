// avalanche-machine-bench: what the cores give two threads, as the ceiling for avalanche-bench's
// 2-thread figures. One JSON line per case:
//   {"test": "arith", "threads": T, ...}  independent multiply-adds (16 chains a thread, no
//       memory): a total rate T times one thread's says the threads run on separate cores
//       (hyperthreads of one core share its execution units and would not add up);
//   {"test": "round_trip", "ns": X}  one cache line's round trip between two threads
//       (bench/core_round_trip.hpp): how far apart the two CPUs are placed right now;
//   {"test": "triad", "kib": S, "threads": T, ...}  a[i] += s b[i] over S KiB of each thread's
//       own two arrays, repeated: GB/s in all (24 bytes an element) and per thread, from L1/L2
//       sizes to DRAM, so a pass's loss at two threads can be set against what the caches allow.
// Every thread allocates and first touches its own arrays, all threads start at a barrier, and
// each case runs for at least --seconds. With --per-cpu, the one-thread cases run again pinned to
// each CPU the process may use in turn, with "cpu": K in their lines: the cores of a virtual
// machine need not be alike (one may share its physical core's caches with another tenant).
//   avalanche-machine-bench --threads 1,2 --kib 256,1024,4096,16384,131072
#include <algorithm>
#include <barrier>
#include <chrono>
#include <cstdio>
#include <sched.h>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bench/core_round_trip.hpp"
#include "bench/cpu_speed.hpp"

namespace {

using Clock = std::chrono::steady_clock;

/// The CPU the one-thread cases' threads are pinned to, or -1: not pinned.
int pin_cpu = -1;

/// Pins the calling thread to pin_cpu when set.
void pin_this_thread() {
  if (pin_cpu < 0)
    return;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(pin_cpu, &set);
  sched_setaffinity(0, sizeof set, &set); // 0: the calling thread
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Runs work(k, rounds) on `threads` threads from one barrier, doubling `rounds` until the
/// slowest thread took at least `min_seconds`; returns each thread's rounds per second.
template <class Work>
std::vector<double> rates(int threads, double min_seconds, std::vector<double>& sink,
                          const Work& work) {
  std::size_t rounds = 1;
  for (;;) {
    std::vector<double> took(static_cast<std::size_t>(threads));
    std::barrier start(threads);
    std::vector<std::thread> team;
    for (int k = 0; k < threads; ++k)
      team.emplace_back([&, k] {
        pin_this_thread();
        start.arrive_and_wait();
        const auto t0 = Clock::now();
        sink[static_cast<std::size_t>(k)] += work(k, rounds);
        took[static_cast<std::size_t>(k)] = seconds_since(t0);
      });
    for (std::thread& t : team)
      t.join();
    if (*std::min_element(took.begin(), took.end()) >= min_seconds) {
      std::vector<double> r;
      for (double s : took)
        r.push_back(static_cast<double>(rounds) / s);
      return r;
    }
    rounds *= 2;
  }
}

double sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v)
    s += x;
  return s;
}

/// The arith case per thread count, then the triad per working set and thread count: one JSON
/// line each (with "cpu" when pinned).
void run_cases(const std::vector<int>& threads, const std::vector<int>& kib, double min_seconds) {
  // 0: the process may use one CPU only (the same affinity the function pins to), no line
  if (const double ns = pin_cpu < 0 ? av::bench::core_round_trip_ns() : 0.0; ns > 0) {
    nlohmann::json j;
    j["test"] = "round_trip";
    j["ns"] = ns;
    std::printf("%s\n", j.dump().c_str());
  }
  for (int t : threads) {
    std::vector<double> sink(static_cast<std::size_t>(t), 0.0);
    const std::vector<double> r = rates(
        t, min_seconds, sink, [](int, std::size_t rounds) { return av::bench::arith(rounds); });
    nlohmann::json j;
    j["test"] = "arith";
    j["threads"] = t;
    j["gflops"] = 1e-9 * av::bench::arith_flops_per_round * sum(r);
    j["gflops_per_thread"] = 1e-9 * av::bench::arith_flops_per_round * sum(r) / t;
    j["checksum"] = sum(sink);
    if (pin_cpu >= 0)
      j["cpu"] = pin_cpu;
    std::printf("%s\n", j.dump().c_str());
  }
  for (int size : kib) {
    const std::size_t n = static_cast<std::size_t>(size) * 1024 / (2 * sizeof(double));
    for (int t : threads) {
      std::vector<std::vector<double>> a(static_cast<std::size_t>(t)), b(a.size());
      std::vector<std::thread> touch; // each thread's arrays first touched by that thread
      for (int k = 0; k < t; ++k)
        touch.emplace_back([&, k] {
          pin_this_thread();
          a[static_cast<std::size_t>(k)].assign(n, 1.0);
          b[static_cast<std::size_t>(k)].assign(n, 2.0);
        });
      for (std::thread& th : touch)
        th.join();
      std::vector<double> sink(static_cast<std::size_t>(t), 0.0);
      const std::vector<double> r = rates(t, min_seconds, sink, [&](int k, std::size_t rounds) {
        double* __restrict pa = a[static_cast<std::size_t>(k)].data();
        const double* __restrict pb = b[static_cast<std::size_t>(k)].data();
        for (std::size_t q = 0; q < rounds; ++q)
          for (std::size_t i = 0; i < n; ++i)
            pa[i] += 1e-9 * pb[i];
        return pa[n / 2];
      });
      const double bytes_per_round = 24.0 * static_cast<double>(n);
      nlohmann::json j;
      j["test"] = "triad";
      j["kib"] = size;
      j["threads"] = t;
      j["gbs"] = 1e-9 * bytes_per_round * sum(r);
      j["gbs_per_thread"] = 1e-9 * bytes_per_round * sum(r) / t;
      j["checksum"] = sum(sink);
      if (pin_cpu >= 0)
        j["cpu"] = pin_cpu;
      std::printf("%s\n", j.dump().c_str());
    }
  }
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"avalanche-machine-bench: the arithmetic and bandwidth two threads get"};
  std::vector<int> threads{1, 2};
  std::vector<int> kib{256, 1024, 2048, 4096, 16384, 131072};
  double min_seconds = 0.2;
  app.add_option("--threads", threads, "thread counts (a list: 1,2)")
      ->delimiter(',')
      ->check(CLI::Range(1, 256));
  app.add_option("--kib", kib, "triad working sets per thread, KiB (a list)")
      ->delimiter(',')
      ->check(CLI::Range(16, 1 << 22));
  app.add_option("--seconds", min_seconds, "least time of a case")->check(CLI::PositiveNumber);
  bool per_cpu = false;
  app.add_flag("--per-cpu", per_cpu,
               "also run the one-thread cases pinned to each CPU in turn (lines with \"cpu\")");
  CLI11_PARSE(app, argc, argv);

  run_cases(threads, kib, min_seconds);
  if (per_cpu) {
    cpu_set_t allowed;
    CPU_ZERO(&allowed);
    sched_getaffinity(0, sizeof allowed, &allowed);
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &allowed)) {
        pin_cpu = c;
        run_cases({1}, kib, min_seconds);
      }
  }
  return 0;
}
