#pragma once
// Concave flow: the spatial correlation of the velocity fluctuations in a layer, the "eddy-like"
// correlations the paper's conjecture invokes (paper/methods.md, "The eddies"). In each window
// frame, a flowing particle's fluctuation velocity is its velocity minus the frame's mean flow at
// its height: v_x - u_f(z) with profile (i) of the layer diffusivities (the frame's layer means,
// interpolated in z), and v_y, v_z minus the frame's layer means. For the pairs of one layer,
//   C_cc(r) = < v'_c(a) v'_c(b) >  over pairs a != b at separation r along x (|dy| < d/2) or
//                                  along y (|dx| < d/2), in bins of width bin_width,
// normalised by the layer's C_cc(0) = < v'_c^2 >, c_cc(r) = C_cc(r) / C_cc(0). The correlation
// length is the integral of c from the nearest neighbours to its first zero,
//   xi = bin_width * sum of c over the bins from the one starting at r = d/2 up to (excluding)
//        the first with c <= 0
// (r is the separation in the plane: neighbours at different heights in the layer touch at r < d,
// and c peaks in the bin just below d; below d/2 are the few pairs stacked in z, left out);
// when c stays positive to half the cell's side the integral is cut there and flagged: such a
// length is set by the cell, not by the flow. Across layers: the correlation of v'_c of a particle
// of layer l with those of layer l + 1 within d/2 of it in the plane, over sqrt(C(0)_l C(0)_{l+1}).
// Removing each frame's layer mean makes the pair correlations of a layer of n_l particles sum to
// -1 (sum over b != a of v'(a) v'(b) = -v'(a)^2): positive correlation at short range is paid for
// by negative correlation at long range in a finite cell, on average -1/(n_l - 1) over all pairs
// (1% at the 10 d cells' ~100 particles per layer, 0.25% in the 20 d cells).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "granular_analysis/concave/concave_diffusion.hpp"
#include "granular_analysis/core/statistics.hpp"
#include "granular_analysis/core/trajectory.hpp"

namespace granular_analysis {

struct EddyOptions {
  double bin_width = 0.25;       // d
  double strip_half_width = 0.5;  // d: the transverse band of "along x" and "along y"
  double contact = 0.5;          // d: where the integral of the correlation length starts
};

// One window frame's flowing particles: layer, position and fluctuation velocity.
struct EddyFrame {
  std::vector<std::size_t> layer;
  std::vector<Eigen::Vector3d> x, v;
};

inline constexpr std::array<const char*, 3> eddy_components = {"xx", "yy", "zz"};
inline constexpr std::array<const char*, 2> eddy_directions = {"x", "y"};

// One layer's result for one slot (the window, or one block of frames).
struct LayerCorrelation {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  std::array<double, 3> self{nan, nan, nan};  // C_cc(0)
  // c[component][direction][bin]: NaN in a bin without pairs.
  std::array<std::array<std::vector<double>, 2>, 3> c;
  std::array<std::array<double, 2>, 3> length{};           // xi, d
  std::array<std::array<bool, 2>, 3> reaches_half_cell{};  // no zero before half the side
  std::array<double, 3> across{nan, nan, nan};              // with layer l + 1 (NaN for the top layer)
};

class EddyCorrelations {
 public:
  // Lx, Ly: the periodic in-plane sides; frames will be added with their window index 0 .. F-1.
  EddyCorrelations(std::size_t layers, double Lx, double Ly, const FrameBlocks& blocks,
                   const EddyOptions& options = {});
  void add(std::size_t frame, const EddyFrame& particles);

  std::size_t bins() const { return bins_; }
  // The first bin of the correlation length's integral (its lower edge at r = options.contact).
  std::size_t contact_bin() const;
  double half_side() const { return 0.5 * std::min(Lx_, Ly_); }
  double bin_centre(std::size_t b) const { return (static_cast<double>(b) + 0.5) * options_.bin_width; }
  // slot 0: the window; slot 1 + b: block b's frames.
  LayerCorrelation layer(std::size_t l, std::size_t slot) const;
  std::size_t slots() const { return blocks_.count() + 1; }
  // Pairs counted at bin b along direction dir in the window.
  double pairs(std::size_t l, std::size_t dir, std::size_t b) const;

 private:
  struct Sums {
    std::array<double, 3> self{};
    double self_count = 0.0;
    std::array<std::array<std::vector<double>, 2>, 3> pair;  // [c][dir][bin]
    std::array<std::vector<double>, 2> pair_count;          // [dir][bin]
    std::array<double, 3> across{};
    double across_count = 0.0;
  };
  Sums empty_sums() const;  // zero sums over bins_ bins
  Sums& sums(std::size_t slot, std::size_t l) { return sums_[slot * layers_ + l]; }
  const Sums& sums(std::size_t slot, std::size_t l) const { return sums_[slot * layers_ + l]; }

  std::size_t layers_;
  double Lx_, Ly_;
  FrameBlocks blocks_;
  EddyOptions options_;
  std::size_t bins_;
  std::vector<std::size_t> block_of_;
  std::vector<Sums> sums_;
};

// Every window frame of a concave run: x, y, z the window's positions and v its lab-frame
// velocity components (frames x particles), `counted` the flowing particles; profile (i) of
// `flow` and the frames' layer means of v_y and v_z removed.
EddyCorrelations measure_eddies(const LayerSamples& samples, const FrameSeries& x, const FrameSeries& y,
                                const FrameSeries& z, const std::array<FrameSeries, 3>& v,
                                const std::vector<bool>& counted, const MeanFlow& flow, const FrameBlocks& blocks,
                                const EddyOptions& options = {});

// diffusion.json "eddies" of layer l: the lengths with their block intervals, the flags, the
// correlation at contact and across to layer l + 1, and the window's c(r).
nlohmann::json layer_eddies_json(const EddyCorrelations& eddies, std::size_t l);

}  // namespace granular_analysis
