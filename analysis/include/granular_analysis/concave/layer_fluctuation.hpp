#pragma once
// Concave flow: the fluctuation in time of a layer's mean streamwise velocity about its window
// mean, delta u_l(t) = u_l(t) - <u_l>, and what it predicts for the two streamwise MSDs
// (paper/methods.md, "The layer-mean fluctuation"). The time-averaged correction leaves
// delta u_l in a particle's streamwise displacement, the instantaneous one removes it; if a
// particle's own motion about the frame's mean is uncorrelated with its layer's mean motion,
// the MSDs differ by the MSD of the integral of delta u_l,
//   msd_xx,ii(k) - msd_xx,i(k) = < (I_l(f + k) - I_l(f))^2 >_f,  I_l(f) = int_0^{t_f} delta u_l dt,
// which is 2 int_0^t (t - s) C_l(s) ds with C_l the autocorrelation of delta u_l. Fitted like
// the measured MSDs, it predicts D_xx,ii - D_xx,i and alpha_xx,ii.
#include <cstddef>
#include <limits>
#include <vector>

#include "granular_analysis/core/statistics.hpp"

namespace granular_analysis {

struct LayerFluctuation {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  double variance = nan;                // <delta u^2> over the window's frames
  std::vector<double> variance_blocks;  // over each block's own frames
  // Integral of C(s)/C(0) from 0 to the first lag at which C is not positive (trapezoid rule
  // between frames; NaN for a constant layer mean): the time over which delta u stays alike.
  double correlation_time = nan;
  std::vector<double> autocorrelation;  // C(k)/C(0), k = 0 .. max_lag frames
  // The predicted MSD difference at `lags`: whole window, and per block b the intervals that
  // start in b and end by its last frame (the convention of the layer-piece MSD's blocks).
  std::vector<double> msd_difference;
  std::vector<std::vector<double>> msd_difference_blocks;  // [block][lag]
};

// delta_u[f]: a layer's mean streamwise velocity minus its window mean at every window frame
// (0 where the frame holds too few particles to give one); dt the frame interval; lags in frames,
// 1 .. frames - 1; max_lag the autocorrelation's longest lag.
LayerFluctuation layer_fluctuation(const std::vector<double>& delta_u, double dt,
                                   const std::vector<std::size_t>& lags, const FrameBlocks& blocks,
                                   std::size_t max_lag);

}  // namespace granular_analysis
