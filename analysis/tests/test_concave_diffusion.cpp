#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>

#include "granular_analysis/concave/concave_diffusion.hpp"
#include "granular_analysis/concave/eddies.hpp"
#include "granular_analysis/concave/layer_fluctuation.hpp"
#include "granular_analysis/concave/profiles.hpp"
#include "granular_analysis/core/statistics.hpp"
#include "granular_analysis/core/trajectory.hpp"
#include "synthetic_trajectory.hpp"
#include "temporary_path.hpp"

using namespace granular_analysis;
using granular_analysis::testing::ConcaveSpec;
using granular_analysis::testing::temporary_path;
using granular_analysis::testing::write_synthetic_concave_trajectory;

namespace {

LayerGeometry four_layers() {
  LayerGeometry geometry;
  geometry.Lx = geometry.Ly = 10.0;
  geometry.Lz = 4.0;
  geometry.h = 1.0;
  geometry.count = 4;
  geometry.z0 = 2.0;
  return geometry;
}

}  // namespace

// A flow with the same mean velocity u everywhere, in every frame.
MeanFlow uniform_flow(const LayerGeometry& geometry, std::size_t frames, double u, double dt) {
  const std::vector<std::vector<double>> layer_u(frames, std::vector<double>(geometry.count, u));
  const std::vector<std::vector<double>> counts(frames, std::vector<double>(geometry.count, 50.0));
  return mean_flow(layer_u, counts, std::vector<double>(geometry.count, u), geometry, dt);
}

TEST(LayerPieceMsd, PairsOnlyInsidePiecesAndBlocks) {
  // Particle 0: layer 1 for frames 0..4, layer 2 for frames 5..9, moving at c along x.
  // Particle 1: a wall particle (not flowing) that must be ignored.
  const std::size_t F = 10;
  const double c = 0.3;
  FrameSeries x(F, 2), y(F, 2), z(F, 2);
  for (std::size_t f = 0; f < F; ++f) {
    const auto r = static_cast<Eigen::Index>(f);
    x(r, 0) = c * static_cast<double>(f);
    y(r, 0) = 0.0;
    z(r, 0) = f < 5 ? 1.5 : 2.2;
    x(r, 1) = 100.0 * static_cast<double>(f);
    y(r, 1) = 0.0;
    z(r, 1) = 0.5;
  }
  const LayerGeometry geometry = four_layers();
  const std::vector<std::size_t> lags{1, 2, 3};
  const FrameBlocks blocks = split_frames(F, 3);  // edges 0, 3, 6, 9
  const LayerPieceMsd msd =
      layer_piece_msd(x, y, z, concave_tracks(z, {true, false}, geometry),
                      uniform_flow(geometry, F, 0.0, 1.0), 1.0, lags, blocks);
  EXPECT_EQ(msd.pieces[0], 0u);
  EXPECT_EQ(msd.pieces[1], 1u);
  EXPECT_EQ(msd.pieces[2], 1u);
  for (std::size_t j = 0; j < lags.size(); ++j) {
    const double k = static_cast<double>(lags[j]);
    for (const std::size_t l : {1, 2}) {
      const MsdSums& all = msd.at(l, j, 0);
      EXPECT_EQ(all.count, 5.0 - k) << l << " lag " << k;
      EXPECT_NEAR(all.xx_instantaneous / all.count, c * c * k * k, 1e-12);
      EXPECT_NEAR(all.xx_time_averaged / all.count, c * c * k * k, 1e-12);
      EXPECT_NEAR(all.xx_plug / all.count, c * c * k * k, 1e-12);
      EXPECT_EQ(all.yy, 0.0);
      EXPECT_EQ(msd.segments[l * lags.size() + j], std::floor(4.0 / k));
    }
    EXPECT_EQ(msd.at(0, j, 0).count, 0.0);
  }
  // Layer 1's piece (frames 0..4) in block 0 (frames 0..3) and block 1 (3..6): pairs within.
  EXPECT_EQ(msd.at(1, 0, 1).count, 3.0);
  EXPECT_EQ(msd.at(1, 1, 1).count, 2.0);
  EXPECT_EQ(msd.at(1, 2, 1).count, 1.0);
  EXPECT_EQ(msd.at(1, 0, 2).count, 1.0);  // (3, 4)
  EXPECT_EQ(msd.at(1, 1, 2).count, 0.0);
  // Layer 2's piece (5..9): block 1 has (5, 6); block 2 (6..9) has 3, 2, 1.
  EXPECT_EQ(msd.at(2, 0, 2).count, 1.0);
  EXPECT_EQ(msd.at(2, 0, 3).count, 3.0);
  EXPECT_EQ(msd.at(2, 2, 3).count, 1.0);
}

TEST(LayerPieceMsd, AdvectionIsRemovedEveryWay) {
  const std::size_t F = 12;
  FrameSeries x(F, 1), y(F, 1), z(F, 1);
  const double u = 0.25, dt = 2.0;
  for (std::size_t f = 0; f < F; ++f) {
    const auto r = static_cast<Eigen::Index>(f);
    x(r, 0) = u * dt * static_cast<double>(f);
    y(r, 0) = 0.0;
    z(r, 0) = 1.5;
  }
  std::vector<std::vector<double>> u_instant(F, std::vector<double>(4, u));
  std::vector<std::vector<double>> counts(F, std::vector<double>(4, 20.0));
  u_instant[3][1] = std::nan("");  // an empty layer in one frame falls back to the mean
  counts[3][1] = 0.0;
  const std::vector<double> u_mean(4, u);
  const MeanFlow flow = mean_flow(u_instant, counts, u_mean, four_layers(), dt);
  EXPECT_NEAR(flow.plug_advection(11, 1), u * dt * 11.0, 1e-12);
  const LayerGeometry geometry = four_layers();
  const LayerPieceMsd msd = layer_piece_msd(x, y, z, concave_tracks(z, {true}, geometry), flow, dt,
                                            {1, 2, 5}, split_frames(F, 2));
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_NEAR(msd.at(1, j, 0).xx_instantaneous, 0.0, 1e-20);
    EXPECT_NEAR(msd.at(1, j, 0).xx_time_averaged, 0.0, 1e-20);
    EXPECT_NEAR(msd.at(1, j, 0).xx_plug, 0.0, 1e-20);
  }
}

TEST(LayerProfileInterpolation, ExactForALinearProfileAndContinuous) {
  const LayerGeometry geometry = four_layers();
  const auto u = [](double z) { return 0.3 * (z - 2.0); };
  std::vector<double> values;
  for (std::size_t l = 0; l < 4; ++l) values.push_back(u(geometry.centre(l)));
  const LayerProfileInterpolation profile(values, geometry);
  for (double z = 0.0; z < 4.0; z += 0.125) EXPECT_NEAR(profile(z), u(z), 1e-14) << z;
  // Heights outside the cell extend the end layers' lines.
  EXPECT_NEAR(profile(-0.5), u(-0.5), 1e-14);
  EXPECT_NEAR(profile(4.5), u(4.5), 1e-14);
}

TEST(LayerProfileInterpolation, LayersWithoutAValueExtendTheirNearestNeighbour) {
  // Values at centres 1.5 and 2.5 only (layers 0 and 3 without a value, e.g. walls): every
  // height gets the line through those two.
  const LayerGeometry geometry = four_layers();
  const double nan = std::nan("");
  const LayerProfileInterpolation profile({nan, 1.0, 2.0, nan}, geometry);
  EXPECT_DOUBLE_EQ(profile(1.5), 1.0);
  EXPECT_DOUBLE_EQ(profile(2.0), 1.5);
  EXPECT_DOUBLE_EQ(profile(1.0), 0.5);   // layer 1 below its centre: its one-sided gradient
  EXPECT_DOUBLE_EQ(profile(0.25), -0.25);  // layer 0 extends layer 1
  EXPECT_DOUBLE_EQ(profile(3.75), 3.25);   // layer 3 extends layer 2
  // A curved profile: continuous at every layer boundary.
  const LayerProfileInterpolation curved({0.0, 1.0, 4.0, 9.0}, geometry);
  for (const double boundary : {1.0, 2.0, 3.0})
    EXPECT_NEAR(curved(boundary - 1e-12), curved(boundary + 1e-12), 1e-9) << boundary;
  EXPECT_THROW(LayerProfileInterpolation({nan, nan, nan, nan}, geometry), std::invalid_argument);
}

TEST(LayerTracks, PeriodicLabelsEndAPieceAtABoundaryCrossing) {
  // Unwrapped heights 3.6, 3.9, 4.2 (crossed into the next image, layer 0), 3.8 (back).
  FrameSeries z(4, 1);
  z << 3.6, 3.9, 4.2, 3.8;
  const LayerTracks tracks = periodic_tracks(z, 1.0, 4);
  EXPECT_EQ(tracks.layer(tracks.label(0, 0)), 3u);
  EXPECT_EQ(tracks.layer(tracks.label(2, 0)), 0u);
  const auto pieces = layer_pieces(tracks);
  ASSERT_EQ(pieces[3].size(), 1u);  // frames 0..1; frame 3 alone is no piece
  EXPECT_EQ(pieces[3][0], 2u);
  FrameSeries below(2, 1);
  below << -0.5, -0.4;  // an image below the cell: layer 3
  EXPECT_EQ(periodic_tracks(below, 1.0, 4).layer(-1), 3u);
}

namespace {

// Synthetic concave runs analysed once: a steady profile, and a profile whose every layer
// velocity oscillates coherently in time.
class ConcaveDiffusionRuns : public ::testing::Test {
 protected:
  static ConcaveSpec steady() { return {}; }
  static ConcaveSpec oscillating() {
    ConcaveSpec s;
    s.u_amplitude = 0.08;
    s.u_period = 400.0;
    s.seed = 99;
    return s;
  }
  // Shear inside every layer: gdot = 2V/H = 0.1, so that a particle 0.3 d from its layer's
  // centre moves 0.03 d per frame relative to the layer mean; heights change slowly within a
  // layer (a new random height with probability 0.02 per frame).
  static ConcaveSpec sheared() {
    ConcaveSpec s;
    s.linear_profile = true;
    s.wall_velocity = 0.8;
    s.redraw_probability = 0.02;
    s.seed = 7;
    return s;
  }
  static void SetUpTestSuite() {
    steady_ = new ConcaveDiffusion(run(steady(), "steady.h5"));
    oscillating_ = new ConcaveDiffusion(run(oscillating(), "oscillating.h5"));
    sheared_ = new ConcaveDiffusion(run(sheared(), "sheared.h5"));
  }
  static void TearDownTestSuite() {
    delete steady_;
    delete oscillating_;
    delete sheared_;
  }
  static ConcaveDiffusion run(const ConcaveSpec& spec, const std::string& name) {
    const auto path = temporary_path(name);
    write_synthetic_concave_trajectory(path, spec);
    ConcaveDiffusion result;
    {
      const Trajectory trajectory(path);
      result = analyse_concave_diffusion(trajectory, {});
    }
    std::filesystem::remove(path);
    return result;
  }
  static ConcaveDiffusion* steady_;
  static ConcaveDiffusion* oscillating_;
  static ConcaveDiffusion* sheared_;
};

ConcaveDiffusion* ConcaveDiffusionRuns::steady_ = nullptr;
ConcaveDiffusion* ConcaveDiffusionRuns::oscillating_ = nullptr;
ConcaveDiffusion* ConcaveDiffusionRuns::sheared_ = nullptr;

}  // namespace

TEST_F(ConcaveDiffusionRuns, SteadyProfileBothCorrectionsRecoverTheLayerDiffusivity) {
  const ConcaveSpec spec = steady();
  const nlohmann::json& layers = steady_->summary["layers"];
  ASSERT_EQ(layers.size(), 20u);
  int checks = 0, covered = 0;
  for (std::size_t l = 2; l < 18; ++l) {
    const nlohmann::json& layer = layers[l];
    const double D_true = spec.D_of_layer_centre(layer["z"].get<double>());
    ASSERT_TRUE(layer["D"].is_object()) << l << ": " << layer["not_used_because"];
    for (const char* name : {"xx_instantaneous", "xx_time_averaged", "yy"}) {
      const nlohmann::json& D = layer["D"][name];
      const double value = D["value"], ci95 = D["ci95"];
      EXPECT_GT(ci95, 0.0);
      EXPECT_LT(ci95, 0.3 * D_true) << l << " " << name;
      EXPECT_NEAR(value, D_true, 2.5 * ci95) << l << " " << name;
      covered += std::abs(value - D_true) < ci95;
      ++checks;
      EXPECT_NEAR(D["alpha"].get<double>(), 1.0, 0.1) << l << " " << name;
      EXPECT_NEAR(D["D_over_d_sqrtT"]["value"].get<double>(),
                  value / std::sqrt(layer["T"].get<double>()), 1e-12);
      EXPECT_NEAR(D["D_over_gdot_d2"]["value"].get<double>(),
                  value / std::abs(layer["shear_rate"].get<double>()), 1e-9);
      // The intercept form fits the same diffusive MSD: the same D within the interval.
      EXPECT_NEAR(D["intercept_form"]["value"].get<double>(), D_true,
                  2.5 * D["intercept_form"]["ci95"].get<double>());
    }
    const nlohmann::json& xy = layer["D"]["xy"];
    EXPECT_NEAR(xy["value"].get<double>(), 0.0, 2.5 * xy["ci95"].get<double>()) << l;
    EXPECT_TRUE(xy["alpha"].is_null());
    // Walls adjacent: layers 2 and 17 are not used for the scalings.
    EXPECT_EQ(layer["used_for_scalings"].get<bool>(), l != 2 && l != 17) << l;
  }
  // A 95% interval: most checks cover the true value.
  EXPECT_GE(covered, checks * 3 / 4) << covered << " of " << checks;
  for (const std::size_t l : {0, 1, 18, 19}) {
    EXPECT_TRUE(layers[l]["D"].is_null());
    EXPECT_FALSE(layers[l]["used_for_scalings"].get<bool>());
    EXPECT_EQ(layers[l]["not_used_because"].get<std::string>(), "wall layer");
  }
  EXPECT_FALSE(steady_->summary["split_into_blocks"].get<bool>());
}

TEST_F(ConcaveDiffusionRuns, FitWindowFollowsTheRulePerLayer) {
  const ConcaveDiffusionOptions options;
  const nlohmann::json& summary = steady_->summary;
  for (std::size_t l = 2; l < 18; ++l) {
    const nlohmann::json& window = summary["layers"][l]["fit_window"];
    const double tau_min = window["lag_min"]["rescaled"], tau_max = window["lag_max"]["rescaled"];
    EXPECT_GE(tau_min, options.tau_min);
    EXPECT_LE(tau_max, options.tau_max);
    EXPECT_GE(window["n_lags"].get<int>(), 3);
    EXPECT_GE(window["segments_at_lag_max"].get<double>(), 800.0);
    // 40 particles over 600 frames hold fewer than 800 segments of 150 frames (window/4).
    EXPECT_EQ(window["limited_by"].get<std::string>(), "independent segments");
    EXPECT_GT(summary["layers"][l]["n_pieces"].get<int>(), 40);
  }
  EXPECT_NE(summary["fit_window"]["rule"].get<std::string>().find("min_segments = 800"),
            std::string::npos);
  EXPECT_GE(summary["statistics"]["blocks"].get<int>(), 4);
}

TEST_F(ConcaveDiffusionRuns, FluctuatingProfileSuperDiffusiveOnlyWithTheTimeAveragedMean) {
  const ConcaveSpec spec = oscillating();
  const nlohmann::json& layers = oscillating_->summary["layers"];
  for (std::size_t l = 3; l < 17; ++l) {
    const double D_true = spec.D_of_layer_centre(layers[l]["z"].get<double>());
    const nlohmann::json& instantaneous = layers[l]["D"]["xx_instantaneous"];
    const nlohmann::json& averaged = layers[l]["D"]["xx_time_averaged"];
    EXPECT_NEAR(instantaneous["value"].get<double>(), D_true,
                2.5 * instantaneous["ci95"].get<double>())
        << l;
    EXPECT_NEAR(instantaneous["alpha"].get<double>(), 1.0, 0.1) << l;
    EXPECT_GT(averaged["alpha"].get<double>(), 1.3) << l;
    EXPECT_GT(averaged["value"].get<double>(), 2.0 * D_true) << l;
  }
}

TEST_F(ConcaveDiffusionRuns, LayerMsdTable) {
  std::ostringstream out;
  write_layer_msd_table(out, steady_->msd, "steady.h5");
  const std::string text = out.str();
  EXPECT_NE(text.find("# z lag tau msd_xx_i msd_xx_ii msd_yy msd_xy count"), std::string::npos);
  // One block of rows per layer holding flowing particles, separated for gnuplot's index.
  std::size_t blocks = 1, position = 0;
  while ((position = text.find("\n\n\n", position)) != std::string::npos) {
    ++blocks;
    position += 3;
  }
  EXPECT_EQ(blocks, 16u);
  const LayerMsdRow& row = steady_->msd.front();
  EXPECT_EQ(row.layer, 2u);
  EXPECT_EQ(row.lag_frames, 1u);
  EXPECT_NEAR(row.tau, row.lag_time * std::sqrt(steady_->summary["layers"][2]["T"].get<double>()),
              1e-12);
}

TEST_F(ConcaveDiffusionRuns, ShearInsideTheLayersIsRemovedAtEachParticlesHeight) {
  // The advection at the particle's own height leaves the imposed diffusion with alpha 1; the
  // layer mean alone (plug) keeps gdot (z_i - z_l) lag in the displacement: ballistic.
  const ConcaveSpec spec = sheared();
  const nlohmann::json& layers = sheared_->summary["layers"];
  int covered = 0, checks = 0;
  for (std::size_t l = 3; l < 17; ++l) {
    const double D_true = spec.D_of_layer_centre(layers[l]["z"].get<double>());
    for (const char* name : {"xx_instantaneous", "xx_time_averaged"}) {
      const nlohmann::json& D = layers[l]["D"][name];
      EXPECT_NEAR(D["value"].get<double>(), D_true, 2.5 * D["ci95"].get<double>()) << l << name;
      EXPECT_NEAR(D["alpha"].get<double>(), 1.0, 0.1) << l << name;
      covered += std::abs(D["value"].get<double>() - D_true) < D["ci95"].get<double>();
      ++checks;
    }
    // Heights fixed over a piece would add gdot^2 h^2/12 lag^2 = 8.3e-4 lag^2 to the plug MSD,
    // 0.33 at the 20-frame lags of the fit against 2 D lag = 0.8; heights redrawn every 50
    // frames on average bring that down to about 0.2.
    const nlohmann::json& plug = layers[l]["D"]["xx_plug"];
    EXPECT_GT(plug["alpha"].get<double>(), 1.08) << l;
    EXPECT_GT(plug["alpha"].get<double>(),
              layers[l]["D"]["xx_instantaneous"]["alpha"].get<double>() + 0.08) << l;
    EXPECT_GT(plug["value"].get<double>(), 1.15 * D_true) << l;
  }
  EXPECT_GE(covered, checks * 3 / 4) << covered << " of " << checks;
}

// A layer mean oscillating as A sin(omega t): variance A^2/2; autocorrelation close to
// cos(omega t), whose integral to its first zero is 1/omega (5%: four periods of window); and at
// each lag the mean, over the interval starts the estimator uses (the window's; a block's), of
// the square of the exact integral (A/omega)(cos(omega t) - cos(omega (t + lag))), to the
// trapezoid rule's error.
TEST(LayerFluctuation, SineDriftHasItsAnalyticMsdAndCorrelationTime) {
  const double A = 0.08, period = 400.0, dt = 1.0, omega = 2.0 * std::numbers::pi / period;
  const std::size_t F = 4 * 400 + 1;
  std::vector<double> du(F);
  for (std::size_t f = 0; f < F; ++f) du[f] = A * std::sin(omega * static_cast<double>(f) * dt);
  const std::vector<std::size_t> lags = {10, 50, 100, 150};
  const FrameBlocks blocks = split_frames(F, 4);
  const LayerFluctuation fl = layer_fluctuation(du, dt, lags, blocks, 400);
  EXPECT_NEAR(fl.variance, A * A / 2.0, 1e-3 * A * A);
  EXPECT_NEAR(fl.correlation_time, 1.0 / omega, 0.05 / omega);
  const auto exact = [&](std::size_t first, std::size_t last_end, std::size_t k) {
    double s = 0.0, n = 0.0;
    for (std::size_t f = first; f + k <= last_end; ++f) {
      const double t = static_cast<double>(f) * dt, lag = static_cast<double>(k) * dt;
      const double I = A / omega * (std::cos(omega * t) - std::cos(omega * (t + lag)));
      s += I * I;
      n += 1.0;
    }
    return s / n;
  };
  for (std::size_t j = 0; j < lags.size(); ++j) {
    const double whole = exact(0, F - 1, lags[j]);
    EXPECT_NEAR(fl.msd_difference[j], whole, 1e-3 * whole) << lags[j];
    for (std::size_t b = 0; b < blocks.count(); ++b) {
      // Starts in block b (before its last edge) that end by that edge.
      double s = 0.0, n = 0.0;
      for (std::size_t f = blocks.edges[b]; f < blocks.edges[b + 1] && f + lags[j] <= blocks.edges[b + 1]; ++f) {
        const double t = static_cast<double>(f) * dt, lag = static_cast<double>(lags[j]) * dt;
        const double I = A / omega * (std::cos(omega * t) - std::cos(omega * (t + lag)));
        s += I * I;
        n += 1.0;
      }
      EXPECT_NEAR(fl.msd_difference_blocks[b][j], s / n, 1e-3 * s / n) << lags[j] << " block " << b;
    }
  }
  // Twice the amplitude: four times the MSD, which the bounds above would refuse.
  for (double& v : du) v *= 2.0;
  const LayerFluctuation twice = layer_fluctuation(du, dt, lags, blocks, 400);
  EXPECT_NEAR(twice.msd_difference[2], 4.0 * fl.msd_difference[2], 1e-9 * fl.msd_difference[2]);
  EXPECT_GT(std::abs(twice.msd_difference[2] - exact(0, F - 1, lags[2])), 0.01 * fl.msd_difference[2]);
}

// The synthetic flow with a coherent layer-mean oscillation: the excess of the time-averaged
// streamwise diffusivity over the instantaneous one is large (a prediction of zero or of four times
// the excess is refused), and the layer-mean fluctuation predicts it, and the time-averaged
// alpha, within the intervals.
// Without the oscillation the prediction is small against D.
TEST_F(ConcaveDiffusionRuns, LayerMeanFluctuationPredictsTheTimeAveragedExcess) {
  const nlohmann::json& layers = oscillating_->summary["layers"];
  int checked = 0;
  for (std::size_t l = 3; l < 17; ++l) {
    const nlohmann::json& f = layers[l]["layer_mean_fluctuation"];
    ASSERT_TRUE(f.is_object()) << l;
    EXPECT_NEAR(f["rms"].get<double>(), 0.08 / std::sqrt(2.0), 0.01) << l;
    const nlohmann::json& e = f["D_xx_excess"];
    const double measured = e["measured"]["value"], measured_ci = e["measured"]["ci95"];
    const double predicted = e["predicted"]["value"];
    const double residual = e["measured_minus_predicted"]["value"], residual_ci = e["measured_minus_predicted"]["ci95"];
    EXPECT_GT(measured, measured_ci) << l;
    EXPECT_NEAR(residual, measured - predicted, 1e-12 * std::abs(measured));
    EXPECT_LT(std::abs(residual), 2.5 * residual_ci + 0.05 * measured) << l;
    // A prediction of zero, or of twice the amplitude (four times the excess), is refused.
    EXPECT_GT(std::abs(measured), 2.5 * residual_ci + 0.05 * measured) << l;
    EXPECT_GT(std::abs(measured - 4.0 * predicted), 2.5 * residual_ci + 0.05 * measured) << l;
    const nlohmann::json& alpha = f["alpha_xx_time_averaged_predicted"];
    EXPECT_NEAR(alpha["value"].get<double>(), layers[l]["D"]["xx_time_averaged"]["alpha"].get<double>(),
                2.5 * alpha["ci95"].get<double>() + 0.05)
        << l;
    ++checked;
  }
  EXPECT_EQ(checked, 14);
  const ConcaveSpec spec = steady();
  for (std::size_t l = 3; l < 17; ++l) {
    const nlohmann::json& e = steady_->summary["layers"][l]["layer_mean_fluctuation"]["D_xx_excess"];
    EXPECT_LT(std::abs(e["predicted"]["value"].get<double>()), 0.02 * spec.D) << l;
  }
}

// A layer whose streamwise fluctuation is a wave of random phase per frame plus noise,
// v'_x = A cos(k x + phi_f) + sigma n: c_xx(r) along x is a cos(k r), a = (A^2/2) / (A^2/2 + sigma^2),
// with its first zero at a quarter wavelength, so xi_xx,x = (a/k)(sin(k lambda/4) - sin(k d/2));
// along y it stays at a (flagged: no zero before half the side). v'_y is noise alone (xi about 0)
// and v'_z copies v'_x in the layer above (the correlation across layers). A wave of twice the
// amplitude or half the wavelength gives lengths the bounds refuse.
TEST(Eddies, RandomPhaseWaveHasItsAnalyticCorrelation) {
  const double L = 10.0, lambda = 10.0, k = 2.0 * std::numbers::pi / lambda, A = 1.0, sigma = 0.5;
  const std::size_t F = 400, n = 200;
  const FrameBlocks blocks = split_frames(F, 8);
  EddyCorrelations eddies(2, L, L, blocks);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (std::size_t f = 0; f < F; ++f) {
    const double phase = 2.0 * std::numbers::pi * uniform(rng);
    EddyFrame frame;
    std::vector<double> vx(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d x{L * uniform(rng), L * uniform(rng), 0.5};
      vx[i] = A * std::cos(k * x.x() + phase) + sigma * normal(rng);
      frame.layer.push_back(0);
      frame.x.push_back(x);
      frame.v.push_back({vx[i], normal(rng), normal(rng)});
    }
    for (std::size_t i = 0; i < n; ++i) {  // layer 1: the same wave in v_z, just above
      frame.layer.push_back(1);
      frame.x.push_back(frame.x[i] + Eigen::Vector3d{0.0, 0.0, 1.0});
      frame.v.push_back({normal(rng), normal(rng), vx[i]});
    }
    eddies.add(f, frame);
  }
  const double a = 0.5 * A * A / (0.5 * A * A + sigma * sigma);
  const auto length = [&](double amplitude, double wave) {
    const double aa = 0.5 * amplitude * amplitude / (0.5 * amplitude * amplitude + sigma * sigma);
    const double kk = 2.0 * std::numbers::pi / wave;
    return aa / kk * (std::sin(kk * wave / 4.0) - std::sin(kk * 0.5));
  };
  const LayerCorrelation whole = eddies.layer(0, 0);
  std::vector<double> blocks_xi;
  for (std::size_t b = 1; b < eddies.slots(); ++b) blocks_xi.push_back(eddies.layer(0, b).length[0][0]);
  const double ci = ci95_of_blocks(blocks_xi);
  const double xi = whole.length[0][0], exact = length(A, lambda);
  EXPECT_NEAR(xi, exact, 2.5 * ci + 0.02) << "ci95 " << ci;
  EXPECT_LT(ci, 0.1);
  EXPECT_FALSE(whole.reaches_half_cell[0][0]);
  EXPECT_GT(std::abs(xi - length(2.0 * A, lambda)), 2.5 * ci + 0.02);
  EXPECT_GT(std::abs(xi - length(A, lambda / 2.0)), 2.5 * ci + 0.02);
  // The binned correlation follows a cos(k r) (bin averages), along x; a constant along y.
  for (std::size_t b = eddies.contact_bin(); b < eddies.bins(); ++b) {
    const double lo = static_cast<double>(b) * 0.25, hi = lo + 0.25;
    const double expected = a * (std::sin(k * hi) - std::sin(k * lo)) / (k * 0.25);
    EXPECT_NEAR(whole.c[0][0][b], expected, 0.05) << "bin " << b;
    EXPECT_NEAR(whole.c[0][1][b], a, 0.05) << "bin " << b;
  }
  EXPECT_TRUE(whole.reaches_half_cell[0][1]);
  EXPECT_LT(whole.length[1][0], 0.03);
  EXPECT_LT(whole.length[1][1], 0.03);
  EXPECT_NEAR(whole.self[0], 0.5 * A * A + sigma * sigma, 0.02);
  // Across: v'_z of layer 0 (noise) against layer 1's copy of the wave: the noise of layer 0 is
  // uncorrelated with it; v'_x of layer 0 against layer 1's v'_x (noise) likewise.
  EXPECT_NEAR(whole.across[0], 0.0, 0.03);
  EXPECT_NEAR(whole.across[2], 0.0, 0.03);
  EXPECT_TRUE(std::isnan(eddies.layer(1, 0).across[0]));  // the top layer has none above
}

// The same wave in v'_x of layer 0 and v'_x of layer 1 just above: the correlation across layers
// is a (the pairs are within d/2 in the plane, where cos(k r) ~ 1).
TEST(Eddies, CorrelationAcrossLayers) {
  const double L = 10.0, k = 2.0 * std::numbers::pi / 10.0, sigma = 0.5;
  const std::size_t F = 200, n = 150;
  EddyCorrelations eddies(2, L, L, split_frames(F, 4));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (std::size_t f = 0; f < F; ++f) {
    const double phase = 2.0 * std::numbers::pi * uniform(rng);
    EddyFrame frame;
    for (std::size_t l = 0; l < 2; ++l)
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d x{L * uniform(rng), L * uniform(rng), 0.5 + static_cast<double>(l)};
        frame.layer.push_back(l);
        frame.x.push_back(x);
        frame.v.push_back({std::cos(k * x.x() + phase) + sigma * normal(rng), normal(rng), normal(rng)});
      }
    eddies.add(f, frame);
  }
  const double a = 0.5 / (0.5 + sigma * sigma);
  EXPECT_NEAR(eddies.layer(0, 0).across[0], a, 0.05);
  EXPECT_NEAR(eddies.layer(0, 0).across[1], 0.0, 0.05);
}

// Through the whole analysis: the synthetic flows' fluctuations are independent Gaussians about
// the mean flow, so no layer has a correlation length. In the oscillating flow every layer's mean
// moves coherently in time (rms 0.057 against sqrt(T) = 0.1): the frame's mean flow removes it;
// left in (the window's profile), it would give c = 0.24 at every separation and xi ~ 1.1 d.
TEST_F(ConcaveDiffusionRuns, EddiesOfIndependentFluctuationsVanish) {
  for (const ConcaveDiffusion* run : {steady_, oscillating_}) {
    int checked = 0;
    for (std::size_t l = 3; l < 17; ++l) {
      const nlohmann::json& e = run->summary["layers"][l]["eddies"];
      ASSERT_TRUE(e.is_object()) << l;
      for (const auto& [key, xi] : e["xi"].items()) {
        EXPECT_LT(xi["value"].get<double>(), 0.06) << l << " " << key;
        // Independent velocities: c at contact within 4.5 standard errors 1/sqrt(pairs) of 0
        // (about 0.09 here, against the 0.24 of a layer mean left in).
        const std::string along = key.substr(key.size() - 1);
        const std::size_t bin = 2;  // [d/2, 3d/4)
        const double pairs = e["correlation"]["pairs_along_" + along][bin].get<double>();
        EXPECT_LT(std::abs(e["c_at_contact"][key].get<double>()), 4.5 / std::sqrt(pairs)) << l << " " << key;
        EXPECT_LT(4.5 / std::sqrt(pairs), 0.12);
      }
      EXPECT_NEAR(e["fluctuation_variance"]["yy"].get<double>(), 0.01, 0.001) << l;
      EXPECT_NEAR(e["half_cell"].get<double>(), 5.0, 1e-12);
      ++checked;
    }
    EXPECT_EQ(checked, 14);
  }
}
