#include "granular_analysis/claims/scaling_claims.hpp"
#include "granular_analysis/core/common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "granular_analysis/core/statistics.hpp"

namespace granular_analysis {

namespace {

using nlohmann::json;

// One way of deciding a scaling claim (scaling_claims.hpp).
struct ScalingChoice {
  std::string reference;
  std::string cell;
  std::string grouping;
  bool window_T = false;
  FitForm fit = FitForm::origin;
};

json choice_json(const ScalingChoice& c) {
  return {{"reference", c.reference},
          {"cell", c.cell},
          {"grouping", c.grouping},
          {"T", c.window_T ? "window" : "frame"},
          {"fit", c.fit == FitForm::origin ? "origin" : "intercept"}};
}

// A variant's result: the statistic and how many points and runs it rests on.
struct Evaluated {
  ClaimEstimate statistic;
  std::size_t points = 0, points_other = 0, runs = 0, outside_range = 0;
  std::string note;
};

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

// The points of a concave cell with the temperature chosen.
std::vector<ScaledPoint> points_of(const ClaimInputs& in, const ScalingChoice& c) {
  std::vector<ScaledPoint> pts = c.cell == "L20" && in.basis ? in.basis->concave_L20 : in.concave;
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

std::size_t run_count(const std::vector<std::string>& a, const std::vector<std::string>& b = {}) {
  std::vector<std::string> all = a;
  all.insert(all.end(), b.begin(), b.end());
  std::ranges::sort(all);
  return static_cast<std::size_t>(std::unique(all.begin(), all.end()) - all.begin());
}

// The reference of a choice: a basis reference, or the tier's homogeneous points as wc10 when
// the inputs have no basis.
struct ReferenceHolder {
  std::shared_ptr<const Reference> own;
  const Reference* ref = nullptr;
};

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
  return c;
}

// The alternatives, one choice changed at a time.
std::vector<std::pair<std::string, ScalingChoice>> alternatives(const ClaimInputs& in, const ScalingChoice& h,
                                                                const std::vector<std::string>& groupings) {
  std::vector<std::pair<std::string, ScalingChoice>> out;
  const auto cell_reference = [](const std::string& id, const std::string& cell) {
    return id == "g0" ? "g0_" + cell : id;
  };
  for (const std::string id : {"wc10", "wc20", "lfl10", "lfl20", "g0"}) {
    ScalingChoice c = h;
    c.reference = cell_reference(id, c.cell);
    if (c.reference != h.reference && reference_of(in, c.reference).ref) out.emplace_back("reference", c);
  }
  for (const std::string cell : {"L10", "L20"}) {
    ScalingChoice c = h;
    c.cell = cell;
    if (c.cell != h.cell && has_cell(in, cell)) {
      if (c.reference.rfind("g0_", 0) == 0) c.reference = "g0_" + cell;
      out.emplace_back("cell", c);
    }
  }
  for (const std::string& g : groupings) {
    ScalingChoice c = h;
    c.grouping = g;
    if (g != h.grouping) out.emplace_back("grouping", c);
  }
  ScalingChoice t = h;
  t.window_T = !h.window_T;
  out.emplace_back("T", t);
  ScalingChoice f = h;
  f.fit = FitForm::intercept;
  out.emplace_back("fit", f);
  return out;
}

json variant_json(const std::string& dimension, const ScalingChoice& c, const Evaluated& e, const Threshold& t,
                  const std::string& statistic) {
  return {{"dimension", dimension},
          {"choice", choice_json(c)},
          {"statistic", statistic},
          {"value", finite_or_null(e.statistic.value)},
          {"ci95", finite_or_null(e.statistic.ci95)},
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
    const std::string what = dimension == "statistic" ? v["statistic"].get<std::string>()
                                                      : dimension + " " + v["choice"][dimension].get<std::string>();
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
  return h.cell == "L20" && in.basis ? in.basis->concave_L20_measure_strain : in.concave_measure_strain;
}

// The common skeleton: headline, statistics, robustness.
json decide(const ClaimInputs& in, const ClaimText& text, const ScalingChoice& h, const Threshold& threshold,
            const std::string& statistic_name, const std::string& method,
            const std::function<Evaluated(const ScalingChoice&)>& evaluate,
            const std::vector<std::string>& groupings, const std::function<Evaluated(const ScalingChoice&)>& within,
            const std::string& within_name, json statistics) {
  const Evaluated head = evaluate(h);
  std::vector<ClaimPart> parts;
  if (std::isfinite(head.statistic.value))
    parts.push_back({statistic_name, head.statistic, threshold, method + "; " + head.note});
  json details = {{"headline_choice", choice_json(h)},
                  {"headline_basis",
                   "the paper's 20 d cell for both flows where the tier has it (else the tier's 10 d cell), "
                   "the homogeneous reference measured as the layers are (lfl: the paper's layer "
                   "definition of D on homogeneous shear, each layer's own lag window; whole cell where the "
                   "tier has no layer control), the frame-local temperature and the fit through the origin "
                   "(paper/methods.md, section 10)"},
                  {"points", head.points},
                  {"points_other_group", head.points_other},
                  {"runs", head.runs}};
  json j = claim_json(text, parts, in.tier, measure_strain_of(in, h), details);
  json variants = json::array();
  for (const auto& [dimension, c] : alternatives(in, h, groupings))
    variants.push_back(variant_json(dimension, c, evaluate(c), threshold, statistic_name));
  for (const std::string cell : {"L10", "L20"}) {
    if (!has_cell(in, cell)) continue;
    ScalingChoice c = h;
    c.cell = cell;
    const Evaluated w = within(c);
    variants.push_back(variant_json("statistic", c, w, Threshold::greater_than(0.0), within_name + "_" + cell));
    statistics["within_flow_" + cell] = {{"value", finite_or_null(w.statistic.value)},
                                         {"ci95", finite_or_null(w.statistic.ci95)},
                                         {"runs", w.runs},
                                         {"note", w.note}};
  }
  j["statistics"] = statistics;
  j["robustness"] = variants;
  j["robustness_summary"] = robustness_summary(j["verdict"].get<std::string>(), variants);
  return j;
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
  const auto evaluate = [&](const ScalingChoice& c) {
    Evaluated e;
    const ReferenceHolder r = reference_of(in, c.reference);
    if (!r.ref) {
      e.note = "reference " + c.reference + " not available";
      return e;
    }
    const std::vector<ScaledPoint> pts = points_of(in, c);
    const PointTerms strong = excess_terms(*r.ref, pts, q, c.fit, grouping_mask(pts, c.grouping, true));
    const PointTerms weak = excess_terms(*r.ref, pts, q, c.fit, grouping_mask(pts, c.grouping, false));
    e.statistic = difference_of_terms(strong, weak);
    e.points = strong.value.size();
    e.points_other = weak.value.size();
    e.runs = run_count(strong.cluster, weak.cluster);
    e.outside_range = strong.outside_range + weak.outside_range;
    const ClaimEstimate ms = mean_of_terms(strong), mw = mean_of_terms(weak);
    e.note = fmt::format("excess strong {:.4g} +- {:.2g} ({} layers), weak {:.4g} +- {:.2g} ({} layers), {} runs",
                         ms.value, ms.ci95, e.points, mw.value, mw.ci95, e.points_other, e.runs);
    return e;
  };
  const auto within = [&](const ScalingChoice& c) {
    Evaluated e;
    const std::vector<ScaledPoint> pts = points_of(in, c);
    const WithinFlow w = within_flow(pts, q, c.fit, grouping_mask(pts, "layer_gradient", true),
                                     grouping_mask(pts, "layer_gradient", false));
    // Departure in either direction: |mean|, decided when the interval of the signed mean
    // excludes 0.
    e.statistic = {std::abs(w.estimate.value), w.estimate.ci95};
    e.runs = w.runs.size();
    e.note = fmt::format("signed mean {:.4g} +- {:.2g} over {} runs with both groups: ln D_yy/(gdot d^2) of the "
                         "strong-gradient layers (d grad(T)/T > 0.5) minus the weak ones, same run",
                         w.estimate.value, w.estimate.ci95, w.runs.size());
    return e;
  };
  const ScalingChoice h = headline_choice(in, "run_g");
  const std::string method =
      "mean excess squared log deviation e_i of D_yy/(gdot d^2) from the reference (each point's own noise "
      "and the reference's removed) over the strong-gradient group minus that over the weak one; interval "
      "with runs as clusters plus the reference's shared noise";
  json statistics = {{"departure", {{"level_offset_of_g1e-07_runs", level_offsets(in, h, q)}}}};
  return decide(in, text, h, Threshold::greater_than(0.0), "excess_strong_minus_weak", method, evaluate,
                {"layer_gradient", "run_g"}, within, "within_flow_abs_strong_minus_weak", statistics);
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
  const auto evaluate = [&](const ScalingChoice& c) {
    Evaluated e;
    const ReferenceHolder r = reference_of(in, c.reference);
    if (!r.ref) {
      e.note = "reference " + c.reference + " not available";
      return e;
    }
    const std::vector<ScaledPoint> pts = points_of(in, c);
    const std::vector<bool> selected =
        c.grouping == "all" ? std::vector<bool>{} : grouping_mask(pts, c.grouping, true);
    const PointTerms t = collapse_terms(*r.ref, pts, qg, qT, c.fit, selected);
    e.statistic = mean_of_terms(t);
    e.points = t.value.size();
    e.runs = run_count(t.cluster);
    e.outside_range = t.outside_range;
    const ClaimEstimate eg = mean_of_terms(excess_terms(*r.ref, pts, qg, c.fit, selected));
    const ClaimEstimate eT = mean_of_terms(excess_terms(*r.ref, pts, qT, c.fit, selected));
    e.note = fmt::format("mean excess of the shear-rate scaling {:.4g} +- {:.2g}, of the temperature scaling "
                         "{:.4g} +- {:.2g}; {} layers of {} runs",
                         eg.value, eg.ci95, eT.value, eT.ci95, e.points, e.runs);
    return e;
  };
  const auto within = [&](const ScalingChoice& c) {
    Evaluated e;
    const std::vector<ScaledPoint> pts = points_of(in, c);
    const auto strong = grouping_mask(pts, "layer_gradient", true);
    const auto weak = grouping_mask(pts, "layer_gradient", false);
    const WithinFlow wg = within_flow(pts, qg, c.fit, strong, weak);
    const WithinFlow wT = within_flow(pts, qT, c.fit, strong, weak);
    // |mean shift of D/(gdot d^2)| - |mean shift of D/(d sqrt T)|, per run with each sign fixed
    // by its own mean.
    const double sg = wg.estimate.value >= 0.0 ? 1.0 : -1.0;
    const double sT = wT.estimate.value >= 0.0 ? 1.0 : -1.0;
    std::vector<double> diff;
    for (std::size_t i = 0; i < wg.runs.size(); ++i)
      for (std::size_t k = 0; k < wT.runs.size(); ++k)
        if (wg.runs[i] == wT.runs[k]) diff.push_back(sg * wg.per_run[i] - sT * wT.per_run[k]);
    e.runs = diff.size();
    if (diff.size() >= 2) {
      const double m = mean(diff);
      double ss = 0.0;
      for (const double x : diff) ss += (x - m) * (x - m);
      e.statistic = {m, student_t_975(diff.size() - 1) *
                            std::sqrt(ss / static_cast<double>(diff.size() - 1) / static_cast<double>(diff.size()))};
    }
    e.note = fmt::format("strong minus weak layers of the same run, mean ln D: shear-rate scaling {:.4g} +- "
                         "{:.2g}, temperature scaling {:.4g} +- {:.2g}; the statistic is |shift of the "
                         "shear-rate scaling| - |shift of the temperature scaling| (paired by run)",
                         wg.estimate.value, wg.estimate.ci95, wT.estimate.value, wT.estimate.ci95);
    return e;
  };
  const ScalingChoice h = headline_choice(in, "all");
  const std::string method = fmt::format(
      "mean over the concave layers inside the reference's phi range of e_i(gdot) - e_i(T), e_i = "
      "ln(D_i/D_ref(phi_i))^2 minus its own and the reference's noise variance; interval: runs as clusters "
      "plus the reference's shared noise (delta method)");
  json statistics = {{"departure",
                      {{"level_offset_of_g1e-07_runs_shear_rate_scaling", level_offsets(in, h, qg)},
                       {"level_offset_of_g1e-07_runs_temperature_scaling", level_offsets(in, h, qT)}}}};
  json j = decide(in, text, h, Threshold::greater_than(0.0), "excess_shear_minus_temperature", method, evaluate,
                  {"all", "run_g", "layer_gradient"}, within, "within_flow_shift_shear_minus_temperature",
                  statistics);
  // The headline's two scalings on their own: mean excess e_i of each.
  if (const ReferenceHolder r = reference_of(in, h.reference); r.ref) {
    const std::vector<ScaledPoint> pts = points_of(in, h);
    for (const auto& [name, q] : {std::pair{"shear_rate_scaling", qg}, std::pair{"temperature_scaling", qT}}) {
      const PointTerms t = excess_terms(*r.ref, pts, q, h.fit, {});
      const ClaimEstimate m = mean_of_terms(t);
      j["details"][name] = {{"mean_excess", finite_or_null(m.value)},
                            {"ci95", finite_or_null(m.ci95)},
                            {"rms_log_deviation_beyond_noise", m.value > 0.0 ? std::sqrt(m.value) : 0.0},
                            {"points", t.value.size()},
                            {"outside_reference_range", t.outside_range}};
    }
  }
  return j;
}

}  // namespace granular_analysis
