#pragma once
// The claims of Figs. 3 and 4 (which scaling collapses the concave layers on homogeneous shear)
// decided with what they rest on (paper/methods.md, sections 9 and 10):
//   shear_scaling_fails_with_gradient   D_yy/(gdot d^2) departs from the reference more in the
//                                       strong-gradient group than in the weak one;
//   temperature_scaling_better_yy, _xx  D/(d sqrt T) collapses the layers on the reference better
//                                       than D/(gdot d^2).
// Each is evaluated under every choice the paper leaves open, one at a time from the headline
// choice (the one closest to the paper's: its 20 d cell for both flows, its grouping by run g,
// the whole-cell reference, the frame-local temperature, the fit through the origin):
//   reference  wc10, wc20 (whole cell, 10 d / 20 d cube), lfl10, lfl20 (the layer code on the
//              homogeneous runs, each layer's own fit window), g0 (the whole-cell curve at the
//              level of the concave geometry at g = 0)
//   cell       L10 (the tier's 10 x 10 x 20 d concave runs), L20 (20 x 20 x 20 d)
//   grouping   layer_gradient (d grad(T)/T > 0.5 against <= 0.5), run_g (runs with g >= 3e-6
//              against g <= 1e-6: the paper's large-g symbols)
//   T          frame (the frame's gradient-expanded layer mean), window (the window's mean)
//   fit        origin, intercept
// and by the within-flow statistic, which involves no homogeneous curve. `robustness` lists each
// variant's value, interval and verdict; `robustness_summary` says whether the headline verdict
// holds under all of them.
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "granular_analysis/claims/basis.hpp"
#include "granular_analysis/claims/claims.hpp"

namespace granular_analysis {

struct ScalingBasis {
  std::vector<std::shared_ptr<const Reference>> references;
  std::vector<ScaledPoint> concave_L20;  // layers of the 20 d concave runs (the tier's selection rule)
  std::vector<ConcaveRun> runs_L20;
  double concave_L20_measure_strain = claim_nan;
  // Runs prepared as the paper prepared its states (a global strain of 1e4 at their g).
  std::vector<ConcaveRun> protocol_runs;
  // The clusters of the headline intervals: runs, or the chains of preparation where the replicate
  // study finds their departures correlated (basis.replicates.chain_correlation).
  std::string headline_clusters = "runs";
  const Reference* find(std::string_view id) const;  // nullptr when absent or not usable
};

// A reference built from the tier's homogeneous points alone (whole cell), for claim inputs
// without a basis.
std::shared_ptr<const Reference> whole_cell_reference(const std::vector<ScaledPoint>& homogeneous,
                                                      const std::string& id);

nlohmann::json shear_scaling_fails_with_gradient_claim(const ClaimInputs& in);
nlohmann::json temperature_scaling_better_claim(const ClaimInputs& in, const std::string& component);
// diffusivity_follows_temperature_yy, _xx (slope_claims.cpp): the within-run slope b of a layer's
// departure from the shear-rate scaling against its temperature excess over homogeneous shear.
nlohmann::json temperature_slope_claim(const ClaimInputs& in, const std::string& component);

// Per run, over its bulk layers (more than 2 d from the wall plane) against a reference: the mean
// departure y from the shear-rate scaling and the slope of y against the temperature excess x
// (slope_claims.cpp; the replicate study compares them between seeds).
struct RunDeparture {
  double mean_y = claim_nan, slope = claim_nan;
};
std::map<std::string, RunDeparture> run_departures(const Reference& ref, const std::vector<ScaledPoint>& points,
                                                   Quantity q);

// theta(phi) = T / (gdot d)^2 of a reference's nodes, linear in phi (NaN outside its nodes).
double reference_theta(const Reference& ref, double phi);

// What the design study takes from the headline slope (figures/figD/README.md): the headline
// reference, and per run its leverage S_r = sum (x - mean_r x)^2 over its bulk layers and its
// score u_r = sum (x - mean_r x) e (e: the residuals of the within-run fit).
struct SlopeRunScore {
  std::string run;
  double leverage = claim_nan, score = claim_nan;
};
struct SlopeScores {
  std::string reference;
  double slope = claim_nan;
  std::vector<SlopeRunScore> runs;
};
SlopeScores slope_run_scores(const ClaimInputs& in, Quantity q);

// The layers of the headline slope as Figs. 3 and 4 draw them: x and y, both less their run's mean
// over its bulk layers, the run's flows (0: the tier's 10 d cells, 1: its 20 d cells, 2: the
// design flows) and whether the layer is a wall-side one (not in the headline).
struct SlopeLayer {
  double x = claim_nan, y = claim_nan, x_in_run = claim_nan, y_in_run = claim_nan;
  int flows = 0;
  bool wall_side = false;
};
std::vector<SlopeLayer> slope_layers(const ClaimInputs& in, Quantity q);

}  // namespace granular_analysis
