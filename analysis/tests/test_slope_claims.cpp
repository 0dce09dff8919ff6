// The slope claims of Figs. 3 and 4 (claims/slope_claims.cpp) on synthetic flows whose answer is
// known: a layer's D that follows d sqrt(T) gives b = 1, one that follows gdot d^2 gives b = 0,
// each within its interval and decided on its side of 1/2; the levels of the reference (k and
// theta) do not move b.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "granular_analysis/claims/claims.hpp"
#include "granular_analysis/claims/scaling_claims.hpp"
#include "granular_analysis/core/statistics.hpp"

using namespace granular_analysis;

namespace {

double theta_of(double phi) { return 0.3 * std::exp(-20.0 * (phi - 0.55)); }  // T/(gdot d)^2
double k_of(double phi) { return 0.03 * std::exp(-25.0 * (phi - 0.55)); }       // D/(gdot d^2)

// Homogeneous runs at phi 0.50 .. 0.60 (gdot 1e-3) with D = k gdot d^2 and T = theta gdot^2 d^2,
// their levels scaled by k_scale and theta_scale; 8 concave runs of 10 bulk layers with a
// temperature excess x from 0 to 0.6, D = k gdot_l d^2 exp(b x) (b = 1: D follows d sqrt(T);
// b = 0: it follows the shear rate), a slope that scatters by 0.1 between runs, noise 4% on D,
// 1% on T and 2% on gdot (intervals as from 4 blocks).
ClaimInputs slope_inputs(double b, std::uint64_t seed, double k_scale = 1.0, double theta_scale = 1.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double t3 = student_t_975(3);
  ClaimInputs in;
  in.tier = "test";
  in.concave_measure_strain = 25.0;
  in.homogeneous_measure_strain = 50.0;
  const double gh = 1e-3;
  for (int j = 0; j <= 5; ++j) {
    const double phi = 0.50 + 0.02 * j;
    const double D = k_scale * k_of(phi) * gh, T = theta_scale * theta_of(phi) * gh * gh;
    ScaledPoint p;
    p.cluster = fmt::format("hom{}", j);
    p.phi = phi;
    p.student_t = t3;
    const auto with_ci = [&](double v) { return ClaimEstimate{v, 0.01 * t3 * v}; };
    p.D_yy = p.D_yy_intercept = with_ci(D);
    p.D_xx = p.D_xx_intercept = with_ci(1.5 * D);
    p.yy_gdot = with_ci(D / gh);
    p.xx_gdot = with_ci(1.5 * D / gh);
    p.yy_sqrtT = with_ci(D / std::sqrt(T));
    p.xx_sqrtT = with_ci(1.5 * D / std::sqrt(T));
    in.homogeneous.push_back(p);
  }
  const auto noisy = [&](double truth, double sd) { return ClaimEstimate{truth * (1.0 + sd * normal(rng)), t3 * sd * truth}; };
  for (int r = 0; r < 8; ++r) {
    const double b_run = b + 0.1 * normal(rng);
    for (int l = 0; l < 10; ++l) {
      ScaledPoint p;
      p.cluster = fmt::format("run{}", r);
      p.chain = fmt::format("chain{}", r % 4);
      p.g = 1e-6 * (1 + r);
      p.phi = 0.52 + 0.06 * unit(rng);
      p.student_t = t3;
      p.tau_lo = 1.0;
      p.tau_hi = 3.0;
      p.wall_distance = 2.5 + 0.5 * l;
      const double gdot = 3e-4 + 1.7e-3 * unit(rng);
      const double x = 0.6 * unit(rng);
      const double T = theta_of(p.phi) * gdot * gdot * std::exp(2.0 * x);
      const double D = k_of(p.phi) * gdot * std::exp(b_run * x);
      p.T = noisy(T, 0.01);
      p.T_window = p.T;
      p.shear_rate = noisy(gdot, 0.02);
      const ClaimEstimate Dm = noisy(D, 0.04);
      p.D_yy = p.D_yy_intercept = Dm;
      p.D_xx = p.D_xx_intercept = {1.5 * Dm.value, 1.5 * Dm.ci95};
      // The scaled values as the analysis forms them: the measured D over the measured gdot_l and T_l.
      p.yy_gdot = {Dm.value / p.shear_rate.value, Dm.ci95 / p.shear_rate.value};
      p.xx_gdot = {1.5 * p.yy_gdot.value, 1.5 * p.yy_gdot.ci95};
      p.yy_sqrtT = {Dm.value / std::sqrt(p.T.value), Dm.ci95 / std::sqrt(p.T.value)};
      p.xx_sqrtT = {1.5 * p.yy_sqrtT.value, 1.5 * p.yy_sqrtT.ci95};
      p.sqrtT_ratio_window = 1.0;
      p.dgradT_over_T = p.dgradT_over_T_window = x;
      in.concave.push_back(p);
    }
  }
  return in;
}

}  // namespace

TEST(SlopeClaims, DiffusivityFollowingTheTemperatureGivesSlopeOne) {
  const ClaimInputs in = slope_inputs(1.0, 3);
  for (const std::string component : {"yy", "xx"}) {
    const nlohmann::json j = temperature_slope_claim(in, component);
    EXPECT_EQ(j["id"], "diffusivity_follows_temperature_" + component);
    const double v = j["statistic"]["value"], ci = j["statistic"]["ci95"];
    EXPECT_LE(std::abs(v - 1.0), ci) << v << " +- " << ci;
    EXPECT_EQ(j["verdict"], "reproduced") << v << " +- " << ci;
    EXPECT_EQ(j["details"]["points"], 80);
    EXPECT_EQ(j["details"]["runs"], 8);
  }
}

TEST(SlopeClaims, DiffusivityFollowingTheShearRateGivesSlopeZero) {
  const ClaimInputs in = slope_inputs(0.0, 4);
  for (const std::string component : {"yy", "xx"}) {
    const nlohmann::json j = temperature_slope_claim(in, component);
    const double v = j["statistic"]["value"], ci = j["statistic"]["ci95"];
    EXPECT_LE(std::abs(v), ci) << v << " +- " << ci;
    EXPECT_EQ(j["verdict"], "not reproduced") << v << " +- " << ci;
  }
}

TEST(SlopeClaims, LevelsOfTheReferenceDoNotMoveTheSlope) {
  // Scaling k or theta by 5% shifts every y or x by a constant: neither the within-run slope nor
  // the pooled one moves.
  const auto pooled = [](const nlohmann::json& j) {
    for (const nlohmann::json& v : j["robustness"])
      if (v["dimension"] == "estimator" && v["choice"]["estimator"] == "pooled") return v["value"].get<double>();
    return std::nan("");
  };
  const nlohmann::json base = temperature_slope_claim(slope_inputs(0.7, 5), "yy");
  const double b = base["statistic"]["value"];
  ASSERT_TRUE(std::isfinite(pooled(base)));
  for (const auto& [k, theta] : {std::pair{1.05, 1.0}, std::pair{1.0, 1.05}, std::pair{0.95, 1.05}}) {
    const nlohmann::json j = temperature_slope_claim(slope_inputs(0.7, 5, k, theta), "yy");
    EXPECT_NEAR(j["statistic"]["value"].get<double>(), b, 1e-9) << k << " " << theta;
    EXPECT_NEAR(pooled(j), pooled(base), 1e-9) << k << " " << theta;
  }
}

TEST(SlopeClaims, ErrorsInBothVariablesAreReported) {
  const nlohmann::json j = temperature_slope_claim(slope_inputs(1.0, 6), "yy");
  const double reliability = j["statistics"]["reliability_of_x"];
  // x spans 0 .. 0.6 (variance 0.03) against a noise of about 2% in ln: reliability near 1.
  EXPECT_GT(reliability, 0.95);
  EXPECT_LE(reliability, 1.0);
  const double corrected = j["statistics"]["errors_in_variables_corrected_slope"];
  EXPECT_NEAR(corrected, j["statistic"]["value"].get<double>(), 0.1);
  ASSERT_TRUE(j["statistics"]["leverage"].is_array());
  double share = 0.0;
  for (const nlohmann::json& l : j["statistics"]["leverage"]) share += l["share_of_sum_of_squares"].get<double>();
  EXPECT_NEAR(share, 1.0, 1e-9);
}

TEST(SlopeClaims, AnUnresolvedSlopeStatesItsPower) {
  // Two layers per run and large scatter between runs: undecided, with the flows that would decide it.
  ClaimInputs in = slope_inputs(0.55, 7);
  std::vector<ScaledPoint> few;
  for (std::size_t i = 0; i < in.concave.size(); ++i)
    if (i % 10 < 3) few.push_back(in.concave[i]);
  in.concave = few;
  const nlohmann::json j = temperature_slope_claim(in, "yy");
  ASSERT_EQ(j["verdict"], "unresolved") << j["statistic"].dump(2);
  ASSERT_TRUE(j["power"].is_object()) << j.dump(2);
  EXPECT_TRUE(j["power"]["available"].get<bool>());
  ASSERT_TRUE(j["power"]["flows_needed"].is_number());
  EXPECT_GT(j["power"]["flows_needed"].get<double>(), 8.0);
  EXPECT_EQ(j["power"]["direction"], j["statistic"]["value"].get<double>() > 0.5 ? "reproduced" : "not reproduced");
}
