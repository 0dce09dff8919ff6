#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <filesystem>
#include <string>

#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/green_kubo.hpp"
#include "granular_analysis/core/statistics.hpp"
#include "synthetic_trajectory.hpp"
#include "temporary_path.hpp"

using namespace granular_analysis;

namespace {

// Ornstein-Uhlenbeck velocities of n particles, sampled every dt: C(t) = s2 exp(-t / tau), so
// D = s2 tau. Exact updates: v(t + dt) = a v(t) + sqrt(s2 (1 - a^2)) n, a = exp(-dt / tau).
FrameSeries ornstein_uhlenbeck(std::size_t frames, std::size_t n, double dt, double tau, double s2,
                               std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double a = std::exp(-dt / tau), b = std::sqrt(s2 * (1.0 - a * a));
  FrameSeries v(static_cast<Eigen::Index>(frames), static_cast<Eigen::Index>(n));
  for (Eigen::Index i = 0; i < v.cols(); ++i) {
    double x = std::sqrt(s2) * normal(rng);
    for (Eigen::Index f = 0; f < v.rows(); ++f) {
      v(f, i) = x;
      x = a * x + b * normal(rng);
    }
  }
  return v;
}

LabelSeries one_label(const FrameSeries& v) { return LabelSeries::Zero(v.rows(), v.cols()); }

}  // namespace

// Pairs are counted inside a piece only (a change of label ends it), per block only when both
// frames lie in it.
TEST(VelocityCorrelation, PairsInsidePiecesAndBlocks) {
  FrameSeries v(6, 1);
  v << 1.0, 2.0, 3.0, 4.0, 5.0, 6.0;
  LabelSeries label(6, 1);
  label << 0, 0, 0, 1, 1, 1;
  const FrameBlocks blocks = split_frames(6, 2);  // edges 0, 2, 5
  const VelocityCorrelation C = velocity_correlation(v, label, 2, 2, blocks);
  EXPECT_DOUBLE_EQ(C.C(0, 0, 0), (1.0 + 4.0 + 9.0) / 3.0);
  EXPECT_DOUBLE_EQ(C.C(0, 1, 0), (2.0 + 6.0) / 2.0);
  EXPECT_DOUBLE_EQ(C.C(0, 2, 0), 3.0);
  EXPECT_DOUBLE_EQ(C.C(1, 1, 0), (20.0 + 30.0) / 2.0);
  // Block 0 holds the pairs that start at frames 0, 1 and end by frame 2.
  EXPECT_DOUBLE_EQ(C.C(0, 2, 1), 3.0);
  EXPECT_DOUBLE_EQ(C.C(0, 1, 1), (2.0 + 6.0) / 2.0);
  // Block 1 (frames 2 .. 5): label 0's frame 2 alone, and label 1's pieces.
  EXPECT_DOUBLE_EQ(C.C(0, 0, 2), 9.0);
  EXPECT_TRUE(std::isnan(C.C(0, 1, 2)));
  EXPECT_DOUBLE_EQ(C.C(1, 2, 2), 24.0);
  // Not counted: nothing.
  const VelocityCorrelation none = velocity_correlation(v, label, 2, 2, blocks, {false});
  EXPECT_TRUE(std::isnan(none.C(0, 0, 0)));
}

// An Ornstein-Uhlenbeck velocity with a correlation time of 20 frame units: the fine frames
// (dt 1) resolve it, the coarse ones (dt 25) do not. The combined estimate recovers D = s2 tau
// within its interval, which refuses twice or half the correlation time; the coarse frames alone
// are declared unresolved; the coarse quadrature error it reports is the trapezoid rule's on an
// exponential.
TEST(GreenKubo, OrnsteinUhlenbeckRecoversItsDiffusivity) {
  const double tau = 20.0, s2 = 2.0, D = s2 * tau, dt_fine = 1.0, dt_coarse = 25.0;
  const FrameSeries fine = ornstein_uhlenbeck(401, 200, dt_fine, tau, s2, 1);
  const FrameSeries coarse = ornstein_uhlenbeck(801, 200, dt_coarse, tau, s2, 2);
  const FrameBlocks fine_blocks = split_frames(401, 8), coarse_blocks = split_frames(801, 8);
  const VelocityCorrelation Cf = velocity_correlation(fine, one_label(fine), 1, 150, fine_blocks);
  const VelocityCorrelation Cc = velocity_correlation(coarse, one_label(coarse), 1, 20, coarse_blocks);
  const std::vector<std::size_t> fit_lags = {6, 8, 10, 12};  // 150 .. 300: C has fallen to e^-7.5
  const GreenKuboEstimate e = green_kubo_estimate(&Cf, dt_fine, Cc, dt_coarse, 0, fit_lags);
  ASSERT_TRUE(e.resolved) << e.not_resolved_because;
  const double ci = ci95_of_blocks(e.D_blocks);
  EXPECT_NEAR(e.D, D, 2.5 * ci + 0.02 * D) << "ci95 " << ci;
  EXPECT_LT(ci, 0.15 * D);
  EXPECT_GT(std::abs(e.D - 2.0 * D), 2.5 * ci + 0.02 * D);
  EXPECT_GT(std::abs(e.D - 0.5 * D), 2.5 * ci + 0.02 * D);
  EXPECT_NEAR(e.first_lag_ratio, std::exp(-dt_fine / tau), 0.02);
  EXPECT_NEAR(e.fine_C0_ratio, 1.0, 0.05);
  // Trapezoid rule with h = 25 on s2 exp(-t/20) from 25 to 125, against the exact integral.
  const double h = dt_coarse;
  double trapezoid = 0.0;
  for (int j = 1; j < 5; ++j) trapezoid += 0.5 * h * s2 * (std::exp(-j * h / tau) + std::exp(-(j + 1) * h / tau));
  const double exact = s2 * tau * (std::exp(-h / tau) - std::exp(-5.0 * h / tau));
  EXPECT_NEAR(e.quadrature_error, (trapezoid - exact) / e.D, 0.01);
  // The coarse frames alone keep C(25)/C(0) = e^-1.25 = 0.29: not resolved.
  const GreenKuboEstimate sparse = green_kubo_estimate(nullptr, 0.0, Cc, dt_coarse, 0, fit_lags);
  EXPECT_FALSE(sparse.resolved);
  EXPECT_NE(sparse.not_resolved_because.find("--velocity-frames"), std::string::npos);
}

// The running integral: the fine series to the coarse interval (interpolated at its end), then
// the coarse trapezoids; a constant C integrates to C t.
TEST(GreenKubo, RunningIntegralJoinsTheTwoSeries) {
  const std::vector<double> fine(40, 3.0), coarse(6, 3.0);
  const std::vector<double> D = green_kubo_running(fine, 0.3, coarse, 2.0);  // 2.0 / 0.3: not whole
  for (std::size_t k = 0; k < coarse.size(); ++k) EXPECT_NEAR(D[k], 3.0 * 2.0 * static_cast<double>(k), 1e-12) << k;
  const std::vector<double> alone = green_kubo_running({}, 0.0, {1.0, 0.0, 0.0}, 2.0);
  EXPECT_DOUBLE_EQ(alone[1], 1.0);
  EXPECT_DOUBLE_EQ(alone[2], 1.0);
  // A fine series that stops short of the coarse interval gives nothing.
  EXPECT_TRUE(std::isnan(green_kubo_running(std::vector<double>(5, 1.0), 0.3, coarse, 2.0)[1]));
}

// --velocity-frames must be a run of the same flow: another particle count, shear rate or cell is
// refused in one line naming the file and what differs; a run too short to cover two frame
// intervals of the run too, and another timestep. The same flow with denser frames passes.
TEST(GreenKubo, VelocityFramesOfAnotherFlowAreRefused) {
  using granular_analysis::testing::SyntheticSpec;
  using granular_analysis::testing::temporary_path;
  using granular_analysis::testing::write_synthetic_trajectory;
  SyntheticSpec run_spec;
  run_spec.frame_interval = 10.0;
  const auto run_path = temporary_path("gk_run.h5");
  write_synthetic_trajectory(run_path, run_spec);
  const Trajectory run(run_path);
  // The synthetic writer gives a timestep of a tenth of the frame interval: the fine runs take
  // the run's (a frame every timestep), as a run of the same flow with denser frames has.
  const auto message = [&](SyntheticSpec spec) {
    const auto path = temporary_path("gk_fine.h5");
    spec.steps_per_frame = 1;
    write_synthetic_trajectory(path, spec);
    std::string what;
    try {
      check_fine_frames(run, Trajectory(path));
    } catch (const InputError& e) {
      what = e.what();
    }
    std::filesystem::remove(path);
    return what;
  };
  SyntheticSpec same = run_spec;
  same.frame_interval = 1.0;
  EXPECT_EQ(message(same), "");
  SyntheticSpec fewer = same;
  fewer.N = 100;
  EXPECT_NE(message(fewer).find("gk_fine.h5: --velocity-frames: not a run of the flow of"), std::string::npos);
  EXPECT_NE(message(fewer).find("100 particles against 200"), std::string::npos);
  SyntheticSpec slower = same;
  slower.shear_rate = 0.01;
  EXPECT_NE(message(slower).find("shear rate 0.01 against 0.05"), std::string::npos);
  SyntheticSpec wider = same;
  wider.L = 12.0;
  EXPECT_NE(message(wider).find("box edge 0 is 12 against 10"), std::string::npos);
  {
    const auto path = temporary_path("gk_fine.h5");
    write_synthetic_trajectory(path, same);  // its own timestep, a tenth of its frame interval
    std::string what;
    try {
      check_fine_frames(run, Trajectory(path));
    } catch (const InputError& e) {
      what = e.what();
    }
    std::filesystem::remove(path);
    EXPECT_NE(what.find("timestep 0.1 against 1"), std::string::npos) << what;
  }
  SyntheticSpec short_run = same;
  short_run.frames = 15;  // 14 time units, under two of the run's 10
  EXPECT_NE(message(short_run).find("shorter than two of the run's frame intervals"), std::string::npos);
  std::filesystem::remove(run_path);
}
