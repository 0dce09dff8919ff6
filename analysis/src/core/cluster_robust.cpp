#include "granular_analysis/core/cluster_robust.hpp"

#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <map>

namespace granular_analysis {

namespace {

constexpr double no_value = std::numeric_limits<double>::quiet_NaN();

struct OlsFit {
  bool ok = false;
  Eigen::MatrixXd bread;  // (X'X)^{-1}
  Eigen::VectorXd residual, w;  // e = y - X beta; w = (X'X)^{-1} c
  double value = no_value;
};

OlsFit ols_fit(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const Eigen::VectorXd& c) {
  OlsFit f;
  if (X.rows() <= X.cols() || X.cols() == 0) return f;
  const Eigen::MatrixXd XtX = X.transpose() * X;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(XtX);
  if (lu.rank() < XtX.cols()) return f;
  f.bread = lu.inverse();
  const Eigen::VectorXd beta = f.bread * (X.transpose() * y);
  f.residual = y - X * beta;
  f.w = f.bread * c;
  f.value = c.dot(beta);
  f.ok = std::isfinite(f.value);
  return f;
}

std::vector<std::vector<Eigen::Index>> cluster_members(const std::vector<std::size_t>& cluster) {
  std::size_t G = 0;
  for (const std::size_t c : cluster) G = std::max(G, c + 1);
  std::vector<std::vector<Eigen::Index>> out(G);
  for (std::size_t i = 0; i < cluster.size(); ++i) out[cluster[i]].push_back(static_cast<Eigen::Index>(i));
  std::erase_if(out, [](const auto& m) { return m.empty(); });
  return out;
}

Eigen::MatrixXd cluster_rows(const Eigen::MatrixXd& M, const std::vector<Eigen::Index>& idx) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(idx.size()), M.cols());
  for (std::size_t k = 0; k < idx.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = M.row(idx[k]);
  return out;
}

// (I - H_cc)^{-1/2} by its eigenvectors; directions with no residual left (an eigenvalue of
// zero: a cluster's own fixed effect) get 0, the Moore-Penrose form.
Eigen::MatrixXd cr2_adjustment(const Eigen::MatrixXd& B) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(B);
  Eigen::VectorXd s = eig.eigenvalues();
  for (Eigen::Index k = 0; k < s.size(); ++k) s[k] = s[k] > 1e-10 ? 1.0 / std::sqrt(s[k]) : 0.0;
  return eig.eigenvectors() * s.asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

double student_t_975_real(double dof) {
  if (!(dof > 0.0)) return no_value;
  if (!std::isfinite(dof) || dof > 1e7) return 1.959963984540054;
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), 0.975);
}

namespace {

RobustEstimate cr2_with_terms(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                              const std::vector<std::size_t>& cluster, const Eigen::VectorXd& contrast,
                              std::vector<std::pair<std::size_t, double>>* terms) {
  RobustEstimate r;
  r.points = static_cast<std::size_t>(X.rows());
  const OlsFit f = ols_fit(X, y, contrast);
  if (!f.ok) return r;
  r.value = f.value;
  const auto groups = cluster_members(cluster);
  r.clusters = groups.size();
  if (groups.size() < min_clusters) return r;
  const Eigen::Index n = X.rows();
  const Eigen::MatrixXd H = X * f.bread * X.transpose();
  Eigen::MatrixXd Gm(n, static_cast<Eigen::Index>(groups.size()));
  double V = 0.0;
  for (std::size_t s = 0; s < groups.size(); ++s) {
    const auto& idx = groups[s];
    const auto m = static_cast<Eigen::Index>(idx.size());
    Eigen::MatrixXd Hss(m, m);
    for (Eigen::Index a = 0; a < m; ++a)
      for (Eigen::Index b = 0; b < m; ++b) Hss(a, b) = H(idx[a], idx[b]);
    const Eigen::MatrixXd A = cr2_adjustment(Eigen::MatrixXd::Identity(m, m) - Hss);
    Eigen::VectorXd es(m);
    for (Eigen::Index a = 0; a < m; ++a) es[a] = f.residual[idx[a]];
    const Eigen::VectorXd q = A * (cluster_rows(X, idx) * f.w);  // A_s X_s (X'X)^{-1} c
    const double v = q.dot(es);
    V += v * v;
    if (terms) terms->emplace_back(static_cast<std::size_t>(idx.front()), v * v);
    // g_s = (I - H)[:, s] q: the linear map from the errors to this cluster's term.
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    for (Eigen::Index a = 0; a < m; ++a) {
      g[idx[a]] += q[a];
      g -= H.col(idx[a]) * q[a];
    }
    Gm.col(static_cast<Eigen::Index>(s)) = g;
  }
  const Eigen::MatrixXd GtG = Gm.transpose() * Gm;
  const double tr = GtG.trace();
  const double tr2 = GtG.squaredNorm();
  r.se = std::sqrt(V);
  r.dof = tr2 > 0.0 ? tr * tr / tr2 : no_value;
  r.ci95 = student_t_975_real(r.dof) * r.se;
  return r;
}

}  // namespace

RobustEstimate cr2_contrast(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                            const std::vector<std::size_t>& cluster, const Eigen::VectorXd& contrast) {
  return cr2_with_terms(X, y, cluster, contrast, nullptr);
}

RobustEstimate cr1_contrast(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                            const std::vector<std::size_t>& cluster, const Eigen::VectorXd& contrast) {
  RobustEstimate r;
  r.points = static_cast<std::size_t>(X.rows());
  const OlsFit f = ols_fit(X, y, contrast);
  if (!f.ok) return r;
  r.value = f.value;
  const auto groups = cluster_members(cluster);
  r.clusters = groups.size();
  if (groups.size() < 2) return r;
  double V = 0.0;
  for (const auto& idx : groups) {
    double v = 0.0;
    for (const Eigen::Index i : idx) v += X.row(i).dot(f.w) * f.residual[i];
    V += v * v;
  }
  const double G = static_cast<double>(groups.size());
  r.se = std::sqrt(V * G / (G - 1.0));
  r.dof = G - 1.0;
  r.ci95 = student_t_975_real(r.dof) * r.se;
  return r;
}

std::vector<std::size_t> cluster_indices(const std::vector<std::string>& labels) {
  std::map<std::string, std::size_t> index;
  std::vector<std::size_t> out;
  out.reserve(labels.size());
  for (const std::string& l : labels) out.push_back(index.try_emplace(l, index.size()).first->second);
  return out;
}

RobustEstimate cr2_mean(const std::vector<double>& values, const std::vector<std::string>& clusters) {
  const auto n = static_cast<Eigen::Index>(values.size());
  if (n == 0) return {};
  const Eigen::MatrixXd X = Eigen::MatrixXd::Ones(n, 1);
  const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(values.data(), n);
  RobustEstimate r = cr2_contrast(X, y, cluster_indices(clusters), Eigen::VectorXd::Ones(1));
  if (n == 1) r.value = values.front();
  return r;
}

RobustEstimate cr2_difference(const std::vector<double>& a, const std::vector<std::string>& ca,
                              const std::vector<double>& b, const std::vector<std::string>& cb) {
  if (a.empty() || b.empty()) return {};
  const auto n = static_cast<Eigen::Index>(a.size() + b.size());
  Eigen::MatrixXd X = Eigen::MatrixXd::Ones(n, 2);
  Eigen::VectorXd y(n);
  std::vector<std::string> labels = ca;
  labels.insert(labels.end(), cb.begin(), cb.end());
  for (std::size_t i = 0; i < a.size(); ++i) y[static_cast<Eigen::Index>(i)] = a[i];
  for (std::size_t i = 0; i < b.size(); ++i) {
    y[static_cast<Eigen::Index>(a.size() + i)] = b[i];
    X(static_cast<Eigen::Index>(a.size() + i), 1) = 0.0;
  }
  Eigen::VectorXd c(2);
  c << 0.0, 1.0;
  std::vector<std::pair<std::size_t, double>> terms;
  const std::vector<std::size_t> clusters = cluster_indices(labels);
  RobustEstimate r = cr2_with_terms(X, y, clusters, c, &terms);
  // Every cluster in one group: the CR2 variance is the sum of the two groups' parts, and its
  // degrees of freedom Welch-Satterthwaite's from those parts and the groups' cluster counts.
  std::map<std::size_t, int> group_of;
  bool nested = true;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const int gi = i < a.size() ? 1 : 0;
    const auto [it, fresh] = group_of.emplace(clusters[i], gi);
    if (!fresh && it->second != gi) nested = false;
  }
  if (nested && std::isfinite(r.se) && !terms.empty()) {
    double V[2] = {0.0, 0.0};
    double G[2] = {0.0, 0.0};
    for (const auto& [first, v2] : terms) {
      const int gi = group_of.at(clusters[first]);
      V[gi] += v2;
      G[gi] += 1.0;
    }
    if (G[0] >= 2.0 && G[1] >= 2.0 && V[0] + V[1] > 0.0) {
      r.dof = (V[0] + V[1]) * (V[0] + V[1]) / (V[0] * V[0] / (G[0] - 1.0) + V[1] * V[1] / (G[1] - 1.0));
      r.ci95 = student_t_975_real(r.dof) * r.se;
    }
  }
  if (!std::isfinite(r.value)) {
    double ma = 0.0, mb = 0.0;
    for (const double v : a) ma += v / static_cast<double>(a.size());
    for (const double v : b) mb += v / static_cast<double>(b.size());
    r.value = ma - mb;
  }
  return r;
}

RobustEstimate cr2_slope(const std::vector<double>& x, const std::vector<double>& y,
                         const std::vector<std::string>& clusters, const std::vector<std::string>& groups,
                         bool within) {
  const auto n = static_cast<Eigen::Index>(x.size());
  if (n < 3) return {};
  const std::vector<std::size_t> g = cluster_indices(within ? groups : std::vector<std::string>(x.size(), "all"));
  std::size_t G = 0;
  for (const std::size_t k : g) G = std::max(G, k + 1);
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(G) + 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    X(i, 0) = x[static_cast<std::size_t>(i)];
    X(i, static_cast<Eigen::Index>(g[static_cast<std::size_t>(i)]) + 1) = 1.0;
  }
  Eigen::VectorXd c = Eigen::VectorXd::Zero(X.cols());
  c[0] = 1.0;
  return cr2_contrast(X, Eigen::Map<const Eigen::VectorXd>(y.data(), n), cluster_indices(clusters), c);
}

RobustEstimate with_shared_noise(const RobustEstimate& e, double shared_se) {
  RobustEstimate r = e;
  if (!(shared_se > 0.0)) return r;
  if (!std::isfinite(e.se)) return r;
  const double v = e.se * e.se + shared_se * shared_se;
  r.se = std::sqrt(v);
  r.dof = e.se > 0.0 && std::isfinite(e.dof) ? v * v / (e.se * e.se * e.se * e.se / e.dof)
                                             : std::numeric_limits<double>::infinity();
  r.ci95 = student_t_975_real(r.dof) * r.se;
  return r;
}

}  // namespace granular_analysis
