// The claims of the paper's numerical methods: the ranges of the global and local inertial
// numbers and the separation of the time scales.
#include "granular_analysis/claims/figure_claims.hpp"
#include "granular_analysis/core/common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "granular_analysis/claims/estimators.hpp"
#include "granular_analysis/core/statistics.hpp"

namespace granular_analysis::figure_claims {

using nlohmann::json;
using namespace estimators;

json inertial_number_ranges(const ClaimInputs& in) {
  const ClaimText text{
      "inertial_number_ranges",
      "The concave flows span I_glob = V d / (H sqrt(g H)) = 0.14 to 1.4 (each end taken as matched "
      "within a factor 2): the paper's formula with the paper's own V, H and g",
      "Numerical methods: I_glob = 0.14-1.4 for g = 1e-7 to 1e-5"};
  std::vector<ClaimPart> parts;
  const ConcaveRun* smallest = nullptr;
  for (const ConcaveRun& r : in.runs)
    if (r.g > 0.0 && (!smallest || r.g < smallest->g)) smallest = &r;
  if (smallest) {
    const double formula = smallest->wall_velocity / (smallest->flow_height *
                                                      std::sqrt(smallest->g * smallest->flow_height));
    const double stated = 1.4 * std::sqrt(1e-7 / smallest->g);
    ClaimPart p{"I_glob_formula_over_stated", {formula / stated, 0.0}, Threshold::between(0.5, 2.0),
                fmt::format("V d / (H sqrt(g H)) with the paper's protocol, V = {:g} (2V/H = 1e-3), H = {:g}, "
                            "at g = {:g}: {:.3g}, against the stated {:.3g} (the formula's ratio is the same "
                            "at every g); a number of the paper's own statements, not a measurement",
                            smallest->wall_velocity, smallest->flow_height, smallest->g, formula, stated)};
    p.formula_only = true;
    parts.push_back(p);
  }
  return claim_json(text, parts, in.tier, in.concave_measure_strain);
}

json local_inertial_numbers(const ClaimInputs& in) {
  const ClaimText text{
      "local_inertial_numbers",
      "The local inertial numbers of the concave flows span 4e-2 to 5 (each end taken as matched within "
      "a factor 2)",
      "Numerical methods: I_loc = 4e-2 to 5"};
  std::vector<ClaimPart> parts;
  const ProfileLayer* lo = nullptr;
  const ProfileLayer* hi = nullptr;
  // Per mean phi: the largest local I of each stationary unsplit run, and the smallest g that split.
  std::map<double, json> per_phi;
  std::map<double, double> split_g;
  for (const ConcaveRun& r : in.runs)
    if (r.split && (!split_g.contains(r.phi_mean) || r.g < split_g[r.phi_mean])) split_g[r.phi_mean] = r.g;
  for (const ConcaveRun& r : in.runs) {
    if (!r.measured()) continue;
    const ProfileLayer* run_hi = nullptr;
    for (const ProfileLayer& l : r.layers) {
      if (!(l.inertial_number.value > 0.0)) continue;
      if (!lo || l.inertial_number.value < lo->inertial_number.value) lo = &l;
      if (!hi || l.inertial_number.value > hi->inertial_number.value) hi = &l;
      if (!run_hi || l.inertial_number.value > run_hi->inertial_number.value) run_hi = &l;
    }
    if (!run_hi) continue;
    const auto split = split_g.find(r.phi_mean);
    per_phi[r.phi_mean].push_back(
        {{"run", r.key},
         {"g", r.g},
         {"largest_I", run_hi->inertial_number.value},
         {"ln_g_split_over_g",
          split != split_g.end() ? json(std::log(split->second / r.g)) : json("no split at the sampled g")}});
  }
  // The paper's own numbers: its stated I_glob is this factor times its formula with its
  // parameters (inertial_number_ranges). If its local I carried the same convention, the measured
  // I in the paper's units is the factor times ours.
  double convention = nan;
  for (const ConcaveRun& r : in.runs)
    if (r.g > 0.0 && std::isfinite(r.wall_velocity) && std::isfinite(r.flow_height)) {
      const double formula = r.wall_velocity / (r.flow_height * std::sqrt(r.g * r.flow_height));
      convention = 1.4 * std::sqrt(1e-7 / r.g) / formula;
      break;
    }
  json alternative = nullptr;
  if (lo && hi) {
    parts.push_back({"I_loc_min_over_4e-2",
                     {lo->inertial_number.value / 4e-2, lo->inertial_number.ci95 / 4e-2},
                     Threshold::between(0.5, 2.0),
                     "smallest local I = gdot_l d / sqrt(p_l/rho) over the flowing layers not next "
                     "to a wall of the stationary unsplit runs, over the stated 4e-2"});
    parts.push_back({"I_loc_max_over_5", {hi->inertial_number.value / 5.0, hi->inertial_number.ci95 / 5.0},
                     Threshold::between(0.5, 2.0), "largest local I over the stated 5"});
    if (std::isfinite(convention)) {
      const std::vector<ClaimPart> conv = {
          {"I_loc_min_paper_convention_over_4e-2",
           {convention * lo->inertial_number.value / 4e-2, convention * lo->inertial_number.ci95 / 4e-2},
           Threshold::between(0.5, 2.0), "the smallest local I times the paper's convention factor"},
          {"I_loc_max_paper_convention_over_5",
           {convention * hi->inertial_number.value / 5.0, convention * hi->inertial_number.ci95 / 5.0},
           Threshold::between(0.5, 2.0), "the largest local I times the paper's convention factor"}};
      alternative = claim_json({"local_inertial_numbers_paper_convention", text.claim, text.paper}, conv, in.tier,
                               in.concave_measure_strain);
      alternative["variant"] = fmt::format("the paper's convention (I times {:.3g}, its stated I_glob over its formula)",
                                           convention);
    }
  }
  json by_phi = json::object();
  for (const auto& [phi, runs] : per_phi) by_phi[fmt::format("{:.3f}", phi)] = runs;
  json j = claim_json(text, parts, in.tier, in.concave_measure_strain,
                      {{"largest_I_by_run", by_phi},
                       {"paper_convention_factor", finite_or_null(convention)},
                       {"readings",
                        "headline: I = gdot_l d / sqrt(p_l / rho), the package's and the paper's stated definition; "
                        "alternative: the paper's convention, the factor by which its stated I_glob exceeds its own "
                        "formula with its parameters (alternatives.local_inertial_numbers_paper_convention). The "
                        "largest I grows without bound as g nears the split (the centre's pressure falls), so the "
                        "upper end tests how close to the split the sampled g come, not the flows' regime"}});
  if (!alternative.is_null()) j["alternatives"] = json::array({alternative});
  return j;
}

json time_scale_separation(const ClaimInputs& in) {
  const ClaimText text{
      "time_scale_separation",
      "The contacts stay stiff: locally tau_gamma = 1/gdot_l > 2e2 tau_s in every concave layer, "
      "and tau_p = d / sqrt(p/rho) >> tau_s (taken as > 10 tau_s); homogeneous shear at "
      "tau_gamma ~ 1e3 tau_s",
      "Numerical methods: tau_gamma ~ 1e3 tau_s, locally > 2e2 tau_s; tau_p >> tau_s"};
  const ProfileLayer* fastest = nullptr;
  const ProfileLayer* softest = nullptr;
  for (const ConcaveRun& r : in.runs) {
    if (!r.measured()) continue;
    for (const ProfileLayer& l : r.layers) {
      if (std::isfinite(l.shear_rate.value) &&
          (!fastest || std::abs(l.shear_rate.value) > std::abs(fastest->shear_rate.value)))
        fastest = &l;
      if (l.pressure.value > 0.0 && (!softest || l.pressure.value > softest->pressure.value))
        softest = &l;
    }
  }
  std::vector<ClaimPart> parts;
  if (fastest) {
    const double g = std::abs(fastest->shear_rate.value);
    parts.push_back({"min_tau_gamma_over_tau_s", {1.0 / g, fastest->shear_rate.ci95 / (g * g)},
                     Threshold::greater_than(200.0),
                     "1/gdot_l (tau_s = sqrt(m/k_n) = 1) of the fastest-sheared layer"});
  }
  if (softest) {
    const double tau_p = 1.0 / std::sqrt(softest->pressure.value / rho);
    parts.push_back({"min_tau_p_over_tau_s", {tau_p, 0.5 * tau_p * softest->pressure.ci95 / softest->pressure.value},
                     Threshold::greater_than(10.0), "d / sqrt(p_l/rho) of the layer of highest pressure"});
  }
  if (std::isfinite(in.shear_rate_homogeneous) && in.shear_rate_homogeneous > 0.0)
    parts.push_back({"homogeneous_tau_gamma_over_tau_s", {1.0 / in.shear_rate_homogeneous, 0.0},
                     Threshold::between(5e2, 2e3), "1/gdot of the homogeneous runs (imposed)"});
  return claim_json(text, parts, in.tier, in.concave_measure_strain);
}

}  // namespace granular_analysis::figure_claims
