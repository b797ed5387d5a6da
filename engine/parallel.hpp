#pragma once
/// \file
/// Deterministic data-parallel loops over TBB: fixed block boundaries, so per-element results
/// and block-ordered reductions are bitwise identical for any thread count.
#include <algorithm>
#include <cstddef>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

namespace av {

/// Elements per block; large enough that scheduling overhead stays small.
inline constexpr std::size_t block_size = 2048;

/// Blocks of block_size covering [0, n): how many per-block partials a loop over n leaves.
constexpr std::size_t block_count(std::size_t n) {
  return (n + block_size - 1) / block_size;
}

/// Calls fn(begin, end) over [0, n) in blocks of block_size, possibly concurrently.
template <class Fn> void parallel_blocks(std::size_t n, Fn&& fn) {
  const std::size_t blocks = block_count(n);
  if (blocks <= 1) {
    if (n)
      fn(std::size_t{0}, n);
    return;
  }
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, blocks, 1),
      [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t b = r.begin(); b != r.end(); ++b)
          fn(b * block_size, std::min(n, (b + 1) * block_size));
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
