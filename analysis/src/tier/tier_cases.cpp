#include "tier_cases.hpp"

namespace granular_analysis::tier_cases {

double number_or_nan(const json& node) { return node.is_number() ? node.get<double>() : nan; }

double at_path(const json& doc, const std::string& path) {
  const json* node = &doc;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const std::string key = path.substr(start, dot - start);
    if (!node->is_object() || !node->contains(key)) return nan;
    node = &(*node)[key];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return number_or_nan(*node);
}

bool xi_reaches_half_cell(const json& layer) {
  const json eddies = layer.value("eddies", json());
  return eddies.is_object() && eddies["reaches_half_cell"].value("xx_along_x", false);
}

ClaimEstimate estimate_at(const json& doc, const std::string& path) {
  return {at_path(doc, path + ".value"), at_path(doc, path + ".ci95")};
}

ScaledPoint concave_point(const json& layer, const std::string& run, double student_t,
                          const RunContext& context) {
  ScaledPoint p;
  p.cluster = run;
  p.phi = number_or_nan(layer["phi"]);
  p.dgradT_over_T = number_or_nan(layer["dgradT_over_T"]);
  p.student_t = student_t;
  const std::string xx = std::string("D.") + concave_xx;
  p.D_yy = estimate_at(layer, "D.yy");
  p.D_xx = estimate_at(layer, xx);
  p.D_xy = estimate_at(layer, "D.xy");
  p.yy_gdot = estimate_at(layer, "D.yy.D_over_gdot_d2");
  p.xx_gdot = estimate_at(layer, xx + ".D_over_gdot_d2");
  p.yy_sqrtT = estimate_at(layer, "D.yy.D_over_d_sqrtT");
  p.xx_sqrtT = estimate_at(layer, xx + ".D_over_d_sqrtT");
  p.alpha_yy = {at_path(layer, "D.yy.alpha"), at_path(layer, "D.yy.alpha_ci95")};
  p.alpha_xx_instantaneous = {at_path(layer, xx + ".alpha"), at_path(layer, xx + ".alpha_ci95")};
  p.alpha_xx_time_averaged = {at_path(layer, "D.xx_time_averaged.alpha"),
                              at_path(layer, "D.xx_time_averaged.alpha_ci95")};
  p.g = context.g;
  p.z0 = context.z0;
  p.z = number_or_nan(layer.value("z", json()));
  p.tau_lo = at_path(layer, "fit_window.lag_min.rescaled");
  p.tau_hi = at_path(layer, "fit_window.lag_max.rescaled");
  const double T = number_or_nan(layer.value("T", json()));
  const double T_window = number_or_nan(layer.value("T_window_mean", json()));
  p.sqrtT_ratio_window = T > 0.0 && T_window > 0.0 ? std::sqrt(T / T_window) : nan;
  const auto it = context.dgradT_window.find(layer.value("layer", -1));
  p.dgradT_over_T_window = it != context.dgradT_window.end() ? it->second : nan;
  p.D_yy_intercept = estimate_at(layer, "D.yy.intercept_form");
  p.D_xx_intercept = estimate_at(layer, xx + ".intercept_form");
  p.D_xx_excess_measured = estimate_at(layer, "layer_mean_fluctuation.D_xx_excess.measured");
  p.D_xx_excess_predicted = estimate_at(layer, "layer_mean_fluctuation.D_xx_excess.predicted");
  p.xi_xx_along_x = estimate_at(layer, "eddies.xi.xx_along_x");
  p.xi_yy_along_y = estimate_at(layer, "eddies.xi.yy_along_y");
  p.xi_reaches_half_cell = xi_reaches_half_cell(layer);
  p.half_cell = at_path(layer, "eddies.half_cell");
  p.inertial_number = number_or_nan(layer.value("inertial_number", json()));
  p.T = {T, number_or_nan(layer.value("T_ci95", json()))};
  p.T_window = {T_window, p.T.ci95 / p.T.value * T_window};
  p.shear_rate = estimate_at(layer, "shear_rate");
  if (!std::isfinite(p.shear_rate.ci95))
    p.shear_rate = {number_or_nan(layer.value("shear_rate", json())), number_or_nan(layer.value("shear_rate_ci95", json()))};
  p.wall_distance = context.flow_height / 2.0 - std::abs(p.z - p.z0);
  p.chain = context.chain;
  return p;
}

}  // namespace granular_analysis::tier_cases
