// Verdicts of the paper's claims (claims.hpp) on synthetic inputs whose answer is known: a true
// effect, none, and one too noisy to tell; the collapse statistic on synthetic layers where one
// scaling is exact and the other off by a known amount.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "granular_analysis/claims/claims.hpp"
#include "granular_analysis/claims/figure_claims.hpp"
#include "granular_analysis/core/statistics.hpp"

using namespace granular_analysis;

TEST(Verdict, DecidedOnlyWhenTheIntervalLiesOnOneSide) {
  const Threshold above = Threshold::greater_than(0.0);
  EXPECT_EQ(verdict({0.3, 0.1}, above), "reproduced");       // a true effect
  EXPECT_EQ(verdict({-0.3, 0.1}, above), "not reproduced");  // the opposite effect
  EXPECT_EQ(verdict({0.05, 0.1}, above), "unresolved");      // too noisy
  EXPECT_EQ(verdict({0.0, 0.1}, above), "unresolved");       // no effect
  EXPECT_EQ(verdict({0.1, 0.1}, above), "unresolved");       // touching the threshold
  EXPECT_EQ(verdict({0.3, 0.1}, Threshold::less_than(0.0)), "not reproduced");
  EXPECT_EQ(verdict({std::nan(""), 0.1}, above), "unresolved");
  EXPECT_EQ(verdict({0.3, std::nan("")}, above), "unresolved");
  // A quantity without noise is decided by its value.
  EXPECT_EQ(verdict({0.28, 0.0}, Threshold::between(0.5, 2.0)), "not reproduced");
  EXPECT_EQ(verdict({1.0, 0.0}, Threshold::between(0.5, 2.0)), "reproduced");
}

TEST(Verdict, IntervalThresholds) {
  const Threshold near_one = Threshold::between(0.9, 1.1);
  EXPECT_EQ(verdict({1.02, 0.03}, near_one), "reproduced");
  EXPECT_EQ(verdict({1.25, 0.05}, near_one), "not reproduced");
  EXPECT_EQ(verdict({0.7, 0.1}, near_one), "not reproduced");
  EXPECT_EQ(verdict({1.08, 0.05}, near_one), "unresolved");
  EXPECT_EQ(verdict({1.0, 0.2}, near_one), "unresolved");  // wider than the range itself
}

TEST(ClusterMean, IntervalFromTheClustersNotThePoints) {
  // Three clusters of identical points: the interval reflects three independent values, not twelve.
  const std::vector<double> v{1, 1, 1, 1, 3, 3, 3, 3, 5, 5, 5, 5};
  const std::vector<std::string> c{"a", "a", "a", "a", "b", "b", "b", "b", "c", "c", "c", "c"};
  const ClaimEstimate m = cluster_mean(v, c);
  EXPECT_DOUBLE_EQ(m.value, 3.0);
  // CR2: sum_c (sum (x - 3))^2 / (1 - n_c/n) = (64 + 0 + 64) / (2/3) = 192; / n^2 -> 4/3; the
  // Bell-McCaffrey dof of three equal clusters is 2, t_2 = 4.3027.
  EXPECT_NEAR(m.dof, 2.0, 1e-9);
  EXPECT_NEAR(m.ci95, 4.3027 * std::sqrt(4.0 / 3.0), 1e-3);
  // Two clusters give no interval (core/cluster_robust.hpp, min_clusters).
  EXPECT_TRUE(std::isnan(cluster_mean({1.0, 1.0, 3.0, 3.0}, {"a", "a", "b", "b"}).ci95));
  EXPECT_TRUE(std::isnan(cluster_mean({1.0, 2.0}, {"a", "a"}).ci95));
}

namespace {

// One synthetic study: a homogeneous curve D_hom(phi) = exp(-20 (phi - 0.55)) at five phi, and
// `runs` concave runs of `layers` layers at phi in 0.50 .. 0.58. The temperature scaling is
// exact; the shear-rate one is off by a known log offset b per layer. Every value carries noise
// of a known relative size, estimated like the real pipeline from 4 blocks.
struct Study {
  std::vector<ScaledPoint> homogeneous, concave;
  double true_difference = 0.0;  // mean b^2
};

ClaimEstimate noisy(double truth, double relative_sd, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  // Four block values; the estimate is their mean, the interval t_3 sd / sqrt(4).
  std::vector<double> blocks(4);
  for (double& b : blocks) b = truth * (1.0 + 2.0 * relative_sd * normal(rng));
  return {mean(blocks), student_t_975(3) * standard_deviation(blocks) / 2.0};
}

Study make_study(std::uint64_t seed, int runs, int layers, double offset) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto curve = [](double phi) { return std::exp(-20.0 * (phi - 0.55)); };
  Study s;
  for (const double phi : {0.49, 0.52, 0.55, 0.57, 0.59}) {
    ScaledPoint p;
    p.cluster = "hom" + std::to_string(phi);
    p.phi = phi;
    p.student_t = student_t_975(3);
    p.yy_gdot = noisy(curve(phi), 0.03, rng);
    p.yy_sqrtT = noisy(curve(phi), 0.03, rng);
    s.homogeneous.push_back(p);
  }
  double sum_b2 = 0.0;
  for (int r = 0; r < runs; ++r) {
    // A run-level offset shared by its layers (layers of a run are correlated), plus a layer part.
    const double run_offset = offset * (unit(rng) - 0.5) * 2.0;
    for (int l = 0; l < layers; ++l) {
      ScaledPoint p;
      p.cluster = "run" + std::to_string(r);
      p.phi = 0.50 + 0.08 * unit(rng);
      p.student_t = student_t_975(3);
      const double b = run_offset + 0.5 * offset * (unit(rng) - 0.5);
      sum_b2 += b * b;
      p.yy_gdot = noisy(curve(p.phi) * std::exp(b), 0.15, rng);
      p.yy_sqrtT = noisy(curve(p.phi), 0.15, rng);
      s.concave.push_back(p);
    }
  }
  s.true_difference = sum_b2 / static_cast<double>(runs * layers);
  return s;
}

}  // namespace

TEST(CollapseStatistic, RemovesEachPointsOwnNoise) {
  // No offset: both scalings exact. The naive mean squared log deviation is about the noise
  // variance (0.15^2 from the layers); the excess has each point's own variance removed and is
  // near zero.
  double naive = 0.0, excess = 0.0;
  const int seeds = 50;
  for (int k = 0; k < seeds; ++k) {
    const Study s = make_study(100 + static_cast<std::uint64_t>(k), 8, 10, 0.0);
    const CollapseStatistic c = collapse_statistic(s.homogeneous, s.concave, &ScaledPoint::yy_sqrtT);
    ASSERT_EQ(c.points, 80u);
    excess += c.mean_excess.value / seeds;
    double sum = 0.0;
    for (const std::size_t i : c.index) {
      const ScaledPoint& p = s.concave[i];
      // Linear interpolation of the homogeneous values at p.phi.
      std::size_t j = 0;
      while (s.homogeneous[j + 1].phi < p.phi) ++j;
      const ScaledPoint& a = s.homogeneous[j];
      const ScaledPoint& b = s.homogeneous[j + 1];
      const double w = (p.phi - a.phi) / (b.phi - a.phi);
      const double H = (1.0 - w) * a.yy_sqrtT.value + w * b.yy_sqrtT.value;
      sum += std::pow(std::log(p.yy_sqrtT.value / H), 2);
    }
    naive += sum / static_cast<double>(c.points) / seeds;
  }
  EXPECT_NEAR(excess, 0.0, 0.004);
  EXPECT_GT(naive, 0.015);
}

TEST(CollapseStatistic, DifferenceRecoversAKnownOffsetWithAbout95PercentCoverage) {
  int covered = 0, decided = 0;
  double mean_error = 0.0;
  const int seeds = 300;
  for (int k = 0; k < seeds; ++k) {
    const Study s = make_study(1000 + static_cast<std::uint64_t>(k), 8, 10, 0.3);
    const ClaimEstimate d = collapse_difference(s.homogeneous, s.concave, &ScaledPoint::yy_gdot,
                                                &ScaledPoint::yy_sqrtT);
    ASSERT_TRUE(std::isfinite(d.value) && std::isfinite(d.ci95));
    covered += std::abs(d.value - s.true_difference) <= d.ci95;
    decided += verdict(d, Threshold::greater_than(0.0)) == "reproduced";
    mean_error += (d.value - s.true_difference) / seeds;
  }
  // Binomial sd of the coverage over 300 seeds at 95%: 1.3%.
  EXPECT_GE(covered, static_cast<int>(0.90 * seeds)) << covered;
  EXPECT_LE(covered, static_cast<int>(0.99 * seeds)) << covered;
  EXPECT_NEAR(mean_error, 0.0, 0.005);
  // The offset (mean b^2 about 0.03, against layer noise of 15%) is resolved in about 40% of
  // studies of this size (8 runs of 10 layers).
  EXPECT_GT(decided, seeds / 4);
}

TEST(CollapseStatistic, NoOffsetIsRarelyCalledAnEffect) {
  int reproduced = 0, not_reproduced = 0;
  const int seeds = 200;
  for (int k = 0; k < seeds; ++k) {
    const Study s = make_study(5000 + static_cast<std::uint64_t>(k), 8, 10, 0.0);
    const ClaimEstimate d = collapse_difference(s.homogeneous, s.concave, &ScaledPoint::yy_gdot,
                                                &ScaledPoint::yy_sqrtT);
    const std::string v = verdict(d, Threshold::greater_than(0.0));
    reproduced += v == "reproduced";
    not_reproduced += v == "not reproduced";
  }
  // Two-sided 95%: about 2.5% on each side.
  EXPECT_LE(reproduced, seeds / 15);
  EXPECT_LE(not_reproduced, seeds / 15);
}

// ---- formula-only parts: "inconsistent" ------------------------------------------------------

#include <fmt/format.h>

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>

#include "granular_analysis/claims/scaling_claims.hpp"

namespace {

ClaimPart claims_part(const std::string& name, ClaimEstimate statistic, Threshold threshold, bool formula_only) {
  ClaimPart p;
  p.name = name;
  p.statistic = statistic;
  p.threshold = threshold;
  p.method = "synthetic";
  p.formula_only = formula_only;
  return p;
}

const ClaimText claims_text{"synthetic_claim", "a synthetic claim", "nowhere"};

}  // namespace

TEST(ClaimVerdictFormulaOnly, WrongSideOfItsThresholdIsInconsistent) {
  // A formula's number (no noise) outside its range: the paper's statements contradict each other.
  const ClaimPart outside = claims_part("formula", {0.28, 0.0}, Threshold::between(0.5, 2.0), true);
  const ClaimPart inside = claims_part("formula", {1.0, 0.0}, Threshold::between(0.5, 2.0), true);
  EXPECT_EQ(part_verdict(outside), "inconsistent");
  EXPECT_EQ(part_verdict(inside), "reproduced");
  // The same numbers measured: the ordinary verdicts.
  EXPECT_EQ(part_verdict(claims_part("measured", {0.28, 0.0}, Threshold::between(0.5, 2.0), false)),
            "not reproduced");
  // A formula_only part whose interval holds the threshold stays unresolved.
  EXPECT_EQ(part_verdict(claims_part("formula", {0.5, 0.1}, Threshold::greater_than(0.45), true)), "unresolved");

  const nlohmann::json bad = claim_json(claims_text, {outside}, "small", 10.0);
  EXPECT_EQ(bad["verdict"], "inconsistent");
  EXPECT_EQ(bad["statistic"]["name"], "formula");
  EXPECT_TRUE(bad["power"].is_null());
  EXPECT_EQ(claim_json(claims_text, {inside}, "small", 10.0)["verdict"], "reproduced");
}

TEST(ClaimVerdictFormulaOnly, NotReproducedBeforeInconsistentBeforeUnresolved) {
  const ClaimPart inconsistent = claims_part("formula", {3.0, 0.0}, Threshold::less_than(1.0), true);
  const ClaimPart not_reproduced = claims_part("measured_no", {-0.3, 0.1}, Threshold::greater_than(0.0), false);
  const ClaimPart unresolved = claims_part("measured_open", {0.05, 0.1}, Threshold::greater_than(0.0), false);
  const ClaimPart reproduced = claims_part("measured_yes", {0.3, 0.1}, Threshold::greater_than(0.0), false);

  nlohmann::json j = claim_json(claims_text, {inconsistent, not_reproduced}, "small", 10.0);
  EXPECT_EQ(j["verdict"], "not reproduced");
  EXPECT_EQ(j["statistic"]["name"], "measured_no");  // the deciding part
  ASSERT_EQ(j["parts"].size(), 2u);
  EXPECT_EQ(j["parts"][0]["verdict"], "inconsistent");
  EXPECT_EQ(j["parts"][0]["formula_only"], true);
  EXPECT_EQ(j["parts"][1]["verdict"], "not reproduced");
  EXPECT_FALSE(j["parts"][1].contains("formula_only"));

  j = claim_json(claims_text, {unresolved, inconsistent, reproduced}, "small", 10.0);
  EXPECT_EQ(j["verdict"], "inconsistent");
  EXPECT_EQ(j["statistic"]["name"], "formula");
  EXPECT_TRUE(j["needed"].is_null());

  j = claim_json(claims_text, {reproduced, unresolved}, "small", 10.0);
  EXPECT_EQ(j["verdict"], "unresolved");
  EXPECT_EQ(claim_json(claims_text, {reproduced}, "small", 10.0)["verdict"], "reproduced");
}

// ---- the scaling claims (scaling_claims.hpp) without a basis ----------------------------------

namespace {

// Homogeneous runs at phi 0.50 .. 0.60 (gdot = 0.1, T and D falling with phi, D_xx = 1.5 D_yy,
// 1% relative ci95 of D) and 12 concave runs of 8 layers, 3 at each g of 1e-7, 1e-6, 3e-6, 5e-6.
// Layers 0..3 and 4..7 of a run sit at the same four phi. In the strong runs (g >= 3e-6) layers
// 0..3 have d grad(T)/T = 0.8 and their shear-rate scalings D/(gdot d^2) (yy and xx) are off the
// homogeneous curve by the log offset `departure`; every other layer has d grad(T)/T = 0.2 and
// sits on the curve. The temperature scalings are on the curve everywhere. Relative noise 3%
// on every concave value, estimated from 4 blocks.
ClaimInputs claims_scaling_inputs(double departure, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double t3 = student_t_975(3);
  ClaimInputs in;
  in.tier = "small";
  in.basis = nullptr;
  in.concave_measure_strain = 10.0;
  in.homogeneous_measure_strain = 10.0;
  in.shear_rate_homogeneous = 0.1;
  for (int k = 0; k <= 5; ++k) {
    const double phi = 0.50 + 0.02 * k;
    const double gdot = 0.1, T = 0.01 * std::exp(-30.0 * (phi - 0.55));
    const double Dyy = 0.003 * std::exp(-25.0 * (phi - 0.55)), Dxx = 1.5 * Dyy;
    ScaledPoint p;
    p.cluster = "hom" + std::to_string(k);
    p.phi = phi;
    p.student_t = t3;
    const auto with_ci = [&](double v) { return ClaimEstimate{v, 0.01 * t3 * v}; };
    p.D_yy = p.D_yy_intercept = with_ci(Dyy);
    p.D_xx = p.D_xx_intercept = with_ci(Dxx);
    p.yy_gdot = with_ci(Dyy / gdot);
    p.xx_gdot = with_ci(Dxx / gdot);
    p.yy_sqrtT = with_ci(Dyy / std::sqrt(T));
    p.xx_sqrtT = with_ci(Dxx / std::sqrt(T));
    in.homogeneous.push_back(p);
  }
  const auto ref = whole_cell_reference(in.homogeneous, "wc10");
  const auto H = [&](double phi, Quantity q) {
    return ref->at_phi(phi, claim_nan, claim_nan, q, FitForm::origin).H;
  };
  const double sd = 0.03;
  const auto noisy_value = [&](double truth) {
    return ClaimEstimate{truth * (1.0 + sd * normal(rng)), t3 * sd * truth};
  };
  for (const double g : {1e-7, 1e-6, 3e-6, 5e-6})
    for (int r = 0; r < 3; ++r)
      for (int l = 0; l < 8; ++l) {
        const bool strong = g >= 3e-6 && l < 4;
        ScaledPoint p;
        p.cluster = fmt::format("g{:g}_r{}", g, r);
        p.g = g;
        p.phi = 0.52 + 0.015 * (l % 4);
        p.student_t = t3;
        p.dgradT_over_T = p.dgradT_over_T_window = strong ? 0.8 : 0.2;
        p.sqrtT_ratio_window = 1.0;
        p.tau_lo = 0.5;
        p.tau_hi = 5.0;
        const double b = strong ? departure : 0.0;
        p.yy_gdot = noisy_value(H(p.phi, Quantity::yy_gdot) * std::exp(b));
        p.xx_gdot = noisy_value(H(p.phi, Quantity::xx_gdot) * std::exp(b));
        p.yy_sqrtT = noisy_value(H(p.phi, Quantity::yy_sqrtT));
        p.xx_sqrtT = noisy_value(H(p.phi, Quantity::xx_sqrtT));
        // Intercept forms equal to the origin fits, with the same relative interval.
        p.D_yy = p.D_yy_intercept = {1.0, t3 * sd};
        p.D_xx = p.D_xx_intercept = {1.0, t3 * sd};
        in.concave.push_back(p);
      }
  return in;
}

}  // namespace

TEST(ScalingClaims, WholeCellReferenceFromTheHomogeneousPoints) {
  const ClaimInputs in = claims_scaling_inputs(0.0, 1);
  const auto ref = whole_cell_reference(in.homogeneous, "wc10");
  ASSERT_TRUE(ref->usable());
  ASSERT_EQ(ref->nodes.size(), 6u);
  // gdot and T recovered from D and the scaled values: the node values are the points' own.
  EXPECT_NEAR(ref->nodes[2].shear_rate, 0.1, 1e-12);
  EXPECT_NEAR(ref->nodes[2].T, 0.01 * std::exp(-30.0 * (0.54 - 0.55)), 1e-12);
  const ReferenceAt at = ref->at_phi(0.53, claim_nan, claim_nan, Quantity::xx_sqrtT, FitForm::origin);
  ASSERT_TRUE(at.ok);
  EXPECT_NEAR(at.H, 0.5 * (in.homogeneous[1].xx_sqrtT.value + in.homogeneous[2].xx_sqrtT.value), 1e-12);
}

TEST(ScalingClaims, ShearScalingFailsWhenTheStrongGradientRunsDepart) {
  const ClaimInputs in = claims_scaling_inputs(0.4, 7);
  const nlohmann::json j = shear_scaling_fails_with_gradient_claim(in);
  ASSERT_EQ(j["id"], "shear_scaling_fails_with_gradient");
  EXPECT_EQ(j["verdict"], "reproduced") << j.dump(2);
  // Half the layers of the strong runs off by 0.4: mean excess 0.4^2 / 2 = 0.08 over the weak runs.
  EXPECT_EQ(j["statistic"]["name"], "excess_strong_minus_weak");
  EXPECT_NEAR(j["statistic"]["value"].get<double>(), 0.08, 0.02);
  const nlohmann::json& details = j["details"];
  EXPECT_EQ(details["headline_choice"]["reference"], "wc10");
  EXPECT_EQ(details["headline_choice"]["cell"], "L10");
  EXPECT_EQ(details["headline_choice"]["grouping"], "run_g");
  EXPECT_EQ(details["points"], 48);
  EXPECT_EQ(details["points_other_group"], 48);
  EXPECT_EQ(details["runs"], 12);

  // Without a basis: the other grouping, the intercept form and the chains as clusters (here the
  // runs: the synthetic runs have no chain); every one departs too. The claim takes no
  // temperature, so it has no window-T alternative.
  ASSERT_TRUE(j["robustness"].is_array());
  ASSERT_EQ(j["robustness"].size(), 3u) << j["robustness"].dump(2);
  std::vector<std::string> dimensions;
  for (const nlohmann::json& v : j["robustness"]) {
    dimensions.push_back(v["dimension"]);
    EXPECT_EQ(v["verdict"], "reproduced") << v.dump(2);
  }
  EXPECT_EQ(dimensions, (std::vector<std::string>{"grouping", "fit", "clusters"}));
  // layer_gradient grouping: the departing layers against all the others, 0.4^2.
  EXPECT_EQ(j["robustness"][0]["choice"]["grouping"], "layer_gradient");
  EXPECT_NEAR(j["robustness"][0]["value"].get<double>(), 0.16, 0.03);
  ASSERT_TRUE(j["robustness_summary"]["summary"].is_string());
  EXPECT_EQ(j["robustness_summary"]["summary"], "holds under every alternative");
  EXPECT_TRUE(j["power"].is_null());
}

// The other side: the nearly homogeneous runs depart and the strong-gradient ones do not.
TEST(ScalingClaims, ShearScalingNotReproducedWhenTheWeakRunsDepartMore) {
  ClaimInputs in = claims_scaling_inputs(0.0, 7);
  for (ScaledPoint& p : in.concave)
    if (p.g <= 1e-6) {
      p.yy_gdot.value *= std::exp(0.4);
      p.yy_gdot.ci95 *= std::exp(0.4);
    }
  const nlohmann::json j = shear_scaling_fails_with_gradient_claim(in);
  EXPECT_EQ(j["verdict"], "not reproduced") << j["statistic"].dump(2);
  EXPECT_LT(j["statistic"]["value"].get<double>(), 0.0);
}

TEST(ScalingClaims, ShearScalingNotReproducedWithoutADeparture) {
  const ClaimInputs in = claims_scaling_inputs(0.0, 7);
  const nlohmann::json j = shear_scaling_fails_with_gradient_claim(in);
  EXPECT_NE(j["verdict"], "reproduced") << j.dump(2);
  const double v = j["statistic"]["value"].get<double>(), ci = j["statistic"]["ci95"].get<double>();
  EXPECT_LE(std::abs(v), ci) << v << " +- " << ci;
  ASSERT_TRUE(j["robustness"].is_array());
  EXPECT_EQ(j["robustness"].size(), 3u);
  ASSERT_TRUE(j["robustness_summary"]["summary"].is_string());
}

TEST(ScalingClaims, TemperatureScalingBetterWhenOnlyTheShearRateScalingDeparts) {
  const ClaimInputs in = claims_scaling_inputs(0.4, 11);
  for (const std::string component : {"yy", "xx"}) {
    const nlohmann::json j = temperature_scaling_better_claim(in, component);
    EXPECT_EQ(j["id"], "temperature_scaling_better_" + component);
    EXPECT_EQ(j["verdict"], "reproduced") << j.dump(2);
    // 24 of the 96 layers off by 0.4 in the shear-rate scaling: 0.16 / 4.
    EXPECT_NEAR(j["statistic"]["value"].get<double>(), 0.04, 0.015) << component;
    EXPECT_EQ(j["details"]["headline_choice"]["grouping"], "all");
    EXPECT_EQ(j["details"]["points"], 96);
    // grouping run_g and layer_gradient, T, fit, and the clusters.
    ASSERT_EQ(j["robustness"].size(), 5u) << j["robustness"].dump(2);
    EXPECT_EQ(j["robustness_summary"]["summary"], "holds under every alternative") << j["robustness"].dump(2);
  }
  const ClaimInputs none = claims_scaling_inputs(0.0, 11);
  EXPECT_NE(temperature_scaling_better_claim(none, "yy")["verdict"], "reproduced");
  EXPECT_NE(temperature_scaling_better_claim(none, "xx")["verdict"], "reproduced");
}

// With a basis, the headline compares like with like: the layer-piece reference of the largest
// cell the basis has, the whole-cell ones become alternatives.
TEST(ScalingClaims, HeadlineTakesTheLikeForLikeReferenceOfTheLargestCell) {
  ClaimInputs in = claims_scaling_inputs(0.4, 7);
  ScalingBasis basis;
  for (const char* id : {"wc10", "wc20", "lfl10"}) basis.references.push_back(whole_cell_reference(in.homogeneous, id));
  in.basis = &basis;
  nlohmann::json j = shear_scaling_fails_with_gradient_claim(in);
  EXPECT_EQ(j["details"]["headline_choice"]["reference"], "lfl10") << j["details"].dump(2);
  std::vector<std::string> alternatives;
  for (const nlohmann::json& v : j["robustness"])
    if (v["dimension"] == "reference") alternatives.push_back(v["choice"]["reference"]);
  EXPECT_EQ(alternatives, (std::vector<std::string>{"wc10", "wc20"}));
  basis.references.push_back(whole_cell_reference(in.homogeneous, "lfl20"));
  j = temperature_scaling_better_claim(in, "xx");
  EXPECT_EQ(j["details"]["headline_choice"]["reference"], "lfl20");
  // The same curve under every name: the verdict holds under every reference.
  EXPECT_EQ(j["verdict"], "reproduced");
}

TEST(ScalingClaims, EvaluateClaimsListsTheScalingClaims) {
  const ClaimInputs in = claims_scaling_inputs(0.4, 7);
  const nlohmann::json list = evaluate_claims(in);
  ASSERT_TRUE(list.is_array());
  std::map<std::string, std::string> verdicts;
  for (const nlohmann::json& c : list) verdicts[c["id"]] = c["verdict"];
  EXPECT_EQ(verdicts["shear_scaling_fails_with_gradient"], "reproduced");
  EXPECT_EQ(verdicts["temperature_scaling_better_yy"], "reproduced");
  EXPECT_EQ(verdicts["temperature_scaling_better_xx"], "reproduced");
}

// ---- beyond the paper: the time-averaged excess from the layer-mean fluctuation ---------------

namespace {

// 12 runs of 8 concave layers with D_xx,i = 1 and a measured excess D_xx,ii - D_xx,i of 0.5 with
// 10% noise per layer; `predicted_fraction` of it predicted (with its own 10% noise).
ClaimInputs excess_inputs(double predicted_fraction, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  ClaimInputs in;
  in.tier = "small";
  in.concave_measure_strain = 10.0;
  for (int r = 0; r < 12; ++r)
    for (int l = 0; l < 8; ++l) {
      ScaledPoint p;
      p.cluster = "run" + std::to_string(r);
      p.D_xx = {1.0, 0.05};
      const double excess = 0.5 * (1.0 + 0.1 * normal(rng));
      p.D_xx_excess_measured = {excess, 0.1};
      p.D_xx_excess_predicted = {predicted_fraction * 0.5 * (1.0 + 0.1 * normal(rng)), 0.1};
      in.concave.push_back(p);
    }
  return in;
}

}  // namespace

TEST(BeyondThePaper, TimeAveragedExcessFromTheLayerMeanFluctuation) {
  using figure_claims::time_averaged_excess_from_layer_mean_fluctuation;
  const nlohmann::json explained = time_averaged_excess_from_layer_mean_fluctuation(excess_inputs(1.0, 3));
  EXPECT_EQ(explained["scope"], "beyond the paper");
  EXPECT_EQ(explained["verdict"], "reproduced");
  EXPECT_NEAR(explained["statistic"]["value"].get<double>(), 0.0, 0.05);
  EXPECT_NEAR(explained["details"]["mean_measured_excess_over_D_xx"]["value"].get<double>(), 0.5, 0.05);
  // A prediction of nothing, or of half the excess, leaves a residual the verdict refuses.
  EXPECT_EQ(time_averaged_excess_from_layer_mean_fluctuation(excess_inputs(0.0, 3))["verdict"], "not reproduced");
  EXPECT_EQ(time_averaged_excess_from_layer_mean_fluctuation(excess_inputs(0.5, 3))["verdict"], "not reproduced");
  // Layers without the measurement (analyses that predate it): no data, unresolved.
  ClaimInputs none = excess_inputs(1.0, 3);
  for (ScaledPoint& p : none.concave) p.D_xx_excess_measured = p.D_xx_excess_predicted = {claim_nan, claim_nan};
  const nlohmann::json unresolved = time_averaged_excess_from_layer_mean_fluctuation(none);
  EXPECT_EQ(unresolved["verdict"], "unresolved");
  EXPECT_TRUE(unresolved["statistic"]["value"].is_null());
}

// ---- beyond the paper: the eddies' length against the temperature gradient ----------------------

namespace {

// 8 runs of 6 concave layers with |d grad T / T| = 0.1 .. 1.1 and xi = 0.4 + slope g + noise
// (0.03 per layer), in cells of half side 5.
ClaimInputs eddy_inputs(double slope, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  ClaimInputs in;
  in.tier = "small";
  in.concave_measure_strain = 10.0;
  for (int r = 0; r < 8; ++r)
    for (int l = 0; l < 6; ++l) {
      ScaledPoint p;
      p.cluster = "run" + std::to_string(r);
      p.phi = 0.55 - 0.01 * l;
      p.inertial_number = 0.01 + 0.02 * l;
      p.dgradT_over_T = (l % 2 == 0 ? 1.0 : -1.0) * (0.1 + 0.2 * l);  // the sign does not count
      p.xi_xx_along_x = {0.4 + slope * std::abs(p.dgradT_over_T) + 0.03 * normal(rng), 0.06};
      p.xi_yy_along_y = {0.3 + 0.03 * normal(rng), 0.06};
      p.half_cell = 5.0;
      in.concave.push_back(p);
    }
  return in;
}

}  // namespace

TEST(BeyondThePaper, EddyLengthAgainstTheTemperatureGradient) {
  using figure_claims::eddy_length_grows_with_gradient;
  const nlohmann::json grows = eddy_length_grows_with_gradient(eddy_inputs(0.2, 5));
  EXPECT_EQ(grows["scope"], "beyond the paper");
  EXPECT_EQ(grows["verdict"], "reproduced");
  EXPECT_NEAR(grows["statistic"]["value"].get<double>(), 0.2, 0.05);
  EXPECT_NEAR(grows["details"]["mean_within_run_slope_of_xi_yy_along_y"]["value"].get<double>(), 0.0, 0.05);
  // Against the local phi and I (each linear in the layer index, like |d grad T / T| = 0.1 + 0.2 l):
  // slopes -0.2 * 0.2 / 0.01 = -4 and 0.2 * 0.2 / 0.02 = 2.
  EXPECT_NEAR(grows["details"]["mean_within_run_slope_of_xi_xx_along_x_against_phi"]["value"].get<double>(), -4.0, 0.5);
  EXPECT_NEAR(grows["details"]["mean_within_run_slope_of_xi_xx_along_x_against_inertial_number"]["value"].get<double>(),
              2.0, 0.25);
  EXPECT_NEAR(grows["details"]["mean_xi_xx_along_x"]["value"].get<double>(), 0.4 + 0.2 * 0.6, 0.02);
  EXPECT_NEAR(grows["details"]["mean_xi_xx_along_x_over_half_cell"]["value"].get<double>(), (0.4 + 0.2 * 0.6) / 5.0,
              0.005);
  // A length that falls with the gradient is refused; one that does not depend on it is undecided.
  EXPECT_EQ(eddy_length_grows_with_gradient(eddy_inputs(-0.2, 5))["verdict"], "not reproduced");
  EXPECT_EQ(eddy_length_grows_with_gradient(eddy_inputs(0.0, 5))["verdict"], "unresolved");
  // Without the measurement: unresolved, no statistic.
  ClaimInputs none = eddy_inputs(0.2, 5);
  for (ScaledPoint& p : none.concave) p.xi_xx_along_x = p.xi_yy_along_y = {claim_nan, claim_nan};
  const nlohmann::json unresolved = eddy_length_grows_with_gradient(none);
  EXPECT_EQ(unresolved["verdict"], "unresolved");
  EXPECT_TRUE(unresolved["statistic"]["value"].is_null());
}
