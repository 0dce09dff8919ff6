// Verdicts of the paper's claims (claims.hpp) on synthetic inputs whose answer is known: a true
// effect, none, and one too noisy to tell; the collapse statistic on synthetic layers where one
// scaling is exact and the other off by a known amount.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "granular_analysis/claims.hpp"
#include "granular_analysis/statistics.hpp"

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

TEST(Verdict, DataNeededScalesWithTheSquareOfTheIntervalOverTheDistance) {
  // 0.05 +- 0.1 against 0: a 4x longer window halves the interval to 0.05, 16x... the value
  // must be 1 interval away: (0.1 / 0.05)^2 = 4.
  EXPECT_DOUBLE_EQ(data_factor_needed({0.05, 0.1}, Threshold::greater_than(0.0)), 4.0);
  // Inside a range: the nearer edge.
  EXPECT_NEAR(data_factor_needed({1.08, 0.05}, Threshold::between(0.9, 1.1)), 6.25, 1e-12);
  // Outside: the edge to be shown beyond.
  EXPECT_NEAR(data_factor_needed({1.15, 0.1}, Threshold::between(0.9, 1.1)), 4.0, 1e-12);
  EXPECT_TRUE(std::isnan(data_factor_needed({0.0, 0.1}, Threshold::greater_than(0.0))));
  EXPECT_LT(data_factor_needed({0.3, 0.1}, Threshold::greater_than(0.0)), 1.0);
}

TEST(ClusterMean, IntervalFromTheClustersNotThePoints) {
  // Two clusters of identical points: the interval reflects two independent values, not eight.
  const std::vector<double> v{1, 1, 1, 1, 3, 3, 3, 3};
  const std::vector<std::string> c{"a", "a", "a", "a", "b", "b", "b", "b"};
  const ClaimEstimate m = cluster_mean(v, c);
  EXPECT_DOUBLE_EQ(m.value, 2.0);
  // sum_c (sum (x - 2))^2 = 16 + 16; * G/(G-1) = 2 -> 64; / n^2 = 1; t_1 = 12.7062.
  EXPECT_NEAR(m.ci95, 12.7062 * 1.0, 1e-9);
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
