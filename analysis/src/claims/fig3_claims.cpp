// The claims of Fig. 3 drawn from homogeneous shear and the layers directly: k of order 0.05,
// D_xx > D_yy, the growth of D as phi falls (the collapse claim with its alternatives is in
// scaling_claims.cpp).
#include "granular_analysis/claims/figure_claims.hpp"
#include "granular_analysis/core/common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "granular_analysis/claims/estimators.hpp"
#include "granular_analysis/core/statistics.hpp"

namespace granular_analysis::figure_claims {

using nlohmann::json;
using namespace estimators;

json k_homogeneous(const ClaimInputs& in) {
  const ClaimText text{"k_homogeneous",
                       "In dense homogeneous shear D_yy = k d^2 gdot with k of order 0.05 (taken as "
                       "within a factor 2: 0.025 to 0.1), here at phi = 0.55",
                       "Introduction and Fig. 3: D ~ k d^2 gdot, k ~ 0.05 (the paper's references)"};
  std::vector<ClaimPart> parts;
  if (const ScaledPoint* p = homogeneous_at(in.homogeneous, 0.55))
    parts.push_back({"D_yy_over_gdot_d2", p->yy_gdot, Threshold::between(0.025, 0.1),
                     fmt::format("whole-cell D_yy/(gdot d^2) of the homogeneous run at phi = {:.3f}",
                                 p->phi)});
  return claim_json(text, parts, in.tier, in.homogeneous_measure_strain);
}

json anisotropy_xx_gt_yy(const ClaimInputs& in) {
  const ClaimText text{"anisotropy_xx_gt_yy",
                       "The streamwise diffusivity exceeds the transverse one, D_xx > D_yy, in "
                       "homogeneous shear and in the concave layers",
                       "Fig. 3 discussion: the hierarchy D_xx > D_yy holds in both flows"};
  const auto log_ratio = [](const ScaledPoint& p) {
    return p.D_xx.value > 0.0 && p.D_yy.value > 0.0 ? std::log(p.D_xx.value / p.D_yy.value) : nan;
  };
  std::vector<ClaimPart> parts;
  for (const auto& [name, points] : {std::pair{"homogeneous", &in.homogeneous},
                                     std::pair{"concave", &in.concave}}) {
    std::vector<double> v;
    std::vector<std::string> c;
    for (const ScaledPoint& p : *points)
      if (std::isfinite(log_ratio(p))) {
        v.push_back(log_ratio(p));
        c.push_back(p.cluster);
      }
    if (v.empty()) continue;
    parts.push_back({fmt::format("mean_ln_Dxx_over_Dyy_{}", name), cluster_mean(v, c),
                     Threshold::greater_than(0.0),
                     fmt::format("mean over the {} points of ln(D_xx/D_yy) (concave: "
                                 "instantaneous correction), interval with runs as clusters ({} "
                                 "points)",
                                 name, v.size())});
  }
  return claim_json(text, parts, in.tier, in.concave_measure_strain);
}

json dilute_growth(const ClaimInputs& in) {
  const ClaimText text{
      "dilute_growth",
      "In homogeneous shear D_yy/(gdot d^2) and the gap (D_xx - D_yy)/(gdot d^2) grow as phi "
      "falls towards and below 0.5 (slopes against phi over the runs with phi < 0.54 negative)",
      "Fig. 3 discussion: the diffusivities and the difference between D_xx and D_yy increase "
      "when phi decreases below 0.5"};
  std::vector<double> x, ly, ly_se, gap, gap_se;
  for (const ScaledPoint& p : in.homogeneous) {
    if (!(p.phi < 0.54) || !(p.yy_gdot.value > 0.0) || !usable(p.xx_gdot)) continue;
    x.push_back(p.phi);
    ly.push_back(std::log(p.yy_gdot.value));
    ly_se.push_back(standard_error(p.yy_gdot, p.student_t) / p.yy_gdot.value);
    gap.push_back(p.xx_gdot.value - p.yy_gdot.value);
    gap_se.push_back(std::hypot(standard_error(p.xx_gdot, p.student_t),
                                standard_error(p.yy_gdot, p.student_t)));
  }
  std::vector<ClaimPart> parts;
  const std::string method = fmt::format(
      "weighted least-squares slope against phi over the {} homogeneous runs with phi < 0.54 "
      "(weights 1/se^2 of each run; interval 1.96 standard errors of the slope)",
      x.size());
  if (x.size() >= 3) {
    parts.push_back({"slope_ln_Dyy_over_gdot_d2", weighted_slope(x, ly, ly_se),
                     Threshold::less_than(0.0), method});
    parts.push_back({"slope_gap_over_gdot_d2", weighted_slope(x, gap, gap_se),
                     Threshold::less_than(0.0), method});
  }
  json details = {{"runs_below_0_54", x.size()}};
  if (x.size() < 3)
    details["note"] = "three or more homogeneous runs with phi < 0.54 are needed (phi 0.49, 0.51, 0.53)";
  return claim_json(text, parts, in.tier, in.homogeneous_measure_strain, details);
}

}  // namespace granular_analysis::figure_claims
