#pragma once
// Private to claims/: the choices the paper leaves open for the claims of Figs. 3 and 4 (the
// reference, the cell, the grouping, the temperature, the fit, the clusters; for the slope claims
// also the layers and the estimator), how a claim is evaluated under each, and the skeleton
// that turns a headline and its alternatives into claims.json (paper/methods.md, section 10).
// Used by scaling_claims.cpp (the collapse claims) and slope_claims.cpp (the slope claims).
#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "granular_analysis/claims/basis.hpp"
#include "granular_analysis/claims/claims.hpp"
#include "granular_analysis/claims/scaling_claims.hpp"

namespace granular_analysis::scaling_choices {

// One way of deciding a scaling claim.
struct ScalingChoice {
  std::string reference;
  std::string cell;
  std::string grouping;
  bool window_T = false;
  FitForm fit = FitForm::origin;
  std::string clusters = "runs";   // runs | chains (the runs continued from one homogeneous state)
  std::string layers = "bulk";     // slope claims: bulk | all (with the wall-side layers) | wall_side
  std::string estimator = "within";  // slope claims: within | pooled | corrected (errors in x removed)
  // all | tier (the paper's cases) | design (the design study's flows alone) | design_L20 (their 20 d
  // replications alone) | design_L20_twins (the 10 d runs those replicate)
  std::string flows = "all";
};

nlohmann::json choice_json(const ScalingChoice& c, bool slope = false);

// A variant's result: the statistic, how many points and runs it rests on and how its variance
// splits (the power rule).
struct Evaluated {
  ClaimEstimate statistic;
  std::size_t points = 0, points_other = 0, runs = 0, outside_range = 0;
  VarianceSplit variance;
  std::string note;
};

bool near_g(double g, double target);
std::vector<bool> grouping_mask(const std::vector<ScaledPoint>& pts, const std::string& grouping, bool strong);
// The points of a concave cell with the temperature and the clusters chosen.
std::vector<ScaledPoint> points_of(const ClaimInputs& in, const ScalingChoice& c);
std::size_t run_count(const std::vector<std::string>& a, const std::vector<std::string>& b = {});

// The reference of a choice: a basis reference, or the tier's homogeneous points as wc10 when
// the inputs have no basis.
struct ReferenceHolder {
  std::shared_ptr<const Reference> own;
  const Reference* ref = nullptr;
};
ReferenceHolder reference_of(const ClaimInputs& in, const std::string& id);
bool has_cell(const ClaimInputs& in, const std::string& cell);
ScalingChoice headline_choice(const ClaimInputs& in, const std::string& grouping);
double measure_strain_of(const ClaimInputs& in, const ScalingChoice& h);

// The alternatives of a headline, one choice changed at a time. `dimensions` names the ones
// that apply: reference, cell, grouping, T, fit, clusters, layers, estimator.
std::vector<std::pair<std::string, ScalingChoice>> alternatives(const ClaimInputs& in, const ScalingChoice& h,
                                                                const std::vector<std::string>& groupings,
                                                                const std::vector<std::string>& dimensions);

// The claim: the headline's statistic and verdict, its power, every alternative (`robustness`)
// and whether the verdict survives them (`robustness_summary`).
nlohmann::json decide(const ClaimInputs& in, const ClaimText& text, const ScalingChoice& h,
                      const Threshold& threshold, const std::string& statistic_name, const std::string& method,
                      const std::function<Evaluated(const ScalingChoice&)>& evaluate,
                      const std::vector<std::string>& groupings, const std::vector<std::string>& dimensions,
                      nlohmann::json statistics, bool slope = false);

}  // namespace granular_analysis::scaling_choices
