#pragma once
// What the verdicts of Figs. 3 and 4 rest on (paper/methods.md, section 10): the homogeneous
// references a concave layer is compared with, and the studies that tell a physical departure
// from a mismatch of the reference.
//
// A reference gives, for a concave layer (or any point with a solid fraction), the homogeneous
// value of a scaled diffusivity at the layer's phi, linear in phi between the homogeneous runs
// (its nodes), with the variance of its logarithm and its derivative with respect to each node,
// so that the noise every layer shares through the curve enters the intervals once (the delta
// method of claims.hpp). Kinds:
//   whole_cell     the runs' whole-cell diffusivities (analysis/src/homogeneous/diffusion.cpp): the paper's
//                  reference, in the tier's 10 d cube (`wc10`) or the paper's 20 d cube (`wc20`);
//   layer_pieces   the layer code on the homogeneous runs (layer-control's pooled layer pieces,
//                  instantaneous correction for D_xx), refitted for each layer over that layer's
//                  own window of rescaled lags, [tau_lo, tau_hi] of its fit: the like-for-like
//                  reference (`lfl10`, `lfl20`);
//   level          another reference times one factor per quantity: the offset of the centre
//                  layers of the concave geometry at g = 0 from it (`g0`), i.e. the shape of the
//                  homogeneous curve at the level where the concave geometry meets it.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granular_analysis/claims/claims.hpp"

namespace granular_analysis {

// The scaled diffusivities a reference provides.
enum class Quantity { yy_gdot, xx_gdot, yy_sqrtT, xx_sqrtT };
inline constexpr Quantity all_quantities[] = {Quantity::yy_gdot, Quantity::xx_gdot, Quantity::yy_sqrtT,
                                              Quantity::xx_sqrtT};
const char* quantity_name(Quantity q);  // "D_yy_over_gdot_d2", ...
ScaledComponent member_of(Quantity q);  // &ScaledPoint::yy_gdot, ...

// The MSD fit a value comes from: through the origin (the paper's Eq. 2) or with an intercept.
enum class FitForm { origin, intercept };

// A point's scaled diffusivity with the fit form chosen: the intercept form scales the value by
// D_intercept/D of its component, with the intercept form's own relative interval.
ClaimEstimate scaled_value(const ScaledPoint& p, Quantity q, FitForm f);

// The pooled layer-piece MSD of a homogeneous run at each lag (layer_control_msd.dat).
struct LagTable {
  std::vector<double> lag_time, tau;
  std::size_t blocks = 0;
  // [component][lag] and [component][block][lag]; component 0 xx (instantaneous), 1 yy.
  std::vector<double> msd[2];
  std::vector<std::vector<double>> block_msd[2];
  bool empty() const { return lag_time.empty(); }
};
// Reads layer_control_msd.dat (InputError when malformed).
LagTable read_lag_table(const std::filesystem::path& file);

// One homogeneous run as a node of the references.
struct ReferenceNode {
  std::string run;
  double phi = claim_nan, T = claim_nan, T_ci95 = claim_nan, shear_rate = claim_nan, student_t = claim_nan;
  // Whole cell: D_yy, D_xx and their intercept forms (value, ci95).
  ClaimEstimate D_yy, D_xx, D_yy_intercept, D_xx_intercept;
  // The whole-cell D/(d sqrt T) of diffusion.json: its interval comes from per-block ratios, so it
  // holds T's noise and its covariance with D.
  ClaimEstimate yy_sqrtT, xx_sqrtT;
  LagTable table;  // empty without a layer control
};

// The layer-piece D (component 0 xx, 1 yy) of a node refitted over the lags with
// tau_lo <= tau <= tau_hi: value and standard error (from the blocks); NaN with fewer than 3 lags.
struct NodeFit {
  double D = claim_nan, se = claim_nan;
};
NodeFit layer_piece_fit(const ReferenceNode& node, int component, double tau_lo, double tau_hi, FitForm f);

// A reference's value at a point (see the top of this file).
struct ReferenceAt {
  bool ok = false;
  double H = claim_nan;
  double var_lnH = claim_nan;
  // The noise sources the value depends on: index, d ln H / d ln(source), relative standard
  // error of the source (sources: the nodes, then the level factor).
  std::vector<std::size_t> source;
  std::vector<double> weight, se_rel;
};

struct Reference {
  enum class Kind { whole_cell, layer_pieces, level } kind = Kind::whole_cell;
  std::string id;           // wc10, wc20, lfl10, lfl20, g0_L10, g0_L20
  std::string description;
  std::vector<ReferenceNode> nodes;  // sorted by phi
  // level: the reference it scales, and ln(factor) with its standard error per quantity and fit
  // form ([quantity][fit form]).
  std::shared_ptr<const Reference> base;
  double ln_factor[4][2] = {};
  double ln_factor_se[4][2] = {};  // the factor's own noise (the g = 0 layers'), without the base's
  // d ln(factor) / d ln(base source s) ([quantity][fit form][s]): the factor is measured against
  // the base curve, so the base's noise partly cancels in base x factor.
  std::vector<double> ln_factor_weight[4][2];
  std::vector<double> ln_factor_source_se[4][2];  // the base sources' relative standard errors
  nlohmann::json level_from = nullptr;  // what the factor was measured on
  std::size_t sources() const;
  // The value for point p; layer_pieces takes the window [p.tau_lo, p.tau_hi].
  ReferenceAt at(const ScaledPoint& p, Quantity q, FitForm f) const;
  // The same at a phi over a given window of rescaled lags (the curves drawn in Figs. 3, 4).
  ReferenceAt at_phi(double phi, double tau_lo, double tau_hi, Quantity q, FitForm f) const;
  bool usable() const;  // at least two nodes with values (or a usable base)
};

// Nodes from homogeneous run folders: diffusion.json, and layer_control.json with
// layer_control_msd.dat where present.
std::vector<ReferenceNode> read_reference_nodes(const std::vector<std::filesystem::path>& dirs);

// The offset ln(S_i / S_ref(phi_i)) of a set of points from a reference, averaged: over the
// points of each run, then over the runs. The standard error of a run's mean is the larger of
// the layers' own errors combined as independent and the scatter of its layers; runs are
// independent; the reference's own noise is added in quadrature. `value`/`ci95` (ci95 = 1.96 se).
struct Offset {
  ClaimEstimate estimate;
  std::size_t points = 0, runs = 0, outside_range = 0;
  double own_se = claim_nan;           // the layers' part of the standard error
  std::vector<double> source_weight;   // d value / d ln(reference source s)
  std::vector<double> source_se_rel;   // the sources' relative standard errors
};
Offset mean_offset(const Reference& ref, const std::vector<ScaledPoint>& points, Quantity q, FitForm f);

// One point value and its noise terms for the mean statistics below.
struct PointTerms {
  std::vector<double> value;
  std::vector<std::string> cluster;
  // The measurement noise of each value (first order, from the blocks of its run): var(e_i) of
  // e_i = r^2 - v is 4 r^2 v + 2 v^2 (the power rule's noise share).
  std::vector<double> noise_var;
  std::vector<std::vector<double>> grad_se;  // [point][source]: d value / d ln source * se_rel
  std::size_t outside_range = 0;
};
// e_i = r_i^2 - var(r_i) of every selected point against the reference (claims.hpp).
PointTerms excess_terms(const Reference& ref, const std::vector<ScaledPoint>& points, Quantity q, FitForm f,
                        const std::vector<bool>& selected);
// e_i(gdot) - e_i(T) of every selected point, the two quantities of one component.
PointTerms collapse_terms(const Reference& ref, const std::vector<ScaledPoint>& points, Quantity by_gdot,
                          Quantity by_T, FitForm f, const std::vector<bool>& selected);
// Mean with a cluster-robust interval plus the shared noise of the reference in quadrature.
ClaimEstimate mean_of_terms(const PointTerms& t);
// Mean of a minus mean of b, cluster-robust, plus the shared noise of the difference.
ClaimEstimate difference_of_terms(const PointTerms& a, const PointTerms& b);

// The measurement-noise variance of mean_of_terms (of difference_of_terms: a and b), and
// its share of the statistic's variance.
double noise_variance_of_mean(const PointTerms& t);
double noise_variance_of_difference(const PointTerms& a, const PointTerms& b);

}  // namespace granular_analysis
