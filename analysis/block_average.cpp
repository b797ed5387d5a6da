#include "analysis/block_average.hpp"

#include <cmath>
#include <limits>

namespace av::analysis {

std::vector<double> block_means(std::span<const double> x, std::size_t blocks) {
  std::vector<double> out;
  if (blocks == 0 || x.size() < blocks)
    return out;
  const std::size_t len = x.size() / blocks;
  for (std::size_t b = 0; b < blocks; ++b) {
    double s = 0;
    for (std::size_t k = b * len; k < (b + 1) * len; ++k)
      s += x[k];
    out.push_back(s / static_cast<double>(len));
  }
  return out;
}

BlockMean pool_blocks(std::span<const double> v) {
  BlockMean r;
  r.blocks = v.size();
  if (v.empty()) {
    r.mean = r.se = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  double s = 0;
  for (double x : v)
    s += x;
  r.mean = s / static_cast<double>(v.size());
  if (v.size() < 2) {
    r.se = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  double ss = 0;
  for (double x : v)
    ss += (x - r.mean) * (x - r.mean);
  r.se = std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
  return r;
}

} // namespace av::analysis
