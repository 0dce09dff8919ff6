// The claims of Fig. 4 and of the layer MSDs it rests on: kinetic theory against the
// homogeneous D_yy, alpha_yy close to 1, D_xy close to 0 (the temperature-collapse claims with
// their alternatives are in scaling_claims.cpp).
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

std::vector<ClaimPart> kinetic_theory_parts(const ClaimInputs& in, ContactRdf rdf) {
  std::vector<double> x, y, se;
  for (const ScaledPoint& p : in.homogeneous) {
    const double kt = kinetic_theory_D_over_d_sqrtT(rdf, p.phi, in.kinetic_theory);
    if (!(kt > 0.0) || !usable(p.yy_sqrtT)) continue;
    x.push_back(p.phi);
    y.push_back(p.yy_sqrtT.value / kt);
    se.push_back(standard_error(p.yy_sqrtT, p.student_t) / kt);
  }
  std::vector<ClaimPart> parts;
  const std::string name(rdf_name(rdf));
  if (x.size() >= 3)
    parts.push_back({"slope_ratio_vs_phi_" + name, weighted_slope(x, y, se), Threshold::greater_than(0.0),
                     fmt::format("weighted least-squares slope against phi of D_yy/(d sqrt T) measured "
                                 "over kinetic theory with {} ({} homogeneous runs)",
                                 rdf_formula(rdf), x.size())});
  // The densest run where this g0 is finite (the form diverging at phi_c has no value there).
  const ScaledPoint* dense = nullptr;
  for (const ScaledPoint& p : in.homogeneous)
    if (kinetic_theory_D_over_d_sqrtT(rdf, p.phi, in.kinetic_theory) > 0.0 && usable(p.yy_sqrtT) &&
        (!dense || p.phi > dense->phi))
      dense = &p;
  if (dense) {
    const double kt = kinetic_theory_D_over_d_sqrtT(rdf, dense->phi, in.kinetic_theory);
    parts.push_back({"ratio_at_densest_" + name, {dense->yy_sqrtT.value / kt, dense->yy_sqrtT.ci95 / kt},
                     Threshold::between(2.0, 4.5),
                     fmt::format("measured over kinetic theory at the densest homogeneous run where "
                                 "the theory is finite, phi = {:.3f} ('about 3' taken as 2 to 4.5)",
                                 dense->phi)});
  }
  return parts;
}

json kinetic_theory_ratio(const ClaimInputs& in) {
  const ClaimText text{
      "kinetic_theory_ratio",
      "Kinetic theory, D = d sqrt(pi T) / (8 (1 + e) phi g0(phi)), under-predicts the homogeneous "
      "D_yy by a factor that grows with phi to about 3 in the densest states (verdict with "
      "Torquato's g0, the form made for the dense branch above freezing, phi > 0.49, where every "
      "measured state lies; Carnahan-Starling and the form diverging at phi_c = 0.587 under "
      "alternatives)",
      "Fig. 4 discussion: kinetic theory underestimates D_yy by a factor increasing with phi and "
      "reaching about 3 for denser systems"};
  json j = claim_json(text, kinetic_theory_parts(in, ContactRdf::torquato), in.tier,
                      in.homogeneous_measure_strain);
  j["g0"] = std::string(rdf_formula(ContactRdf::torquato));
  j["alternatives"] = json::array();
  for (const ContactRdf rdf : {ContactRdf::carnahan_starling, ContactRdf::diverging}) {
    const ClaimText alt{fmt::format("kinetic_theory_ratio_{}", rdf_name(rdf)), text.claim, text.paper};
    json a = claim_json(alt, kinetic_theory_parts(in, rdf), in.tier, in.homogeneous_measure_strain);
    a["g0"] = rdf == ContactRdf::carnahan_starling
                  ? std::string(rdf_formula(rdf))
                  : fmt::format("{}, phi_f = {}, phi_c = {} (Torquato's form diverging at the "
                                "paper's phi_c instead of random close packing)",
                                rdf_formula(rdf), in.kinetic_theory.phi_f, in.kinetic_theory.phi_c);
    a["variant"] = rdf == ContactRdf::carnahan_starling ? "Carnahan-Starling's g0"
                                                         : fmt::format("the g0 diverging at phi_c = {}", in.kinetic_theory.phi_c);
    j["alternatives"].push_back(a);
  }
  return j;
}

json alpha_yy_diffusive(const ClaimInputs& in) {
  const ClaimText text{"alpha_yy_diffusive",
                       "The transverse layer MSD is diffusive: alpha_yy close to 1 (taken as 0.9 to 1.1)",
                       "Self-diffusivity computation: the (yy) component is clearly diffusive, alpha ~ 1"};
  const auto alpha = [](const ScaledPoint& p) { return p.alpha_yy.value; };
  std::vector<ClaimPart> parts;
  parts.push_back(concave_mean_part(in, "mean_alpha_yy", alpha, {}, Threshold::between(0.9, 1.1),
                                    "the log-log slope of the yy MSD over the fitted lags"));
  return claim_json(text, parts, in.tier, in.concave_measure_strain,
                    {{"homogeneous_mean_alpha_yy", homogeneous_mean(in.homogeneous, alpha)}});
}

json Dxy_zero(const ClaimInputs& in) {
  const ClaimText text{"Dxy_zero",
                       "The mixed layer diffusivity vanishes: D_xy within a tenth of D_yy either side of 0",
                       "Self-diffusivity computation: the mixed (xy) component is close to zero"};
  const auto r = [](const ScaledPoint& p) {
    return p.D_yy.value > 0.0 ? p.D_xy.value / p.D_yy.value : nan;
  };
  std::vector<ClaimPart> parts;
  parts.push_back(concave_mean_part(in, "mean_Dxy_over_Dyy", r, {}, Threshold::between(-0.1, 0.1),
                                    "D_xy/D_yy (xy from the instantaneous-corrected x displacement)"));
  return claim_json(text, parts, in.tier, in.concave_measure_strain);
}

}  // namespace granular_analysis::figure_claims
