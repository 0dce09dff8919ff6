#pragma once
// The power rule of an unresolved claim (paper/methods.md, section 9, "Power"): what it would take
// to decide it, with 80% probability, if the true value were the present estimate.
//
// A statistic's variance splits into the measurement noise of each flow (it shrinks as 1/strain
// of the measuring window) and the scatter between flows (it does not: only more flows reduce
// it). With G flows now, standard error se, a noise share eta and Bell-McCaffrey degrees of
// freedom nu, G' flows of f times the strain give
//   se'^2 = se^2 (G / G') (1 - eta + eta / f),   nu' = nu (G' - 1) / (G - 1),
// and the probability that the 95% interval then lies on one side of the threshold is that of a
// non-central t: P = P(|T| > t_{nu', 0.975}), T ~ t(nu', delta / se'), delta the distance of the
// estimate from the threshold edge it must clear. The rule reports the flows that reach P = 0.8
// at today's strain, whether any strain reaches it with today's flows (only if the scatter alone
// leaves P >= 0.8), the strain factor that does, and the direction the estimate points.
// analysis/tests/test_power.cpp checks the rule against simulated decisions.
#include <nlohmann/json.hpp>

#include <limits>

#include "granular_analysis/claims/claims.hpp"

namespace granular_analysis {

inline constexpr double power_target = 0.8;

// The probability of a decided interval with G' flows of f times today's strain (see above).
double decision_probability(double distance, double se, double dof, double flows, double noise_share,
                            double flows_new, double strain_factor);

struct PowerStatement {
  bool available = false;
  std::string direction;  // "reproduced" or "not reproduced": the verdict the estimate points to
  double distance = std::numeric_limits<double>::quiet_NaN();  // |estimate - threshold edge|
  double noise_share = std::numeric_limits<double>::quiet_NaN();
  double flows = std::numeric_limits<double>::quiet_NaN();
  double probability_now = std::numeric_limits<double>::quiet_NaN();  // a replication of today's size
  double flows_needed = std::numeric_limits<double>::quiet_NaN();     // at today's strain per flow
  bool strain_can_decide = false;                                     // with today's flows
  double strain_factor_needed = std::numeric_limits<double>::quiet_NaN();
  std::string note;
};

// The statement for one part (its statistic, threshold and variance split).
PowerStatement power_of(const ClaimPart& part);
nlohmann::json power_json(const PowerStatement& p, double measure_strain);

}  // namespace granular_analysis
