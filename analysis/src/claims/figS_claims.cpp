// The claims of the supplementary figure (Fig. S): the streamwise MSD exponent with the
// instantaneous and the time-averaged mean-flow correction.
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

json alpha_xx_instantaneous_diffusive(const ClaimInputs& in) {
  const ClaimText text{
      "alpha_xx_instantaneous_diffusive",
      "With the instantaneous mean-flow profile removed, the streamwise layer MSD is diffusive: "
      "alpha_xx close to 1 (taken as 0.9 to 1.1)",
      "Self-diffusivity computation and supplementary material: the instantaneous average "
      "profile yields a diffusive behaviour"};
  const auto alpha = [](const ScaledPoint& p) { return p.alpha_xx_instantaneous.value; };
  std::vector<ClaimPart> parts;
  parts.push_back(concave_mean_part(in, "mean_alpha_xx_instantaneous", alpha, {},
                                    Threshold::between(0.9, 1.1),
                                    "the log-log slope of the xx MSD, instantaneous correction"));
  const auto hom = [](const ScaledPoint& p) { return p.alpha_xx_instantaneous.value; };
  return claim_json(text, parts, in.tier, in.concave_measure_strain,
                    {{"homogeneous_mean_alpha_xx_whole_cell", homogeneous_mean(in.homogeneous, hom)},
                     {"note", "homogeneous: whole-cell non-affine MSD over its own fit lags"}});
}

json alpha_xx_time_averaged_superdiffusive(const ClaimInputs& in) {
  const ClaimText text{
      "alpha_xx_time_averaged_superdiffusive_with_gradient",
      "With the time-averaged mean-flow profile removed, the streamwise layer MSD is "
      "super-diffusive where the temperature gradient is strong (alpha_xx > 1 in the layers with "
      "d grad(T)/T > 0.5), and more so than in the other layers",
      "Self-diffusivity computation and supplementary material: time-space averaging may give "
      "super-diffusion, stronger where d grad T / T -> 1"};
  const auto alpha = [](const ScaledPoint& p) { return p.alpha_xx_time_averaged.value; };
  const auto strong = by_gradient(in.concave, true);
  const auto weak = by_gradient(in.concave, false);
  std::vector<ClaimPart> parts;
  ClaimPart s = concave_mean_part(in, "mean_alpha_xx_time_averaged_strong_gradient", alpha, strong,
                             Threshold::greater_than(1.0),
                             "alpha_xx (time-averaged correction) in the layers with d grad(T)/T > 0.5");
  if (std::isfinite(s.statistic.value)) parts.push_back(s);
  std::vector<double> a, b;
  std::vector<std::string> ca, cb;
  collect(in.concave, strong, alpha, a, ca);
  collect(in.concave, weak, alpha, b, cb);
  if (!a.empty() && !b.empty())
    parts.push_back({"alpha_xx_time_averaged_strong_minus_weak", cluster_difference(a, ca, b, cb),
                     Threshold::greater_than(0.0),
                     fmt::format("mean alpha_xx (time-averaged) over the {} strong-gradient layers "
                                 "minus that over the {} others; runs as clusters",
                                 a.size(), b.size())});
  const auto gap = [](const ScaledPoint& p) {
    return p.alpha_xx_time_averaged.value - p.alpha_xx_instantaneous.value;
  };
  std::vector<double> g;
  std::vector<std::string> cg;
  collect(in.concave, strong, gap, g, cg);
  const ClaimEstimate gm = cluster_mean(g, cg);
  return claim_json(text, parts, in.tier, in.concave_measure_strain,
                    {{"alpha_time_averaged_minus_instantaneous_strong_gradient",
                      {{"value", finite_or_null(gm.value)}, {"ci95", finite_or_null(gm.ci95)}, {"points", g.size()}}}});
}

}  // namespace granular_analysis::figure_claims
