#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>

#include "granular_analysis/homogeneous/diffusion.hpp"
#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/msd.hpp"
#include "granular_analysis/core/statistics.hpp"
#include "granular_analysis/core/trajectory.hpp"
#include "synthetic_trajectory.hpp"
#include "temporary_path.hpp"

using namespace granular_analysis;
using granular_analysis::testing::SyntheticSpec;

namespace {

// One synthetic homogeneous-shear run, analysed once for the whole suite.
class BrownianTrajectory : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    path_ = new std::filesystem::path(granular_analysis::testing::temporary_path("brownian.h5"));
    granular_analysis::testing::write_synthetic_trajectory(*path_, spec());
    const Trajectory trajectory(*path_);
    result_ = new HomogeneousDiffusion(analyse_homogeneous_diffusion(trajectory, {}));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove(*path_);
    delete result_;
    delete path_;
  }
  static SyntheticSpec spec() { return {}; }
  static const nlohmann::json& summary() { return result_->summary; }

  static std::filesystem::path* path_;
  static HomogeneousDiffusion* result_;
};

std::filesystem::path* BrownianTrajectory::path_ = nullptr;
HomogeneousDiffusion* BrownianTrajectory::result_ = nullptr;

}  // namespace

TEST_F(BrownianTrajectory, RecoversDiagonalDiffusivitiesWithinTheirIntervals) {
  for (const char* component : {"xx", "yy", "zz"}) {
    const nlohmann::json& D = summary()["D"][component];
    const double value = D["value"];
    const double ci95 = D["ci95"];
    EXPECT_NEAR(value, spec().D, ci95) << component;
    EXPECT_GT(ci95, 0.0) << component;
    EXPECT_LT(ci95, 0.3 * spec().D) << component;
    EXPECT_LT(std::abs(D["alpha"].get<double>() - 1.0), 0.1) << component;
  }
}

TEST_F(BrownianTrajectory, RecoversCrossDiffusivityXZ) {
  const nlohmann::json& D = summary()["D"]["xz"];
  EXPECT_NEAR(D["value"].get<double>(), spec().D_xz, D["ci95"].get<double>());
  EXPECT_LT(D["ci95"].get<double>(), 0.3 * spec().D);
  EXPECT_TRUE(D["alpha"].is_null());
}

TEST_F(BrownianTrajectory, FitWindowFollowsTheRescaledLagRule) {
  // sqrt(T) ~ 0.5 and a frame interval of 1: 1 <= tau <= 15 means lags of about 2 .. 30 frames,
  // well inside window/4 = 99 frames.
  const nlohmann::json& window = summary()["fit_window"];
  const int lag_min = window["lag_min"]["frames"];
  const int lag_max = window["lag_max"]["frames"];
  const double tau_per_frame = window["lag_min"]["rescaled"].get<double>() / lag_min;
  EXPECT_NEAR(tau_per_frame, std::sqrt(summary()["T"].get<double>()), 1e-12);
  EXPECT_LT(tau_per_frame * (lag_min - 1), 1.0);
  EXPECT_GE(tau_per_frame * lag_min, 1.0);
  EXPECT_LE(tau_per_frame * lag_max, 15.0);
  EXPECT_GT(tau_per_frame * (lag_max + 1), 15.0);
  EXPECT_EQ(window["n_lags"].get<int>(), lag_max - lag_min + 1);
  EXPECT_EQ(summary()["statistics"]["blocks"].get<int>(), 8);
  EXPECT_NEAR(summary()["window_strain"].get<double>(), 399 * spec().shear_rate, 1e-12);
}

TEST_F(BrownianTrajectory, StressesAndScalings) {
  const double p = spec().p_contact + spec().p_kinetic;
  EXPECT_NEAR(summary()["pressure"].get<double>(), p, summary()["pressure_ci95"].get<double>());
  EXPECT_NEAR(summary()["mu"].get<double>(), spec().mu_contact * spec().p_contact / p,
              summary()["mu_ci95"].get<double>());
  EXPECT_NEAR(summary()["pressure_kinetic_fraction"].get<double>(), spec().p_kinetic / p, 1e-3);
  const double I =
      spec().shear_rate / std::sqrt(summary()["pressure"].get<double>() * std::numbers::pi / 6.0);
  EXPECT_NEAR(summary()["inertial_number"].get<double>(), I, 1e-12);
  const nlohmann::json& yy = summary()["D"]["yy"];
  EXPECT_NEAR(yy["D_over_gdot_d2"]["value"].get<double>(),
              yy["value"].get<double>() / spec().shear_rate, 1e-12);
  EXPECT_NEAR(yy["D_over_d_sqrtT"]["value"].get<double>(),
              yy["value"].get<double>() / std::sqrt(summary()["T"].get<double>()), 1e-12);
}

TEST_F(BrownianTrajectory, MsdTableHasNamedColumnsAndGrowsLinearly) {
  std::ostringstream out;
  write_msd_table(out, result_->msd, "brownian.h5");
  EXPECT_NE(
      out.str().find("# lag_time lag_strain rescaled_lag msd_xx msd_yy msd_zz msd_xz origins"),
      std::string::npos);
  const MsdRow& row = result_->msd.at(19);  // lag 20 frames
  EXPECT_DOUBLE_EQ(row.lag_time, 20.0);
  EXPECT_EQ(row.origins, 380u);
  EXPECT_NEAR(row.yy, 2.0 * spec().D * 20.0, 0.1 * 2.0 * spec().D * 20.0);
}

TEST(GranularTemperature, DriftOfTheMeanStreamwiseVelocityIsNotAgitation) {
  SyntheticSpec spec;
  spec.frames = 100;
  // The mean x velocity drifts by 4 sqrt(T) over the run.
  spec.mean_vx_drift_rate = 2.0 / 100.0;
  const auto path = granular_analysis::testing::temporary_path("drift.h5");
  granular_analysis::testing::write_synthetic_trajectory(path, spec);
  const Trajectory trajectory(path);
  const std::vector<double> T = granular_temperature(trajectory);
  std::filesystem::remove(path);
  // Removing three means per frame leaves (1 - 1/N) of the variance.
  const double expected = spec.T * (1.0 - 1.0 / static_cast<double>(spec.N));
  const FrameBlocks blocks = split_frames(T.size(), 8);
  const double ci95 = ci95_of_blocks(block_means(T, blocks));
  EXPECT_NEAR(mean(T), expected, 3.0 * ci95);
  EXPECT_LT(ci95, 0.02 * spec.T);
}

TEST(Msd, ExactForDeterministicDisplacements) {
  // Particle i moves with constant velocity c_i: <dx^2>(k) = k^2 <c^2> for every origin.
  FrameSeries x(11, 3);
  const double c[3] = {0.1, -0.2, 0.3};
  for (Eigen::Index f = 0; f < 11; ++f)
    for (Eigen::Index i = 0; i < 3; ++i) x(f, i) = 5.0 + c[i] * static_cast<double>(f);
  const std::vector<std::size_t> lags{1, 2, 5};
  const FrameBlocks blocks = split_frames(11, 2);
  const DisplacementCorrelation msd = displacement_correlation(x, x, lags, blocks);
  const double c2 = (0.01 + 0.04 + 0.09) / 3.0;
  for (std::size_t l = 0; l < lags.size(); ++l) {
    const double k = static_cast<double>(lags[l]);
    EXPECT_NEAR(msd.mean[l], k * k * c2, 1e-12);
    EXPECT_EQ(msd.origins[l], 11 - lags[l]);
    EXPECT_NEAR(msd.block_mean(static_cast<Eigen::Index>(l), 0), k * k * c2, 1e-12);
    EXPECT_NEAR(msd.block_mean(static_cast<Eigen::Index>(l), 1), k * k * c2, 1e-12);
  }
}

TEST(Diffusion, ShortWindowIsRefusedSayingByHowMuch) {
  SyntheticSpec spec;
  // tau = 1 is about 20 frames, so 3 lags need 4 * 22 frame intervals; there are 39.
  spec.frames = 40;
  spec.frame_interval = 0.1;
  const auto path = granular_analysis::testing::temporary_path("short.h5");
  granular_analysis::testing::write_synthetic_trajectory(path, spec);
  const Trajectory trajectory(path);
  try {
    analyse_homogeneous_diffusion(trajectory, {});
    ADD_FAILURE() << "a window of 3.9 time units was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("measuring window too short"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("strain more"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Diffusion, OtherFlowsAreNotSupportedYet) {
  // The concave flow has its own analysis (analyse_concave_diffusion); any other flow is refused.
  SyntheticSpec spec;
  spec.frames = 20;
  spec.flow = "plane_couette";
  const auto path = granular_analysis::testing::temporary_path("other_flow.h5");
  granular_analysis::testing::write_synthetic_trajectory(path, spec);
  const Trajectory trajectory(path);
  EXPECT_THROW(
      {
        try {
          analyse_homogeneous_diffusion(trajectory, {});
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("not supported yet"), std::string::npos);
          throw;
        }
      },
      InputError);
  std::filesystem::remove(path);
}
