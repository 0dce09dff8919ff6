#include "granular_analysis/core/statistics.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace granular_analysis {

double student_t_975(std::size_t dof) {
  if (dof == 0) throw std::invalid_argument("student_t_975: zero degrees of freedom");
  // Tabulated for the block counts in use; beyond 30 the Cornish-Fisher expansion around the
  // normal quantile is accurate to better than 1e-4.
  static constexpr std::array<double, 30> table = {
      12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060, 2.2622, 2.2281,
      2.2010,  2.1788, 2.1604, 2.1448, 2.1314, 2.1199, 2.1098, 2.1009, 2.0930, 2.0860,
      2.0796,  2.0739, 2.0687, 2.0639, 2.0595, 2.0555, 2.0518, 2.0484, 2.0452, 2.0423};
  if (dof <= table.size()) return table[dof - 1];
  const double z = 1.959963984540054;
  const double nu = static_cast<double>(dof);
  const double z3 = z * z * z;
  const double z5 = z3 * z * z;
  const double z7 = z5 * z * z;
  return z + (z3 + z) / (4.0 * nu) + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * nu * nu) +
         (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * nu * nu * nu);
}

FrameBlocks split_frames(std::size_t frames, std::size_t blocks) {
  if (blocks < 2 || frames < blocks + 1)
    throw std::invalid_argument("split_frames: need 2 <= blocks <= frames - 1");
  FrameBlocks result;
  result.edges.resize(blocks + 1);
  const std::size_t intervals = frames - 1;
  for (std::size_t b = 0; b <= blocks; ++b) result.edges[b] = b * intervals / blocks;
  return result;
}

std::vector<std::size_t> FrameBlocks::interval_blocks() const {
  std::vector<std::size_t> block_of(edges.back() + 1, count() - 1);
  for (std::size_t b = 0; b < count(); ++b)
    for (std::size_t f = edges[b]; f < edges[b + 1]; ++f) block_of[f] = b;
  return block_of;
}

double mean(std::span<const double> values) {
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

double standard_deviation(std::span<const double> values) {
  const double centre = mean(values);
  double sum = 0.0;
  for (const double v : values) sum += (v - centre) * (v - centre);
  return std::sqrt(sum / static_cast<double>(values.size() - 1));
}

double ci95_of_blocks(std::span<const double> block_values) {
  const std::size_t count = block_values.size();
  if (count < 2) throw std::invalid_argument("ci95_of_blocks: need at least 2 blocks");
  return student_t_975(count - 1) * standard_deviation(block_values) /
         std::sqrt(static_cast<double>(count));
}

double ci95_of_finite_blocks(std::span<const double> block_values) {
  if (block_values.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  for (const double v : block_values)
    if (!std::isfinite(v)) return std::numeric_limits<double>::quiet_NaN();
  return ci95_of_blocks(block_values);
}

std::vector<double> block_means(std::span<const double> per_frame, const FrameBlocks& blocks) {
  std::vector<double> means(blocks.count());
  for (std::size_t b = 0; b < blocks.count(); ++b)
    means[b] =
        mean(per_frame.subspan(blocks.owned_begin(b), blocks.owned_end(b) - blocks.owned_begin(b)));
  return means;
}

}  // namespace granular_analysis
