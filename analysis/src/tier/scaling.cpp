#include "granular_analysis/tier/scaling.hpp"
#include "granular_analysis/core/common.hpp"
#include "granular_analysis/core/provenance.hpp"
#include "granular_analysis/tier/tier_commit.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <regex>
#include <ostream>
#include <sstream>
#include <string>

#include "granular_analysis/claims/basis.hpp"
#include "granular_analysis/claims/claims.hpp"
#include "granular_analysis/claims/estimators.hpp"
#include "granular_analysis/claims/scaling_claims.hpp"
#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/output.hpp"
#include "granular_analysis/core/scene_values.hpp"
#include "granular_analysis/core/statistics.hpp"
#include "granular_analysis/core/trajectory.hpp"
#include "design.hpp"
#include "figure_tables.hpp"
#include "tier_cases.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace granular_analysis {

using namespace tier_cases;

namespace {

// The keys of an analysis's document the scaling reads, each with its type: a document without one
// (or with another type) is refused in one line naming the file and the key, never read as NaN.
enum class Type { number, string, array, object, boolean };
void require_keys(const json& doc, const fs::path& file,
                  std::initializer_list<std::pair<const char*, Type>> keys) {
  for (const auto& [path, type] : keys) {
    const json* node = &doc;
    std::string walked;
    std::stringstream parts(path);
    std::string key;
    while (std::getline(parts, key, '.')) {
      walked += (walked.empty() ? "" : ".") + key;
      if (!node->is_object() || !node->contains(key))
        throw InputError(file, fmt::format("no key {} (the scaling reads {})", walked, path));
      node = &(*node)[key];
    }
    const bool ok = type == Type::number ? node->is_number() : type == Type::string ? node->is_string()
                    : type == Type::array  ? node->is_array()
                    : type == Type::object ? node->is_object()
                                           : node->is_boolean();
    if (!ok) {
      const char* want = type == Type::number ? "a number" : type == Type::string ? "a string"
                         : type == Type::array ? "an array" : type == Type::object ? "an object" : "true or false";
      throw InputError(file, fmt::format("{} is {} ({}), expected {}", path, std::string(node->type_name()),
                                         node->dump().substr(0, 40), want));
    }
  }
}

void require_homogeneous(const json& d, const fs::path& file) {
  require_keys(d, file,
               {{"flow", Type::string}, {"phi", Type::number}, {"seed", Type::number}, {"scene", Type::string},
                {"T", Type::number}, {"shear_rate", Type::number}, {"statistics.student_t", Type::number},
                {"D.yy.value", Type::number}, {"D.yy.ci95", Type::number}, {"D.xx.value", Type::number},
                {"D.xx.ci95", Type::number}, {"D.yy.D_over_gdot_d2.value", Type::number},
                {"D.yy.D_over_d_sqrtT.value", Type::number}});
}

void require_concave(const json& d, const fs::path& file) {
  require_keys(d, file,
               {{"flow", Type::string}, {"phi", Type::number}, {"seed", Type::number}, {"scene", Type::string},
                {"layers", Type::array}, {"window", Type::object}, {"flow_height", Type::number}});
  // A run split into two blocks has no layer diffusivities, and so no block statistics.
  if (!d.value("split_into_blocks", false)) require_keys(d, file, {{"statistics.student_t", Type::number}});
  for (const json& layer : d["layers"])
    require_keys(layer, file, {{"layer", Type::number}, {"z", Type::number}, {"wall", Type::boolean}});
}

ScaledPoint homogeneous_point(const json& d, const std::string& run) {
  ScaledPoint p;
  p.cluster = run;
  p.phi = number_or_nan(d["phi"]);
  p.student_t = at_path(d, "statistics.student_t");
  p.D_yy = estimate_at(d, "D.yy");
  p.D_xx = estimate_at(d, "D.xx");
  p.yy_gdot = estimate_at(d, "D.yy.D_over_gdot_d2");
  p.xx_gdot = estimate_at(d, "D.xx.D_over_gdot_d2");
  p.yy_sqrtT = estimate_at(d, "D.yy.D_over_d_sqrtT");
  p.xx_sqrtT = estimate_at(d, "D.xx.D_over_d_sqrtT");
  p.alpha_yy = {at_path(d, "D.yy.alpha"), at_path(d, "D.yy.alpha_ci95")};
  // One streamwise MSD in homogeneous shear: the non-affine displacement (the imposed profile
  // removed), in both slots.
  p.alpha_xx_instantaneous = {at_path(d, "D.xx.alpha"), at_path(d, "D.xx.alpha_ci95")};
  p.alpha_xx_time_averaged = p.alpha_xx_instantaneous;
  p.D_yy_intercept = estimate_at(d, "D.yy.intercept_form");
  p.D_xx_intercept = estimate_at(d, "D.xx.intercept_form");
  p.sqrtT_ratio_window = 1.0;
  return p;
}

// d |dT/dz| / T of the window-mean temperature over the flowing layers: central differences,
// one-sided at the ends of the flowing layers and at a layer without a value.
std::map<int, double> window_temperature_gradients(const json& layers) {
  std::vector<int> index;
  std::vector<double> z, T;
  for (const json& l : layers) {
    if (l.value("wall", false)) continue;
    const double t = number_or_nan(l.value("T_window_mean", json()));
    if (!std::isfinite(t)) continue;
    index.push_back(l.value("layer", -1));
    z.push_back(number_or_nan(l["z"]));
    T.push_back(t);
  }
  std::map<int, double> out;
  const std::size_t n = T.size();
  for (std::size_t i = 0; i < n; ++i) {
    // Neighbours are the adjacent layers that have a value: one-sided at a gap or an end, none
    // for an isolated layer.
    const bool has_lo = i > 0 && index[i - 1] == index[i] - 1;
    const bool has_hi = i + 1 < n && index[i + 1] == index[i] + 1;
    if (!has_lo && !has_hi) {
      out[index[i]] = nan;
      continue;
    }
    const std::size_t a = has_lo ? i - 1 : i, b = has_hi ? i + 1 : i;
    const double dTdz = (T[b] - T[a]) / (z[b] - z[a]);
    out[index[i]] = T[i] > 0.0 ? d * std::abs(dTdz) / T[i] : nan;
  }
  return out;
}

json point_json(const ScaledPoint& p) {
  const auto est = [](const ClaimEstimate& e) { return estimate(e.value, e.ci95); };
  return {{"phi", finite_or_null(p.phi)},
          {"D_yy", est(p.D_yy)},
          {"D_xx", est(p.D_xx)},
          {"D_yy_over_gdot_d2", est(p.yy_gdot)},
          {"D_xx_over_gdot_d2", est(p.xx_gdot)},
          {"D_yy_over_d_sqrtT", est(p.yy_sqrtT)},
          {"D_xx_over_d_sqrtT", est(p.xx_sqrtT)},
          {"alpha_yy", est(p.alpha_yy)},
          {"alpha_xx", est(p.alpha_xx_instantaneous)}};
}

// Keys without dots, so that granular-check's dotted paths reach them.
std::string phi_key(double phi) { return fmt::format("phi{:03.0f}", std::round(phi * 1000.0)); }
std::string g_key(double g) {
  std::string s = fmt::format("{:.0e}", g);
  s.erase(std::remove(s.begin(), s.end(), '+'), s.end());
  return "g" + s;
}

// The resolved scene of an analysis (TOML text of /parameters scene), empty if it does not parse.
toml::table scene_of(const json& d) {
  try {
    return toml::parse(d.value("scene", std::string()));
  } catch (const toml::parse_error&) {
    return {};
  }
}

// A layer of the scalings: `analysis` takes used_for_scalings of diffusion.json; `fitted` every
// fitted flowing layer not adjacent to a wall.
bool selected(const json& layer, const std::string& rule) {
  if (rule == "analysis") return layer.value("used_for_scalings", false);
  const auto reason = layer.find("not_used_because");
  const std::string why = reason != layer.end() && reason->is_string() ? reason->get<std::string>() : "";
  const bool excluded_by_position = why == "wall layer" || why == "adjacent to a wall layer";
  return !excluded_by_position && std::isfinite(at_path(layer, "D.yy.value")) &&
         std::isfinite(at_path(layer, std::string("D.") + concave_xx + ".value"));
}

// A run that fails the stationarity rules is kept out of the scalings unless require_stationary
// is false.
ConcaveCase read_case(const fs::path& dir, const std::string& rule, bool require_stationary) {
  ConcaveCase c;
  c.dir = dir;
  c.diffusion = read_json(dir / "diffusion.json");
  if (c.diffusion.value("flow", std::string()) != "concave")
    throw InputError(dir / "diffusion.json", "not a concave-flow analysis");
  require_concave(c.diffusion, dir / "diffusion.json");
  const toml::table scene = scene_of(c.diffusion);
  c.phi_mean = scene_number(scene, SceneKey::particles_phi);
  c.g = c.diffusion.contains("g") && c.diffusion["g"].is_number() ? c.diffusion["g"].get<double>()
                                                                  : scene_number(scene, SceneKey::flow_g);
  // A second seed of a case is its own run (replicates of the resolved tier): the seed joins its key.
  const double seed = number_or_nan(c.diffusion.value("seed", json()));
  const std::string seed_suffix = std::isfinite(seed) && seed != 1.0 ? fmt::format("_s{:.0f}", seed) : "";
  c.key = phi_key(c.phi_mean) + "_" + g_key(c.g) + seed_suffix;
  c.context.chain = phi_key(c.phi_mean) + seed_suffix;
  c.context.flow_height = number_or_nan(c.diffusion.value("flow_height", json()));
  // The engine's verdict (granular-sim exits 4, and the pipeline leaves the split_into_blocks
  // marker) or the analysis's own.
  c.split = c.diffusion.value("split_into_blocks", false) || fs::exists(dir / "split_into_blocks");
  c.stationary = c.diffusion.value("stationary", true);
  if (fs::exists(dir / "profiles.json")) {
    c.profiles = read_json(dir / "profiles.json");
    c.split = c.split || c.profiles.value("split_into_blocks", false);
    c.stationary = c.stationary && c.profiles.value("stationary", true);
  }
  if (!c.split && (c.stationary || !require_stationary))
    for (const json& layer : c.diffusion["layers"])
      if (selected(layer, rule)) c.used_layers.push_back(layer);
  c.context.g = c.g;
  c.cell_x = scene_number(scene, SceneKey::cell_size, 0);
  c.cell_z = scene_number(scene, SceneKey::cell_size, 2);
  c.context.z0 = std::isfinite(c.cell_z) ? c.cell_z / 2.0 : nan;
  if (c.diffusion.contains("layers")) c.context.dgradT_window = window_temperature_gradients(c.diffusion["layers"]);
  if (fs::exists(dir / "run_case.json")) {
    const json rc = read_json(dir / "run_case.json");
    if (rc.value("extensions", 0) > 0) c.prepared_longer = rc;
  }
  return c;
}

// The claims' view of a concave run: its flowing layers not adjacent to a wall.
ConcaveRun claim_run(const ConcaveCase& c) {
  ConcaveRun r;
  r.key = c.key;
  r.phi_mean = c.phi_mean;
  r.g = c.g;
  r.split = c.split;
  r.stationary = c.stationary;
  r.measure_strain = at_path(c.diffusion, "window.window_strain");
  r.prepare_strain = scene_number(scene_of(c.diffusion), SceneKey::run_strain_prepare);
  if (c.prepared_longer.is_object()) {
    r.extensions = c.prepared_longer.value("extensions", 0);
    r.extension_strain = number_or_nan(c.prepared_longer.value("extension_strain_each", json()));
  }
  r.wall_velocity = number_or_nan(c.diffusion.value("wall_velocity", json()));
  r.flow_height = number_or_nan(c.diffusion.value("flow_height", json()));
  const json& st = c.profiles.is_object() ? c.profiles : c.diffusion;
  if (st.contains("stationarity") && st["stationarity"].is_object() &&
      st["stationarity"].value("worst", json()).is_string())
    r.stationarity = st["stationarity"]["worst"].get<std::string>();
  if (c.split) return r;
  const json& layers = c.diffusion["layers"];
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const bool wall = layers[i].value("wall", false);
    const bool next_to_wall = (i > 0 && layers[i - 1].value("wall", false)) ||
                              (i + 1 < layers.size() && layers[i + 1].value("wall", false));
    if (wall || next_to_wall) continue;
    const json& l = layers[i];
    const auto e = [&](const char* key) {
      return ClaimEstimate{number_or_nan(l.value(key, json())), number_or_nan(l.value(std::string(key) + "_ci95", json()))};
    };
    ProfileLayer p;
    p.z = number_or_nan(l["z"]);
    p.used = c.uses(l);
    p.u = e("u");
    p.T = e("T");
    p.shear_rate = e("shear_rate");
    p.phi = e("phi");
    p.dgradT_over_T = e("dgradT_over_T");
    p.pressure = e("pressure");
    p.inertial_number = e("inertial_number");
    r.layers.push_back(p);
  }
  return r;
}

// Mean measuring strain of a set of analyses (window_strain, or window.window_strain).
double mean_window_strain(const std::vector<json>& docs) {
  std::vector<double> s;
  for (const json& d : docs) {
    double v = number_or_nan(d.value("window_strain", json()));
    if (!std::isfinite(v)) v = at_path(d, "window.window_strain");
    if (std::isfinite(v)) s.push_back(v);
  }
  return s.empty() ? nan : mean(s);
}

}  // namespace

double interpolate_linear(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (x.empty() || !(at >= x.front() && at <= x.back())) return nan;
  if (x.size() == 1) return y.front();
  const auto upper = std::upper_bound(x.begin(), x.end(), at);
  const std::size_t i = upper == x.end() ? x.size() - 1 : static_cast<std::size_t>(upper - x.begin());
  const std::size_t j = i == 0 ? 0 : i - 1;
  if (x[i] == x[j]) return y[i];
  const double w = (at - x[j]) / (x[i] - x[j]);
  return (1.0 - w) * y[j] + w * y[i];
}

namespace {

// The homogeneous-shear runs sorted by phi: their points, analyses and scaling.json entries.
struct HomogeneousPoints {
  std::vector<ScaledPoint> points;
  std::vector<json> docs;
  json by_phi = json::object();
};

// ---- homogeneous shear: the reference curve of Figs. 3 and 4 ----
HomogeneousPoints collect_homogeneous_points(const std::vector<fs::path>& dirs) {
  std::vector<std::pair<ScaledPoint, json>> hom_runs;
  for (const fs::path& dir : dirs) {
    const json doc = read_json(dir / "diffusion.json");
    if (doc.value("flow", std::string()) != "homogeneous_shear")
      throw InputError(dir / "diffusion.json", "not a homogeneous-shear analysis");
    require_homogeneous(doc, dir / "diffusion.json");
    hom_runs.emplace_back(homogeneous_point(doc, dir.filename().string()), doc);
  }
  std::ranges::stable_sort(hom_runs, [](const auto& a, const auto& b) { return a.first.phi < b.first.phi; });
  HomogeneousPoints hom;
  for (const auto& [p, doc] : hom_runs) {
    hom.points.push_back(p);
    hom.docs.push_back(doc);
    hom.by_phi[phi_key(p.phi)] = point_json(p);
  }
  return hom;
}

// ---- concave flow ----
// Every concave run, sorted by mean phi, then g.
std::vector<ConcaveCase> read_concave_cases(const ScalingOptions& options) {
  std::vector<ConcaveCase> cases;
  for (const fs::path& dir : options.concave)
    cases.push_back(read_case(dir, options.layers, options.require_stationary));
  std::ranges::stable_sort(cases, [](const ConcaveCase& a, const ConcaveCase& b) {
    return a.phi_mean != b.phi_mean ? a.phi_mean < b.phi_mean : a.g < b.g;
  });
  return cases;
}

// The layers of the concave runs that enter the scalings, and the runs' scaling.json entries.
struct ConcavePoints {
  std::vector<ScaledPoint> points;
  std::vector<json> docs;
  json by_case = json::object();
  json split_runs = json::array();
};

ConcavePoints collect_concave_points(const std::vector<ConcaveCase>& cases) {
  ConcavePoints concave;
  for (const ConcaveCase& c : cases) {
    concave.docs.push_back(c.diffusion);
    if (c.split)
      concave.split_runs.push_back(
          {{"case", c.key}, {"dir", c.dir.string()}, {"phi_mean", c.phi_mean}, {"g", c.g}});
    json entry = {{"dir", c.dir.string()},
                  {"phi_mean", finite_or_null(c.phi_mean)},
                  {"g", finite_or_null(c.g)},
                  {"split_into_blocks", c.split},
                  {"stationary", c.stationary},
                  {"layers_used", c.used_layers.size()}};
    json layers = json::object();
    const double t = at_path(c.diffusion, "statistics.student_t");
    for (const json& layer : c.used_layers) {
      const ScaledPoint p = concave_point(layer, c.key, t, c.context);
      concave.points.push_back(p);
      json lj = point_json(p);
      lj["z"] = layer["z"];
      lj["dgradT_over_T"] = layer["dgradT_over_T"];
      layers[fmt::format("layer{:02d}", layer.value("layer", 0))] = lj;
    }
    entry["layers"] = layers;
    concave.by_case[c.key] = entry;
  }
  return concave;
}

// ---- tables ----
// The design study's flows (figures/figD/README.md), read once: the 10 d flows and their 20 d
// replications.
struct DesignCases {
  std::vector<ConcaveCase> narrow, wide;
};

DesignCases read_design_cases(const ScalingOptions& options) {
  DesignCases d;
  for (const fs::path& dir : options.design_flows) d.narrow.push_back(read_case(dir, options.layers, options.require_stationary));
  for (const fs::path& dir : options.design_flows_L20) d.wide.push_back(read_case(dir, options.layers, options.require_stationary));
  return d;
}

void write_scaling_tables(const ScalingOptions& options, const HomogeneousPoints& hom,
                          const std::vector<ConcaveCase>& cases, const DesignCases& design) {
  const fs::path& out = options.out_dir;
  write_homogeneous_table(out, hom.points, hom.docs);
  std::vector<const ConcaveCase*> plotted, fig2;
  for (const ConcaveCase& c : cases) {
    if (!c.used_layers.empty()) plotted.push_back(&c);
    if (std::abs(c.phi_mean - options.profiles_phi) < 1e-6 && !c.split) fig2.push_back(&c);
  }
  write_concave_tables(out, plotted);
  write_kinetic_theory_tables(out, hom.points, options.kinetic_theory);
  write_fig2_tables(out, fig2, options.profiles_phi);
  write_alpha_tables(out, cases);
  // Fig. E: the tier's cases and the design study's flows, whose analyses carry its measurements
  // (their layers enter its claims as they enter those of Figs. 3 and 4).
  std::vector<ConcaveCase> figE_cases = cases;
  figE_cases.insert(figE_cases.end(), design.narrow.begin(), design.narrow.end());
  for (const ConcaveCase& c : design.wide) {
    figE_cases.push_back(c);
    figE_cases.back().key = "L20_" + c.key;
  }
  write_layer_fluctuation_tables(out, figE_cases);
  if (!options.snapshot_homogeneous.empty())
    write_snapshot(options.snapshot_homogeneous, out / "snapshot_homogeneous.dat");
  if (!options.snapshot_concave.empty())
    write_snapshot(options.snapshot_concave, out / "snapshot_concave.dat");
}

// ---- the claims ----
ClaimInputs claim_inputs(const ScalingOptions& options, const HomogeneousPoints& hom,
                         const ConcavePoints& concave, const std::vector<ConcaveCase>& cases) {
  ClaimInputs inputs;
  inputs.tier = options.tier;
  inputs.homogeneous = hom.points;
  inputs.concave = concave.points;
  for (const ConcaveCase& c : cases) inputs.runs.push_back(claim_run(c));
  inputs.homogeneous_measure_strain = mean_window_strain(hom.docs);
  inputs.concave_measure_strain = mean_window_strain(concave.docs);
  inputs.shear_rate_homogeneous = hom.docs.empty() ? nan : number_or_nan(hom.docs.front()["shear_rate"]);
  inputs.profiles_phi = options.profiles_phi;
  inputs.kinetic_theory = options.kinetic_theory;
  return inputs;
}

// ---- what the verdicts of Figs. 3 and 4 rest on (basis.hpp) ----------------------------------

std::shared_ptr<Reference> make_reference(Reference::Kind kind, const std::string& id, const std::string& description,
                                          std::vector<ReferenceNode> nodes) {
  auto r = std::make_shared<Reference>();
  r->kind = kind;
  r->id = id;
  r->description = description;
  r->nodes = std::move(nodes);
  return r;
}

// The median of the layers' largest fitted rescaled lag: the window of the like-for-like curves
// drawn in Figs. 3 and 4 and of the size study's layer-piece values.
double median_tau_hi(const std::vector<ScaledPoint>& points) {
  std::vector<double> t;
  for (const ScaledPoint& p : points)
    if (std::isfinite(p.tau_hi)) t.push_back(p.tau_hi);
  if (t.empty()) return nan;
  std::ranges::sort(t);
  const std::size_t n = t.size();
  return n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
}

json reference_at_json(const ReferenceAt& at) {
  if (!at.ok) return {{"value", nullptr}, {"ci95", nullptr}};
  return {{"value", at.H}, {"ci95", estimators::z975 * std::sqrt(at.var_lnH) * at.H}};
}

// A reference's values at its own nodes (a level reference: at its base's nodes).
json reference_curve_json(const Reference& r, double tau_lo, double tau_hi) {
  const Reference& shape = r.kind == Reference::Kind::level ? *r.base : r;
  json points = json::array();
  for (const ReferenceNode& n : shape.nodes) {
    json p = {{"phi", n.phi}, {"run", n.run}};
    for (const Quantity q : all_quantities)
      p[quantity_name(q)] = reference_at_json(r.at_phi(n.phi, tau_lo, tau_hi, q, FitForm::origin));
    points.push_back(p);
  }
  return points;
}

void write_reference_curves(const fs::path& out, const ScalingBasis& basis, double tau_lo, double tau_hi) {
  std::vector<const Reference*> drawn;
  for (const auto& r : basis.references)
    if (r->usable()) drawn.push_back(r.get());
  write_atomically(out / "reference_curves.dat", [&](std::ostream& o) {
    o << fmt::format("# granular-analysis scaling: the homogeneous references of Figs. 3 and 4 at their runs' phi "
                     "(layer pieces over {:.3g} <= tau <= {:.3g}), one block per reference "
                     "(reference_curves.gp names them)\n",
                     tau_lo, tau_hi);
    o << "# phi  Dyy/(gdot d^2) ci95  Dxx/(gdot d^2) ci95  Dyy/(d sqrtT) ci95  Dxx/(d sqrtT) ci95\n";
    for (std::size_t k = 0; k < drawn.size(); ++k) {
      if (k > 0) o << "\n\n";
      o << "# reference " << drawn[k]->id << ": " << drawn[k]->description << '\n';
      const Reference& shape = drawn[k]->kind == Reference::Kind::level ? *drawn[k]->base : *drawn[k];
      for (const ReferenceNode& n : shape.nodes) {
        o << fmt::format("{:.6g}", n.phi);
        for (const Quantity q : all_quantities) {
          const ReferenceAt at = drawn[k]->at_phi(n.phi, tau_lo, tau_hi, q, FitForm::origin);
          o << fmt::format(" {:.6g} {:.6g}", at.ok ? at.H : nan,
                           at.ok ? estimators::z975 * std::sqrt(at.var_lnH) * at.H : nan);
        }
        o << '\n';
      }
    }
  });
  write_atomically(out / "reference_curves.gp", [&](std::ostream& o) {
    o << "# granular-analysis scaling: the blocks of reference_curves.dat (gnuplot index k-1 = reference k)\n";
    o << "n_references = " << drawn.size() << "\narray reference_id[" << std::max<std::size_t>(drawn.size(), 1)
      << "]\n";
    for (std::size_t k = 0; k < drawn.size(); ++k)
      o << fmt::format("reference_id[{}] = \"{}\"\n", k + 1, drawn[k]->id);
  });
}

// ---- the size study ----
struct SizeRun {
  double L = nan;
  json doc;
  ReferenceNode node;
};

// v(L) = v_inf + a / L by weighted least squares: v_inf and a with 95% intervals (normal).
json extrapolate_in_size(const std::vector<double>& L, const std::vector<ClaimEstimate>& v) {
  double S = 0, Sx = 0, Sxx = 0, Sy = 0, Sxy = 0, n = 0;
  for (std::size_t i = 0; i < L.size(); ++i) {
    if (!std::isfinite(v[i].value) || !(v[i].ci95 > 0.0)) continue;
    const double x = 1.0 / L[i], se = v[i].ci95 / estimators::z975, w = 1.0 / (se * se);
    S += w;
    Sx += w * x;
    Sxx += w * x * x;
    Sy += w * v[i].value;
    Sxy += w * x * v[i].value;
    ++n;
  }
  const double det = S * Sxx - Sx * Sx;
  if (n < 2 || !(det > 0.0)) return nullptr;
  const double a = (S * Sxy - Sx * Sy) / det, v_inf = (Sxx * Sy - Sx * Sxy) / det;
  return {{"infinite_cell", estimate(v_inf, estimators::z975 * std::sqrt(Sxx / det))},
          {"slope_in_inverse_L", estimate(a, estimators::z975 * std::sqrt(S / det))},
          {"sizes", n}};
}

// size_study.dat: one block per phi, one row per cube size, D/(gdot d^2) and T/gdot^2.
void write_size_table(const fs::path& out, const json& study) {
  write_atomically(out / "size_study.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: the size study, one block per phi (size_study.gp names them), one row per "
         "cube\n# L 1/L  T/gdot^2 ci  Dyy/(gdot d^2) ci  Dxx/(gdot d^2) ci  Dzz/(gdot d^2) ci  layer pieces: "
         "Dyy/(gdot d^2) ci  Dxx/(gdot d^2) ci (instantaneous)\n";
    bool first = true;
    for (const auto& [key, entry] : study.items()) {
      if (!first) o << "\n\n";
      first = false;
      o << "# phi " << entry["phi"].get<double>() << '\n';
      for (const json& sz : entry["sizes"]) {
        const double gdot = sz.value("shear_rate", nan);
        const auto col = [&](const char* name, double scale) {
          const json& e = sz[name];
          o << fmt::format(" {:.6g} {:.6g}", e["value"].is_number() ? e["value"].get<double>() * scale : nan,
                           e["ci95"].is_number() ? e["ci95"].get<double>() * scale : nan);
        };
        o << fmt::format("{:g} {:.6g}", sz["L"].get<double>(), 1.0 / sz["L"].get<double>());
        col("T", 1.0 / (gdot * gdot));
        for (const char* name : {"D_yy", "D_xx", "D_zz", "D_yy_layer_pieces", "D_xx_layer_pieces"}) col(name, 1.0 / gdot);
        o << '\n';
      }
    }
  });
  write_atomically(out / "size_study.gp", [&](std::ostream& o) {
    o << "# granular-analysis scaling: the blocks of size_study.dat\nn_size = " << study.size() << "\narray size_phi["
      << std::max<std::size_t>(study.size(), 1) << "]\n";
    std::size_t k = 0;
    for (const auto& [key, entry] : study.items()) o << fmt::format("size_phi[{}] = {}\n", ++k, entry["phi"].get<double>());
  });
}

json size_study(const ScalingOptions& options, double tau_hi, std::string& markdown) {
  std::map<std::string, std::vector<SizeRun>> by_phi;
  for (const fs::path& dir : options.size_study) {
    SizeRun r;
    r.doc = read_json(dir / "diffusion.json");
    r.L = scene_number(scene_of(r.doc), SceneKey::cell_size, 0);
    r.node = read_reference_nodes({dir}).front();
    by_phi[phi_key(number_or_nan(r.doc["phi"]))].push_back(std::move(r));
  }
  json out = json::object();
  if (by_phi.empty()) return out;
  // The header names the sizes the runs have (the same at every phi of the study).
  std::vector<double> all_L;
  for (auto& [key, runs] : by_phi) {
    std::ranges::sort(runs, [](const SizeRun& a, const SizeRun& b) { return a.L < b.L; });
    for (const SizeRun& r : runs)
      if (std::ranges::find(all_L, r.L) == all_L.end()) all_L.push_back(r.L);
  }
  std::ranges::sort(all_L);
  std::string sizes_text;
  for (double L : all_L) sizes_text += fmt::format("{}{:g}", sizes_text.empty() ? "" : ", ", L);
  markdown += fmt::format(
      "| phi | quantity | L = {} d | {:g} d against {:g} d | extrapolated to an infinite cell |\n"
      "|---|---|---|---|---|\n",
      sizes_text, all_L.back(), all_L.front());
  for (auto& [key, runs] : by_phi) {
    json entry = {{"phi", number_or_nan(runs.front().doc["phi"])}, {"sizes", json::array()}};
    std::map<std::string, std::vector<ClaimEstimate>> values;
    std::vector<double> Ls;
    for (const SizeRun& r : runs) {
      Ls.push_back(r.L);
      const auto wc = [&](const char* path) { return estimate_at(r.doc, path); };
      std::map<std::string, ClaimEstimate> v = {
          {"T", {number_or_nan(r.doc["T"]), number_or_nan(r.doc["T_ci95"])}},
          {"pressure", {number_or_nan(r.doc["pressure"]), number_or_nan(r.doc["pressure_ci95"])}},
          {"mu", {number_or_nan(r.doc["mu"]), number_or_nan(r.doc["mu_ci95"])}},
          {"D_xx", wc("D.xx")},
          {"D_yy", wc("D.yy")},
          {"D_zz", wc("D.zz")}};
      for (int c = 0; c < 2; ++c) {
        const NodeFit f = layer_piece_fit(r.node, c, 1.0, tau_hi, FitForm::origin);
        const double t = r.node.table.blocks >= 2 ? student_t_975(r.node.table.blocks - 1) : nan;
        v[c == 0 ? "D_xx_layer_pieces" : "D_yy_layer_pieces"] = {f.D, t * f.se};
      }
      json size = {{"L", r.L},
                   {"N", r.doc.value("N", 0)},
                   {"shear_rate", number_or_nan(r.doc["shear_rate"])},
                   {"window_strain", r.doc.value("window_strain", json())}};
      for (const auto& [name, e] : v) {
        size[name] = estimate(e.value, e.ci95);
        values[name].push_back(e);
      }
      entry["sizes"].push_back(size);
    }
    json shift = json::object(), extrapolated = json::object();
    const std::size_t i10 = 0, i20 = Ls.size() - 1;
    for (const auto& [name, v] : values) {
      const ClaimEstimate& a = v[i10];
      const ClaimEstimate& b = v[i20];
      const double ratio = b.value / a.value;
      const ClaimEstimate rel{ratio - 1.0, std::abs(ratio) * std::hypot(a.ci95 / a.value, b.ci95 / b.value)};
      shift[name] = estimate(rel.value, rel.ci95);
      extrapolated[name] = extrapolate_in_size(Ls, v);
      std::string cells;
      for (const ClaimEstimate& e : v) cells += fmt::format("{}{:.4g} +- {:.2g}", cells.empty() ? "" : "; ", e.value, e.ci95);
      const json& ex = extrapolated[name];
      markdown += fmt::format("| {:.3f} | {} | {} | {:+.3f} +- {:.3f} | {} |\n", entry["phi"].get<double>(), name, cells,
                              rel.value, rel.ci95,
                              ex.is_object() ? fmt::format("{:.4g} +- {:.2g}", ex["infinite_cell"]["value"].get<double>(),
                                                           ex["infinite_cell"]["ci95"].get<double>())
                                             : "n/a");
    }
    entry["relative_shift_largest_against_smallest"] = shift;
    entry["extrapolated"] = extrapolated;
    entry["shift_note"] = fmt::format("{} d against {} d: value(L = {}) / value(L = {}) - 1, intervals combined "
                                      "in quadrature (independent runs)",
                                      Ls[i20], Ls[i10], Ls[i20], Ls[i10]);
    out[key] = entry;
  }
  markdown += fmt::format("\nLayer-piece values over 1 <= tau <= {:.3g}; extrapolation: v(L) = v_inf + a / L, "
                          "weighted least squares over the sizes.\n\n",
                          tau_hi);
  return out;
}

// Points of concave-geometry runs (g = 0), every layer the tier's rule selects; `centre` keeps
// the layers within 4 d of the mid-plane.
struct G0Run {
  ConcaveCase c;
  std::vector<ScaledPoint> centre;
};

std::vector<G0Run> read_g0_runs(const ScalingOptions& options) {
  std::vector<G0Run> runs;
  for (const fs::path& dir : options.g0) {
    G0Run r;
    r.c = read_case(dir, options.layers, options.require_stationary);
    r.c.key = dir.filename().string();
    const double t = at_path(r.c.diffusion, "statistics.student_t");
    for (const json& layer : r.c.used_layers) {
      const ScaledPoint p = concave_point(layer, r.c.key, t, r.c.context);
      if (std::abs(p.z - p.z0) <= 4.0) r.centre.push_back(p);
    }
    runs.push_back(std::move(r));
  }
  return runs;
}

// The g -> 0 meeting point: the centre layers of each g = 0 run against every reference.
json g0_study(const std::vector<G0Run>& runs, const ScalingBasis& basis, const fs::path& out_dir,
              std::string& markdown) {
  json out = json::object();
  if (runs.empty()) return out;
  markdown += "| run | cell | centre phi | centre gdot | reference | D_yy/(gdot d^2) | D_xx/(gdot d^2) | "
              "D_yy/(d sqrt T) | D_xx/(d sqrt T) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const G0Run& r : runs) {
    double phi = r.centre.empty() ? nan : 0.0, gdot = r.centre.empty() ? nan : 0.0;
    for (const ScaledPoint& p : r.centre) {
      phi += p.phi / static_cast<double>(r.centre.size());
      gdot += p.D_yy.value / p.yy_gdot.value / static_cast<double>(r.centre.size());
    }
    json entry = {{"cell", {r.c.cell_x, r.c.cell_x, r.c.cell_z}},
                  {"centre_layers", r.centre.size()},
                  {"centre_phi", finite_or_null(phi)},
                  {"centre_shear_rate", finite_or_null(gdot)},
                  {"stationary", r.c.stationary},
                  {"offsets", json::object()}};
    for (const std::string id : {"wc10", "wc20", "lfl10", "lfl20"}) {
      const Reference* ref = basis.find(id);
      if (!ref) continue;
      json o = json::object();
      std::string row = fmt::format("| {} | {:g} x {:g} x {:g} | {:.3f} | {:.3g} | {} |", r.c.key, r.c.cell_x, r.c.cell_x,
                                    r.c.cell_z, phi, gdot, id);
      for (const Quantity q : all_quantities) {
        const Offset off = mean_offset(*ref, r.centre, q, FitForm::origin);
        o[quantity_name(q)] = {{"mean_ln_ratio", finite_or_null(off.estimate.value)},
                               {"ci95", finite_or_null(off.estimate.ci95)},
                               {"points", off.points}};
        row += fmt::format(" {:+.3f} +- {:.3f} |", off.estimate.value, off.estimate.ci95);
      }
      entry["offsets"][id] = o;
      markdown += row + "\n";
    }
    out[r.c.key] = entry;
  }
  write_atomically(out_dir / "g0_offsets.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: centre layers (|z - z0| <= 4 d) of the g = 0 runs against the references, "
         "one block per run (g0_offsets.gp names them), one row per reference (1 wc10, 2 wc20, 3 lfl10, 4 lfl20)\n"
         "# reference  ln(D/D_ref): Dyy/(gdot d^2) ci  Dxx/(gdot d^2) ci  Dyy/(d sqrtT) ci  Dxx/(d sqrtT) ci\n";
    bool first = true;
    for (const auto& [key, entry] : out.items()) {
      if (!first) o << "\n\n";
      first = false;
      o << "# run " << key << '\n';
      int k = 0;
      for (const std::string id : {"wc10", "wc20", "lfl10", "lfl20"}) {
        ++k;
        if (!entry["offsets"].contains(id)) continue;
        o << k;
        for (const Quantity q : all_quantities) {
          const json& e = entry["offsets"][id][quantity_name(q)];
          o << fmt::format(" {:.6g} {:.6g}", e["mean_ln_ratio"].is_number() ? e["mean_ln_ratio"].get<double>() : nan,
                           e["ci95"].is_number() ? e["ci95"].get<double>() : nan);
        }
        o << '\n';
      }
    }
  });
  write_atomically(out_dir / "g0_offsets.gp", [&](std::ostream& o) {
    o << "# granular-analysis scaling: the blocks of g0_offsets.dat\nn_g0 = " << out.size() << "\narray g0_run["
      << std::max<std::size_t>(out.size(), 1) << "]\n";
    std::size_t k = 0;
    for (const auto& [key, entry] : out.items()) o << fmt::format("g0_run[{}] = \"{}\"\n", ++k, key);
  });
  markdown += "\nOffsets: mean over the centre layers (|z - z0| <= 4 d) of ln(D / D_ref(phi)), each layer at its "
              "own phi and shear rate; 0 where the concave geometry meets homogeneous shear.\n\n";
  return out;
}

// ---- replicates: a second seed of runs of the inputs -----------------------------------------

// The centre layers (|z - z0| <= 4 d) of a case as points.
std::vector<ScaledPoint> centre_points(const ConcaveCase& c) {
  std::vector<ScaledPoint> out;
  const double t = at_path(c.diffusion, "statistics.student_t");
  for (const json& layer : c.used_layers) {
    const ScaledPoint p = concave_point(layer, c.key, t, c.context);
    if (std::abs(p.z - p.z0) <= 4.0) out.push_back(p);
  }
  return out;
}

// Mean over the layers both seeds hold (matched by height) of ln(a / b) of one value, with the
// interval of mean_offset: the larger of the layers' errors combined and their scatter, 1.96 se.
json seed_difference(const std::vector<ScaledPoint>& a, const std::vector<ScaledPoint>& b,
                     const std::function<ClaimEstimate(const ScaledPoint&)>& value) {
  std::vector<double> r, var;
  for (const ScaledPoint& pa : a)
    for (const ScaledPoint& pb : b) {
      if (std::abs(pa.z - pb.z) > 1e-6) continue;
      const ClaimEstimate va = value(pa), vb = value(pb);
      if (!(va.value > 0.0) || !(vb.value > 0.0)) continue;
      r.push_back(std::log(va.value / vb.value));
      const double sa = standard_error(va, pa.student_t) / va.value, sb = standard_error(vb, pb.student_t) / vb.value;
      var.push_back(sa * sa + sb * sb);
    }
  if (r.empty()) return nullptr;
  const double n = static_cast<double>(r.size());
  double own = 0.0;
  for (const double v : var) own += v / (n * n);
  const double scatter = r.size() > 1 ? standard_deviation(r) * standard_deviation(r) / n : 0.0;
  return {{"mean_ln_ratio", mean(r)}, {"ci95", estimators::z975 * std::sqrt(std::max(own, scatter))}, {"layers", r.size()}};
}

struct ReplicateStudy {
  json report = json::object();
  std::string markdown;
  std::string headline_clusters = "runs";
};

// Each replicate against its twin (the run of the same folder name without _s<seed>): the centre
// layers' D and T between the seeds, both seeds' offsets from the references; and over the 10 d
// concave chains run with both seeds, the correlation between neighbouring g of the seed-to-seed
// differences of each run's departure (mean y and slope of the slope statistic), which decides
// the clusters of the headline intervals (paper/methods.md, section 9, "Clusters").
ReplicateStudy replicate_study(const ScalingOptions& options, const ScalingBasis& basis) {
  ReplicateStudy out;
  if (options.replicates.empty()) return out;
  std::map<std::string, fs::path> twins;
  for (const auto* list : {&options.concave, &options.concave_L20, &options.g0})
    for (const fs::path& d : *list) twins[d.filename().string()] = d;
  const Reference* ref = nullptr;
  std::string ref_id;
  for (const char* id : {"lfl20", "lfl10", "wc20", "wc10"})
    if ((ref = basis.find(id))) {
      ref_id = id;
      break;
    }
  const std::regex seed_re(R"(^(.*)_s([0-9]+)$)");
  json pairs = json::object();
  struct ChainPoint {
    std::string chain;
    double g;
    double d_mean, d_slope;
  };
  std::vector<ChainPoint> chain_points;
  out.markdown += "| replicate | twin | layers | ln ratio D_yy/(gdot d^2) | D_xx/(gdot d^2) | T | offset from " + ref_id +
                  " (D_yy/(gdot d^2)): seed 1 | seed 2 |\n|---|---|---|---|---|---|---|---|\n";
  for (const fs::path& dir : options.replicates) {
    std::smatch m;
    const std::string name = dir.filename().string();
    if (!std::regex_match(name, m, seed_re) || !twins.contains(m[1].str()))
      throw InputError(dir, "a replicate folder is named <twin>_s<seed> after a run folder given to the scaling");
    const ConcaveCase a = read_case(dir, options.layers, options.require_stationary);
    const ConcaveCase b = read_case(twins[m[1].str()], options.layers, options.require_stationary);
    const std::vector<ScaledPoint> ca = centre_points(a), cb = centre_points(b);
    json e = {{"twin", m[1].str()},
              {"seed", std::stoi(m[2].str())},
              {"split_into_blocks", {a.split, b.split}},
              {"stationary", {a.stationary, b.stationary}},
              {"centre_layers", {ca.size(), cb.size()}},
              {"D_yy_over_gdot_d2", seed_difference(ca, cb, [](const ScaledPoint& p) { return p.yy_gdot; })},
              {"D_xx_over_gdot_d2", seed_difference(ca, cb, [](const ScaledPoint& p) { return p.xx_gdot; })},
              {"T", seed_difference(ca, cb, [](const ScaledPoint& p) { return p.T; })}};
    json offsets = json::object();
    std::string off_text[2] = {"n/a", "n/a"};
    if (ref) {
      int k = 0;
      for (const auto* pts : {&cb, &ca}) {
        const Offset o = mean_offset(*ref, *pts, Quantity::yy_gdot, FitForm::origin);
        offsets[k == 0 ? "seed_1" : "seed_2"] = {{"mean_ln_ratio", finite_or_null(o.estimate.value)},
                                                {"ci95", finite_or_null(o.estimate.ci95)}};
        off_text[k] = fmt::format("{:+.3f} +- {:.3f}", o.estimate.value, o.estimate.ci95);
        ++k;
      }
    }
    e["offset_from_" + ref_id] = offsets;
    // Both seeds' offsets from every reference (the g = 0 statement compares with each).
    json all = json::object();
    for (const char* id : {"wc10", "wc20", "lfl10", "lfl20"}) {
      const Reference* r = basis.find(id);
      if (!r) continue;
      json o = json::object();
      for (const Quantity q : all_quantities) {
        const Offset o1 = mean_offset(*r, cb, q, FitForm::origin), o2 = mean_offset(*r, ca, q, FitForm::origin);
        o[quantity_name(q)] = {{"seed_1", {{"mean_ln_ratio", finite_or_null(o1.estimate.value)}, {"ci95", finite_or_null(o1.estimate.ci95)}}},
                               {"seed_2", {{"mean_ln_ratio", finite_or_null(o2.estimate.value)}, {"ci95", finite_or_null(o2.estimate.ci95)}}}};
      }
      all[id] = o;
    }
    e["offsets"] = all;
    const auto cell_of = [](const json& j) {
      return j.is_object() ? fmt::format("{:+.3f} +- {:.3f}", j["mean_ln_ratio"].get<double>(), j["ci95"].get<double>())
                           : std::string("n/a");
    };
    out.markdown += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", name, m[1].str(), ca.size(),
                                cell_of(e["D_yy_over_gdot_d2"]), cell_of(e["D_xx_over_gdot_d2"]), cell_of(e["T"]),
                                off_text[0], off_text[1]);
    pairs[name] = e;
    // A concave run of the tier's 10 d chains: its departure for the chain correlation.
    if (ref && std::isfinite(a.g) && a.g > 0.0 && std::abs(a.cell_x - 10.0) < 1e-9 && !a.split && a.stationary &&
        !b.split && b.stationary) {
      std::vector<ScaledPoint> pa, pb;
      const double ta = at_path(a.diffusion, "statistics.student_t"), tb = at_path(b.diffusion, "statistics.student_t");
      for (const json& l : a.used_layers) pa.push_back(concave_point(l, a.key, ta, a.context));
      for (const json& l : b.used_layers) pb.push_back(concave_point(l, b.key, tb, b.context));
      const auto da = run_departures(*ref, pa, Quantity::yy_gdot), db = run_departures(*ref, pb, Quantity::yy_gdot);
      if (da.contains(a.key) && db.contains(b.key))
        chain_points.push_back({phi_key(b.phi_mean), b.g, da.at(a.key).mean_y - db.at(b.key).mean_y,
                                da.at(a.key).slope - db.at(b.key).slope});
    }
  }
  out.report["pairs"] = pairs;
  out.report["reference"] = ref_id;
  // The scatter of one run's centre layers from its history alone: the rms over the pairs of the
  // seed-to-seed mean ln ratio of D_yy/(gdot d^2), over sqrt 2 (each seed carries half of it).
  {
    double ss = 0.0;
    std::size_t n = 0;
    for (const auto& [name, e] : pairs.items())
      if (e["D_yy_over_gdot_d2"].is_object()) {
        const double r = e["D_yy_over_gdot_d2"]["mean_ln_ratio"].get<double>();
        ss += r * r;
        ++n;
      }
    out.report["seed_scatter"] = {{"rms_ln_ratio_D_yy", n > 0 ? json(std::sqrt(ss / static_cast<double>(n))) : json(nullptr)},
                                  {"per_run_ln_D_yy", n > 0 ? json(std::sqrt(ss / static_cast<double>(n) / 2.0)) : json(nullptr)},
                                  {"pairs", n}};
  }
  // Neighbouring g of one chain: corr(delta_k, delta_{k+1}), uncentred (delta has mean 0 when the
  // seeds are independent), Fisher's interval.
  std::ranges::sort(chain_points, [](const ChainPoint& x, const ChainPoint& y) {
    return x.chain != y.chain ? x.chain < y.chain : x.g < y.g;
  });
  json corr = json::object();
  bool correlated = false;
  for (const auto& [name, member] : {std::pair{"mean_y", &ChainPoint::d_mean}, std::pair{"slope", &ChainPoint::d_slope}}) {
    double sab = 0.0, saa = 0.0, sbb = 0.0;
    std::size_t n = 0;
    for (std::size_t k = 0; k + 1 < chain_points.size(); ++k) {
      if (chain_points[k].chain != chain_points[k + 1].chain) continue;
      const double x = chain_points[k].*member, y = chain_points[k + 1].*member;
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      sab += x * y;
      saa += x * x;
      sbb += y * y;
      ++n;
    }
    const double rho = n > 0 && saa > 0.0 && sbb > 0.0 ? sab / std::sqrt(saa * sbb) : nan;
    double lo = nan, hi = nan;
    if (n > 3 && std::abs(rho) < 1.0) {
      const double z = std::atanh(rho), w = estimators::z975 / std::sqrt(static_cast<double>(n) - 3.0);
      lo = std::tanh(z - w);
      hi = std::tanh(z + w);
    }
    correlated = correlated || lo > 0.0;
    corr[name] = {{"rho", finite_or_null(rho)}, {"ci95_lo", finite_or_null(lo)}, {"ci95_hi", finite_or_null(hi)},
                  {"neighbour_pairs", n}};
  }
  out.headline_clusters = correlated ? "chains" : "runs";
  corr["runs_compared"] = chain_points.size();
  corr["rule"] = "the headline intervals take the chains of preparation as clusters when the 95% interval of either "
                 "correlation lies above 0, the runs otherwise (chains as an alternative); fewer than 4 neighbour pairs "
                 "give no interval and leave the runs";
  corr["headline_clusters"] = out.headline_clusters;
  out.report["chain_correlation"] = corr;
  out.markdown += fmt::format(
      "\nCentre layers (|z - z0| <= 4 d), matched by height: mean ln(seed 2 / seed 1), 95% interval. Chains of "
      "preparation (10 d cells, {} runs with both seeds): correlation between neighbouring g of the seed-to-seed "
      "difference of a run's mean departure {} and of its slope {}; headline clusters: {}.\n\n",
      chain_points.size(), corr["mean_y"]["rho"].is_number() ? fmt::format("{:.2f}", corr["mean_y"]["rho"].get<double>()) : "n/a",
      corr["slope"]["rho"].is_number() ? fmt::format("{:.2f}", corr["slope"]["rho"].get<double>()) : "n/a",
      out.headline_clusters);
  return out;
}

// The g = 0 level of a reference: one factor per quantity and fit form from the centre layers of
// the g = 0 runs of one cross-section.
std::shared_ptr<Reference> level_reference(const std::string& id, const std::shared_ptr<const Reference>& base,
                                           const std::vector<const G0Run*>& runs) {
  auto r = std::make_shared<Reference>();
  r->kind = Reference::Kind::level;
  r->id = id;
  r->base = base;
  std::vector<ScaledPoint> centre;
  json from = json::array();
  for (const G0Run* g : runs) {
    centre.insert(centre.end(), g->centre.begin(), g->centre.end());
    from.push_back(g->c.key);
  }
  r->level_from = from;
  r->description = fmt::format("{} at the level of the centre layers of the g = 0 concave geometry ({} run(s))",
                               base->id, runs.size());
  for (const Quantity q : all_quantities)
    for (const FitForm f : {FitForm::origin, FitForm::intercept}) {
      const Offset o = mean_offset(*base, centre, q, f);
      const int fi = f == FitForm::origin ? 0 : 1;
      r->ln_factor[static_cast<int>(q)][fi] = o.estimate.value;
      // The factor's own noise; the base curve's enters through its sources' weights (it was
      // measured against the same curve, so that noise partly cancels in base x factor).
      r->ln_factor_se[static_cast<int>(q)][fi] = o.own_se;
      r->ln_factor_weight[static_cast<int>(q)][fi] = o.source_weight;
      r->ln_factor_source_se[static_cast<int>(q)][fi] = o.source_se_rel;
    }
  if (runs.empty()) r->base = nullptr;
  return r;
}

// ---- the 20 d concave cells against their 10 d twins ----
json layer_estimate(const json& l, const char* key) {
  return estimate(number_or_nan(l.value(key, json())), number_or_nan(l.value(std::string(key) + "_ci95", json())));
}

json cross_section(const std::vector<ConcaveCase>& wide, const std::vector<ConcaveCase>& twins, const fs::path& out,
                   std::string& markdown) {
  json result = json::object();
  if (wide.empty()) return result;
  markdown += "| case | stationary (20 d) | copies parted: v_y correlation at the window's start | mean ln(D_yy 20 d / 10 d) | "
              "mean ln(D_xx 20 d / 10 d) | mean ln(T 20 d / 10 d) | mean phi 20 d - 10 d |\n|---|---|---|---|---|---|---|\n";
  std::vector<std::pair<std::string, std::string>> blocks;
  std::ostringstream table;
  for (const ConcaveCase& w : wide) {
    const ConcaveCase* twin = nullptr;
    for (const ConcaveCase& t : twins)
      if (t.key == w.key) twin = &t;
    json entry = {{"stationary", w.stationary}, {"split_into_blocks", w.split}, {"twin", twin ? twin->key : ""}};
    if (w.profiles.is_object() && w.profiles.contains("tiling")) entry["tiling"] = w.profiles["tiling"];
    if (!twin || w.split || twin->split) {
      result[w.key] = entry;
      continue;
    }
    std::map<int, const json*> twin_layers;
    for (const json& l : twin->diffusion["layers"]) twin_layers[l.value("layer", -1)] = &l;
    json layers = json::array();
    std::map<std::string, std::vector<std::pair<double, double>>> logs;  // value, se
    if (!blocks.empty()) table << "\n\n";
    table << "# case " << w.key << "\n";
    const json& wl = w.diffusion["layers"];
    for (std::size_t i = 0; i < wl.size(); ++i) {
      const json& a = wl[i];
      const auto it = twin_layers.find(a.value("layer", -1));
      if (it == twin_layers.end() || a.value("wall", false)) continue;
      const json& b = *it->second;
      const bool next_to_wall = (i > 0 && wl[i - 1].value("wall", false)) || (i + 1 < wl.size() && wl[i + 1].value("wall", false));
      json layer = {{"z", a["z"]}, {"next_to_wall", next_to_wall}};
      for (const char* key : {"u", "T", "phi"}) layer[key] = {{"L20", layer_estimate(a, key)}, {"L10", layer_estimate(b, key)}};
      table << fmt::format("{:.4g}", number_or_nan(a["z"]));
      for (const char* key : {"u", "T", "phi"})
        table << fmt::format(" {:.6g} {:.6g} {:.6g} {:.6g}", number_or_nan(b.value(key, json())),
                             number_or_nan(b.value(std::string(key) + "_ci95", json())), number_or_nan(a.value(key, json())),
                             number_or_nan(a.value(std::string(key) + "_ci95", json())));
      for (const auto& [name, path] : {std::pair{"D_yy", "D.yy"}, std::pair{"D_xx", "D.xx_instantaneous"}}) {
        const ClaimEstimate ea = estimate_at(a, path), eb = estimate_at(b, path);
        layer[name] = {{"L20", estimate(ea.value, ea.ci95)}, {"L10", estimate(eb.value, eb.ci95)}};
        table << fmt::format(" {:.6g} {:.6g} {:.6g} {:.6g}", eb.value, eb.ci95, ea.value, ea.ci95);
        const bool both = ea.value > 0.0 && eb.value > 0.0 && std::isfinite(ea.ci95) && std::isfinite(eb.ci95);
        if (both && !next_to_wall) {
          const double se = std::hypot(ea.ci95 / ea.value, eb.ci95 / eb.value) / estimators::z975;
          logs[name].emplace_back(std::log(ea.value / eb.value), se);
        }
      }
      for (const char* key : {"T", "phi"}) {
        const double va = number_or_nan(a.value(key, json())), vb = number_or_nan(b.value(key, json()));
        const double ca = number_or_nan(a.value(std::string(key) + "_ci95", json()));
        const double cb = number_or_nan(b.value(std::string(key) + "_ci95", json()));
        if (next_to_wall || !std::isfinite(va) || !std::isfinite(vb)) continue;
        if (std::string(key) == "T" && va > 0.0 && vb > 0.0)
          logs["T"].emplace_back(std::log(va / vb), std::hypot(ca / va, cb / vb) / estimators::z975);
        if (std::string(key) == "phi") logs["phi"].emplace_back(va - vb, std::hypot(ca, cb) / estimators::z975);
      }
      for (const char* comp : {"yy", "xx_instantaneous"})
        layer[std::string("alpha_") + comp] = {
            {"L20", estimate(at_path(a, std::string("D.") + comp + ".alpha"), at_path(a, std::string("D.") + comp + ".alpha_ci95"))},
            {"L10", estimate(at_path(b, std::string("D.") + comp + ".alpha"), at_path(b, std::string("D.") + comp + ".alpha_ci95"))}};
      table << '\n';
      layers.push_back(layer);
    }
    blocks.emplace_back(w.key, "");
    entry["layers"] = layers;
    json summary = json::object();
    std::string cells;
    for (const char* name : {"D_yy", "D_xx", "T", "phi"}) {
      const auto& v = logs[name];
      if (v.empty()) {
        summary[name] = nullptr;
        cells += " n/a |";
        continue;
      }
      const double n = static_cast<double>(v.size());
      double m = 0.0, own = 0.0, scatter = 0.0;
      for (const auto& [x, se] : v) {
        m += x / n;
        own += se * se / (n * n);
      }
      for (const auto& [x, se] : v) scatter += (x - m) * (x - m) / ((n - 1.0) * n);
      const double ci = estimators::z975 * std::sqrt(std::max(own, v.size() > 1 ? scatter : 0.0));
      summary[name] = {{"mean", m}, {"ci95", ci}, {"layers", v.size()}};
      cells += fmt::format(" {:+.3f} +- {:.3f} |", m, ci);
    }
    entry["summary"] = summary;
    entry["summary_note"] =
        "mean over the flowing layers not next to a wall of ln(20 d / 10 d) (D_yy, D_xx instantaneous, T) or of the "
        "difference (phi); interval: the larger of the layers' intervals combined as independent and their scatter";
    std::string corr = "n/a";
    if (entry.contains("tiling"))
      corr = fmt::format("{:.3f}", entry["tiling"]["first_frame"].value("velocity_correlation_y", nan));
    markdown += fmt::format("| {} | {} | {} |{}\n", w.key, w.stationary ? "yes" : "no", corr, cells);
    result[w.key] = entry;
  }
  markdown += "\n";
  write_atomically(out / "cross_section.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: concave layers of the 20 x 20 x 20 d runs against their 10 x 10 x 20 d twins, "
         "one block per case\n# z  u_10 ci u_20 ci  T_10 ci T_20 ci  phi_10 ci phi_20 ci  Dyy_10 ci Dyy_20 ci  "
         "Dxx_10 ci Dxx_20 ci (instantaneous)\n"
      << table.str();
  });
  write_atomically(out / "cross_section.gp", [&](std::ostream& o) {
    o << "# granular-analysis scaling: the blocks of cross_section.dat\nn_cross = " << blocks.size()
      << "\narray cross_case[" << std::max<std::size_t>(blocks.size(), 1) << "]\n";
    for (std::size_t k = 0; k < blocks.size(); ++k) o << fmt::format("cross_case[{}] = \"{}\"\n", k + 1, blocks[k].first);
  });
  // One row per case: its summary (the mean ln(20 d / 10 d) over its flowing layers not next to a
  // wall), for Fig. B (d).
  write_atomically(out / "cross_section_summary.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: per case, the mean over its flowing layers not next to a wall of "
         "ln(D(20 d)/D(10 d)) and its 95% interval (basis.cross_section summary)\n"
         "# k  mean_ln_Dyy ci95  mean_ln_Dxx ci95 (instantaneous)  layers  case\n";
    std::size_t k = 0;
    for (const auto& [key, entry] : blocks) {
      ++k;
      const json& summary = result[key]["summary"];
      const auto part = [&](const char* name, const char* field) {
        return summary[name].is_object() ? summary[name][field].get<double>() : nan;
      };
      const double layers = summary["D_yy"].is_object() ? summary["D_yy"]["layers"].get<double>() : 0.0;
      o << fmt::format("{} {:.6g} {:.6g} {:.6g} {:.6g} {:.0f} {}\n", k, part("D_yy", "mean"), part("D_yy", "ci95"),
                       part("D_xx", "mean"), part("D_xx", "ci95"), layers, key);
    }
  });
  return result;
}

struct BasisResult {
  ScalingBasis basis;
  json report = json::object();
  std::string markdown;
};

BasisResult build_basis(const ScalingOptions& options, const HomogeneousPoints& hom,
                        const std::vector<ConcaveCase>& cases, const ConcavePoints& concave) {
  BasisResult b;
  using Kind = Reference::Kind;
  const std::vector<ReferenceNode> nodes10 = read_reference_nodes(options.homogeneous);
  const std::vector<ReferenceNode> nodes20 = read_reference_nodes(options.homogeneous_L20);
  auto wc10 = make_reference(Kind::whole_cell, "wc10", "whole cell, the tier's 10 d cubes", nodes10);
  auto wc20 = make_reference(Kind::whole_cell, "wc20", "whole cell, the paper's 20 d cubes", nodes20);
  auto lfl10 = make_reference(Kind::layer_pieces, "lfl10",
                              "layer pieces of the 10 d cubes, refitted over each layer's own window of rescaled lags",
                              nodes10);
  auto lfl20 = make_reference(Kind::layer_pieces, "lfl20",
                              "layer pieces of the 20 d cubes, refitted over each layer's own window of rescaled lags",
                              nodes20);
  b.basis.references = {wc10, wc20, lfl10, lfl20};
  // The 20 d concave runs.
  std::vector<ConcaveCase> wide;
  for (const fs::path& dir : options.concave_L20) wide.push_back(read_case(dir, options.layers, options.require_stationary));
  std::vector<json> wide_docs;
  for (const ConcaveCase& c : wide) {
    wide_docs.push_back(c.diffusion);
    b.basis.runs_L20.push_back(claim_run(c));
    const double t = at_path(c.diffusion, "statistics.student_t");
    // Labelled apart from the 10 d run of the same case (its chain, the phi and seed, is shared).
    for (const json& layer : c.used_layers)
      b.basis.concave_L20.push_back(concave_point(layer, "L20_" + c.key, t, c.context));
  }
  b.basis.concave_L20_measure_strain = mean_window_strain(wide_docs);
  if (!wide.empty()) {
    std::vector<const ConcaveCase*> plotted;
    for (const ConcaveCase& c : wide)
      if (!c.used_layers.empty()) plotted.push_back(&c);
    write_concave_tables(options.out_dir, plotted, "concave_L20", "_L20");
  }
  // The g = 0 runs and the level references.
  const std::vector<G0Run> g0 = read_g0_runs(options);
  std::vector<const G0Run*> g0_L10, g0_L20;
  for (const G0Run& r : g0) {
    if (std::abs(r.c.cell_z - 20.0) > 1e-9) continue;  // the wall-distance run is a study, not a level
    (std::abs(r.c.cell_x - 20.0) < 1e-9 ? g0_L20 : g0_L10).push_back(&r);
  }
  const std::shared_ptr<const Reference> level_base = wc20->usable() ? wc20 : wc10;
  if (!g0_L10.empty()) b.basis.references.push_back(level_reference("g0_L10", level_base, g0_L10));
  if (!g0_L20.empty()) b.basis.references.push_back(level_reference("g0_L20", level_base, g0_L20));

  const double tau_hi = median_tau_hi(concave.points);
  json refs = json::array();
  for (const auto& r : b.basis.references) {
    if (!r->usable()) continue;
    json e = {{"id", r->id}, {"description", r->description}};
    if (r->kind == Kind::level) {
      e["level_from"] = r->level_from;
      json f = json::object();
      for (const Quantity q : all_quantities)
        f[quantity_name(q)] = {{"ln_factor", finite_or_null(r->ln_factor[static_cast<int>(q)][0])},
                               {"ci95", finite_or_null(estimators::z975 * r->ln_factor_se[static_cast<int>(q)][0])}};
      e["level"] = f;
    }
    e["curve"] = reference_curve_json(*r, 1.0, tau_hi);
    refs.push_back(e);
  }
  b.report["references"] = refs;
  b.report["curve_window"] = {{"tau_lo", 1.0},
                              {"tau_hi", finite_or_null(tau_hi)},
                              {"rule", "the layer-piece curves are drawn over 1 <= tau <= the median of the largest "
                                       "fitted rescaled lag of the tier's concave layers; the claims refit every "
                                       "layer's reference over that layer's own window"}};
  write_reference_curves(options.out_dir, b.basis, 1.0, tau_hi);
  std::string size_md, g0_md, cross_md;
  b.report["size_study"] = size_study(options, std::isfinite(tau_hi) ? tau_hi : 3.0, size_md);
  if (!b.report["size_study"].empty()) write_size_table(options.out_dir, b.report["size_study"]);
  b.report["g0"] = g0_study(g0, b.basis, options.out_dir, g0_md);
  for (const fs::path& dir : options.paper_protocol)
    b.basis.protocol_runs.push_back(claim_run(read_case(dir, options.layers, options.require_stationary)));
  const ReplicateStudy replicates = replicate_study(options, b.basis);
  b.report["replicates"] = replicates.report;
  b.basis.headline_clusters = replicates.headline_clusters;
  b.report["cross_section"] = cross_section(wide, cases, options.out_dir, cross_md);
  if (!size_md.empty()) b.markdown += "### The size of the homogeneous cell\n\n" + size_md;
  if (!g0_md.empty()) b.markdown += "### Where the concave geometry meets homogeneous shear (g = 0)\n\n" + g0_md;
  if (!cross_md.empty()) b.markdown += "### The paper's 20 x 20 x 20 d cell against the 10 x 10 x 20 d one\n\n" + cross_md;
  if (!replicates.markdown.empty()) b.markdown += "### A second seed\n\n" + replicates.markdown;
  (void)hom;
  return b;
}

// The design study's flows (figures/figD/README.md): their layers join the scaled points of the
// claims (flows "design"), the 20 d replications those of the 20 d cell, each marked with its twin.
json add_design_flows(const DesignCases& design, ClaimInputs& inputs, ScalingBasis& basis) {
  json out = json::object();
  const std::vector<ConcaveCase>& narrow = design.narrow;
  const std::vector<ConcaveCase>& wide = design.wide;
  const auto has = [](const std::vector<ConcaveCase>& v, const std::string& key) {
    return std::ranges::any_of(v, [&](const ConcaveCase& c) { return c.key == key; });
  };
  for (auto* list : {&narrow, &wide}) {
    const bool is_wide = list == &wide;
    for (const ConcaveCase& c : *list) {
      const double t = at_path(c.diffusion, "statistics.student_t");
      const bool twinned = is_wide ? has(narrow, c.key) : has(wide, c.key);
      for (const json& layer : c.used_layers) {
        ScaledPoint p = concave_point(layer, (is_wide ? "L20_" : "") + c.key, t, c.context);
        p.flows = "design";
        if (twinned) p.twin = (is_wide ? "" : "L20_") + c.key;
        (is_wide ? basis.concave_L20 : inputs.concave).push_back(p);
      }
      out[(is_wide ? "L20_" : "") + c.key] = {{"dir", c.dir.string()},
                                             {"cell", {c.cell_x, c.cell_x, c.cell_z}},
                                             {"stationary", c.stationary},
                                             {"split_into_blocks", c.split},
                                             {"layers_used", c.used_layers.size()}};
    }
  }
  return out;
}

// The robustness table of the claims of Figs. 3 and 4 (basis.md).
// "value +- ci95"; an estimate without a finite interval (fewer than 3 clusters) says so.
std::string value_with_interval(const json& value, const json& ci95) {
  if (!value.is_number()) return "n/a";
  const double ci = ci95.is_number() ? ci95.get<double>() : nan;
  if (!std::isfinite(ci)) return fmt::format("{:.4g} (no interval: fewer than 3 clusters)", value.get<double>());
  return fmt::format("{:.4g} +- {:.2g}", value.get<double>(), ci);
}

std::string robustness_markdown(const json& claims) {
  std::string md = "### What each verdict of Figs. 3 and 4 rests on\n\n"
                   "| claim | headline choice | statistic | verdict | under the alternatives |\n|---|---|---|---|---|\n";
  std::string detail;
  for (const json& c : claims) {
    if (!c.contains("robustness")) continue;
    const json& h = c["details"]["headline_choice"];
    const json& s = c["statistic"];
    std::string choice;
    for (const auto& [key, value] : h.items())
      if (value.is_string()) choice += (choice.empty() ? "" : ", ") + key + " " + value.get<std::string>();
    md += fmt::format("| `{}` | {} | {} | {} | {} |\n", c["id"].get<std::string>(), choice,
                      value_with_interval(s["value"], s["ci95"]),
                      c["verdict"].get<std::string>(), c["robustness_summary"]["summary"].get<std::string>());
    detail += fmt::format("\n`{}`:\n\n| changed | to | statistic | value | verdict | layers (other group) | runs |\n|---|---|---|---|---|---|---|\n",
                          c["id"].get<std::string>());
    for (const json& v : c["robustness"]) {
      const std::string dim = v["dimension"];
      const std::string to = v["choice"][dim].get<std::string>();
      detail += fmt::format("| {} | {} | {} | {} | {} | {} ({}) | {} |\n", dim, to, v["statistic"].get<std::string>(),
                            value_with_interval(v["value"], v["ci95"]),
                            v["verdict"].get<std::string>(), v["points"].get<std::size_t>(), v["points_other_group"].get<std::size_t>(),
                            v["runs"].get<std::size_t>());
    }
  }
  return md + detail + "\n";
}

// How many claims have each verdict.
json verdict_counts(const json& claims) {
  json verdicts = {{"reproduced", 0}, {"not reproduced", 0}, {"unresolved", 0}, {"inconsistent", 0}};
  for (const json& c : claims) verdicts[c["verdict"].get<std::string>()] = verdicts[c["verdict"].get<std::string>()].get<int>() + 1;
  return verdicts;
}

// scaling.json: the inputs, the points of both flows, the runs set apart, counts and claims.
json scaling_json(const ScalingOptions& options, const HomogeneousPoints& hom,
                  const ConcavePoints& concave, const std::vector<ConcaveCase>& cases,
                  const json& claims) {
  json claims_by_id = json::object();
  for (const json& c : claims) claims_by_id[c["id"].get<std::string>()] = c;

  json result;
  result["inputs"] = {{"homogeneous", json::array()}, {"concave", json::array()}};
  for (const auto& dir : options.homogeneous) result["inputs"]["homogeneous"].push_back(dir.string());
  for (const auto& dir : options.concave) result["inputs"]["concave"].push_back(dir.string());
  result["analysis_version"] = GRANULAR_VERSION;
  result["analysis_commit"] = tier_analysis_commit();
  result["tier"] = options.tier;
  result["concave_xx_component"] = concave_xx;
  result["layer_selection"] =
      options.layers == "analysis"
          ? "used_for_scalings of diffusion.json (its used_for_scalings_rule)"
          : "fitted: every flowing layer not adjacent to a wall with D_yy and D_xx fitted, whatever its ci95";
  result["homogeneous"] = hom.by_phi;
  result["concave"] = concave.by_case;
  result["split_runs"] = concave.split_runs;
  json not_stationary = json::array();
  for (const ConcaveCase& c : cases)
    if (!c.split && !c.stationary) not_stationary.push_back(c.key);
  result["not_stationary_runs"] = not_stationary;
  result["stationarity_rule"] =
      options.require_stationary
          ? "runs whose profiles fail the stationarity rules (halves and trend, profiles.json) are "
            "listed in not_stationary_runs and kept out of the scalings and the claims about "
            "steady flows"
          : "every unsplit run enters the scalings, stationary or not";
  result["counts"] = {{"homogeneous_runs", hom.points.size()},
                      {"concave_runs", cases.size()},
                      {"concave_split", concave.split_runs.size()},
                      {"concave_layers_used", concave.points.size()}};
  result["claims"] = claims_by_id;
  result["verdict_counts"] = verdict_counts(claims);
  return result;
}

// The restitution of the kinetic-theory comparison: the one given, or the one scene value of the
// homogeneous runs (read once, from the scenes recorded in their diffusion.json: contact.restitution,
// or the en of the params line of an imported LAMMPS run).
double kinetic_theory_restitution(const ScalingOptions& options, const HomogeneousPoints& hom) {
  if (std::isfinite(options.kinetic_theory.restitution)) return options.kinetic_theory.restitution;
  double e = nan;
  for (std::size_t k = 0; k < hom.docs.size(); ++k) {
    const toml::table scene = scene_of(hom.docs[k]);
    double run_e = scene_number(scene, SceneKey::contact_restitution);
    if (!std::isfinite(run_e)) run_e = scene_number(scene, SceneKey::lammps_en);  // an imported LAMMPS run
    const std::string& run = hom.points[k].cluster;
    if (!std::isfinite(run_e))
      throw InputError(options.out_dir, fmt::format("homogeneous run {}: its scene states no contact.restitution "
                                                    "(pass --restitution)", run));
    if (std::isfinite(e) && run_e != e)
      throw InputError(options.out_dir, fmt::format("homogeneous run {}: contact.restitution = {:g}, the runs before "
                                                    "it {:g}: one kinetic theory needs one restitution (pass "
                                                    "--restitution)", run, run_e, e));
    e = run_e;
  }
  return e;
}

}  // namespace

// The analyses of the runs the scaling reads: the analysis_commit of each of their documents
// (diffusion.json, profiles.json, layer_control.json). `commit` is that commit when every
// document names the same one, else "mixed"; `documents` counts them per commit ("none recorded"
// for a document written before the analysis recorded it); `first_other` names the first document
// that differs from the first one read. The check figdata.one_analysis fails on "mixed"
// (figures/one_analysis.cmake): a tier's claims must come from one analysis.
json analyses_of_runs(const ScalingOptions& options) {
  std::map<std::string, int> counts;
  std::string first_commit, first_other;
  fs::path first;
  for (const auto* list : {&options.homogeneous, &options.concave, &options.homogeneous_L20, &options.size_study,
                           &options.g0, &options.concave_L20, &options.replicates, &options.paper_protocol,
                           &options.design_pilots, &options.design_flows, &options.design_flows_L20})
    for (const fs::path& dir : *list)
      for (const char* name : {"diffusion.json", "profiles.json", "layer_control.json"}) {
        const fs::path file = dir / name;
        if (!fs::exists(file)) continue;
        const json doc = read_json(file);
        const auto found = doc.find("analysis_commit");
        const std::string c = found != doc.end() && found->is_string() ? found->get<std::string>() : "none recorded";
        ++counts[c];
        if (first.empty()) {
          first = file;
          first_commit = c;
        } else if (c != first_commit && first_other.empty()) {
          first_other = fmt::format("{} ({}; {} has {})", file.string(), c, first.string(), first_commit);
        }
      }
  json out;
  out["commit"] = counts.size() == 1 && first_commit != "none recorded" ? first_commit : std::string("mixed");
  out["documents"] = counts;
  out["first_other"] = first_other;
  out["rule"] = "every document of every run names one analysis_commit (the commit of the per-run analysis code)";
  return out;
}

json run_scaling(const ScalingOptions& given) {
  ScalingOptions options = given;
  if (options.homogeneous.empty())
    throw InputError(options.out_dir, "scaling needs at least one --homogeneous run folder");
  if (options.layers != "analysis" && options.layers != "fitted")
    throw InputError(options.out_dir, "--layers must be analysis or fitted, not '" + options.layers + "'");
  const json run_analyses = analyses_of_runs(options);
  create_output_directory(options.out_dir);
  const fs::path& out = options.out_dir;

  const HomogeneousPoints hom = collect_homogeneous_points(options.homogeneous);
  options.kinetic_theory.restitution = kinetic_theory_restitution(options, hom);
  const std::vector<ConcaveCase> cases = read_concave_cases(options);
  const ConcavePoints concave = collect_concave_points(cases);
  const DesignCases design_cases = read_design_cases(options);
  write_scaling_tables(options, hom, cases, design_cases);

  BasisResult basis = build_basis(options, hom, cases, concave);
  ClaimInputs inputs = claim_inputs(options, hom, concave, cases);
  json design_flows = add_design_flows(design_cases, inputs, basis.basis);
  inputs.basis = &basis.basis;
  const json claims = evaluate_claims(inputs);
  json result = scaling_json(options, hom, concave, cases, claims);
  result["case_analysis_commit"] = run_analyses["commit"];
  result["case_analyses"] = run_analyses;
  result["basis"] = basis.report;
  if (!design_flows.empty()) result["design_flows"] = design_flows;
  if (!options.design_pilots.empty()) {
    std::string design_md;
    const json design = design_study(options.design_pilots, inputs, options.design_budget_core_hours, out, design_md);
    write_json(out / "design.json", design);
    write_atomically(out / "design.md", [&](std::ostream& o) { o << design_md; });
    const json last = design["order"].empty() ? json(nullptr) : design["order"].back();
    result["design"] = {{"new_flows", design["new_flows"]},
                        {"spent_core_hours", design["spent_core_hours"]},
                        {"budget_core_hours", design["budget_core_hours"]},
                        {"candidates", design["candidates"].size()},
                        {"power_either_hypothesis", last.is_null() ? json(nullptr) : last["power_either_hypothesis"]}};
    for (const auto& dir : options.design_pilots) result["inputs"]["design_pilots"].push_back(dir.string());
  }
  for (const auto& dir : options.homogeneous_L20) result["inputs"]["homogeneous_L20"].push_back(dir.string());
  for (const auto& dir : options.size_study) result["inputs"]["size_study"].push_back(dir.string());
  for (const auto& dir : options.g0) result["inputs"]["g0"].push_back(dir.string());
  for (const auto& dir : options.concave_L20) result["inputs"]["concave_L20"].push_back(dir.string());
  for (const auto& dir : options.replicates) result["inputs"]["replicates"].push_back(dir.string());
  for (const auto& dir : options.paper_protocol) result["inputs"]["paper_protocol"].push_back(dir.string());
  // The slope of Figs. 3 and 4: every layer's departure from the shear-rate scaling against its
  // temperature excess, both less the run's mean over its bulk layers (slope_layers.dat, slope.gp).
  write_atomically(out / "slope_layers.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: the layers of the slope claims, block 0 D_yy, block 1 D_xx\n"
         "# x y x_in_run y_in_run flows(0 tier 10 d, 1 tier 20 d, 2 design) wall_side(1: not in the headline)\n";
    bool first = true;
    for (const Quantity q : {Quantity::yy_gdot, Quantity::xx_gdot}) {
      if (!first) o << "\n\n";
      first = false;
      const std::vector<SlopeLayer> layers = slope_layers(inputs, q);
      for (const SlopeLayer& l : layers)
        o << fmt::format("{:.6g} {:.6g} {:.6g} {:.6g} {} {}\n", l.x, l.y, l.x_in_run, l.y_in_run, l.flows,
                         l.wall_side ? 1 : 0);
      if (layers.empty()) o << "nan nan nan nan 0 0\n";
    }
  });
  write_atomically(out / "slope.gp", [&](std::ostream& o) {
    o << "# granular-analysis scaling: the headline slopes of diffusivity_follows_temperature_yy, _xx\n";
    for (const json& c : claims) {
      const std::string id = c["id"];
      if (id.rfind("diffusivity_follows_temperature_", 0) != 0) continue;
      const std::string comp = id.substr(id.size() - 2);
      const json& st = c["statistic"];
      o << fmt::format("slope_{0} = {1}\nslope_{0}_ci = {2}\nslope_{0}_verdict = \"{3}\"\n", comp,
                       st["value"].is_number() ? st["value"].get<double>() : nan,
                       st["ci95"].is_number() ? st["ci95"].get<double>() : nan, c["verdict"].get<std::string>());
    }
  });
  write_atomically(out / "claims.md", [&](std::ostream& o) { o << claims_table(claims); });
  if (!options.answer.empty() && fs::exists(options.answer)) {
    const json answer = read_json(options.answer);
    write_atomically(out / "verdicts.md", [&](std::ostream& o) {
      o << verdict_table(claims, answer, options.answer_label, options.tier_label);
    });
    result["answer"] = {{"claims", options.answer.string()}, {"label", options.answer_label}};
  } else {
    write_atomically(out / "verdicts.md", [&](std::ostream& o) {
      if (!options.answer_label.empty()) o << "The package's answer: " << options.answer_label << ".\n\n";
      o << verdict_table(claims);
    });
  }
  write_atomically(out / "basis.md", [&](std::ostream& o) { o << basis.markdown << robustness_markdown(claims); });
  write_json(out / "claims.json", claims);
  // Written last: its presence means every table above is complete.
  write_json(out / "scaling.json", result);
  return result;
}

}  // namespace granular_analysis
