#pragma once
// The estimators the claims share (paper/methods.md sections 9 and 10): weighted slopes, ratios
// of estimates, the homogeneous curve of a scaled diffusivity and a layer's noise-corrected
// excess over it, cluster-robust means of point values. Used by the claims of every figure
// (claims/fig*_claims.cpp) and by the collapse statistics of claims.hpp.
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "granular_analysis/claims/claims.hpp"
#include "granular_analysis/core/cluster_robust.hpp"

namespace granular_analysis::estimators {

inline constexpr double z975 = 1.959963984540054;  // the standard normal's 97.5% point

// The claims' form of a clustered estimate (value, 95% half-width, degrees of freedom).
ClaimEstimate estimate_of(const RobustEstimate& r);

inline bool usable(const ClaimEstimate& e) { return std::isfinite(e.value) && std::isfinite(e.ci95); }

// Weighted least-squares slope of y against x with known standard errors of y; the interval
// is z_0.975 times the standard error of the slope.
ClaimEstimate weighted_slope(const std::vector<double>& x, const std::vector<double>& y,
                             const std::vector<double>& se);
// a / b with the first-order interval of a ratio of independent estimates.
ClaimEstimate ratio(const ClaimEstimate& a, const ClaimEstimate& b);

// The homogeneous curve of one scaled component: points with a positive value, sorted by phi.
struct Curve {
  std::vector<double> phi, value, se;
};
Curve curve_of(const std::vector<ScaledPoint>& homogeneous, ScaledComponent c);

// Per point: excess e_i and the derivative of e_i with respect to ln D_hom at every curve point.
struct Excess {
  bool counted = false;
  double e = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> gradient;  // d e_i / d ln(curve value j)
};
Excess excess_of(const Curve& curve, const ScaledPoint& p, ScaledComponent c);

// Interval of a mean of point values from clusters and a shared curve (delta method).
double combined_ci95(const std::vector<double>& values, const std::vector<std::string>& clusters,
                     const std::vector<double>& mean_gradient, const std::vector<double>& curve_se_rel);
std::vector<double> relative_se(const Curve& curve);

// The homogeneous run nearest phi (within 0.006), or nullptr.
const ScaledPoint* homogeneous_at(const std::vector<ScaledPoint>& homogeneous, double phi);

// Point values of one estimate (and their clusters) over the points that have it.
void collect(const std::vector<ScaledPoint>& points, const std::vector<bool>& selected,
             double (*value)(const ScaledPoint&), std::vector<double>& values,
             std::vector<std::string>& clusters);

// The points with |d grad T / T| above 0.5 (strong) or at most 0.5.
std::vector<bool> by_gradient(const std::vector<ScaledPoint>& points, bool strong);

// The plain mean of a value over the homogeneous points that have it (null: none).
nlohmann::json homogeneous_mean(const std::vector<ScaledPoint>& points, double (*value)(const ScaledPoint&));

// A part of a claim: the mean over the concave points (those `selected`, or all) of a value,
// with runs as clusters.
ClaimPart concave_mean_part(const ClaimInputs& in, const std::string& name,
                            double (*value)(const ScaledPoint&), const std::vector<bool>& selected,
                            const Threshold& threshold, const std::string& what);

}  // namespace granular_analysis::estimators
