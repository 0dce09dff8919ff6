#pragma once
// The one interval of every clustered statistic (paper/methods.md, section 9, "Intervals"): a
// linear contrast of ordinary least squares with the cluster-robust variance CR2 (Bell and
// McCaffrey's bias-reduced sandwich: each cluster's residuals scaled by (I - H_cc)^{-1/2}) and
// its Satterthwaite degrees of freedom under a working model of independent, equal-variance
// errors (Bell and McCaffrey 2002; Imbens and Kolesar 2016; Pustejovsky and Tipton 2018), or
// Welch-Satterthwaite's for a difference of two groups of whole clusters. With
// few, unequal clusters the classic CR1 variance with t_{G-1} undercovers (the coverage test in
// analysis/tests/test_cluster_robust.cpp); CR2 with these degrees of freedom covers to within a
// point of nominal on the archive's cluster structures.
//
// A mean, a difference of two group means and a slope (pooled, or within clusters with their
// fixed effects absorbed) are the contrasts the claims use; a noise every point shares (a
// reference curve's) adds in quadrature with infinite degrees of freedom (Welch-Satterthwaite).
#include <Eigen/Dense>

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace granular_analysis {

// Two-sided 95% point of Student's t for real degrees of freedom (the normal one for infinite).
double student_t_975_real(double dof);

struct RobustEstimate {
  double value = std::numeric_limits<double>::quiet_NaN();
  double se = std::numeric_limits<double>::quiet_NaN();
  double dof = std::numeric_limits<double>::quiet_NaN();  // Bell-McCaffrey (infinite: none estimated)
  double ci95 = std::numeric_limits<double>::quiet_NaN();  // t_{dof, 0.975} se
  std::size_t clusters = 0;
  std::size_t points = 0;
};

// Fewer clusters give no interval: with two, the variance rests on one number (one degree of
// freedom) that can come out near zero by chance, and no shared noise added to it can be weighed.
inline constexpr std::size_t min_clusters = 3;

// c'beta of y = X beta + e by least squares, with the CR2 variance over the clusters (cluster[i]
// in 0..G-1) and the Bell-McCaffrey degrees of freedom. NaN interval with fewer than
// min_clusters clusters or a singular design.
RobustEstimate cr2_contrast(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                            const std::vector<std::size_t>& cluster, const Eigen::VectorXd& contrast);

// Cluster labels as indices 0..G-1 in order of first appearance.
std::vector<std::size_t> cluster_indices(const std::vector<std::string>& labels);

// The mean of the values.
RobustEstimate cr2_mean(const std::vector<double>& values, const std::vector<std::string>& clusters);
// Mean of a minus mean of b (regression on a group indicator); where every cluster lies in one
// group, the degrees of freedom are Welch-Satterthwaite's from the groups' parts of the CR2 variance.
RobustEstimate cr2_difference(const std::vector<double>& a, const std::vector<std::string>& ca,
                              const std::vector<double>& b, const std::vector<std::string>& cb);
// Slope of y against x: pooled (one intercept), or within (an intercept per `groups` label,
// i.e. the slope of the departures from each group's own means). The clusters may be coarser
// than the groups (runs within one chain of preparation).
RobustEstimate cr2_slope(const std::vector<double>& x, const std::vector<double>& y,
                         const std::vector<std::string>& clusters, const std::vector<std::string>& groups,
                         bool within);

// The estimate with a shared noise of standard error `shared_se` (infinite degrees of freedom)
// added: se^2 = se_c^2 + shared_se^2, dof = se^4 / (se_c^4 / dof_c).
RobustEstimate with_shared_noise(const RobustEstimate& e, double shared_se);

// The former rule, kept for the coverage test only: CR1 variance G/(G-1) sum_c (X_c'e_c)^2 ... with
// t_{G-1}.
RobustEstimate cr1_contrast(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                            const std::vector<std::size_t>& cluster, const Eigen::VectorXd& contrast);

}  // namespace granular_analysis
