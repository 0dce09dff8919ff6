// The claims of Fig. E (beyond the paper): the paper's conjecture on the origin of the streamwise
// super-diffusion with the time-averaged profile, tested with the layer-mean fluctuation, and the
// correlation length of the velocity fluctuations (the eddies) against the temperature gradient.
#include "granular_analysis/claims/figure_claims.hpp"
#include "granular_analysis/core/common.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "granular_analysis/claims/estimators.hpp"
#include "granular_analysis/core/statistics.hpp"

namespace granular_analysis::figure_claims {

using nlohmann::json;
using namespace estimators;

namespace {

// Per run with at least three points: the least-squares slope of value against along(point)
// over its points (one value per run, the run its own cluster).
struct RunSlopes {
  std::vector<double> slopes;
  std::vector<std::string> runs;
  std::size_t points = 0;
};

RunSlopes within_run_slopes(const std::vector<ScaledPoint>& points, double (*along)(const ScaledPoint&),
                            double (*value)(const ScaledPoint&)) {
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> by_run;
  for (const ScaledPoint& p : points) {
    const double x = along(p), y = value(p);
    if (!std::isfinite(x) || !std::isfinite(y)) continue;
    by_run[p.cluster].first.push_back(x);
    by_run[p.cluster].second.push_back(y);
  }
  RunSlopes out;
  for (const auto& [run, xy] : by_run) {
    const auto& [x, y] = xy;
    // Unit weights: the least-squares slope (and none for fewer than three points or no spread).
    const double slope = weighted_slope(x, y, std::vector<double>(x.size(), 1.0)).value;
    if (!std::isfinite(slope)) continue;
    out.slopes.push_back(slope);
    out.runs.push_back(run);
    out.points += x.size();
  }
  return out;
}

json estimate_json(const ClaimEstimate& e, std::size_t points) {
  return {{"value", finite_or_null(e.value)}, {"ci95", finite_or_null(e.ci95)}, {"points", points}};
}

}  // namespace

json time_averaged_excess_from_layer_mean_fluctuation(const ClaimInputs& in) {
  const ClaimText text{
      "time_averaged_excess_from_layer_mean_fluctuation",
      "Beyond the paper (its conjecture, tested): the excess of the streamwise layer diffusivity "
      "with the time-averaged mean-flow profile over that with the instantaneous one, "
      "D_xx,ii - D_xx,i, is what the fluctuation in time of the layer's mean velocity predicts "
      "(the MSD of its integral), to within 10% of D_xx,i",
      "Self-diffusivity computation: super-diffusion appears with the time-spatial average and "
      "nearly disappears with the instantaneous profile, so it should come from multi-particle, "
      "eddy-like correlations that the instantaneous average removes (a conjecture the paper does "
      "not test)"};
  const auto residual = [](const ScaledPoint& p) {
    return (p.D_xx_excess_measured.value - p.D_xx_excess_predicted.value) / p.D_xx.value;
  };
  const auto excess = [](const ScaledPoint& p) { return p.D_xx_excess_measured.value / p.D_xx.value; };
  std::vector<ClaimPart> parts;
  ClaimPart r = concave_mean_part(in, "mean_measured_minus_predicted_over_D_xx", residual, {},
                                  Threshold::between(-0.1, 0.1),
                                  "(D_xx,ii - D_xx,i measured minus predicted by the layer-mean fluctuation) / D_xx,i");
  if (std::isfinite(r.statistic.value)) parts.push_back(r);
  std::vector<double> e;
  std::vector<std::string> ce;
  collect(in.concave, {}, excess, e, ce);
  const ClaimEstimate em = cluster_mean(e, ce);
  json claim = claim_json(text, parts, in.tier, in.concave_measure_strain,
                    {{"mean_measured_excess_over_D_xx",
                      {{"value", finite_or_null(em.value)}, {"ci95", finite_or_null(em.ci95)}, {"points", e.size()}}},
                     {"note", "the excess itself, (D_xx,ii - D_xx,i) / D_xx,i over the same layers: how much the "
                              "prediction has to explain; a layer counts when its diffusion.json has "
                              "layer_mean_fluctuation (granular-analysis diffusion 0.1.0 on)"}});
  claim["scope"] = "beyond the paper";
  return claim;
}

json eddy_length_grows_with_gradient(const ClaimInputs& in) {
  const ClaimText text{
      "eddy_length_grows_with_gradient",
      "Beyond the paper (its conjecture, tested): the correlation length of the streamwise velocity "
      "fluctuations along the flow, xi_xx,x, grows with d grad(T)/T across the layers of a run",
      "Self-diffusivity computation: the eddy-like correlations behind the super-diffusion should be "
      "strongest where d grad T / T is large (a conjecture the paper does not test)"};
  const auto xi_xx = [](const ScaledPoint& p) { return p.xi_xx_along_x.value; };
  const auto xi_yy = [](const ScaledPoint& p) { return p.xi_yy_along_y.value; };
  const auto gradient = [](const ScaledPoint& p) { return std::abs(p.dgradT_over_T); };
  const auto phi = [](const ScaledPoint& p) { return p.phi; };
  const RunSlopes xx = within_run_slopes(in.concave, gradient, xi_xx);
  const RunSlopes yy = within_run_slopes(in.concave, gradient, xi_yy);
  // Within a run the gradient grows away from the centre, where phi falls and the local inertial
  // number rises: the same slope against the local phi or I tells them apart only if it is
  // decided while the gradient's is not.
  const RunSlopes xx_phi = within_run_slopes(in.concave, phi, xi_xx);
  const auto inertial = [](const ScaledPoint& p) { return p.inertial_number; };
  const RunSlopes xx_I = within_run_slopes(in.concave, inertial, xi_xx);
  std::vector<ClaimPart> parts;
  const ClaimEstimate slope = cluster_mean(xx.slopes, xx.runs);
  if (std::isfinite(slope.value))
    parts.push_back({"mean_within_run_slope_of_xi_xx_along_x", slope, Threshold::greater_than(0.0),
                     fmt::format("per run, the least-squares slope of xi_xx,x / d against |d grad(T)/T| over its "
                                 "layers of the scalings; the mean over the {} runs with three layers or more "
                                 "({} layers), t interval over the runs",
                                 xx.runs.size(), xx.points)});
  std::vector<double> xi, ratio;
  std::vector<std::string> cx;
  std::size_t at_half_cell = 0;
  for (const ScaledPoint& p : in.concave) {
    if (!std::isfinite(p.xi_xx_along_x.value)) continue;
    xi.push_back(p.xi_xx_along_x.value);
    ratio.push_back(p.xi_xx_along_x.value / p.half_cell);
    cx.push_back(p.cluster);
    at_half_cell += p.xi_reaches_half_cell ? 1 : 0;
  }
  json claim = claim_json(
      text, parts, in.tier, in.concave_measure_strain,
      {{"mean_within_run_slope_of_xi_yy_along_y", estimate_json(cluster_mean(yy.slopes, yy.runs), yy.points)},
       {"mean_within_run_slope_of_xi_xx_along_x_against_phi",
        estimate_json(cluster_mean(xx_phi.slopes, xx_phi.runs), xx_phi.points)},
       {"mean_within_run_slope_of_xi_xx_along_x_against_inertial_number",
        estimate_json(cluster_mean(xx_I.slopes, xx_I.runs), xx_I.points)},
       {"mean_xi_xx_along_x", estimate_json(cluster_mean(xi, cx), xi.size())},
       {"mean_xi_xx_along_x_over_half_cell", estimate_json(cluster_mean(ratio, cx), ratio.size())},
       {"layers_whose_xi_xx_along_x_reaches_half_cell", at_half_cell},
       {"note", "xi: the integral of the normalised correlation of the fluctuations from d/2 to its first zero "
                "(diffusion.json eddies); a length that reaches half the cell's side is set by the cell; "
                "layers count when their diffusion.json has eddies"}});
  claim["scope"] = "beyond the paper";
  return claim;
}

}  // namespace granular_analysis::figure_claims
