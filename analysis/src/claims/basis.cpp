#include "granular_analysis/claims/basis.hpp"
#include "granular_analysis/core/common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "granular_analysis/claims/estimators.hpp"
#include "granular_analysis/core/cluster_robust.hpp"
#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/fit.hpp"
#include "granular_analysis/core/output.hpp"
#include "granular_analysis/core/statistics.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace granular_analysis {

namespace {


double json_number(const json& doc, std::initializer_list<const char*> path) {
  const json* node = &doc;
  for (const char* key : path) {
    if (!node->is_object() || !node->contains(key)) return nan;
    node = &(*node)[key];
  }
  return node->is_number() ? node->get<double>() : nan;
}

ClaimEstimate json_estimate(const json& doc, std::initializer_list<const char*> path) {
  const json* node = &doc;
  for (const char* key : path) {
    if (!node->is_object() || !node->contains(key)) return {};
    node = &(*node)[key];
  }
  return {json_number(*node, {"value"}), json_number(*node, {"ci95"})};
}

bool is_xx(Quantity q) { return q == Quantity::xx_gdot || q == Quantity::xx_sqrtT; }
bool is_temperature(Quantity q) { return q == Quantity::yy_sqrtT || q == Quantity::xx_sqrtT; }
std::size_t fit_index(FitForm f) { return f == FitForm::origin ? 0 : 1; }
std::size_t quantity_index(Quantity q) { return static_cast<std::size_t>(q); }

// D of a node over its window, scaled as the quantity asks (gdot imposed, T of the whole cell).
struct NodeValue {
  double v = nan, se_rel = nan;
};

NodeValue node_value(const Reference& ref, const ReferenceNode& n, Quantity q, FitForm f, double tau_lo,
                     double tau_hi) {
  double D = nan, se = nan;
  if (ref.kind == Reference::Kind::layer_pieces) {
    const NodeFit fit = layer_piece_fit(n, is_xx(q) ? 0 : 1, tau_lo, tau_hi, f);
    D = fit.D;
    se = fit.se;
  } else {
    const ClaimEstimate e = f == FitForm::origin ? (is_xx(q) ? n.D_xx : n.D_yy)
                                                 : (is_xx(q) ? n.D_xx_intercept : n.D_yy_intercept);
    D = e.value;
    se = standard_error(e, n.student_t);
    // The whole cell's D/(d sqrt T) as diffusion.json gives it (its interval from the blocks' ratios).
    const ClaimEstimate& scaled = is_xx(q) ? n.xx_sqrtT : n.yy_sqrtT;
    if (f == FitForm::origin && is_temperature(q) && scaled.value > 0.0 && std::isfinite(scaled.ci95))
      return {scaled.value, standard_error(scaled, n.student_t) / scaled.value};
  }
  if (!(D > 0.0) || !std::isfinite(se)) return {};
  const double scale = is_temperature(q) ? 1.0 / (d * std::sqrt(n.T)) : 1.0 / (n.shear_rate * d * d);
  return {D * scale, se / D};
}

}  // namespace

const char* quantity_name(Quantity q) {
  switch (q) {
    case Quantity::yy_gdot: return "D_yy_over_gdot_d2";
    case Quantity::xx_gdot: return "D_xx_over_gdot_d2";
    case Quantity::yy_sqrtT: return "D_yy_over_d_sqrtT";
    case Quantity::xx_sqrtT: return "D_xx_over_d_sqrtT";
  }
  return "";
}

ScaledComponent member_of(Quantity q) {
  switch (q) {
    case Quantity::yy_gdot: return &ScaledPoint::yy_gdot;
    case Quantity::xx_gdot: return &ScaledPoint::xx_gdot;
    case Quantity::yy_sqrtT: return &ScaledPoint::yy_sqrtT;
    case Quantity::xx_sqrtT: return &ScaledPoint::xx_sqrtT;
  }
  return &ScaledPoint::yy_gdot;
}

ClaimEstimate scaled_value(const ScaledPoint& p, Quantity q, FitForm f) {
  const ClaimEstimate& e = p.*member_of(q);
  if (f == FitForm::origin) return e;
  const ClaimEstimate& D = is_xx(q) ? p.D_xx : p.D_yy;
  const ClaimEstimate& Di = is_xx(q) ? p.D_xx_intercept : p.D_yy_intercept;
  if (!(D.value > 0.0) || !(Di.value > 0.0)) return {};
  const double v = e.value * Di.value / D.value;
  return {v, v * Di.ci95 / Di.value};
}

LagTable read_lag_table(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "cannot open the per-lag table");
  LagTable t;
  std::string line;
  const std::regex blocks_re(R"(\(B = ([0-9]+) blocks\))");
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      std::smatch m;
      if (std::regex_search(line, m, blocks_re)) t.blocks = std::stoul(m[1]);
      continue;
    }
    if (t.blocks == 0) throw InputError(file, "no '(B = <n> blocks)' in the header");
    std::istringstream row(line);
    double lag_frames = 0, lag_time = 0, tau = 0, pairs = 0;
    row >> lag_frames >> lag_time >> tau >> pairs;
    std::vector<double> v(3 * (t.blocks + 1));
    for (double& x : v) row >> x;
    if (!row) throw InputError(file, fmt::format("a row with fewer than {} columns: {}", 4 + v.size(), line));
    t.lag_time.push_back(lag_time);
    t.tau.push_back(tau);
    // Columns: xx_instantaneous (window, blocks), xx_time_averaged (...), yy (...).
    for (int c = 0; c < 2; ++c) {
      const std::size_t first = c == 0 ? 0 : 2 * (t.blocks + 1);
      t.msd[c].push_back(v[first]);
      t.block_msd[c].resize(t.blocks);
      for (std::size_t b = 0; b < t.blocks; ++b) t.block_msd[c][b].push_back(v[first + 1 + b]);
    }
  }
  if (t.lag_time.empty()) throw InputError(file, "no lag in the per-lag table");
  return t;
}

NodeFit layer_piece_fit(const ReferenceNode& node, int component, double tau_lo, double tau_hi, FitForm f) {
  const LagTable& t = node.table;
  if (t.empty() || !std::isfinite(tau_lo) || !std::isfinite(tau_hi)) return {};
  // The table must cover the window: the first lag at most one lag step above tau_lo, the last at
  // most one below tau_hi (a table that stops short would fit a shorter window silently).
  const double step = t.tau.size() > 1 ? t.tau[1] - t.tau[0] : 0.0;
  if (t.tau.front() > tau_lo + step + 1e-9 || t.tau.back() < tau_hi - step - 1e-9) return {};
  std::vector<double> times, msd;
  std::vector<std::vector<double>> blocks(t.blocks);
  for (std::size_t j = 0; j < t.tau.size(); ++j) {
    if (t.tau[j] < tau_lo - 1e-9 || t.tau[j] > tau_hi + 1e-9) continue;
    times.push_back(t.lag_time[j]);
    msd.push_back(t.msd[component][j]);
    for (std::size_t b = 0; b < t.blocks; ++b) blocks[b].push_back(t.block_msd[component][b][j]);
  }
  if (times.size() < 3) return {};
  const MsdFit fit = fit_msd(times, msd, blocks, false);
  const double D = f == FitForm::origin ? fit.D : fit.D_intercept_form;
  const std::vector<double>& per_block = f == FitForm::origin ? fit.D_blocks : fit.D_intercept_form_blocks;
  if (per_block.size() != t.blocks || t.blocks < 2) return {};
  return {D, ci95_of_blocks(per_block) / student_t_975(t.blocks - 1)};
}

std::size_t Reference::sources() const {
  return kind == Kind::level ? base->sources() + 1 : nodes.size();
}

bool Reference::usable() const {
  if (kind == Kind::level)
    return base && base->usable() && std::isfinite(ln_factor[0][0]) && std::isfinite(ln_factor_se[0][0]);
  if (nodes.size() < 2) return false;
  if (kind == Kind::layer_pieces)
    return std::count_if(nodes.begin(), nodes.end(), [](const ReferenceNode& n) { return !n.table.empty(); }) >= 2;
  return true;
}

ReferenceAt Reference::at(const ScaledPoint& p, Quantity q, FitForm f) const {
  return at_phi(p.phi, p.tau_lo, p.tau_hi, q, f);
}

ReferenceAt Reference::at_phi(double phi, double tau_lo, double tau_hi, Quantity q, FitForm f) const {
  ReferenceAt r;
  if (kind == Kind::level) {
    const ReferenceAt b = base->at_phi(phi, tau_lo, tau_hi, q, f);
    if (!b.ok) return b;
    const double lnc = ln_factor[quantity_index(q)][fit_index(f)];
    const double se = ln_factor_se[quantity_index(q)][fit_index(f)];
    const std::vector<double>& lw = ln_factor_weight[quantity_index(q)][fit_index(f)];
    const std::vector<double>& lse = ln_factor_source_se[quantity_index(q)][fit_index(f)];
    if (!std::isfinite(lnc) || !std::isfinite(se)) return {};
    // ln H = ln H_base(phi) + ln(factor): per base source, its weight in ln H_base(phi) plus its
    // weight in ln(factor) (negative: the factor is measured against the same curve).
    const std::size_t S = base->sources();
    std::vector<double> w(S, 0.0), se_rel(S, 0.0);
    for (std::size_t k = 0; k < b.source.size(); ++k) {
      w[b.source[k]] += b.weight[k];
      se_rel[b.source[k]] = b.se_rel[k];
    }
    for (std::size_t s2 = 0; s2 < S && s2 < lw.size(); ++s2) {
      w[s2] += lw[s2];
      if (lw[s2] != 0.0 && se_rel[s2] == 0.0 && s2 < lse.size()) se_rel[s2] = lse[s2];
    }
    r.ok = true;
    r.H = b.H * std::exp(lnc);
    r.var_lnH = se * se;
    for (std::size_t s2 = 0; s2 < S; ++s2) {
      if (w[s2] == 0.0) continue;
      r.var_lnH += w[s2] * w[s2] * se_rel[s2] * se_rel[s2];
      r.source.push_back(s2);
      r.weight.push_back(w[s2]);
      r.se_rel.push_back(se_rel[s2]);
    }
    r.source.push_back(S);
    r.weight.push_back(1.0);
    r.se_rel.push_back(se);
    return r;
  }
  // The nodes that have a value for this quantity and window, by phi.
  std::vector<std::size_t> idx;
  std::vector<NodeValue> values;
  for (std::size_t j = 0; j < nodes.size(); ++j) {
    const NodeValue v = node_value(*this, nodes[j], q, f, tau_lo, tau_hi);
    if (std::isfinite(v.v) && std::isfinite(nodes[j].phi)) {
      idx.push_back(j);
      values.push_back(v);
    }
  }
  const std::size_t n = idx.size();
  if (n < 2 || !std::isfinite(phi) || phi < nodes[idx.front()].phi || phi > nodes[idx.back()].phi) return r;
  std::size_t k = 1;
  while (k + 1 < n && nodes[idx[k]].phi < phi) ++k;
  const std::size_t j = k - 1;
  const double w = (phi - nodes[idx[j]].phi) / (nodes[idx[k]].phi - nodes[idx[j]].phi);
  const double vj = values[j].v, vk = values[k].v;
  r.H = (1.0 - w) * vj + w * vk;
  const double a = (1.0 - w) * vj / r.H, b = w * vk / r.H;  // d ln H / d ln v
  r.var_lnH = a * a * values[j].se_rel * values[j].se_rel + b * b * values[k].se_rel * values[k].se_rel;
  r.source = {idx[j], idx[k]};
  r.weight = {a, b};
  r.se_rel = {values[j].se_rel, values[k].se_rel};
  r.ok = r.H > 0.0;
  return r;
}

std::vector<ReferenceNode> read_reference_nodes(const std::vector<fs::path>& dirs) {
  std::vector<ReferenceNode> nodes;
  for (const fs::path& dir : dirs) {
    const json doc = read_json(dir / "diffusion.json");
    if (doc.value("flow", std::string()) != "homogeneous_shear")
      throw InputError(dir / "diffusion.json", "not a homogeneous-shear analysis");
    ReferenceNode n;
    n.run = dir.filename().string();
    n.phi = json_number(doc, {"phi"});
    n.T = json_number(doc, {"T"});
    n.T_ci95 = json_number(doc, {"T_ci95"});
    n.shear_rate = json_number(doc, {"shear_rate"});
    n.student_t = json_number(doc, {"statistics", "student_t"});
    n.D_yy = json_estimate(doc, {"D", "yy"});
    n.D_xx = json_estimate(doc, {"D", "xx"});
    n.D_yy_intercept = json_estimate(doc, {"D", "yy", "intercept_form"});
    n.D_xx_intercept = json_estimate(doc, {"D", "xx", "intercept_form"});
    n.yy_sqrtT = json_estimate(doc, {"D", "yy", "D_over_d_sqrtT"});
    n.xx_sqrtT = json_estimate(doc, {"D", "xx", "D_over_d_sqrtT"});
    if (fs::exists(dir / "layer_control_msd.dat")) n.table = read_lag_table(dir / "layer_control_msd.dat");
    nodes.push_back(std::move(n));
  }
  std::ranges::stable_sort(nodes, [](const ReferenceNode& a, const ReferenceNode& b) { return a.phi < b.phi; });
  return nodes;
}

Offset mean_offset(const Reference& ref, const std::vector<ScaledPoint>& points, Quantity q, FitForm f) {
  Offset out;
  std::map<std::string, std::vector<std::pair<double, double>>> by_run;  // r_i, se_i
  // Per run, the summed d r_i / d ln(source) and the sources' relative errors.
  const std::size_t S = ref.sources();
  std::map<std::string, std::vector<double>> run_weight;
  std::vector<double> source_se(S, 0.0);
  for (const ScaledPoint& p : points) {
    const ClaimEstimate e = scaled_value(p, q, f);
    if (!(e.value > 0.0) || !std::isfinite(e.ci95)) continue;
    const ReferenceAt at = ref.at(p, q, f);
    if (!at.ok) {
      ++out.outside_range;
      continue;
    }
    const double se = standard_error(e, p.student_t) / e.value;
    by_run[p.cluster].emplace_back(std::log(e.value / at.H), se);
    std::vector<double>& w = run_weight[p.cluster];
    w.resize(S, 0.0);
    for (std::size_t s = 0; s < at.source.size(); ++s) {
      w[at.source[s]] -= at.weight[s];
      source_se[at.source[s]] = std::max(source_se[at.source[s]], at.se_rel[s]);
    }
    ++out.points;
  }
  if (out.points == 0) return out;
  // The statistic is the mean over runs of the mean over a run's layers: so are its weights.
  out.source_weight.assign(S, 0.0);
  for (const auto& [run, w] : run_weight)
    for (std::size_t s = 0; s < S; ++s)
      out.source_weight[s] += w[s] / static_cast<double>(by_run[run].size()) / static_cast<double>(run_weight.size());
  out.source_se_rel = source_se;
  std::vector<double> shared(S, 0.0);
  for (std::size_t s = 0; s < S; ++s) shared[s] = out.source_weight[s] * source_se[s];
  double sum = 0.0, var = 0.0;
  for (const auto& [run, rs] : by_run) {
    const double n = static_cast<double>(rs.size());
    double m = 0.0, own = 0.0;
    for (const auto& [r, se] : rs) {
      m += r / n;
      own += se * se / (n * n);
    }
    double scatter = 0.0;
    if (rs.size() > 1) {
      for (const auto& [r, se] : rs) scatter += (r - m) * (r - m);
      scatter /= (n - 1.0) * n;
    }
    sum += m;
    var += std::max(own, scatter);
  }
  const double R = static_cast<double>(by_run.size());
  double shared_var = 0.0;
  for (const double g : shared) shared_var += g * g;
  out.runs = by_run.size();
  out.own_se = std::sqrt(var / (R * R));
  out.estimate = {sum / R, estimators::z975 * std::sqrt(var / (R * R) + shared_var)};
  return out;
}

PointTerms excess_terms(const Reference& ref, const std::vector<ScaledPoint>& points, Quantity q, FitForm f,
                        const std::vector<bool>& selected) {
  PointTerms t;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!selected.empty() && !selected[i]) continue;
    const ScaledPoint& p = points[i];
    const ClaimEstimate e = scaled_value(p, q, f);
    if (!(e.value > 0.0) || !std::isfinite(e.ci95) || !std::isfinite(p.phi)) continue;
    const ReferenceAt at = ref.at(p, q, f);
    if (!at.ok) {
      ++t.outside_range;
      continue;
    }
    const double se = standard_error(e, p.student_t);
    const double r = std::log(e.value / at.H);
    const double v = se * se / (e.value * e.value);
    t.value.push_back(r * r - (v + at.var_lnH));
    t.noise_var.push_back(4.0 * r * r * v + 2.0 * v * v);
    t.cluster.push_back(p.cluster);
    std::vector<double> g(ref.sources(), 0.0);
    for (std::size_t s = 0; s < at.source.size(); ++s) g[at.source[s]] += -2.0 * r * at.weight[s] * at.se_rel[s];
    t.grad_se.push_back(std::move(g));
  }
  return t;
}

PointTerms collapse_terms(const Reference& ref, const std::vector<ScaledPoint>& points, Quantity by_gdot,
                          Quantity by_T, FitForm f, const std::vector<bool>& selected) {
  PointTerms t;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!selected.empty() && !selected[i]) continue;
    const ScaledPoint& p = points[i];
    const ClaimEstimate eg = scaled_value(p, by_gdot, f), eT = scaled_value(p, by_T, f);
    if (!(eg.value > 0.0) || !(eT.value > 0.0) || !std::isfinite(eg.ci95) || !std::isfinite(eT.ci95)) continue;
    const ReferenceAt ag = ref.at(p, by_gdot, f), aT = ref.at(p, by_T, f);
    if (!ag.ok || !aT.ok) {
      ++t.outside_range;
      continue;
    }
    const double seg = standard_error(eg, p.student_t), seT = standard_error(eT, p.student_t);
    const double rg = std::log(eg.value / ag.H), rT = std::log(eT.value / aT.H);
    const double xg = rg * rg - (seg * seg / (eg.value * eg.value) + ag.var_lnH);
    const double xT = rT * rT - (seT * seT / (eT.value * eT.value) + aT.var_lnH);
    t.value.push_back(xg - xT);
    // The two scalings share the layer's D: their errors in ln are taken as fully correlated up to
    // the smaller variance (first order).
    const double vg = seg * seg / (eg.value * eg.value), vT = seT * seT / (eT.value * eT.value);
    const double c = std::min(vg, vT);
    t.noise_var.push_back(std::max(0.0, 4.0 * rg * rg * vg + 4.0 * rT * rT * vT - 8.0 * rg * rT * c +
                                            2.0 * vg * vg + 2.0 * vT * vT - 4.0 * c * c));
    t.cluster.push_back(p.cluster);
    // Both curves come from the same runs' D: one error per source, moving both together.
    std::vector<double> gg(ref.sources(), 0.0), gT(ref.sources(), 0.0), se(ref.sources(), 0.0);
    for (std::size_t s = 0; s < ag.source.size(); ++s) {
      gg[ag.source[s]] += -2.0 * rg * ag.weight[s];
      se[ag.source[s]] = std::max(se[ag.source[s]], ag.se_rel[s]);
    }
    for (std::size_t s = 0; s < aT.source.size(); ++s) {
      gT[aT.source[s]] += -2.0 * rT * aT.weight[s];
      se[aT.source[s]] = std::max(se[aT.source[s]], aT.se_rel[s]);
    }
    std::vector<double> g(ref.sources(), 0.0);
    for (std::size_t s = 0; s < g.size(); ++s) g[s] = (gg[s] - gT[s]) * se[s];
    t.grad_se.push_back(std::move(g));
  }
  return t;
}

ClaimEstimate mean_of_terms(const PointTerms& t) {
  if (t.value.empty()) return {};
  double shared = 0.0;
  for (std::size_t s = 0; s < t.grad_se.front().size(); ++s) {
    double m = 0.0;
    for (const auto& g : t.grad_se) m += g[s];
    m /= static_cast<double>(t.value.size());
    shared += m * m;
  }
  return estimators::estimate_of(with_shared_noise(cr2_mean(t.value, t.cluster), std::sqrt(shared)));
}

ClaimEstimate difference_of_terms(const PointTerms& a, const PointTerms& b) {
  if (a.value.empty() || b.value.empty()) return {};
  const RobustEstimate c = cr2_difference(a.value, a.cluster, b.value, b.cluster);
  double shared = 0.0;
  const std::size_t S = a.grad_se.front().size();
  for (std::size_t s = 0; s < S; ++s) {
    double ma = 0.0, mb = 0.0;
    for (const auto& g : a.grad_se) ma += g[s];
    for (const auto& g : b.grad_se) mb += g[s];
    const double diff = ma / static_cast<double>(a.value.size()) - mb / static_cast<double>(b.value.size());
    shared += diff * diff;
  }
  return estimators::estimate_of(with_shared_noise(c, std::sqrt(shared)));
}

double noise_variance_of_mean(const PointTerms& t) {
  if (t.value.empty()) return nan;
  double v = 0.0;
  for (const double x : t.noise_var) v += x;
  const double n = static_cast<double>(t.value.size());
  return v / (n * n);
}

double noise_variance_of_difference(const PointTerms& a, const PointTerms& b) {
  return noise_variance_of_mean(a) + noise_variance_of_mean(b);
}

}  // namespace granular_analysis
