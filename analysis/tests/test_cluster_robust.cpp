// The one interval of the clustered statistics (core/cluster_robust.hpp): CR2 against its closed
// forms, and its coverage by simulation on synthetic clustered data with the archive's cluster
// structure (few, unequal clusters; a 4 + 2 split of runs between two groups; scatter between
// clusters beside the noise of each point), where the former rule (CR1 with t_{G-1}) is shown
// to undercover.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "granular_analysis/core/cluster_robust.hpp"

using namespace granular_analysis;

TEST(ClusterRobust, StudentQuantileForRealDegreesOfFreedom) {
  EXPECT_NEAR(student_t_975_real(1.0), 12.7062, 1e-4);
  EXPECT_NEAR(student_t_975_real(5.0), 2.5706, 1e-4);
  EXPECT_NEAR(student_t_975_real(2.2), 4.0, 0.2);
  EXPECT_GT(student_t_975_real(2.0), student_t_975_real(2.2));
  EXPECT_NEAR(student_t_975_real(std::numeric_limits<double>::infinity()), 1.95996, 1e-5);
}

TEST(ClusterRobust, MeanMatchesItsClosedForm) {
  // For a mean, CR2 scales each cluster's residual sum by (1 - n_c/n)^{-1/2}:
  // V = sum_c (sum_i e_i)^2 / (1 - n_c/n) / n^2.
  const std::vector<double> v = {1.0, 2.0, 4.0, 3.0, 7.0, 5.0, 6.0, 2.5, 0.5};
  const std::vector<std::string> c = {"a", "a", "b", "b", "b", "c", "d", "d", "d"};
  const RobustEstimate r = cr2_mean(v, c);
  double m = 0.0;
  for (const double x : v) m += x / 9.0;
  std::map<std::string, std::pair<double, double>> sums;
  for (std::size_t i = 0; i < v.size(); ++i) {
    sums[c[i]].first += v[i] - m;
    sums[c[i]].second += 1.0;
  }
  double V = 0.0;
  for (const auto& [k, s] : sums) V += s.first * s.first / (1.0 - s.second / 9.0);
  EXPECT_NEAR(r.value, m, 1e-12);
  EXPECT_NEAR(r.se, std::sqrt(V) / 9.0, 1e-12);
  EXPECT_EQ(r.clusters, 4u);
  EXPECT_NEAR(r.ci95, student_t_975_real(r.dof) * r.se, 1e-12);
}

TEST(ClusterRobust, BalancedMeanHasGMinusOneDegreesOfFreedom) {
  std::vector<double> v;
  std::vector<std::string> c;
  for (int g = 0; g < 6; ++g)
    for (int i = 0; i < 5; ++i) {
      v.push_back(std::sin(1.3 * g + 0.7 * i));
      c.push_back(fmt::format("r{}", g));
    }
  EXPECT_NEAR(cr2_mean(v, c).dof, 5.0, 1e-9);
}

TEST(ClusterRobust, WithinSlopeIgnoresEachGroupsLevel) {
  // y = 2 x + a level per run: the within slope is 2 whatever the levels; the pooled slope is not.
  std::vector<double> x, y;
  std::vector<std::string> c;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int r = 0; r < 5; ++r)
    for (int i = 0; i < 6; ++i) {
      const double xi = 0.3 * r + 0.1 * i;
      x.push_back(xi);
      y.push_back(2.0 * xi - 5.0 * r + 0.01 * normal(rng));
      c.push_back(fmt::format("run{}", r));
    }
  const RobustEstimate w = cr2_slope(x, y, c, c, true);
  EXPECT_NEAR(w.value, 2.0, 0.05);
  EXPECT_LT(std::abs(w.value - 2.0), w.ci95 + 1e-12);
  EXPECT_LT(cr2_slope(x, y, c, c, false).value, 0.0);
}

TEST(ClusterRobust, SharedNoiseAddsInQuadrature) {
  RobustEstimate e;
  e.value = 1.0;
  e.se = 0.3;
  e.dof = 4.0;
  const RobustEstimate r = with_shared_noise(e, 0.4);
  EXPECT_NEAR(r.se, 0.5, 1e-12);
  EXPECT_NEAR(r.dof, std::pow(0.25, 2) / (std::pow(0.09, 2) / 4.0), 1e-9);
}

namespace {

// Synthetic clustered data: cluster c has n_c points, y = mu + u_c + e, u_c ~ N(0, tau_c^2),
// e ~ N(0, sigma^2). Returns the coverage of the true value by the 95% interval of a rule over
// `reps` replicates.
struct Structure {
  std::vector<int> sizes;     // points per cluster
  std::vector<double> tau;    // between-cluster sd per cluster
  std::vector<int> group;     // 0 / 1 per cluster (difference), all 0 for a mean or slope
  double sigma = 0.0;         // per-point noise
};

enum class Statistic { mean, difference, within_slope };

double coverage(const Structure& s, Statistic stat, bool former_rule, int reps, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  int covered = 0;
  const double truth = 0.3;
  for (int rep = 0; rep < reps; ++rep) {
    std::vector<double> y, x;
    std::vector<std::string> labels;
    std::vector<int> grp;
    for (std::size_t c = 0; c < s.sizes.size(); ++c) {
      const double u = s.tau[c] * normal(rng);
      // A slope that varies between clusters (its own scatter) plus a level per cluster.
      const double slope_c = truth + u;
      const double level = 3.0 * normal(rng);
      for (int i = 0; i < s.sizes[c]; ++i) {
        const double xi = static_cast<double>(i) / s.sizes[c] - 0.5 + 0.2 * normal(rng);
        x.push_back(xi);
        if (stat == Statistic::within_slope)
          y.push_back(level + slope_c * xi + s.sigma * normal(rng));
        else
          y.push_back((s.group[c] == 1 ? truth : 0.0) + (stat == Statistic::mean ? truth : 0.0) + u +
                      s.sigma * normal(rng));
        labels.push_back(fmt::format("c{}", c));
        grp.push_back(s.group[c]);
      }
    }
    const auto n = static_cast<Eigen::Index>(y.size());
    Eigen::MatrixXd X;
    Eigen::VectorXd contrast;
    if (stat == Statistic::mean) {
      X = Eigen::MatrixXd::Ones(n, 1);
      contrast = Eigen::VectorXd::Ones(1);
    } else if (stat == Statistic::difference) {
      X = Eigen::MatrixXd::Ones(n, 2);
      for (Eigen::Index i = 0; i < n; ++i) X(i, 1) = grp[static_cast<std::size_t>(i)];
      contrast = Eigen::VectorXd::Zero(2);
      contrast[1] = 1.0;
    } else {
      X = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(s.sizes.size()) + 1);
      Eigen::Index i = 0;
      for (std::size_t c = 0; c < s.sizes.size(); ++c)
        for (int k = 0; k < s.sizes[c]; ++k, ++i) {
          X(i, 0) = x[static_cast<std::size_t>(i)];
          X(i, static_cast<Eigen::Index>(c) + 1) = 1.0;
        }
      contrast = Eigen::VectorXd::Zero(X.cols());
      contrast[0] = 1.0;
    }
    const Eigen::VectorXd yv = Eigen::Map<const Eigen::VectorXd>(y.data(), n);
    const std::vector<std::size_t> cl = cluster_indices(labels);
    RobustEstimate r;
    if (former_rule)
      r = cr1_contrast(X, yv, cl, contrast);
    else if (stat == Statistic::difference) {
      std::vector<double> a, b;
      std::vector<std::string> ca, cb;
      for (std::size_t k = 0; k < y.size(); ++k) (grp[k] == 1 ? a : b).push_back(y[k]);
      for (std::size_t k = 0; k < y.size(); ++k) (grp[k] == 1 ? ca : cb).push_back(labels[k]);
      r = cr2_difference(a, ca, b, cb);
    } else
      r = cr2_contrast(X, yv, cl, contrast);
    if (std::abs(r.value - truth) <= r.ci95) ++covered;
  }
  return static_cast<double>(covered) / reps;
}

// The archive's structures: 7 runs of 8 to 16 scaling layers (the 20 d cells), 12 and 21 runs
// (the 10 d cells); the shear-rate claim's 2 strong-gradient runs against 4 weak ones. Scatter
// between runs of the size of the noise of one layer, as the archive's statistics show
// (paper/methods.md, section 9).
Structure seven_runs() { return {{8, 16, 12, 14, 9, 11, 15}, std::vector<double>(7, 0.05), std::vector<int>(7, 0), 0.05}; }
Structure twelve_runs() {
  return {{6, 12, 9, 14, 8, 10, 13, 7, 11, 12, 9, 10}, std::vector<double>(12, 0.05), std::vector<int>(12, 0), 0.05};
}
Structure four_plus_two() {
  // The 2-run group carries about 65% of the variance of the difference.
  return {{12, 14, 10, 13, 11, 15}, {0.04, 0.04, 0.04, 0.04, 0.05, 0.05}, {0, 0, 0, 0, 1, 1}, 0.05};
}

constexpr int replicates = 4000;

}  // namespace

TEST(ClusterRobustCoverage, MeanOverSevenAndTwelveUnequalRuns) {
  for (const auto& [name, s] : {std::pair{"7 runs", seven_runs()}, std::pair{"12 runs", twelve_runs()}}) {
    const double cr2 = coverage(s, Statistic::mean, false, replicates, 11);
    std::cout << "mean, " << name << ": CR2 coverage " << cr2 << '\n';
    EXPECT_GE(cr2, 0.93) << name;
    EXPECT_LE(cr2, 0.97) << name;
  }
}

TEST(ClusterRobustCoverage, DifferenceOfFourAndTwoRunsAndTheFormerRuleUndercovers) {
  // The archive's noise shares run from about 10% to 60% of a statistic's variance (claims.json,
  // power.noise_share): a layer noise of 0.05 (about 10%) and of 0.2 (about 60%).
  for (const double sigma : {0.05, 0.2}) {
    Structure s = four_plus_two();
    s.sigma = sigma;
    const double cr2 = coverage(s, Statistic::difference, false, replicates, 12);
    const double former = coverage(s, Statistic::difference, true, replicates, 12);
    std::cout << "difference 4 + 2 runs, layer noise " << sigma << ": CR2 coverage " << cr2
              << ", former rule (CR1, t_{G-1}) " << former << '\n';
    EXPECT_GE(cr2, 0.93) << sigma;
    EXPECT_LE(cr2, 0.97) << sigma;
    EXPECT_LT(former, 0.92) << sigma;
  }
}

TEST(ClusterRobustCoverage, WithinRunSlopeOverSevenAndTwelveRuns) {
  for (const auto& [name, s] : {std::pair{"7 runs", seven_runs()}, std::pair{"12 runs", twelve_runs()}}) {
    const double cr2 = coverage(s, Statistic::within_slope, false, replicates, 13);
    const double former = coverage(s, Statistic::within_slope, true, replicates, 13);
    std::cout << "within-run slope, " << name << ": CR2 coverage " << cr2 << ", former rule " << former << '\n';
    EXPECT_GE(cr2, 0.93) << name;
    EXPECT_LE(cr2, 0.97) << name;
  }
}
