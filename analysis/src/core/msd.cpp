#include "granular_analysis/core/msd.hpp"

#include <limits>
#include <stdexcept>

namespace granular_analysis {

DisplacementCorrelation displacement_correlation(const FrameSeries& a, const FrameSeries& b,
                                                 std::span<const std::size_t> lags,
                                                 const FrameBlocks& blocks) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    throw std::invalid_argument("displacement_correlation: series shapes differ");
  const auto frames = static_cast<std::size_t>(a.rows());
  const auto particles = static_cast<double>(a.cols());

  DisplacementCorrelation result;
  result.lags.assign(lags.begin(), lags.end());
  result.mean.resize(lags.size());
  result.origins.resize(lags.size());
  result.block_mean.setConstant(static_cast<Eigen::Index>(lags.size()),
                                static_cast<Eigen::Index>(blocks.count()),
                                std::numeric_limits<double>::quiet_NaN());

  for (std::size_t l = 0; l < lags.size(); ++l) {
    const std::size_t lag = lags[l];
    if (lag == 0 || lag >= frames)
      throw std::invalid_argument("displacement_correlation: lag outside 1 .. F-1");
    const auto origins = static_cast<Eigen::Index>(frames - lag);
    // Summed over particles once per origin; the full mean and every block reuse these sums.
    const Eigen::VectorXd per_origin = (a.bottomRows(origins) - a.topRows(origins))
                                           .cwiseProduct(b.bottomRows(origins) - b.topRows(origins))
                                           .rowwise()
                                           .sum();
    result.origins[l] = frames - lag;
    result.mean[l] = per_origin.sum() / (static_cast<double>(origins) * particles);
    for (std::size_t block = 0; block < blocks.count(); ++block) {
      const std::size_t first = blocks.edges[block];
      const std::size_t last = blocks.edges[block + 1];
      if (last - first < lag) continue;
      const std::size_t count = last - first - lag + 1;
      result.block_mean(static_cast<Eigen::Index>(l), static_cast<Eigen::Index>(block)) =
          per_origin.segment(static_cast<Eigen::Index>(first), static_cast<Eigen::Index>(count))
              .sum() /
          (static_cast<double>(count) * particles);
    }
  }
  return result;
}

}  // namespace granular_analysis
