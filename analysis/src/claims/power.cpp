#include "granular_analysis/claims/power.hpp"

#include <boost/math/distributions/non_central_t.hpp>
#include <boost/math/distributions/normal.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "granular_analysis/core/cluster_robust.hpp"
#include "granular_analysis/core/common.hpp"

namespace granular_analysis {

namespace {

// The signed distance of the estimate from the threshold edge it has to clear, positive on the
// paper's side.
double signed_distance(double value, const Threshold& t) {
  switch (t.kind) {
    case Threshold::Kind::above: return value - t.value;
    case Threshold::Kind::below: return t.value - value;
    case Threshold::Kind::inside:
      if (value > t.lo && value < t.hi) return std::min(value - t.lo, t.hi - value);
      return -std::min(std::abs(value - t.lo), std::abs(value - t.hi));
  }
  return nan;
}

double new_dof(double dof, double flows, double flows_new) {
  if (!std::isfinite(dof)) return std::numeric_limits<double>::infinity();
  if (!(flows > 1.0)) return dof;
  return std::max(1.0, dof * (flows_new - 1.0) / (flows - 1.0));
}

}  // namespace

double decision_probability(double distance, double se, double dof, double flows, double noise_share,
                            double flows_new, double strain_factor) {
  const double eta = std::isfinite(noise_share) ? std::clamp(noise_share, 0.0, 1.0) : 1.0;
  const double G = std::isfinite(flows) ? flows : 1.0;
  const double Gn = std::isfinite(flows) ? flows_new : 1.0;
  const double share = std::isfinite(strain_factor) ? (1.0 - eta) + eta / strain_factor : 1.0 - eta;
  const double se_new = se * std::sqrt(G / Gn * share);
  if (!(se_new > 0.0)) return 1.0;
  const double lambda = std::abs(distance) / se_new;
  const double nu = new_dof(dof, G, Gn);
  const double t = student_t_975_real(nu);
  if (!std::isfinite(nu) || nu > 1e4) {
    const boost::math::normal_distribution<double> z;
    return boost::math::cdf(boost::math::complement(z, t - lambda)) + boost::math::cdf(z, -t - lambda);
  }
  const boost::math::non_central_t_distribution<double> T(nu, lambda);
  return boost::math::cdf(boost::math::complement(T, t)) + boost::math::cdf(T, -t);
}

PowerStatement power_of(const ClaimPart& part) {
  PowerStatement p;
  const ClaimEstimate& s = part.statistic;
  if (!std::isfinite(s.value) || !(s.ci95 > 0.0)) return p;
  const double delta = signed_distance(s.value, part.threshold);
  if (!std::isfinite(delta) || delta == 0.0) return p;
  p.available = true;
  p.direction = delta > 0.0 ? "reproduced" : "not reproduced";
  p.distance = std::abs(delta);
  p.noise_share = part.variance.noise_share;
  p.flows = part.variance.flows;
  const double se = s.ci95 / student_t_975_real(std::isfinite(s.dof) ? s.dof : std::numeric_limits<double>::infinity());
  const auto P = [&](double flows_new, double f) {
    return decision_probability(p.distance, se, s.dof, p.flows, p.noise_share, flows_new, f);
  };
  p.probability_now = P(p.flows, 1.0);
  if (std::isfinite(p.flows)) {
    double hi = p.flows;
    while (hi < 1e5 && P(hi, 1.0) < power_target) hi *= 2.0;
    if (P(hi, 1.0) >= power_target) {
      double lo = std::max(1.0, hi / 2.0);
      while (hi - lo > 0.5) {
        const double mid = std::floor((lo + hi) / 2.0);
        (P(mid, 1.0) >= power_target ? hi : lo) = mid;
        if (mid == lo || mid == hi) break;
      }
      p.flows_needed = std::ceil(hi);
    }
  }
  // With today's flows: the limit of infinite strain leaves the scatter between flows.
  const double eta = std::isfinite(p.noise_share) ? p.noise_share : 1.0;
  p.strain_can_decide = eta > 0.0 && P(p.flows, std::numeric_limits<double>::infinity()) >= power_target;
  if (p.strain_can_decide) {
    double lo = 1.0, hi = 2.0;
    while (hi < 1e9 && P(p.flows, hi) < power_target) hi *= 2.0;
    for (int k = 0; k < 60; ++k) {
      const double mid = std::sqrt(lo * hi);
      (P(p.flows, mid) >= power_target ? hi : lo) = mid;
    }
    p.strain_factor_needed = hi;
  }
  if (!std::isfinite(p.noise_share))
    p.note = "the interval comes from the measurement noise of single runs (block intervals): all of it "
             "shrinks with strain";
  else
    p.note = fmt::format("{:.0f}% of the variance is measurement noise (shrinks with strain), {:.0f}% "
                         "scatter between the {:.0f} flows (only more flows reduce it)",
                         100.0 * p.noise_share, 100.0 * (1.0 - p.noise_share), p.flows);
  return p;
}

nlohmann::json power_json(const PowerStatement& p, double measure_strain) {
  if (!p.available)
    return {{"available", false},
            {"basis", "the estimate is not finite or sits on the threshold: no power can be computed"}};
  return {{"available", true},
          {"direction", p.direction},
          {"distance_to_threshold", p.distance},
          {"noise_share", finite_or_null(p.noise_share)},
          {"flows", finite_or_null(p.flows)},
          {"probability_now", p.probability_now},
          {"flows_needed", finite_or_null(p.flows_needed)},
          {"strain_can_decide", p.strain_can_decide},
          {"strain_factor_needed", finite_or_null(p.strain_factor_needed)},
          {"measure_strain_needed",
           finite_or_null(p.strain_can_decide ? measure_strain * p.strain_factor_needed : nan)},
          {"current_measure_strain", finite_or_null(measure_strain)},
          {"target", power_target},
          {"note", p.note},
          {"basis",
           "if the true value were the present estimate: the flows (at today's strain each) or the strain "
           "(with today's flows) that put the 95% interval on one side of the threshold with 80% "
           "probability (non-central t; paper/methods.md section 9, 'Power')"}};
}

}  // namespace granular_analysis
