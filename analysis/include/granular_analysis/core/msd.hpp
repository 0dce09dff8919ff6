#pragma once
// Mean displacement products <da db> over particles and time origins, the building block of
// every diffusivity: <dx_i dx_j>(lag) = 2 D_ij lag at long lags.
#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <vector>

#include "granular_analysis/core/statistics.hpp"
#include "granular_analysis/core/trajectory.hpp"

namespace granular_analysis {

struct DisplacementCorrelation {
  std::vector<std::size_t> lags;     // in frames
  std::vector<double> mean;          // over all particles and origins 0 .. F-1-lag
  std::vector<std::size_t> origins;  // number of time origins, F - lag
  // [lag index][block]: from the intervals lying entirely inside the block, so blocks share no
  // displacement; NaN where the block is shorter than the lag.
  Eigen::MatrixXd block_mean;
};

// a, b: coordinates (frames x particles) whose frame-to-frame differences are the particle
// displacements (unwrapped positions, non-affine displacement). Pass the same series twice for
// a mean squared displacement. Every lag must be in 1 .. F-1.
DisplacementCorrelation displacement_correlation(const FrameSeries& a, const FrameSeries& b,
                                                 std::span<const std::size_t> lags,
                                                 const FrameBlocks& blocks);

}  // namespace granular_analysis
