#include "granular_analysis/scaling.hpp"
#include "granular_analysis/common.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <sstream>
#include <string>

#include "granular_analysis/claims.hpp"
#include "granular_analysis/error.hpp"
#include "granular_analysis/output.hpp"
#include "granular_analysis/statistics.hpp"
#include "granular_analysis/trajectory.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace granular_analysis {

namespace {

double number_or_nan(const json& node) { return node.is_number() ? node.get<double>() : nan; }

// doc at a dotted path, NaN when absent or null.
double at_path(const json& doc, const std::string& path) {
  const json* node = &doc;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const std::string key = path.substr(start, dot - start);
    if (!node->is_object() || !node->contains(key)) return nan;
    node = &(*node)[key];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return number_or_nan(*node);
}

ClaimEstimate estimate_at(const json& doc, const std::string& path) {
  return {at_path(doc, path + ".value"), at_path(doc, path + ".ci95")};
}

// Streamwise diffusivity of the concave flow: the displacement corrected with the instantaneous
// mean-flow profile, the correction under which the paper fits D_xx.
constexpr const char* concave_xx = "xx_instantaneous";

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
  return p;
}

ScaledPoint concave_point(const json& layer, const std::string& run, double student_t) {
  ScaledPoint p;
  p.cluster = run;
  p.phi = number_or_nan(layer["phi"]);
  p.dgradT_over_T = number_or_nan(layer["dgradT_over_T"]);
  p.student_t = student_t;
  const std::string xx = std::string("D.") + concave_xx;
  p.D_yy = estimate_at(layer, "D.yy");
  p.D_xx = estimate_at(layer, xx);
  p.D_xy = estimate_at(layer, "D.xy");
  p.yy_gdot = estimate_at(layer, "D.yy.D_over_gdot_d2");
  p.xx_gdot = estimate_at(layer, xx + ".D_over_gdot_d2");
  p.yy_sqrtT = estimate_at(layer, "D.yy.D_over_d_sqrtT");
  p.xx_sqrtT = estimate_at(layer, xx + ".D_over_d_sqrtT");
  p.alpha_yy = {at_path(layer, "D.yy.alpha"), at_path(layer, "D.yy.alpha_ci95")};
  p.alpha_xx_instantaneous = {at_path(layer, xx + ".alpha"), at_path(layer, xx + ".alpha_ci95")};
  p.alpha_xx_time_averaged = {at_path(layer, "D.xx_time_averaged.alpha"),
                              at_path(layer, "D.xx_time_averaged.alpha_ci95")};
  return p;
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

// A number of a scene, NaN if absent.
double scene_number(const toml::table& scene, const char* path) {
  if (const auto v = scene.at_path(path).value<double>()) return *v;
  return nan;
}

struct ConcaveCase {
  fs::path dir;
  std::string key;
  // The homogeneous initial state's mean solid fraction (particles.phi of the scene); the
  // measured `phi` of /parameters counts the wall particles too.
  double phi_mean = nan;
  double g = nan;
  bool split = false;
  bool stationary = true;
  json diffusion;
  json profiles;  // profiles.json when present
  std::vector<json> used_layers;
};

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
  const toml::table scene = scene_of(c.diffusion);
  c.phi_mean = scene_number(scene, "particles.phi");
  c.g = c.diffusion.contains("g") && c.diffusion["g"].is_number() ? c.diffusion["g"].get<double>()
                                                                  : scene_number(scene, "flow.g");
  c.key = phi_key(c.phi_mean) + "_" + g_key(c.g);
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
    p.used = std::ranges::any_of(c.used_layers, [&](const json& u) { return u["layer"] == l["layer"]; });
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

void write_estimate(std::ostream& out, const ClaimEstimate& e) {
  out << fmt::format(" {:.6g} {:.6g}", e.value, e.ci95);
}

void write_point_columns(std::ostream& o, const ScaledPoint& p) {
  for (const ClaimEstimate& e : {p.yy_gdot, p.xx_gdot, p.yy_sqrtT, p.xx_sqrtT, p.alpha_yy,
                                 p.alpha_xx_instantaneous})
    write_estimate(o, e);
}

// ---- tables for gnuplot ------------------------------------------------------------------

void write_homogeneous_table(const fs::path& out, const std::vector<ScaledPoint>& hom,
                             const std::vector<json>& docs) {
  write_atomically(out / "homogeneous.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: homogeneous shear, one run a row (whole-cell D)\n"
         "# phi T shear_rate  Dyy/(gdot d^2) ci95  Dxx/(gdot d^2) ci95  Dyy/(d sqrtT) ci95  "
         "Dxx/(d sqrtT) ci95  alpha_yy ci95  alpha_xx ci95\n";
    for (std::size_t i = 0; i < hom.size(); ++i) {
      o << fmt::format("{:.6g} {:.6g} {:.6g}", hom[i].phi, number_or_nan(docs[i]["T"]),
                       number_or_nan(docs[i]["shear_rate"]));
      write_point_columns(o, hom[i]);
      o << '\n';
    }
  });
}

// One gnuplot `index` block per case with at least one used layer; concave_cases.gp says which
// case each block is, so plot.gp can pick the colour (mean phi) and symbol (g).
void write_concave_tables(const fs::path& out, const std::vector<const ConcaveCase*>& plotted) {
  write_atomically(out / "concave.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: concave flow, layers selected for the scalings "
         "(layer_selection in scaling.json); one block per case (phi_mean, g), blocks separated "
         "by two blank lines\n"
         "# z phi T shear_rate dgradT_over_T  Dyy/(gdot d^2) ci95  Dxx/(gdot d^2) ci95  "
         "Dyy/(d sqrtT) ci95  Dxx/(d sqrtT) ci95  alpha_yy ci95  alpha_xx ci95 (xx: instantaneous "
         "mean-flow correction)\n";
    for (std::size_t k = 0; k < plotted.size(); ++k) {
      if (k > 0) o << "\n\n";
      o << fmt::format("# case {} phi_mean {} g {:g}\n", plotted[k]->key, plotted[k]->phi_mean,
                       plotted[k]->g);
      for (const json& layer : plotted[k]->used_layers) {
        const ScaledPoint p = concave_point(layer, plotted[k]->key, nan);
        o << fmt::format("{:.4g} {:.6g} {:.6g} {:.6g} {:.6g}", number_or_nan(layer["z"]), p.phi,
                         number_or_nan(layer["T"]), number_or_nan(layer["shear_rate"]),
                         number_or_nan(layer["dgradT_over_T"]));
        write_point_columns(o, p);
        o << '\n';
      }
    }
  });
  write_atomically(out / "concave_cases.gp", [&](std::ostream& o) {
    o << "# granular-analysis scaling: the blocks of concave.dat (gnuplot index k-1 = case k)\n";
    o << "n_cases = " << plotted.size() << "\n";
    const std::size_t n = std::max<std::size_t>(plotted.size(), 1);
    o << "array case_phi[" << n << "]\narray case_g[" << n << "]\n";
    for (std::size_t k = 0; k < plotted.size(); ++k)
      o << fmt::format("case_phi[{}] = {}; case_g[{}] = {:g}\n", k + 1, plotted[k]->phi_mean, k + 1,
                       plotted[k]->g);
  });
}

void write_kinetic_theory_tables(const fs::path& out, const std::vector<ScaledPoint>& hom,
                                 const KineticTheory& kt) {
  const ContactRdf rdfs[] = {ContactRdf::carnahan_starling, ContactRdf::diverging,
                             ContactRdf::torquato};
  write_atomically(out / "kinetic_theory.dat", [&](std::ostream& o) {
    o << fmt::format(
        "# granular-analysis scaling: kinetic theory D/(d sqrt T) = sqrt(pi)/(8 (1+e) phi g0), "
        "e = {}\n# phi  carnahan_starling ({})  diverging ({}, phi_f = {}, phi_c = {})  torquato "
        "({})\n",
        kt.restitution, rdf_formula(ContactRdf::carnahan_starling),
        rdf_formula(ContactRdf::diverging), kt.phi_f, kt.phi_c, rdf_formula(ContactRdf::torquato));
    for (double phi = 0.30; phi < kt.phi_c - 1e-9; phi += 0.001) {
      o << fmt::format("{:.4f}", phi);
      for (const ContactRdf rdf : rdfs)
        o << fmt::format(" {:.6g}", kinetic_theory_D_over_d_sqrtT(rdf, phi, kt));
      o << '\n';
    }
  });
  write_atomically(out / "kt_ratio.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: homogeneous D_yy measured over kinetic theory\n"
         "# phi  ratio_carnahan_starling ci95  ratio_diverging ci95  ratio_torquato ci95\n";
    for (const ScaledPoint& p : hom) {
      o << fmt::format("{:.6g}", p.phi);
      for (const ContactRdf rdf : rdfs) {
        const double predicted = kinetic_theory_D_over_d_sqrtT(rdf, p.phi, kt);
        write_estimate(o, {p.yy_sqrtT.value / predicted, p.yy_sqrtT.ci95 / predicted});
      }
      o << '\n';
    }
  });
}

// Fig. 2: the profiles of the runs at profiles_phi, every flowing layer, `selected` marks the
// bold part.
void write_fig2_tables(const fs::path& out, const std::vector<const ConcaveCase*>& fig2,
                       double profiles_phi) {
  write_atomically(out / "profiles_fig2.dat", [&](std::ostream& o) {
    o << fmt::format("# granular-analysis scaling: concave flow profiles at phi_mean = {}, one block per g\n"
                     "# z u T phi selected(0/1: in the scalings; 0 for a run that is not stationary) dgradT_over_T\n",
                     profiles_phi);
    for (std::size_t k = 0; k < fig2.size(); ++k) {
      if (k > 0) o << "\n\n";
      o << fmt::format("# case {} g {:g}\n", fig2[k]->key, fig2[k]->g);
      for (const json& layer : fig2[k]->diffusion["layers"]) {
        if (layer.value("wall", false)) continue;
        const bool used = std::ranges::any_of(fig2[k]->used_layers, [&](const json& u) {
          return u["layer"] == layer["layer"];
        });
        o << fmt::format("{:.4g} {:.6g} {:.6g} {:.6g} {} {:.6g}\n", number_or_nan(layer["z"]),
                         number_or_nan(layer["u"]), number_or_nan(layer["T"]), number_or_nan(layer["phi"]),
                         used ? 1 : 0, number_or_nan(layer["dgradT_over_T"]));
      }
    }
  });
  write_atomically(out / "profiles_fig2.gp", [&](std::ostream& o) {
    const std::size_t n = std::max<std::size_t>(fig2.size(), 1);
    o << "# granular-analysis scaling: the blocks of profiles_fig2.dat\nn_profiles = " << fig2.size()
      << "\narray profile_g[" << n << "]\narray profile_stationary[" << n << "]\n";
    for (std::size_t k = 0; k < fig2.size(); ++k)
      o << fmt::format("profile_g[{}] = {:g}; profile_stationary[{}] = {}\n", k + 1, fig2[k]->g,
                       k + 1, fig2[k]->stationary ? 1 : 0);
  });
}

// Supplementary analysis: alpha(z) for both mean-flow corrections, every fitted flowing layer.
void write_alpha_tables(const fs::path& out, const std::vector<ConcaveCase>& cases) {
  std::vector<const ConcaveCase*> listed;
  for (const ConcaveCase& c : cases)
    if (!c.split) listed.push_back(&c);
  write_atomically(out / "alpha_layers.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: MSD exponents per layer, one block per concave case\n"
         "# z alpha_xx_instantaneous ci95 alpha_xx_time_averaged ci95 alpha_yy ci95 dgradT_over_T "
         "selected(0/1: in the scalings; 0 for a run that is not stationary) alpha_xx_plug ci95\n";
    for (std::size_t k = 0; k < listed.size(); ++k) {
      if (k > 0) o << "\n\n";
      const ConcaveCase& c = *listed[k];
      o << fmt::format("# case {} phi_mean {} g {:g}\n", c.key, c.phi_mean, c.g);
      for (const json& layer : c.diffusion["layers"]) {
        if (layer.value("wall", false) || !layer.contains("D") || !layer["D"].is_object()) continue;
        o << fmt::format("{:.4g}", number_or_nan(layer["z"]));
        for (const char* comp : {"xx_instantaneous", "xx_time_averaged", "yy"})
          write_estimate(o, {at_path(layer, std::string("D.") + comp + ".alpha"),
                             at_path(layer, std::string("D.") + comp + ".alpha_ci95")});
        const bool used = std::ranges::any_of(c.used_layers, [&](const json& u) {
          return u["layer"] == layer["layer"];
        });
        o << fmt::format(" {:.6g} {}", number_or_nan(layer["dgradT_over_T"]), used ? 1 : 0);
        write_estimate(o, {at_path(layer, "D.xx_plug.alpha"), at_path(layer, "D.xx_plug.alpha_ci95")});
        o << '\n';
      }
    }
  });
  write_atomically(out / "alpha_layers.gp", [&](std::ostream& o) {
    o << "# granular-analysis scaling: the blocks of alpha_layers.dat\nn_alpha = " << listed.size()
      << "\narray alpha_phi[" << std::max<std::size_t>(listed.size(), 1) << "]\narray alpha_g["
      << std::max<std::size_t>(listed.size(), 1) << "]\n";
    for (std::size_t k = 0; k < listed.size(); ++k)
      o << fmt::format("alpha_phi[{}] = {}; alpha_g[{}] = {:g}\n", k + 1, listed[k]->phi_mean, k + 1,
                       listed[k]->g);
  });
}

// Last frame of a trajectory: x, y wrapped into the cell (z too under Lees-Edwards, where the
// stored z is unwrapped and the velocity is that of the wrapped image), v_x and species.
void write_snapshot(const fs::path& trajectory_path, const fs::path& target) {
  const Trajectory trajectory(trajectory_path);
  const std::size_t last = trajectory.frames() - 1;
  const ParticleVectors x = trajectory.frame_vectors("position", last);
  const ParticleVectors v = trajectory.frame_vectors("velocity", last);
  const std::vector<double> diameter = trajectory.particle_reals("diameter");
  std::vector<std::int64_t> species(trajectory.particles(), 0);
  const bool concave = trajectory.parameters().flow == "concave";
  if (concave) species = trajectory.particle_integers("species");
  const Eigen::Vector3d& box = trajectory.box();
  write_atomically(target, [&](std::ostream& out) {
    out << "# granular-analysis scaling: last frame (t = " << trajectory.time()[last] << ") of "
        << trajectory_path.string() << "\n# box " << box[0] << ' ' << box[1] << ' ' << box[2]
        << "\n# x y z diameter v_x species (0 flowing, 1 bottom wall, 2 top wall)\n";
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      out << fmt::format("{:.5g} {:.5g} {:.5g} {:.4g} {:.5g} {}\n", wrap(x(i, 0), box[0]),
                         wrap(x(i, 1), box[1]), concave ? x(i, 2) : wrap(x(i, 2), box[2]),
                         diameter[i], v(i, 0), species[i]);
  });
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
      const ScaledPoint p = concave_point(layer, c.key, t);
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
void write_scaling_tables(const ScalingOptions& options, const HomogeneousPoints& hom,
                          const std::vector<ConcaveCase>& cases) {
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

// How many claims have each verdict.
json verdict_counts(const json& claims) {
  json verdicts = {{"reproduced", 0}, {"not reproduced", 0}, {"unresolved", 0}};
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
    double run_e = scene_number(scene, "contact.restitution");
    if (!std::isfinite(run_e)) run_e = scene_number(scene, "lammps.en");  // an imported LAMMPS run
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

json run_scaling(const ScalingOptions& given) {
  ScalingOptions options = given;
  if (options.homogeneous.empty())
    throw InputError(options.out_dir, "scaling needs at least one --homogeneous run folder");
  if (options.layers != "analysis" && options.layers != "fitted")
    throw InputError(options.out_dir, "--layers must be analysis or fitted, not '" + options.layers + "'");
  create_output_directory(options.out_dir);
  const fs::path& out = options.out_dir;

  const HomogeneousPoints hom = collect_homogeneous_points(options.homogeneous);
  options.kinetic_theory.restitution = kinetic_theory_restitution(options, hom);
  const std::vector<ConcaveCase> cases = read_concave_cases(options);
  const ConcavePoints concave = collect_concave_points(cases);
  write_scaling_tables(options, hom, cases);

  const json claims = evaluate_claims(claim_inputs(options, hom, concave, cases));
  json result = scaling_json(options, hom, concave, cases, claims);
  write_atomically(out / "claims.md", [&](std::ostream& o) { o << claims_table(claims); });
  write_json(out / "claims.json", claims);
  // Written last: its presence means every table above is complete.
  write_json(out / "scaling.json", result);
  return result;
}

}  // namespace granular_analysis
