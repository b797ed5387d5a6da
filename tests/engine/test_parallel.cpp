// engine/parallel.hpp's executors: the BlockTeam a ThreadScope opens runs every block of every
// loop exactly once, gives the same reductions as one thread, survives an exception and nested
// loops, and wakes its helpers after they have gone to sleep.
#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <vector>

#include <doctest/doctest.h>

#include "engine/parallel.hpp"

using namespace av;

namespace {

/// How many times each element of [0, n) was visited by one parallel_blocks loop.
std::vector<int> visits(std::size_t n) {
  std::vector<std::atomic<int>> seen(n);
  parallel_blocks(n, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k)
      seen[k].fetch_add(1, std::memory_order_relaxed);
  });
  std::vector<int> out(n);
  for (std::size_t k = 0; k < n; ++k)
    out[k] = seen[k].load();
  return out;
}

struct Sum {
  double v = 0;
  Sum& operator+=(const Sum& o) {
    v += o.v;
    return *this;
  }
};

/// A block-ordered sum whose last bits depend on the order of its terms.
double ordered_sum(std::size_t n) {
  return deterministic_reduce<Sum>(n,
                                   [](std::size_t b, std::size_t e) {
                                     Sum s;
                                     for (std::size_t k = b; k < e; ++k)
                                       s.v += std::sin(static_cast<double>(k)) * 1e3 /
                                              static_cast<double>(k + 1);
                                     return s;
                                   })
      .v;
}

} // namespace

TEST_CASE("a ThreadScope of 2 opens a team; of 1, none; an inner scope of 1 runs alone") {
  CHECK(current_team() == nullptr);
  {
    const ThreadScope two(2);
    REQUIRE(current_team() != nullptr);
    CHECK(current_team()->threads() == 2);
    {
      const ThreadScope one(1);
      CHECK(current_team() == nullptr);
    }
    BlockTeam* outer = current_team();
    {
      const ThreadScope again(2); // the enclosing team is kept
      CHECK(current_team() == outer);
    }
    CHECK(current_team() == outer);
  }
  CHECK(current_team() == nullptr);
}

TEST_CASE("the team runs every block of every loop exactly once") {
  const ThreadScope scope(2);
  // Sizes around the block edges, one block, many blocks, and loops in quick succession.
  for (int round = 0; round < 200; ++round)
    for (std::size_t n :
         {std::size_t{1}, block_size - 1, block_size, block_size + 1, 3 * block_size + 7,
          3 * team_grain, 3 * team_grain + 1, 40 * block_size}) {
      const std::vector<int> v = visits(n);
      bool once = true;
      for (int x : v)
        once = once && x == 1;
      REQUIRE_MESSAGE(once, "n = " << n << ", round " << round);
    }
}

TEST_CASE("block-ordered reductions on the team equal one thread's, bit for bit") {
  const std::size_t n = 37 * block_size + 11;
  double one = 0, two = 0;
  {
    const ThreadScope scope(1);
    one = ordered_sum(n);
  }
  {
    const ThreadScope scope(2);
    for (int k = 0; k < 50; ++k) {
      two = ordered_sum(n);
      REQUIRE(two == one);
    }
  }
  {
    const ThreadScope scope(3); // more threads than the machine may have
    CHECK(ordered_sum(n) == one);
  }
}

TEST_CASE("an exception in a block reaches the caller and the team stays usable") {
  const ThreadScope scope(2);
  const std::size_t n = 16 * block_size;
  CHECK_THROWS_AS(parallel_blocks(n,
                                  [&](std::size_t b, std::size_t) {
                                    if (b == 9 * block_size)
                                      throw std::runtime_error("block 9");
                                  }),
                  std::runtime_error);
  const std::vector<int> v = visits(n);
  int total = 0;
  for (int x : v)
    total += x;
  CHECK(total == static_cast<int>(n));
}

TEST_CASE("a loop inside a block runs (on TBB) and the outer loop still completes") {
  const ThreadScope scope(2);
  const std::size_t outer = 4 * block_size, inner = 3 * block_size;
  std::atomic<long> count{0};
  parallel_blocks(outer, [&](std::size_t b, std::size_t e) {
    parallel_blocks(inner, [&](std::size_t ib, std::size_t ie) {
      count.fetch_add(static_cast<long>((e - b) * (ie - ib)));
    });
  });
  CHECK(count.load() == static_cast<long>(outer * inner));
}

TEST_CASE("helpers asleep after a long serial gap wake for the next loop") {
  const ThreadScope scope(2);
  for (int k = 0; k < 3; ++k) {
    // Many spin budgets: the helper has gone to sleep on the epoch.
    std::this_thread::sleep_for(std::chrono::duration<double>(20 * BlockTeam::spin_seconds));
    const std::size_t n = 8 * team_grain;
    std::vector<std::thread::id> ran(block_count(n));
    parallel_blocks(n, [&](std::size_t b, std::size_t) {
      ran[b / block_size] = std::this_thread::get_id();
      // Long enough blocks that the woken helper gets some of them.
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    });
    std::vector<std::thread::id> ids;
    for (auto id : ran)
      if (std::find(ids.begin(), ids.end(), id) == ids.end())
        ids.push_back(id);
    CHECK(ids.size() == 2);
  }
}

TEST_CASE("a loop of fewer than two team_grain per thread stays on the calling thread") {
  const ThreadScope scope(2);
  for (std::size_t n : {3 * team_grain, 3 * team_grain + 1}) {
    std::vector<std::thread::id> ran(block_count(n));
    parallel_blocks(n, [&](std::size_t b, std::size_t) {
      ran[b / block_size] = std::this_thread::get_id();
      std::this_thread::sleep_for(std::chrono::microseconds(200)); // time for a helper to take one
    });
    bool here = true;
    for (auto id : ran)
      here = here && id == std::this_thread::get_id();
    CHECK_MESSAGE(here == (n <= 3 * team_grain), "n = " << n);
  }
}

TEST_CASE("in a ThreadScope of 1 a loop runs its blocks in order on the calling thread") {
  const ThreadScope one(1);
  CHECK(scope_alone());
  const std::size_t n = 40 * block_size + 3;
  std::vector<std::size_t> order;
  std::vector<std::thread::id> ran;
  parallel_blocks(n, [&](std::size_t b, std::size_t) { // no lock: one thread, or this fails
    order.push_back(b / block_size);
    ran.push_back(std::this_thread::get_id());
  });
  REQUIRE(order.size() == block_count(n));
  for (std::size_t k = 0; k < order.size(); ++k) {
    CHECK(order[k] == k);
    CHECK(ran[k] == std::this_thread::get_id());
  }
  {
    const ThreadScope two(2);
    CHECK_FALSE(scope_alone());
  }
  CHECK(scope_alone());
}
