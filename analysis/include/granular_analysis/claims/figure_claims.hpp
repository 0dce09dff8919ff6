#pragma once
// The claims of the paper, one function each, in the file of the figure they belong to
// (claims/<figure>_claims.cpp); evaluate_claims (claims.cpp) lists them in the order of
// claims.json. The claims of Figs. 3 and 4 that compare the layers with a homogeneous curve
// under every alternative are in scaling_claims.hpp.
#include <nlohmann/json.hpp>

#include "granular_analysis/claims/claims.hpp"

namespace granular_analysis::figure_claims {

// Fig. 2 (fig2_claims.cpp)
nlohmann::json s_shaped_profiles(const ClaimInputs& in);
nlohmann::json strong_temperature_gradients(const ClaimInputs& in);
nlohmann::json stationarity(const ClaimInputs& in);
nlohmann::json split_above_some_g(const ClaimInputs& in);
// Fig. 3 (fig3_claims.cpp)
nlohmann::json k_homogeneous(const ClaimInputs& in);
nlohmann::json anisotropy_xx_gt_yy(const ClaimInputs& in);
nlohmann::json dilute_growth(const ClaimInputs& in);
// Fig. 4 (fig4_claims.cpp)
nlohmann::json kinetic_theory_ratio(const ClaimInputs& in);
nlohmann::json alpha_yy_diffusive(const ClaimInputs& in);
nlohmann::json Dxy_zero(const ClaimInputs& in);
// Fig. S (figS_claims.cpp)
nlohmann::json alpha_xx_instantaneous_diffusive(const ClaimInputs& in);
nlohmann::json alpha_xx_time_averaged_superdiffusive(const ClaimInputs& in);
// Fig. E (figE_claims.cpp), beyond the paper (claims.json "scope"): its conjecture on the origin
// of the time-averaged excess, and the eddies' length against the temperature gradient.
nlohmann::json time_averaged_excess_from_layer_mean_fluctuation(const ClaimInputs& in);
nlohmann::json eddy_length_grows_with_gradient(const ClaimInputs& in);
// The numerical methods (regime_claims.cpp)
nlohmann::json inertial_number_ranges(const ClaimInputs& in);
nlohmann::json local_inertial_numbers(const ClaimInputs& in);
nlohmann::json time_scale_separation(const ClaimInputs& in);

}  // namespace granular_analysis::figure_claims
