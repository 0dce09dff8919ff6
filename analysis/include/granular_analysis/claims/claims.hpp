#pragma once
// One verdict per claim of Artoni, Larcher, Jenkins, Richard, "Self-Diffusion in Inhomogeneous
// Granular Shearing Flows": each claim is a measured statistic with its 95% interval against a
// threshold stated in advance, and the verdict is what the interval says (paper/methods.md,
// "Claims and verdicts"):
//   reproduced      the whole interval is on the paper's side of the threshold;
//   not reproduced  the whole interval is on the other side;
//   unresolved      the interval contains the threshold: `power` (power.hpp) says which verdict the
//                   estimate points to and how many flows, or how much more strain per flow, would
//                   decide it with 80% probability.
// A claim with several parts (e.g. "D and the xx-yy gap both grow") is reproduced when every
// part is, not reproduced when any part is not, unresolved otherwise.
#include <cstddef>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granular_analysis/claims/kinetic_theory.hpp"

namespace granular_analysis {

inline constexpr double claim_nan = std::numeric_limits<double>::quiet_NaN();

struct ClaimEstimate {
  double value = claim_nan;
  double ci95 = claim_nan;  // half-width; 0 for a quantity without noise (a formula, a count)
  double dof = claim_nan;   // degrees of freedom of a clustered interval (Bell-McCaffrey); NaN: none
};

// above: the paper's side is value > threshold; below: value < threshold; inside: lo < value < hi.
struct Threshold {
  enum class Kind { above, below, inside } kind = Kind::above;
  double value = 0.0;
  double lo = 0.0, hi = 0.0;

  static Threshold greater_than(double v) { return {Kind::above, v, 0.0, 0.0}; }
  static Threshold less_than(double v) { return {Kind::below, v, 0.0, 0.0}; }
  static Threshold between(double lo, double hi) { return {Kind::inside, 0.0, lo, hi}; }
};

// "reproduced", "not reproduced" or "unresolved" (also for a non-finite value or interval).
std::string verdict(const ClaimEstimate& statistic, const Threshold& threshold);

nlohmann::json threshold_json(const Threshold& threshold);

// A mean over points grouped in clusters (the layers of one run are correlated; runs are
// independent): the value is the plain mean of the point values, the interval the
// cluster-robust CR2 one with Bell-McCaffrey degrees of freedom (core/cluster_robust.hpp).
// NaN interval with fewer than 2 clusters.
ClaimEstimate cluster_mean(const std::vector<double>& values,
                           const std::vector<std::string>& clusters);

// ---- the building blocks of a claim (claims.cpp, scaling_claims.cpp) ------------------------

// One part of a claim: a statistic against its threshold. A formula_only part is a number the
// paper's own statements imply (its formula with its stated parameters), not a measurement: when
// it lies on the wrong side of the threshold the paper's statements contradict each other, and
// its verdict is "inconsistent" instead of "not reproduced" (paper/methods.md, section 9).
// How a statistic's variance splits, for the power rule (power.hpp): the share that is the
// measurement noise of each flow (shrinks with strain) and the number of independent flows
// (clusters) it rests on. NaN noise share: the whole variance taken as measurement noise (a
// statistic of single runs with block intervals); NaN flows: the flows are not counted.
struct VarianceSplit {
  double noise_share = claim_nan;
  double flows = claim_nan;
};

struct ClaimPart {
  std::string name;
  ClaimEstimate statistic;
  Threshold threshold;
  std::string method;
  nlohmann::json details = nlohmann::json::object();
  bool formula_only = false;
  VarianceSplit variance = {};
};

// "reproduced", "not reproduced", "unresolved", or "inconsistent" for a formula_only part.
std::string part_verdict(const ClaimPart& part);

// Everything a claim needs besides its parts.
struct ClaimText {
  std::string id;
  std::string claim;
  std::string paper;
};

// The claim object of claims.json: the verdict of its parts (any not reproduced: not reproduced;
// else any inconsistent: inconsistent; else any unresolved: unresolved; else reproduced), the part
// that decides it as `statistic`, `power` for an unresolved claim, and `details`.
nlohmann::json claim_json(const ClaimText& text, const std::vector<ClaimPart>& parts,
                          const std::string& tier, double measure_strain,
                          nlohmann::json details = nlohmann::json::object());

// The standard error behind a 95% half-width of B blocks (t = t_{B-1,0.975}; the normal
// quantile when t is not known).
double standard_error(const ClaimEstimate& e, double t);

// Mean over group A minus mean over group B, with the cluster-robust CR2 interval and its
// Bell-McCaffrey degrees of freedom (Welch-Satterthwaite where each cluster lies in one group).
ClaimEstimate cluster_difference(const std::vector<double>& a, const std::vector<std::string>& ca,
                                 const std::vector<double>& b, const std::vector<std::string>& cb);

// One point of the scalings (a homogeneous run or a concave layer): the scaled diffusivities
// with their 95% intervals and the Student quantile of their blocks, t_{B-1, 0.975}.
struct ScaledPoint {
  std::string cluster;  // run
  double phi = claim_nan;
  double dgradT_over_T = claim_nan;  // concave layers
  double student_t = claim_nan;
  ClaimEstimate yy_gdot, xx_gdot, yy_sqrtT, xx_sqrtT;
  ClaimEstimate D_yy, D_xx, D_xy;
  ClaimEstimate alpha_yy, alpha_xx_instantaneous, alpha_xx_time_averaged;
  // Concave layers: the run's g and mid-plane, the layer's height, the rescaled lags of its fit
  // window, sqrt(T / T_window_mean) and d grad(T_window_mean) / T_window_mean (the window-mean
  // temperature, paper/methods.md section 3), and the intercept forms of D_yy and D_xx.
  double g = claim_nan, z = claim_nan, z0 = claim_nan;
  double tau_lo = claim_nan, tau_hi = claim_nan;
  double sqrtT_ratio_window = claim_nan, dgradT_over_T_window = claim_nan;
  ClaimEstimate D_yy_intercept, D_xx_intercept;
  // Concave layers, beyond the paper: D_xx,ii - D_xx,i measured and as the layer-mean
  // fluctuation predicts it (diffusion.json layer_mean_fluctuation.D_xx_excess).
  ClaimEstimate D_xx_excess_measured, D_xx_excess_predicted;
  // Concave layers, beyond the paper: the correlation lengths of the velocity fluctuations
  // (diffusion.json eddies), whether xi_xx,x reached half the side, and that half side.
  ClaimEstimate xi_xx_along_x, xi_yy_along_y;
  bool xi_reaches_half_cell = false;
  double half_cell = claim_nan;
  double inertial_number = claim_nan;  // the layer's local I (concave layers)
  // Concave layers: the layer's temperature (frame-local and window mean) and local shear rate
  // with their intervals, its distance from the nearer wall plane (H/2 - |z - z0|), and the chain
  // of preparation its run belongs to (the runs continued from one homogeneous state: the mean
  // phi and the seed).
  ClaimEstimate T, T_window, shear_rate;
  double wall_distance = claim_nan;
  std::string chain;
  // Which flows the layer's run belongs to: "tier" (the paper's cases and the basis), or "design"
  // (the flows the design study chose, figures/figD/README.md); `twin` names the 20 d replication
  // of a design flow's run, or the 10 d run it replicates.
  std::string flows = "tier";
  std::string twin;
};

// Which scaled diffusivity of a point.
using ScaledComponent = ClaimEstimate ScaledPoint::*;

// The collapse statistic of Figs. 3 and 4: for each concave point inside the homogeneous phi
// range, r_i = ln(D_i / D_hom(phi_i)) with D_hom linear in phi between the homogeneous runs, and
// e_i = r_i^2 - var(r_i) with var(r_i) = (se_i/D_i)^2 + var(ln D_hom(phi_i)), se = ci95 / t: the
// squared deviation with each point's own noise removed, an unbiased estimate of the squared
// true deviation. mean_excess is the mean of e_i; its interval is cluster-robust (runs as
// clusters) plus, in quadrature, the delta-method part from the homogeneous curve's own noise,
// which every point shares.
struct CollapseStatistic {
  ClaimEstimate mean_excess;  // mean of e_i
  std::size_t points = 0;
  std::size_t outside_range = 0;
  std::vector<double> excess;          // e_i of the points counted
  std::vector<std::string> clusters;   // their clusters
  std::vector<std::size_t> index;      // their index in the concave list
};

// `selected(i)` chooses the concave points counted (all when empty).
CollapseStatistic collapse_statistic(const std::vector<ScaledPoint>& homogeneous,
                                     const std::vector<ScaledPoint>& concave, ScaledComponent c,
                                     const std::vector<bool>& selected = {});

// shear-rate scaling minus temperature scaling of the same points: mean of
// e_i(gdot) - e_i(T), with the interval as above (both curves' noise by the delta method).
ClaimEstimate collapse_difference(const std::vector<ScaledPoint>& homogeneous,
                                  const std::vector<ScaledPoint>& concave,
                                  ScaledComponent by_shear_rate, ScaledComponent by_temperature,
                                  const std::vector<bool>& selected = {});

// One layer of a concave run, as the profile claims need it.
struct ProfileLayer {
  double z = claim_nan;
  bool used = false;  // in the scalings (D fitted)
  ClaimEstimate u, T, shear_rate, phi, dgradT_over_T, pressure, inertial_number;
};

struct ConcaveRun {
  std::string key;
  double phi_mean = claim_nan;
  double g = claim_nan;
  bool split = false;
  bool stationary = true;
  std::string stationarity;  // the worst quantity, when not stationary
  // Measuring windows that failed the stationarity rules and became preparation before this one
  // (figures/run_case.cmake), and the strain each added.
  int extensions = 0;
  double extension_strain = claim_nan;
  double measure_strain = claim_nan;
  double prepare_strain = claim_nan;  // run.strain_prepare of its scene (global strain 2V/H t)
  double wall_velocity = claim_nan;
  double flow_height = claim_nan;
  // Flowing layers not adjacent to a wall, bottom to top (none when split).
  std::vector<ProfileLayer> layers;
  // The claims about flows in a steady state take the unsplit runs that pass the stationarity
  // rules.
  bool measured() const { return !split && stationary; }
};

struct ScalingBasis;  // basis.hpp: the references and the 20 d runs (scaling_claims.hpp)

struct ClaimInputs {
  std::string tier;
  // The references, the concave runs of the paper's 20 d cell and the g = 0 runs; null: the
  // scaling claims compare with the tier's own homogeneous runs only.
  const ScalingBasis* basis = nullptr;
  std::vector<ScaledPoint> homogeneous;  // sorted by phi
  std::vector<ScaledPoint> concave;      // the layers of the scalings
  std::vector<ConcaveRun> runs;          // every concave run, split ones included
  double homogeneous_measure_strain = claim_nan;
  double concave_measure_strain = claim_nan;
  double shear_rate_homogeneous = claim_nan;
  double profiles_phi = 0.55;
  KineticTheory kinetic_theory;
};

// The list written to claims.json, one object per claim (keys in analysis/README.md).
nlohmann::json evaluate_claims(const ClaimInputs& inputs);

// claims.md: the list as a Markdown table (claim, paper, statistic with interval, threshold,
// verdict, what would decide it).
std::string claims_table(const nlohmann::json& claims);
// verdicts.md: the same rows in short (claim id linked to #claim-<id> of the reproduction
// document, verdict, statistic with interval, threshold, what would decide it).
std::string verdict_table(const nlohmann::json& claims);
// The same led by another tier's claims (the package's answer: the archived resolved tier at the
// paper's cell), this build's beside them, a claim whose verdicts differ marked.
std::string verdict_table(const nlohmann::json& claims, const nlohmann::json& answer, const std::string& answer_label,
                          const std::string& tier_label);

}  // namespace granular_analysis
