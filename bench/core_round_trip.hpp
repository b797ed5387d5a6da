#pragma once
/// \file
/// The round trip of one cache line between two CPUs: how far apart the cores a two-thread run
/// gets are. A virtual machine's two vCPUs may share a last-level cache or sit on different dies,
/// and the hypervisor may move them while the machine runs: on the project's machine the same two
/// vCPUs measured 420 ns one hour and 140 ns the next, and avalanche-bench's two-thread figure at
/// N = 8192 moved from 7.3e7 to 9.3e7 particle-steps/s with it (bench/ab/last-block-wait.md).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include <sched.h>

namespace av::bench {

/// Median over `trials` of the mean round trip (ns) of `trips` hand-offs of one atomic word
/// between two threads pinned to the first two CPUs this process may use (the calling thread's
/// affinity is left alone); 0 when it may use only one.
inline double core_round_trip_ns(int trips = 2000, int trials = 5) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0)
    return 0.0;
  std::vector<int> cpus;
  for (int c = 0; c < CPU_SETSIZE && cpus.size() < 2; ++c)
    if (CPU_ISSET(c, &allowed))
      cpus.push_back(c);
  if (cpus.size() < 2)
    return 0.0;
  auto pin = [](int cpu) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    sched_setaffinity(0, sizeof one, &one); // 0: the calling thread
  };
  std::vector<double> ns;
  for (int t = 0; t < trials; ++t) {
    alignas(64) std::atomic<int> word{0};
    double seconds = 0;
    std::thread answer([&] {
      pin(cpus[1]);
      for (int k = 0; k < trips; ++k) {
        while (word.load(std::memory_order_acquire) != 2 * k + 1) {
        }
        word.store(2 * k + 2, std::memory_order_release);
      }
    });
    std::thread ask([&] {
      pin(cpus[0]);
      // The first hand-off waits for the other thread to start: the clock starts after it.
      word.store(1, std::memory_order_release);
      while (word.load(std::memory_order_acquire) != 2) {
      }
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 1; k < trips; ++k) {
        word.store(2 * k + 1, std::memory_order_release);
        while (word.load(std::memory_order_acquire) != 2 * k + 2) {
        }
      }
      seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    });
    ask.join();
    answer.join();
    ns.push_back(1e9 * seconds / (trips - 1));
  }
  std::nth_element(ns.begin(), ns.begin() + ns.size() / 2, ns.end());
  return ns[ns.size() / 2];
}

} // namespace av::bench
