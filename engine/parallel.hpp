#pragma once
/// \file
/// Deterministic data-parallel loops: fixed block boundaries, so per-element results and
/// block-ordered reductions are bitwise identical for any thread count and any executor.
///
/// Two executors run the blocks. Inside a ThreadScope of more than one thread (the step loops
/// open one) a team of helper threads that stay put between loops claims them: a loop costs a
/// store and a wake-up-free claim, not a fork and a join, and a helper is never asleep when the
/// next loop of the step starts. Elsewhere (a system driven alone, a nested loop on another
/// thread) TBB's parallel_for runs them.
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

namespace av {

/// Elements per block. Small enough that two threads end a loop together: with blocks of 2048,
/// N = 8192 had 4 particle blocks and 12 slot blocks a loop, and a thread that took the other's
/// last block from the back to its own cold cache kept the loop waiting (the contact loop lasted
/// 77 us where the two shares took 65 and 57 us). Blocks of 512 made two threads 1.085 times
/// faster there (pair median of 11, bench/ab/block-512.md) and one thread 0.982 times, which the
/// inline loops of a one-thread scope won back (1.033, bench/ab/one-thread-inline.md).
/// The block is also the fixed tree of every reduction
/// (deterministic_reduce, the stress and kinetic lanes): the sums' last bits depend on it, and
/// on nothing else of the schedule.
inline constexpr std::size_t block_size = 512;

/// Elements of a loop per thread below which the team leaves it to the calling thread: a loop
/// of fewer than two team_grain per thread (rounded up to whole grains) stays on one core.
inline constexpr std::size_t team_grain = 2048;

/// Blocks of block_size covering [0, n): how many per-block partials a loop over n leaves.
constexpr std::size_t block_count(std::size_t n) {
  return (n + block_size - 1) / block_size;
}

/// threads - 1 helper threads that stay put between loops. A loop's blocks are cut into one
/// contiguous share per thread (the opening thread is thread 0): each thread runs its own share
/// from the front and, when that is done, takes blocks from the back of the others', so a block's
/// data stay on one core from loop to loop (particle and slot blocks are both in cell order) while
/// a late thread's blocks still get done. Idle helpers spin for spin_seconds, then sleep until the
/// next loop. Which thread runs a block never changes its result.
class BlockTeam {
public:
  explicit BlockTeam(int threads);
  ~BlockTeam();
  BlockTeam(const BlockTeam&) = delete;
  BlockTeam& operator=(const BlockTeam&) = delete;

  int threads() const { return static_cast<int>(shares_.size()); }
  /// How long an idle helper spins before it sleeps: longer than a step's serial part.
  static constexpr double spin_seconds = 2e-4;
  /// The most blocks one loop of the team can hold (a larger loop runs on TBB).
  static constexpr std::uint64_t max_blocks = (std::uint64_t{1} << 20) - 1;

  /// Runs body(ctx, block) for every block of [0, blocks) across the team; returns when all are
  /// done, rethrowing the first exception a block threw.
  void run(std::size_t blocks, void (*body)(const void*, std::size_t), const void* ctx);

private:
  void helper(int who);
  void work(int who, std::uint64_t epoch);
  bool take(int share, std::uint64_t epoch, bool front, std::size_t& block);

  /// One thread's share of the current loop: (epoch << 40) | (front << 20) | back, the blocks
  /// [front, back) not yet taken. One word, so a take (a compare-exchange) can only ever take a
  /// block of the loop whose epoch it names. A cache line each.
  struct alignas(64) Share {
    std::atomic<std::uint64_t> word{0};
  };
  std::vector<Share> shares_;
  alignas(64) std::atomic<std::uint64_t> epoch_{0}; // the current loop; helpers wait on it
  alignas(64) std::atomic<std::size_t> done_{0};
  std::atomic<int> sleepers_{0};
  std::mutex sleep_mutex_;
  std::condition_variable wake_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
  void (*body_)(const void*, std::size_t) = nullptr;
  const void* ctx_ = nullptr;
  std::vector<std::thread> helpers_;
};

/// The team loops of this thread run on, or nullptr (TBB runs them).
BlockTeam* current_team();

/// Whether this thread is inside a ThreadScope of one thread: its loops then run their blocks
/// in order on it, without a TBB task each.
bool scope_alone();

/// Threads for one call into the engine: TBB's limit for the duration and, for more than one
/// thread, a BlockTeam for the loops the calling thread runs (an enclosing scope's team of no
/// more threads is kept); for one thread, loops run their blocks in order on the calling thread.
class ThreadScope {
public:
  explicit ThreadScope(int threads);
  ~ThreadScope();
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

private:
  tbb::global_control limit_;
  std::unique_ptr<BlockTeam> team_;
  BlockTeam* previous_;
  bool previous_alone_;
};

/// Calls fn on block b of [0, n): fn(b block_size, min(n, (b + 1) block_size)).
template <class Fn> void call_block(Fn& fn, std::size_t n, std::size_t b) {
  fn(b * block_size, std::min(n, (b + 1) * block_size));
}

/// Calls fn(begin, end) over [0, n) in blocks of block_size, possibly concurrently.
template <class Fn> void parallel_blocks(std::size_t n, Fn&& fn) {
  const std::size_t blocks = block_count(n);
  if (blocks <= 1) {
    if (n)
      fn(std::size_t{0}, n);
    return;
  }
  BlockTeam* team = current_team();
  if (team && blocks > BlockTeam::max_blocks)
    team = nullptr; // more blocks than a team loop holds: TBB runs them
  // On the calling thread, the blocks in order (same blocks, same order: same bits):
  // - on a team, a loop of fewer than two team_grain per thread: at N = 1024 (2 slot loops'
  //   worth of 2048) handing half to the other core cost more in moved data than it saved (the
  //   matrix's N = 1024, mu = 0 row on 2 threads fell from 3.62e7 to 2.75e7 particle-steps/s);
  // - in a single-thread run's scope, every loop, without TBB's task per block (a 1-thread step
  //   at N = 8192 with blocks of 512: 1.033 times faster, pair median of 11,
  //   bench/ab/one-thread-inline.md).
  const bool here =
      team ? (n + team_grain - 1) / team_grain < 2 * static_cast<std::size_t>(team->threads())
           : scope_alone();
  if (here) {
    for (std::size_t b = 0; b < blocks; ++b)
      call_block(fn, n, b);
    return;
  }
  if (team) {
    struct Ctx {
      Fn* fn;
      std::size_t n;
    } ctx{&fn, n};
    team->run(
        blocks,
        [](const void* c, std::size_t b) {
          const Ctx& x = *static_cast<const Ctx*>(c);
          call_block(*x.fn, x.n, b);
        },
        &ctx);
    return;
  }
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, blocks, 1),
      [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t b = r.begin(); b != r.end(); ++b)
          call_block(fn, n, b);
      },
      tbb::simple_partitioner());
}

/// A maximum as a reduction partial (`+=` keeps the larger), for deterministic_reduce.
struct MaxValue {
  double v = 0;
  MaxValue& operator+=(const MaxValue& o) {
    v = std::max(v, o.v);
    return *this;
  }
};

/// Reduction with a fixed tree: fn(begin, end) returns a partial T per block, partials are
/// summed in block order with T::operator+=.
template <class T, class Fn> T deterministic_reduce(std::size_t n, Fn&& fn) {
  const std::size_t blocks = block_count(n);
  std::vector<T> partial(blocks);
  parallel_blocks(n, [&](std::size_t b, std::size_t e) { partial[b / block_size] = fn(b, e); });
  T total{};
  for (const T& p : partial)
    total += p;
  return total;
}

} // namespace av
