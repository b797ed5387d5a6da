#pragma once
/// \file block_average.hpp
/// Means of correlated time series with block-average standard errors (Flyvbjerg-Petersen style
/// with a fixed block count): the series is cut into equal blocks, the block means are treated as
/// independent samples. Used for the steady-state stress, pressure and contact numbers.
#include <cstddef>
#include <span>
#include <vector>

namespace av::analysis {

struct BlockMean {
  double mean = 0; ///< mean of the block means
  double se = 0;   ///< standard deviation of the block means / sqrt(blocks)
  std::size_t blocks = 0;
};

/// Block means of `x` (the tail that does not fill a block is dropped). Empty if x.size() < blocks.
std::vector<double> block_means(std::span<const double> x, std::size_t blocks);
/// Pools block means (e.g. from several runs) into a mean and its standard error.
BlockMean pool_blocks(std::span<const double> block_values);

/// Default number of blocks per run.
inline constexpr std::size_t default_blocks = 20;

} // namespace av::analysis
