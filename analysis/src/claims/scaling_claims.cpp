#include "granular_analysis/claims/scaling_claims.hpp"
#include "granular_analysis/core/common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "granular_analysis/core/cluster_robust.hpp"
#include "granular_analysis/core/statistics.hpp"
#include "scaling_choices.hpp"

namespace granular_analysis {

namespace scaling_choices {

using nlohmann::json;

json choice_json(const ScalingChoice& c, bool slope) {
  json j = {{"reference", c.reference},
            {"cell", c.cell},
            {"T", c.window_T ? "window" : "frame"},
            {"fit", c.fit == FitForm::origin ? "origin" : "intercept"},
            {"clusters", c.clusters}};
  j["flows"] = c.flows;
  if (slope) {
    j["layers"] = c.layers;
    j["estimator"] = c.estimator;
  } else {
    j["grouping"] = c.grouping;
  }
  return j;
}

bool near_g(double g, double target) { return std::abs(g - target) <= 1e-3 * target; }

std::vector<bool> grouping_mask(const std::vector<ScaledPoint>& pts, const std::string& grouping, bool strong) {
  std::vector<bool> out(pts.size(), false);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (grouping == "run_g") {
      const double g = pts[i].g;
      out[i] = std::isfinite(g) && (strong ? g >= 3e-6 * (1.0 - 1e-3) : g <= 1e-6 * (1.0 + 1e-3));
    } else {
      const double x = std::abs(pts[i].dgradT_over_T);
      out[i] = std::isfinite(x) && (strong ? x > 0.5 : x <= 0.5);
    }
  }
  return out;
}

std::vector<ScaledPoint> points_of(const ClaimInputs& in, const ScalingChoice& c) {
  std::vector<ScaledPoint> pts = c.cell == "L20" && in.basis ? in.basis->concave_L20 : in.concave;
  if (c.cell == "both" && in.basis) pts.insert(pts.end(), in.basis->concave_L20.begin(), in.basis->concave_L20.end());
  if (c.flows != "all") {
    std::erase_if(pts, [&](const ScaledPoint& p) {
      if (c.flows == "tier") return p.flows != "tier";
      if (c.flows == "design") return p.flows != "design";
      // The design flows run in both cells: the 20 d replications, or their 10 d twins.
      const bool wide = p.cluster.rfind("L20_", 0) == 0;
      return p.flows != "design" || p.twin.empty() || (c.flows == "design_L20") != wide;
    });
  }
  if (c.clusters == "chains")
    for (ScaledPoint& p : pts)
      if (!p.chain.empty()) p.cluster = p.chain;
  if (!c.window_T) return pts;
  for (ScaledPoint& p : pts) {
    const double r = p.sqrtT_ratio_window;
    for (ClaimEstimate* e : {&p.yy_sqrtT, &p.xx_sqrtT}) {
      e->value = std::isfinite(r) ? e->value * r : nan;
      e->ci95 = std::isfinite(r) ? e->ci95 * r : nan;
    }
    p.dgradT_over_T = p.dgradT_over_T_window;
  }
  return pts;
}

std::size_t run_count(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::vector<std::string> all = a;
  all.insert(all.end(), b.begin(), b.end());
  std::ranges::sort(all);
  return static_cast<std::size_t>(std::unique(all.begin(), all.end()) - all.begin());
}

ReferenceHolder reference_of(const ClaimInputs& in, const std::string& id) {
  ReferenceHolder h;
  if (in.basis) {
    h.ref = in.basis->find(id);
    return h;
  }
  if (id == "wc10") {
    h.own = whole_cell_reference(in.homogeneous, "wc10");
    if (h.own->usable()) h.ref = h.own.get();
  }
  return h;
}

bool has_cell(const ClaimInputs& in, const std::string& cell) {
  if (cell == "both") return has_cell(in, "L10") && has_cell(in, "L20");
  return cell == "L10" ? !in.concave.empty() : in.basis && !in.basis->concave_L20.empty();
}

// The headline: the paper's cell (20 d) where the tier has it, and the reference measured as the
// concave layers are (like for like: the layer code on homogeneous shear, each layer's own lag
// window), at 20 d where the tier has it; the whole-cell references where the tier has no layer
// control (the small tier).
ScalingChoice headline_choice(const ClaimInputs& in, const std::string& grouping) {
  ScalingChoice c;
  c.reference = "wc10";
  for (const char* id : {"lfl20", "lfl10", "wc20"})
    if (reference_of(in, id).ref) {
      c.reference = id;
      break;
    }
  c.cell = has_cell(in, "L20") ? "L20" : "L10";
  c.grouping = grouping;
  c.clusters = in.basis ? in.basis->headline_clusters : "runs";
  return c;
}

std::vector<std::pair<std::string, ScalingChoice>> alternatives(const ClaimInputs& in, const ScalingChoice& h,
                                                                const std::vector<std::string>& groupings,
                                                                const std::vector<std::string>& dimensions) {
  const auto wants = [&](const char* d) { return std::ranges::find(dimensions, d) != dimensions.end(); };
  std::vector<std::pair<std::string, ScalingChoice>> out;
  const auto cell_reference = [](const std::string& id, const std::string& cell) {
    return id == "g0" ? "g0_" + cell : id;
  };
  // reference_shape: the references that differ in their phi dependence, not only in level (a
  // statistic that no level moves, the slope, gives the g0 references' base again).
  const bool level_free = wants("reference_shape");
  if (wants("reference") || level_free)
    for (const std::string id : {"wc10", "wc20", "lfl10", "lfl20", "g0"}) {
      if (level_free && id == "g0") continue;
      ScalingChoice c = h;
      c.reference = cell_reference(id, c.cell);
      if (c.reference != h.reference && reference_of(in, c.reference).ref) out.emplace_back("reference", c);
    }
  // cell_both: the slope, which no level moves, also takes the runs of both cells together.
  if (wants("cell") || wants("cell_both"))
    for (const std::string cell : {"L10", "L20", "both"}) {
      if (cell == "both" && !wants("cell_both")) continue;
      ScalingChoice c = h;
      c.cell = cell;
      if (c.cell != h.cell && has_cell(in, cell)) {
        if (c.reference.rfind("g0_", 0) == 0) c.reference = "g0_" + cell;
        out.emplace_back("cell", c);
      }
    }
  if (wants("grouping"))
    for (const std::string& g : groupings) {
      ScalingChoice c = h;
      c.grouping = g;
      if (g != h.grouping) out.emplace_back("grouping", c);
    }
  if (wants("T")) {
    ScalingChoice t = h;
    t.window_T = !h.window_T;
    out.emplace_back("T", t);
  }
  if (wants("fit")) {
    ScalingChoice f = h;
    f.fit = FitForm::intercept;
    out.emplace_back("fit", f);
  }
  if (wants("clusters")) {
    ScalingChoice c = h;
    c.clusters = h.clusters == "runs" ? "chains" : "runs";
    out.emplace_back("clusters", c);
  }
  if (wants("layers"))
    for (const std::string l : {"all", "wall_side"}) {
      ScalingChoice c = h;
      c.layers = l;
      if (l != h.layers) out.emplace_back("layers", c);
    }
  // flows: the paper's cases alone, the design study's flows alone (a replication), and for the
  // slope the design flows' 20 d replications and their 10 d twins (the lateral size).
  if (wants("flows")) {
    const auto flow_choice = [&](const std::string& f) {
      ScalingChoice c = h;
      c.flows = f;
      if (f.rfind("design_L20", 0) == 0) c.cell = "both";
      return c;
    };
    const auto has = [&](const std::string& f) { return !points_of(in, flow_choice(f)).empty(); };
    if (has("design"))
      for (const std::string f : {"tier", "design", "design_L20", "design_L20_twins"}) {
        if (f.rfind("design_L20", 0) == 0 && (!wants("flows_L20") || !has(f))) continue;
        out.emplace_back("flows", flow_choice(f));
      }
  }
  if (wants("estimator"))
    for (const std::string e : {"pooled", "corrected"}) {
      ScalingChoice c = h;
      c.estimator = e;
      if (e != h.estimator) out.emplace_back("estimator", c);
    }
  return out;
}

json variant_json(const std::string& dimension, const ScalingChoice& c, const Evaluated& e, const Threshold& t,
                  const std::string& statistic, bool slope) {
  return {{"dimension", dimension},
          {"choice", choice_json(c, slope)},
          {"statistic", statistic},
          {"value", finite_or_null(e.statistic.value)},
          {"ci95", finite_or_null(e.statistic.ci95)},
          {"dof", finite_or_null(e.statistic.dof)},
          {"verdict", verdict(e.statistic, t)},
          {"points", e.points},
          {"points_other_group", e.points_other},
          {"runs", e.runs},
          {"outside_reference_range", e.outside_range},
          {"note", e.note}};
}

// What the alternatives do to the headline verdict. A decided headline "holds under every
// alternative", or "flips under" those with the opposite decided verdict, and "is not decided
// under" those left unresolved. An unresolved headline lists the alternatives that decide it.
json robustness_summary(const std::string& headline, const json& variants) {
  std::vector<std::string> flips, undecided, decided;
  for (const json& v : variants) {
    const std::string verdict_v = v["verdict"];
    if (verdict_v == headline) continue;
    const std::string dimension = v["dimension"];
    const std::string what = dimension + " " + v["choice"][dimension].get<std::string>();
    const std::string item = fmt::format("{} ({})", what, verdict_v);
    if (headline == "unresolved")
      decided.push_back(item);
    else if (verdict_v == "unresolved")
      undecided.push_back(item);
    else
      flips.push_back(item);
  }
  const auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  std::string summary;
  if (headline == "unresolved")
    summary = decided.empty() ? "undecided under every alternative" : "undecided at the headline; decided under " + join(decided);
  else if (flips.empty() && undecided.empty())
    summary = "holds under every alternative";
  else {
    if (!flips.empty()) summary = "flips under " + join(flips);
    if (!undecided.empty()) summary += (summary.empty() ? "holds where decided; " : "; ") + std::string("not decided under ") + join(undecided);
  }
  return {{"summary", summary}, {"flips", flips}, {"undecided", undecided}, {"decided_where_headline_is_not", decided}};
}

// Offsets of the near-homogeneous runs (g = 1e-7) from every reference: the level the
// departure statistics compare against.
json level_offsets(const ClaimInputs& in, const ScalingChoice& h, Quantity q) {
  json out = json::object();
  const std::vector<ScaledPoint> pts = points_of(in, h);
  std::vector<ScaledPoint> low;
  for (const ScaledPoint& p : pts)
    if (near_g(p.g, 1e-7)) low.push_back(p);
  for (const std::string& id : std::vector<std::string>{"wc10", "wc20", "lfl10", "lfl20", "g0_" + h.cell}) {
    const ReferenceHolder r = reference_of(in, id);
    if (!r.ref) continue;
    const Offset o = mean_offset(*r.ref, low, q, h.fit);
    out[id] = {{"mean_ln_ratio", finite_or_null(o.estimate.value)},
               {"ci95", finite_or_null(o.estimate.ci95)},
               {"points", o.points},
               {"runs", o.runs}};
  }
  return out;
}

double measure_strain_of(const ClaimInputs& in, const ScalingChoice& h) {
  // "both": the 10 d cells' strain (the 20 d cells' window carries as many layer pieces).
  return h.cell == "L20" && in.basis ? in.basis->concave_L20_measure_strain : in.concave_measure_strain;
}

json decide(const ClaimInputs& in, const ClaimText& text, const ScalingChoice& h, const Threshold& threshold,
            const std::string& statistic_name, const std::string& method,
            const std::function<Evaluated(const ScalingChoice&)>& evaluate, const std::vector<std::string>& groupings,
            const std::vector<std::string>& dimensions, json statistics, bool slope) {
  const Evaluated head = evaluate(h);
  std::vector<ClaimPart> parts;
  if (std::isfinite(head.statistic.value)) {
    ClaimPart part{statistic_name, head.statistic, threshold, method + "; " + head.note};
    part.variance = head.variance;
    parts.push_back(part);
  }
  json details = {{"headline_choice", choice_json(h, slope)},
                  {"headline_basis",
                   "the paper's 20 d cell for both flows where the tier has it (else the tier's 10 d cell), "
                   "the homogeneous reference measured as the layers are (lfl: the paper's layer "
                   "definition of D on homogeneous shear, each layer's own lag window; whole cell where the "
                   "tier has no layer control), the frame-local temperature, the fit through the origin and "
                   "runs as clusters (paper/methods.md, section 10)"},
                  {"points", head.points},
                  {"points_other_group", head.points_other},
                  {"runs", head.runs}};
  json j = claim_json(text, parts, in.tier, measure_strain_of(in, h), details);
  json variants = json::array();
  for (const auto& [dimension, c] : alternatives(in, h, groupings, dimensions))
    variants.push_back(variant_json(dimension, c, evaluate(c), threshold, statistic_name, slope));
  j["statistics"] = statistics;
  j["robustness"] = variants;
  j["robustness_summary"] = robustness_summary(j["verdict"].get<std::string>(), variants);
  return j;
}

}  // namespace scaling_choices

using namespace scaling_choices;

namespace {

// The statistic with every concave value of the chosen quantities scaled by exp(s): the
// reference's ln-level shifted by -s. Its change per unit shift, and the values at a 5% lower and
// higher level (the level of the reference is known to about that).
json level_sensitivity(const ClaimInputs& in, const ScalingChoice& h, const std::vector<Quantity>& shifted,
                       const std::function<ClaimEstimate(const ClaimInputs&)>& statistic) {
  const auto at = [&](double s) {
    ClaimInputs moved = in;
    ScalingBasis basis;
    if (in.basis) {
      basis = *in.basis;
      moved.basis = &basis;
    }
    std::vector<ScaledPoint>& pts = h.cell == "L20" && in.basis ? basis.concave_L20 : moved.concave;
    for (ScaledPoint& p : pts)
      for (const Quantity q : shifted) {
        ClaimEstimate& e = p.*member_of(q);
        e.value *= std::exp(s);
        e.ci95 *= std::exp(s);
      }
    return statistic(moved).value;
  };
  const double down = at(std::log(1.0 / 1.05)), up = at(std::log(1.05)), zero = at(0.0);
  return {{"per_unit_ln_level", finite_or_null((down - up) / (2.0 * std::log(1.05)))},
          {"reference_5pct_lower", finite_or_null(up)},
          {"reference_5pct_higher", finite_or_null(down)},
          {"headline", finite_or_null(zero)},
          {"quantities", [&] {
             json q = json::array();
             for (const Quantity x : shifted) q.push_back(quantity_name(x));
             return q;
           }()},
          {"note", "the statistic with the reference's level moved by 5% either way (its level is known to about "
                   "that): a collapse statistic compares levels, so a level error of that size moves it"}};
}

}  // namespace

const Reference* ScalingBasis::find(std::string_view id) const {
  for (const auto& r : references)
    if (r->id == id) return r->usable() ? r.get() : nullptr;
  return nullptr;
}

std::shared_ptr<const Reference> whole_cell_reference(const std::vector<ScaledPoint>& homogeneous,
                                                      const std::string& id) {
  auto ref = std::make_shared<Reference>();
  ref->kind = Reference::Kind::whole_cell;
  ref->id = id;
  ref->description = "whole-cell diffusivities of the tier's homogeneous runs";
  for (const ScaledPoint& p : homogeneous) {
    ReferenceNode n;
    n.run = p.cluster;
    n.phi = p.phi;
    n.student_t = p.student_t;
    n.D_yy = p.D_yy;
    n.D_xx = p.D_xx;
    n.D_yy_intercept = p.D_yy_intercept;
    n.D_xx_intercept = p.D_xx_intercept;
    n.shear_rate = p.D_yy.value / p.yy_gdot.value;
    const double s = p.D_yy.value / p.yy_sqrtT.value;
    n.T = s * s;
    ref->nodes.push_back(n);
  }
  return ref;
}

json shear_scaling_fails_with_gradient_claim(const ClaimInputs& in) {
  const ClaimText text{
      "shear_scaling_fails_with_gradient",
      "The shear-rate scaling D_yy/(gdot d^2) departs from the homogeneous curve more in the concave "
      "flows with strong temperature gradients than in the nearly homogeneous ones",
      "Fig. 3 discussion: important deviations for the more heterogeneous flows (large g); the shear-rate "
      "scaling fails to predict the effect of temperature gradients, valid only for nearly homogeneous flows"};
  const Quantity q = Quantity::yy_gdot;
  const auto evaluate_inputs = [q](const ClaimInputs& inputs, const ScalingChoice& c) {
    Evaluated e;
    const ReferenceHolder r = reference_of(inputs, c.reference);
    if (!r.ref) {
      e.note = "reference " + c.reference + " not available";
      return e;
    }
    const std::vector<ScaledPoint> pts = points_of(inputs, c);
    const PointTerms strong = excess_terms(*r.ref, pts, q, c.fit, grouping_mask(pts, c.grouping, true));
    const PointTerms weak = excess_terms(*r.ref, pts, q, c.fit, grouping_mask(pts, c.grouping, false));
    e.statistic = difference_of_terms(strong, weak);
    e.points = strong.value.size();
    e.points_other = weak.value.size();
    e.runs = run_count(strong.cluster, weak.cluster);
    e.outside_range = strong.outside_range + weak.outside_range;
    const double se = e.statistic.ci95 / student_t_975_real(e.statistic.dof);
    e.variance = {std::min(1.0, noise_variance_of_difference(strong, weak) / (se * se)), static_cast<double>(e.runs)};
    const ClaimEstimate ms = mean_of_terms(strong), mw = mean_of_terms(weak);
    e.note = fmt::format("excess strong {:.4g} +- {:.2g} ({} layers), weak {:.4g} +- {:.2g} ({} layers), {} "
                         "clusters ({}), {:.1f} degrees of freedom",
                         ms.value, ms.ci95, e.points, mw.value, mw.ci95, e.points_other, e.runs, c.clusters,
                         e.statistic.dof);
    return e;
  };
  const auto evaluate = [&](const ScalingChoice& c) { return evaluate_inputs(in, c); };
  const ScalingChoice h = headline_choice(in, "run_g");
  const std::string method =
      "mean excess squared log deviation e_i of D_yy/(gdot d^2) from the reference (each point's own noise "
      "and the reference's removed) over the strong-gradient group minus that over the weak one; CR2 interval "
      "with runs as clusters (Bell-McCaffrey degrees of freedom) plus the reference's shared noise";
  json statistics = {{"departure", {{"level_offset_of_g1e-07_runs", level_offsets(in, h, q)}}}};
  statistics["level_sensitivity"] = level_sensitivity(
      in, h, {q}, [&](const ClaimInputs& moved) { return evaluate_inputs(moved, h).statistic; });
  // The shear claim takes no temperature: the window-T alternative would equal the headline.
  return decide(in, text, h, Threshold::greater_than(0.0), "excess_strong_minus_weak", method, evaluate,
                {"layer_gradient", "run_g"}, {"reference", "cell", "grouping", "fit", "clusters"}, statistics);
}

json temperature_scaling_better_claim(const ClaimInputs& in, const std::string& component) {
  const bool yy = component == "yy";
  const ClaimText text{
      "temperature_scaling_better_" + component,
      fmt::format("The temperature scaling D_{0}/(d sqrt T) collapses the concave layers on the "
                  "homogeneous curve better than the shear-rate scaling D_{0}/(gdot d^2)",
                  component),
      "Figs. 3 and 4 and the conclusions: the concave data superpose better with D/(d sqrt T), "
      "for both the transverse and the streamwise components"};
  const Quantity qg = yy ? Quantity::yy_gdot : Quantity::xx_gdot;
  const Quantity qT = yy ? Quantity::yy_sqrtT : Quantity::xx_sqrtT;
  const auto evaluate_inputs = [qg, qT](const ClaimInputs& inputs, const ScalingChoice& c) {
    Evaluated e;
    const ReferenceHolder r = reference_of(inputs, c.reference);
    if (!r.ref) {
      e.note = "reference " + c.reference + " not available";
      return e;
    }
    const std::vector<ScaledPoint> pts = points_of(inputs, c);
    const std::vector<bool> selected =
        c.grouping == "all" ? std::vector<bool>{} : grouping_mask(pts, c.grouping, true);
    const PointTerms t = collapse_terms(*r.ref, pts, qg, qT, c.fit, selected);
    e.statistic = mean_of_terms(t);
    e.points = t.value.size();
    e.runs = run_count(t.cluster);
    e.outside_range = t.outside_range;
    const double se = e.statistic.ci95 / student_t_975_real(e.statistic.dof);
    e.variance = {std::min(1.0, noise_variance_of_mean(t) / (se * se)), static_cast<double>(e.runs)};
    const ClaimEstimate eg = mean_of_terms(excess_terms(*r.ref, pts, qg, c.fit, selected));
    const ClaimEstimate eT = mean_of_terms(excess_terms(*r.ref, pts, qT, c.fit, selected));
    e.note = fmt::format("mean excess of the shear-rate scaling {:.4g} +- {:.2g}, of the temperature scaling "
                         "{:.4g} +- {:.2g}; {} layers of {} clusters ({}), {:.1f} degrees of freedom",
                         eg.value, eg.ci95, eT.value, eT.ci95, e.points, e.runs, c.clusters, e.statistic.dof);
    return e;
  };
  const auto evaluate = [&](const ScalingChoice& c) { return evaluate_inputs(in, c); };
  const ScalingChoice h = headline_choice(in, "all");
  const std::string method = fmt::format(
      "mean over the concave layers inside the reference's phi range of e_i(gdot) - e_i(T), e_i = "
      "ln(D_i/D_ref(phi_i))^2 minus its own and the reference's noise variance; CR2 interval with runs as "
      "clusters (Bell-McCaffrey degrees of freedom) plus the reference's shared noise (delta method)");
  json statistics = {{"departure",
                      {{"level_offset_of_g1e-07_runs_shear_rate_scaling", level_offsets(in, h, qg)},
                       {"level_offset_of_g1e-07_runs_temperature_scaling", level_offsets(in, h, qT)}}}};
  const auto headline_statistic = [&](const ClaimInputs& moved) { return evaluate_inputs(moved, h).statistic; };
  statistics["level_sensitivity"] = {
      {"shear_rate_reference", level_sensitivity(in, h, {qg}, headline_statistic)},
      {"temperature_reference", level_sensitivity(in, h, {qT}, headline_statistic)}};
  json j = decide(in, text, h, Threshold::greater_than(0.0), "excess_shear_minus_temperature", method, evaluate,
                  {"all", "run_g", "layer_gradient"}, {"reference", "cell", "grouping", "T", "fit", "clusters", "flows"},
                  statistics);
  // The headline's two scalings on their own: mean excess e_i of each, and the rms departure beyond
  // the noise in % (exp(sqrt(mean excess)) - 1).
  if (const ReferenceHolder r = reference_of(in, h.reference); r.ref) {
    const std::vector<ScaledPoint> pts = points_of(in, h);
    for (const auto& [name, q] : {std::pair{"shear_rate_scaling", qg}, std::pair{"temperature_scaling", qT}}) {
      const PointTerms t = excess_terms(*r.ref, pts, q, h.fit, {});
      const ClaimEstimate m = mean_of_terms(t);
      j["details"][name] = {{"mean_excess", finite_or_null(m.value)},
                            {"ci95", finite_or_null(m.ci95)},
                            {"rms_log_deviation_beyond_noise", m.value > 0.0 ? std::sqrt(m.value) : 0.0},
                            {"rms_percent_departure_beyond_noise",
                             m.value > 0.0 ? 100.0 * (std::exp(std::sqrt(m.value)) - 1.0) : 0.0},
                            {"points", t.value.size()},
                            {"outside_reference_range", t.outside_range}};
    }
  }
  return j;
}

}  // namespace granular_analysis
