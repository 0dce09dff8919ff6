// The power rule (claims/power.hpp) against simulated decisions: clustered data with a known
// scatter between flows and noise within them, decided by the claims' own interval (CR2 with
// Bell-McCaffrey degrees of freedom); the predicted probability of a decided interval must match
// the simulated rate within 10 points, and "more strain cannot decide it" must hold when the
// scatter alone leaves the interval across the threshold.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "granular_analysis/claims/claims.hpp"
#include "granular_analysis/claims/power.hpp"
#include "granular_analysis/core/cluster_robust.hpp"

using namespace granular_analysis;

namespace {

// G flows of n layers: y = mu + u_flow + e, u ~ N(0, tau^2), e ~ N(0, sigma^2 / f) (f: strain
// factor); the fraction of replicates whose 95% interval excludes 0.
double simulated_decision_rate(double mu, double tau, double sigma, int n, int G, double f, int reps,
                               std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  int decided = 0;
  for (int rep = 0; rep < reps; ++rep) {
    std::vector<double> v;
    std::vector<std::string> c;
    for (int g = 0; g < G; ++g) {
      const double u = tau * normal(rng);
      for (int i = 0; i < n; ++i) {
        v.push_back(mu + u + sigma / std::sqrt(f) * normal(rng));
        c.push_back(fmt::format("f{}", g));
      }
    }
    const RobustEstimate r = cr2_mean(v, c);
    if (std::abs(r.value) > r.ci95) ++decided;
  }
  return static_cast<double>(decided) / reps;
}

// The part of a claim whose present estimate is exactly what the model expects of G flows.
ClaimPart present_part(double mu, double tau, double sigma, int n, int G) {
  const double cluster_var = tau * tau + sigma * sigma / n;
  const double se = std::sqrt(cluster_var / G);
  ClaimPart p{"mean", {mu, student_t_975_real(G - 1.0) * se, G - 1.0}, Threshold::greater_than(0.0), "test"};
  p.variance = {sigma * sigma / n / cluster_var, static_cast<double>(G)};
  return p;
}

}  // namespace

TEST(PowerRule, PredictedDecisionRateMatchesSimulation) {
  const double tau = 0.05, sigma = 0.1, mu = 0.04;
  const int n = 10, G = 6;
  const PowerStatement s = power_of(present_part(mu, tau, sigma, n, G));
  ASSERT_TRUE(s.available);
  EXPECT_EQ(s.direction, "reproduced");
  ASSERT_TRUE(std::isfinite(s.flows_needed));
  EXPECT_GT(s.flows_needed, G);
  const double se = std::sqrt((tau * tau + sigma * sigma / n) / G);
  for (const double flows : {s.flows_needed, 2.0 * G, 3.0 * G}) {
    const double predicted = decision_probability(mu, se, G - 1.0, G, s.noise_share, flows, 1.0);
    const double simulated =
        simulated_decision_rate(mu, tau, sigma, n, static_cast<int>(flows), 1.0, 2000, 17 + static_cast<int>(flows));
    std::cout << flows << " flows: predicted " << predicted << ", simulated " << simulated << '\n';
    EXPECT_NEAR(predicted, simulated, 0.10) << flows;
  }
  // At the flows it names, the decision rate is the target.
  const double at_needed = simulated_decision_rate(mu, tau, sigma, n, static_cast<int>(s.flows_needed), 1.0, 2000, 99);
  EXPECT_NEAR(at_needed, power_target, 0.10);
}

TEST(PowerRule, MoreStrainCannotDecideWhatTheScatterHides) {
  // Scatter between flows dominates: with 6 flows no strain decides an effect of 0.02.
  const double tau = 0.05, sigma = 0.1, mu = 0.02;
  const int n = 10, G = 6;
  const PowerStatement s = power_of(present_part(mu, tau, sigma, n, G));
  EXPECT_FALSE(s.strain_can_decide);
  EXPECT_LT(simulated_decision_rate(mu, tau, sigma, n, G, 1e4, 2000, 5), power_target - 0.2);
  // Noise dominates: more strain does decide it, and the factor it names reaches the target.
  const double tau2 = 0.005, sigma2 = 0.2, mu2 = 0.03;
  const PowerStatement s2 = power_of(present_part(mu2, tau2, sigma2, n, G));
  ASSERT_TRUE(s2.strain_can_decide);
  const double at_factor = simulated_decision_rate(mu2, tau2, sigma2, n, G, s2.strain_factor_needed, 2000, 6);
  std::cout << "strain factor " << s2.strain_factor_needed << ": simulated " << at_factor << '\n';
  EXPECT_NEAR(at_factor, power_target, 0.10);
}

TEST(PowerRule, DirectionFollowsTheEstimate) {
  ClaimPart p = present_part(-0.04, 0.05, 0.1, 10, 6);
  EXPECT_EQ(power_of(p).direction, "not reproduced");
  p.threshold = Threshold::between(-0.1, 0.1);
  EXPECT_EQ(power_of(p).direction, "reproduced");
  p.statistic.value = 0.0;
  p.threshold = Threshold::greater_than(0.0);
  EXPECT_FALSE(power_of(p).available);
}
