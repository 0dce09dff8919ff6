// The list of claims.json: every claim of the paper in the order of the table of
// paper/methods.md section 9 (the claims themselves are in the file of their figure).
#include "granular_analysis/claims/claims.hpp"

#include "granular_analysis/claims/figure_claims.hpp"
#include "granular_analysis/claims/scaling_claims.hpp"

namespace granular_analysis {

nlohmann::json evaluate_claims(const ClaimInputs& in) {
  using namespace figure_claims;
  nlohmann::json list = nlohmann::json::array();
  list.push_back(s_shaped_profiles(in));
  list.push_back(strong_temperature_gradients(in));
  list.push_back(k_homogeneous(in));
  list.push_back(anisotropy_xx_gt_yy(in));
  list.push_back(dilute_growth(in));
  list.push_back(temperature_slope_claim(in, "yy"));
  list.push_back(temperature_slope_claim(in, "xx"));
  list.push_back(shear_scaling_fails_with_gradient_claim(in));
  list.push_back(temperature_scaling_better_claim(in, "yy"));
  list.push_back(temperature_scaling_better_claim(in, "xx"));
  list.push_back(kinetic_theory_ratio(in));
  list.push_back(alpha_yy_diffusive(in));
  list.push_back(Dxy_zero(in));
  list.push_back(alpha_xx_instantaneous_diffusive(in));
  list.push_back(alpha_xx_time_averaged_superdiffusive(in));
  list.push_back(time_averaged_excess_from_layer_mean_fluctuation(in));
  list.push_back(eddy_length_grows_with_gradient(in));
  list.push_back(inertial_number_ranges(in));
  list.push_back(local_inertial_numbers(in));
  list.push_back(time_scale_separation(in));
  list.push_back(stationarity(in));
  list.push_back(split_above_some_g(in));
  return list;
}

}  // namespace granular_analysis
