#include "granular_analysis/concave/layer_fluctuation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace granular_analysis {

LayerFluctuation layer_fluctuation(const std::vector<double>& delta_u, double dt,
                                   const std::vector<std::size_t>& lags, const FrameBlocks& blocks,
                                   std::size_t max_lag) {
  const std::size_t F = delta_u.size();
  if (F < 2 || blocks.edges.back() != F - 1)
    throw std::invalid_argument("layer_fluctuation: the blocks do not cover the frames");
  for (const std::size_t k : lags)
    if (k == 0 || k >= F) throw std::invalid_argument("layer_fluctuation: lags must be within 1 .. frames - 1");
  const std::size_t B = blocks.count();
  LayerFluctuation out;

  double sum_sq = 0.0;
  for (const double v : delta_u) sum_sq += v * v;
  out.variance = sum_sq / static_cast<double>(F);
  for (std::size_t b = 0; b < B; ++b) {
    double s = 0.0;
    for (std::size_t f = blocks.owned_begin(b); f < blocks.owned_end(b); ++f) s += delta_u[f] * delta_u[f];
    out.variance_blocks.push_back(s / static_cast<double>(blocks.owned_end(b) - blocks.owned_begin(b)));
  }

  // Autocorrelation over the window, and its integral to the first lag where it is not positive.
  const std::size_t K = std::min(max_lag, F - 1);
  std::vector<double> C(K + 1, 0.0);
  for (std::size_t k = 0; k <= K; ++k) {
    double s = 0.0;
    for (std::size_t f = 0; f + k < F; ++f) s += delta_u[f] * delta_u[f + k];
    C[k] = s / static_cast<double>(F - k);
  }
  if (C[0] > 0.0) {
    out.autocorrelation.resize(K + 1);
    for (std::size_t k = 0; k <= K; ++k) out.autocorrelation[k] = C[k] / C[0];
    double integral = 0.0;
    std::size_t k = 1;
    for (; k <= K && out.autocorrelation[k] > 0.0; ++k)
      integral += 0.5 * dt * (out.autocorrelation[k - 1] + out.autocorrelation[k]);
    // The last positive value down to the zero crossing, linearly (or the window's end).
    if (k <= K) {
      const double a = out.autocorrelation[k - 1], c = out.autocorrelation[k];
      integral += 0.5 * dt * a * a / (a - c);
    }
    out.correlation_time = integral;
  }

  // I(f): trapezoid integral of delta u from the first frame.
  std::vector<double> I(F, 0.0);
  for (std::size_t f = 1; f < F; ++f) I[f] = I[f - 1] + 0.5 * dt * (delta_u[f - 1] + delta_u[f]);
  const std::vector<std::size_t> block_of = blocks.interval_blocks();
  out.msd_difference.assign(lags.size(), 0.0);
  out.msd_difference_blocks.assign(B, std::vector<double>(lags.size(), 0.0));
  for (std::size_t j = 0; j < lags.size(); ++j) {
    const std::size_t k = lags[j];
    double whole = 0.0;
    std::vector<double> sums(B, 0.0), counts(B, 0.0);
    for (std::size_t f = 0; f + k < F; ++f) {
      const double dI = I[f + k] - I[f];
      whole += dI * dI;
      const std::size_t b = block_of[f];
      if (f + k <= blocks.edges[b + 1]) {
        sums[b] += dI * dI;
        counts[b] += 1.0;
      }
    }
    out.msd_difference[j] = whole / static_cast<double>(F - k);
    for (std::size_t b = 0; b < B; ++b)
      out.msd_difference_blocks[b][j] = counts[b] > 0.0 ? sums[b] / counts[b] : LayerFluctuation::nan;
  }
  return out;
}

}  // namespace granular_analysis
