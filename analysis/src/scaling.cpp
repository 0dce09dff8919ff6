#include "granular_analysis/scaling.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <ostream>
#include <random>
#include <string>

#include "granular_analysis/error.hpp"
#include "granular_analysis/output.hpp"
#include "granular_analysis/statistics.hpp"
#include "granular_analysis/trajectory.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace granular_analysis {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// A value with its 95% half-width, as the analyses write them ({value, ci95}).
struct Estimate {
  double value = nan;
  double ci95 = nan;
};

json to_json(const Estimate& e) {
  auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"value", finite(e.value)}, {"ci95", finite(e.ci95)}};
}

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

double number(const json& node) { return node.is_number() ? node.get<double>() : nan; }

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
  return number(*node);
}

Estimate estimate_at(const json& doc, const std::string& path) {
  return {at_path(doc, path + ".value"), at_path(doc, path + ".ci95")};
}

// The four scaled diffusivities of one point of Figs. 3 and 4, with alpha.
struct Point {
  double phi = nan, T = nan, shear_rate = nan;
  Estimate yy_gdot, xx_gdot, yy_sqrtT, xx_sqrtT;
  Estimate D_yy, D_xx;
  Estimate alpha_yy, alpha_xx;
};

Point homogeneous_point(const json& d) {
  Point p;
  p.phi = number(d["phi"]);
  p.T = number(d["T"]);
  p.shear_rate = number(d["shear_rate"]);
  p.D_yy = estimate_at(d, "D.yy");
  p.D_xx = estimate_at(d, "D.xx");
  p.yy_gdot = estimate_at(d, "D.yy.D_over_gdot_d2");
  p.xx_gdot = estimate_at(d, "D.xx.D_over_gdot_d2");
  p.yy_sqrtT = estimate_at(d, "D.yy.D_over_d_sqrtT");
  p.xx_sqrtT = estimate_at(d, "D.xx.D_over_d_sqrtT");
  p.alpha_yy = {at_path(d, "D.yy.alpha"), at_path(d, "D.yy.alpha_ci95")};
  p.alpha_xx = {at_path(d, "D.xx.alpha"), at_path(d, "D.xx.alpha_ci95")};
  return p;
}

// Streamwise diffusivity of the concave flow: the displacement corrected with the instantaneous
// layer velocity, the only correction that leaves a diffusive MSD (the paper's choice).
constexpr const char* concave_xx = "xx_instantaneous";

Point concave_point(const json& layer) {
  Point p;
  p.phi = number(layer["phi"]);
  p.T = number(layer["T"]);
  p.shear_rate = number(layer["shear_rate"]);
  const std::string xx = std::string("D.") + concave_xx;
  p.D_yy = estimate_at(layer, "D.yy");
  p.D_xx = estimate_at(layer, xx);
  p.yy_gdot = estimate_at(layer, "D.yy.D_over_gdot_d2");
  p.xx_gdot = estimate_at(layer, xx + ".D_over_gdot_d2");
  p.yy_sqrtT = estimate_at(layer, "D.yy.D_over_d_sqrtT");
  p.xx_sqrtT = estimate_at(layer, xx + ".D_over_d_sqrtT");
  p.alpha_yy = {at_path(layer, "D.yy.alpha"), at_path(layer, "D.yy.alpha_ci95")};
  p.alpha_xx = {at_path(layer, xx + ".alpha"), at_path(layer, xx + ".alpha_ci95")};
  return p;
}

json point_json(const Point& p) {
  return {{"phi", finite_or_null(p.phi)},
          {"T", finite_or_null(p.T)},
          {"shear_rate", finite_or_null(p.shear_rate)},
          {"D_yy", to_json(p.D_yy)},
          {"D_xx", to_json(p.D_xx)},
          {"D_yy_over_gdot_d2", to_json(p.yy_gdot)},
          {"D_xx_over_gdot_d2", to_json(p.xx_gdot)},
          {"D_yy_over_d_sqrtT", to_json(p.yy_sqrtT)},
          {"D_xx_over_d_sqrtT", to_json(p.xx_sqrtT)},
          {"alpha_yy", to_json(p.alpha_yy)},
          {"alpha_xx", to_json(p.alpha_xx)}};
}

// Keys without dots, so that granular-check's dotted paths reach them.
std::string phi_key(double phi) { return fmt::format("phi{:03.0f}", std::round(phi * 1000.0)); }
std::string g_key(double g) {
  std::string s = fmt::format("{:.0e}", g);
  s.erase(std::remove(s.begin(), s.end(), '+'), s.end());
  return "g" + s;
}

struct ConcaveCase {
  fs::path dir;
  std::string key;
  double phi_mean = nan;  // the homogeneous initial state's, from the resolved scene
  double g = nan;
  bool split = false;
  bool stationary = true;
  json diffusion;
  std::vector<json> used_layers;
};

// The mean solid fraction of a concave run is that of its initial state (particles.phi of the
// resolved scene); the measured `phi` of /parameters counts the wall particles too.
double scene_phi(const json& d) {
  const std::string scene = d.value("scene", std::string());
  const auto section = scene.find("[particles]");
  if (section == std::string::npos) return nan;
  const auto key = scene.find("phi", section);
  if (key == std::string::npos) return nan;
  const auto eq = scene.find('=', key);
  if (eq == std::string::npos) return nan;
  try {
    return std::stod(scene.substr(eq + 1));
  } catch (...) {
    return nan;
  }
}

double scene_g(const json& d) {
  if (d.contains("g") && d["g"].is_number()) return d["g"].get<double>();
  const std::string scene = d.value("scene", std::string());
  const auto section = scene.find("[flow]");
  if (section == std::string::npos) return nan;
  auto key = scene.find("\ng", section);
  if (key == std::string::npos) return nan;
  const auto eq = scene.find('=', key);
  try {
    return std::stod(scene.substr(eq + 1));
  } catch (...) {
    return nan;
  }
}

void write_estimate(std::ostream& out, const Estimate& e) {
  out << fmt::format(" {:.6g} {:.6g}", e.value, e.ci95);
}

std::vector<std::size_t> order_by(const std::vector<double>& keys) {
  std::vector<std::size_t> order(keys.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return keys[a] < keys[b]; });
  return order;
}

// One scaled diffusivity of Figs. 3 and 4, as a member of Point.
using Component = Estimate Point::*;

struct Metric {
  std::string name;
  Component component;
};

// Spread of one scaling with its bootstrap interval: every estimate is redrawn from a normal
// law of standard deviation ci95 / 1.96 (the homogeneous curve too), the spread recomputed.
json spread_json(const std::vector<Point>& hom, const std::vector<Point>& concave, Component c,
                 std::size_t draws, std::mt19937_64& rng, std::vector<double>* samples) {
  SpreadInput base;
  std::vector<double> hom_ci, concave_ci;
  for (const Point& p : hom) {
    if (!(std::isfinite(p.phi) && (p.*c).value > 0.0)) continue;
    base.hom_phi.push_back(p.phi);
    base.hom_value.push_back((p.*c).value);
    hom_ci.push_back((p.*c).ci95);
  }
  for (const Point& p : concave) {
    if (!(std::isfinite(p.phi) && (p.*c).value > 0.0)) continue;
    base.concave_phi.push_back(p.phi);
    base.concave_value.push_back((p.*c).value);
    concave_ci.push_back((p.*c).ci95);
  }
  const auto order = order_by(base.hom_phi);
  SpreadInput sorted = base;
  std::vector<double> sorted_ci(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    sorted.hom_phi[i] = base.hom_phi[order[i]];
    sorted.hom_value[i] = base.hom_value[order[i]];
    sorted_ci[i] = hom_ci[order[i]];
  }
  const Spread s = collapse_spread(sorted);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto redraw = [&](double value, double ci) {
    const double sd = std::isfinite(ci) ? ci / 1.96 : 0.0;
    // A draw at or below zero has no logarithm: keep the smallest positive scale of the data.
    return std::max(value + sd * normal(rng), 1e-3 * value);
  };
  samples->clear();
  for (std::size_t k = 0; k < draws && s.points > 0; ++k) {
    SpreadInput draw = sorted;
    for (std::size_t i = 0; i < draw.hom_value.size(); ++i)
      draw.hom_value[i] = redraw(sorted.hom_value[i], sorted_ci[i]);
    for (std::size_t i = 0; i < draw.concave_value.size(); ++i)
      draw.concave_value[i] = redraw(sorted.concave_value[i], concave_ci[i]);
    samples->push_back(collapse_spread(draw).value);
  }
  double lo = nan, hi = nan;
  if (!samples->empty()) {
    std::vector<double> v = *samples;
    std::sort(v.begin(), v.end());
    lo = v[static_cast<std::size_t>(0.025 * static_cast<double>(v.size() - 1))];
    hi = v[static_cast<std::size_t>(0.975 * static_cast<double>(v.size() - 1))];
  }
  return {{"value", finite_or_null(s.value)},
          {"ci95", finite_or_null(0.5 * (hi - lo))},
          {"bootstrap_2.5", finite_or_null(lo)},
          {"bootstrap_97.5", finite_or_null(hi)},
          {"points", s.points},
          {"outside_homogeneous_range", s.outside_range}};
}

struct Summary {
  double mean = nan, sd = nan, min = nan, max = nan;
  std::size_t n = 0;
};

Summary summarise(const std::vector<double>& v) {
  Summary s;
  s.n = v.size();
  if (v.empty()) return s;
  s.mean = mean(v);
  s.sd = v.size() > 1 ? standard_deviation(v) : 0.0;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

json summary_json(const Summary& s) {
  return {{"n", s.n},
          {"mean", finite_or_null(s.mean)},
          {"sd", finite_or_null(s.sd)},
          {"min", finite_or_null(s.min)},
          {"max", finite_or_null(s.max)}};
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
                         wrap(x(i, 1), box[1]), concave ? x(i, 2) : wrap(x(i, 2), box[2]), diameter[i], v(i, 0),
                         species[i]);
  });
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

Spread collapse_spread(const SpreadInput& input) {
  Spread s;
  double sum = 0.0;
  for (std::size_t i = 0; i < input.concave_phi.size(); ++i) {
    const double reference = interpolate_linear(input.hom_phi, input.hom_value, input.concave_phi[i]);
    if (!(reference > 0.0) || !(input.concave_value[i] > 0.0)) {
      ++s.outside_range;
      continue;
    }
    const double r = std::log(input.concave_value[i] / reference);
    sum += r * r;
    ++s.points;
  }
  s.value = s.points > 0 ? std::sqrt(sum / static_cast<double>(s.points)) : nan;
  return s;
}

json run_scaling(const ScalingOptions& options) {
  if (options.homogeneous.empty())
    throw InputError(options.out_dir, "scaling needs at least one --homogeneous run folder");
  create_output_directory(options.out_dir);
  const KineticTheory& kt = options.kinetic_theory;
  const ContactRdf rdfs[] = {ContactRdf::carnahan_starling, ContactRdf::diverging};

  // ---- homogeneous shear: the reference curve of Figs. 3 and 4 ----
  std::vector<Point> hom;
  json hom_json = json::object();
  for (const fs::path& dir : options.homogeneous) {
    const json d = read_json(dir / "diffusion.json");
    if (d.value("flow", std::string()) != "homogeneous_shear")
      throw InputError(dir / "diffusion.json", "not a homogeneous-shear analysis");
    hom.push_back(homogeneous_point(d));
  }
  std::sort(hom.begin(), hom.end(), [](const Point& a, const Point& b) { return a.phi < b.phi; });

  // Kinetic theory against the homogeneous D_yy: measured / predicted, with the interval of the
  // measurement (the theory has none).
  std::vector<double> ratio_phi, ratio_cs, ratio_div;
  for (const Point& p : hom) {
    json entry = point_json(p);
    for (ContactRdf rdf : rdfs) {
      const double predicted = kinetic_theory_D_over_d_sqrtT(rdf, p.phi, kt);
      const Estimate ratio{p.yy_sqrtT.value / predicted, p.yy_sqrtT.ci95 / predicted};
      entry["kinetic_theory"][std::string(rdf_name(rdf))] = {
          {"D_yy_over_d_sqrtT", finite_or_null(predicted)}, {"ratio_measured_over_theory", to_json(ratio)}};
      (rdf == ContactRdf::carnahan_starling ? ratio_cs : ratio_div).push_back(ratio.value);
    }
    ratio_phi.push_back(p.phi);
    hom_json[phi_key(p.phi)] = entry;
  }

  // ---- concave flow ----
  if (options.layers != "analysis" && options.layers != "fitted")
    throw InputError(options.out_dir, "--layers must be analysis or fitted, not '" + options.layers + "'");
  auto selected = [&](const json& layer) {
    if (options.layers == "analysis") return layer.value("used_for_scalings", false);
    // A layer that is used has no reason (null).
    const auto reason = layer.find("not_used_because");
    const std::string why = reason != layer.end() && reason->is_string() ? reason->get<std::string>() : "";
    const bool excluded_by_position = why == "wall layer" || why == "adjacent to a wall layer";
    return !excluded_by_position && std::isfinite(at_path(layer, "D.yy.value")) &&
           std::isfinite(at_path(layer, std::string("D.") + concave_xx + ".value"));
  };
  std::vector<ConcaveCase> cases;
  json split_runs = json::array();
  for (const fs::path& dir : options.concave) {
    ConcaveCase c;
    c.dir = dir;
    c.diffusion = read_json(dir / "diffusion.json");
    if (c.diffusion.value("flow", std::string()) != "concave")
      throw InputError(dir / "diffusion.json", "not a concave-flow analysis");
    c.phi_mean = scene_phi(c.diffusion);
    c.g = scene_g(c.diffusion);
    c.key = phi_key(c.phi_mean) + "_" + g_key(c.g);
    c.split = c.diffusion.value("split_into_blocks", false);
    c.stationary = c.diffusion.value("stationary", true);
    if (fs::exists(dir / "profiles.json")) {
      const json profiles = read_json(dir / "profiles.json");
      c.split = c.split || profiles.value("split_into_blocks", false);
      c.stationary = c.stationary && profiles.value("stationary", true);
    }
    if (c.split) {
      split_runs.push_back({{"case", c.key}, {"dir", dir.string()}, {"phi_mean", c.phi_mean}, {"g", c.g}});
    } else {
      for (const json& layer : c.diffusion["layers"])
        if (selected(layer)) c.used_layers.push_back(layer);
    }
    cases.push_back(std::move(c));
  }
  std::stable_sort(cases.begin(), cases.end(), [](const ConcaveCase& a, const ConcaveCase& b) {
    return a.phi_mean != b.phi_mean ? a.phi_mean < b.phi_mean : a.g < b.g;
  });

  std::vector<Point> concave;
  json concave_json = json::object();
  for (const ConcaveCase& c : cases) {
    json entry = {{"dir", c.dir.string()},
                  {"phi_mean", finite_or_null(c.phi_mean)},
                  {"g", finite_or_null(c.g)},
                  {"split_into_blocks", c.split},
                  {"stationary", c.stationary},
                  {"layers_used", c.used_layers.size()}};
    json layers = json::object();
    for (const json& layer : c.used_layers) {
      const Point p = concave_point(layer);
      concave.push_back(p);
      json lj = point_json(p);
      lj["z"] = layer["z"];
      lj["dgradT_over_T"] = layer["dgradT_over_T"];
      layers[fmt::format("layer{:02d}", layer.value("layer", 0))] = lj;
    }
    entry["layers"] = layers;
    concave_json[c.key] = entry;
  }

  // ---- tables for gnuplot ----
  const fs::path& out = options.out_dir;
  write_atomically(out / "homogeneous.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: homogeneous shear, one run a row (whole-cell D)\n"
         "# phi T shear_rate  Dyy/(gdot d^2) ci95  Dxx/(gdot d^2) ci95  Dyy/(d sqrtT) ci95  "
         "Dxx/(d sqrtT) ci95  alpha_yy ci95  alpha_xx ci95\n";
    for (const Point& p : hom) {
      o << fmt::format("{:.6g} {:.6g} {:.6g}", p.phi, p.T, p.shear_rate);
      for (const Estimate& e : {p.yy_gdot, p.xx_gdot, p.yy_sqrtT, p.xx_sqrtT, p.alpha_yy, p.alpha_xx})
        write_estimate(o, e);
      o << '\n';
    }
  });

  // One gnuplot `index` block per case with at least one used layer; concave_cases.gp says
  // which case each block is, so plot.gp can pick the colour (mean phi) and symbol (g).
  std::vector<const ConcaveCase*> plotted;
  for (const ConcaveCase& c : cases)
    if (!c.used_layers.empty()) plotted.push_back(&c);
  write_atomically(out / "concave.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: concave flow, layers selected for the scalings (layer_selection in scaling.json); one block per "
         "case (phi_mean, g), blocks separated by two blank lines\n"
         "# z phi T shear_rate dgradT_over_T  Dyy/(gdot d^2) ci95  Dxx/(gdot d^2) ci95  "
         "Dyy/(d sqrtT) ci95  Dxx/(d sqrtT) ci95  alpha_yy ci95  alpha_xx ci95 (xx: instantaneous "
         "mean-flow correction)\n";
    for (std::size_t k = 0; k < plotted.size(); ++k) {
      if (k > 0) o << "\n\n";
      o << fmt::format("# case {} phi_mean {} g {:g}\n", plotted[k]->key, plotted[k]->phi_mean,
                       plotted[k]->g);
      for (const json& layer : plotted[k]->used_layers) {
        const Point p = concave_point(layer);
        o << fmt::format("{:.4g} {:.6g} {:.6g} {:.6g} {:.6g}", number(layer["z"]), p.phi, p.T,
                         p.shear_rate, number(layer["dgradT_over_T"]));
        for (const Estimate& e : {p.yy_gdot, p.xx_gdot, p.yy_sqrtT, p.xx_sqrtT, p.alpha_yy, p.alpha_xx})
          write_estimate(o, e);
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

  write_atomically(out / "kinetic_theory.dat", [&](std::ostream& o) {
    o << fmt::format(
        "# granular-analysis scaling: kinetic theory D/(d sqrt T) = sqrt(pi)/(8 (1+e) phi g0), e = {}\n"
        "# phi  carnahan_starling ({})  diverging ({}, phi_f = {}, phi_c = {})\n",
        kt.restitution, rdf_formula(ContactRdf::carnahan_starling), rdf_formula(ContactRdf::diverging),
        kt.phi_f, kt.phi_c);
    for (double phi = 0.30; phi < kt.phi_c - 1e-9; phi += 0.001)
      o << fmt::format("{:.4f} {:.6g} {:.6g}\n", phi,
                       kinetic_theory_D_over_d_sqrtT(ContactRdf::carnahan_starling, phi, kt),
                       kinetic_theory_D_over_d_sqrtT(ContactRdf::diverging, phi, kt));
  });
  write_atomically(out / "kt_ratio.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: homogeneous D_yy measured over kinetic theory\n"
         "# phi  ratio_carnahan_starling ci95  ratio_diverging ci95\n";
    for (const Point& p : hom) {
      o << fmt::format("{:.6g}", p.phi);
      for (ContactRdf rdf : rdfs) {
        const double predicted = kinetic_theory_D_over_d_sqrtT(rdf, p.phi, kt);
        write_estimate(o, {p.yy_sqrtT.value / predicted, p.yy_sqrtT.ci95 / predicted});
      }
      o << '\n';
    }
  });

  // Fig. 2: the profiles of the runs at profiles_phi, every flowing layer, `used` marks the bold part.
  std::vector<const ConcaveCase*> fig2;
  for (const ConcaveCase& c : cases)
    if (std::abs(c.phi_mean - options.profiles_phi) < 1e-6 && !c.split) fig2.push_back(&c);
  write_atomically(out / "profiles_fig2.dat", [&](std::ostream& o) {
    o << fmt::format("# granular-analysis scaling: concave flow profiles at phi_mean = {}, one block per g\n"
                     "# z u T phi selected(0/1: in the scalings) dgradT_over_T\n",
                     options.profiles_phi);
    for (std::size_t k = 0; k < fig2.size(); ++k) {
      if (k > 0) o << "\n\n";
      o << fmt::format("# case {} g {:g}\n", fig2[k]->key, fig2[k]->g);
      for (const json& layer : fig2[k]->diffusion["layers"]) {
        if (layer.value("wall", false)) continue;
        o << fmt::format("{:.4g} {:.6g} {:.6g} {:.6g} {} {:.6g}\n", number(layer["z"]), number(layer["u"]),
                         number(layer["T"]), number(layer["phi"]),
                         selected(layer) ? 1 : 0, number(layer["dgradT_over_T"]));
      }
    }
  });
  write_atomically(out / "profiles_fig2.gp", [&](std::ostream& o) {
    o << "# granular-analysis scaling: the blocks of profiles_fig2.dat\nn_profiles = " << fig2.size()
      << "\narray profile_g[" << std::max<std::size_t>(fig2.size(), 1) << "]\n";
    for (std::size_t k = 0; k < fig2.size(); ++k) o << fmt::format("profile_g[{}] = {:g}\n", k + 1, fig2[k]->g);
  });

  // Supplementary analysis: alpha(z) for both mean-flow corrections, every fitted flowing layer.
  write_atomically(out / "alpha_layers.dat", [&](std::ostream& o) {
    o << "# granular-analysis scaling: MSD exponents per layer, one block per concave case\n"
         "# z alpha_xx_instantaneous ci95 alpha_xx_time_averaged ci95 alpha_yy ci95 dgradT_over_T "
         "selected(0/1: in the scalings)\n";
    bool first = true;
    for (const ConcaveCase& c : cases) {
      if (c.split) continue;
      if (!first) o << "\n\n";
      first = false;
      o << fmt::format("# case {} phi_mean {} g {:g}\n", c.key, c.phi_mean, c.g);
      for (const json& layer : c.diffusion["layers"]) {
        if (layer.value("wall", false) || !layer.contains("D") || !layer["D"].is_object()) continue;
        o << fmt::format("{:.4g}", number(layer["z"]));
        for (const char* comp : {"xx_instantaneous", "xx_time_averaged", "yy"})
          write_estimate(o, {at_path(layer, std::string("D.") + comp + ".alpha"),
                             at_path(layer, std::string("D.") + comp + ".alpha_ci95")});
        o << fmt::format(" {:.6g} {}\n", number(layer["dgradT_over_T"]), selected(layer) ? 1 : 0);
      }
    }
  });
  write_atomically(out / "alpha_layers.gp", [&](std::ostream& o) {
    std::vector<const ConcaveCase*> listed;
    for (const ConcaveCase& c : cases)
      if (!c.split) listed.push_back(&c);
    o << "# granular-analysis scaling: the blocks of alpha_layers.dat\nn_alpha = " << listed.size()
      << "\narray alpha_phi[" << std::max<std::size_t>(listed.size(), 1) << "]\narray alpha_g["
      << std::max<std::size_t>(listed.size(), 1) << "]\n";
    for (std::size_t k = 0; k < listed.size(); ++k)
      o << fmt::format("alpha_phi[{}] = {}; alpha_g[{}] = {:g}\n", k + 1, listed[k]->phi_mean, k + 1, listed[k]->g);
  });
  if (!options.snapshot_homogeneous.empty())
    write_snapshot(options.snapshot_homogeneous, out / "snapshot_homogeneous.dat");
  if (!options.snapshot_concave.empty()) write_snapshot(options.snapshot_concave, out / "snapshot_concave.dat");

  // ---- the claims ----
  json claims;
  {
    // D_xx > D_yy, point by point; "significant" when the gap exceeds the combined interval.
    auto count = [](const std::vector<Point>& points, std::size_t& n, std::size_t& holds,
                    std::size_t& significant) {
      for (const Point& p : points) {
        if (!(std::isfinite(p.D_xx.value) && std::isfinite(p.D_yy.value))) continue;
        ++n;
        const double gap = p.D_xx.value - p.D_yy.value;
        if (gap > 0.0) ++holds;
        if (gap > std::hypot(p.D_xx.ci95, p.D_yy.ci95)) ++significant;
      }
    };
    json j;
    for (const auto& [name, points] : {std::pair{"homogeneous", &hom}, std::pair{"concave", &concave}}) {
      std::size_t n = 0, holds = 0, significant = 0;
      count(*points, n, holds, significant);
      j[name] = {{"points", n},
                 {"holds", holds},
                 {"significant", significant},
                 {"fraction", n ? json(static_cast<double>(holds) / static_cast<double>(n)) : json(nullptr)}};
    }
    const std::size_t n = j["homogeneous"]["points"].get<std::size_t>() + j["concave"]["points"].get<std::size_t>();
    const std::size_t holds = j["homogeneous"]["holds"].get<std::size_t>() + j["concave"]["holds"].get<std::size_t>();
    j["all"] = {{"points", n},
                {"holds", holds},
                {"fraction", n ? json(static_cast<double>(holds) / static_cast<double>(n)) : json(nullptr)}};
    j["definition"] =
        "D_xx (concave: instantaneous mean-flow correction) > D_yy, per homogeneous run and per "
        "concave layer used for the scalings; significant: D_xx - D_yy > sqrt(ci95_xx^2 + ci95_yy^2)";
    claims["Dxx_gt_Dyy"] = j;
  }
  {
    std::mt19937_64 rng(options.bootstrap_seed);
    json j;
    j["definition"] =
        "RMS over the concave layers used for the scalings of ln(D_concave / D_hom(phi)), D_hom "
        "linear in phi between the homogeneous runs; layers outside the homogeneous phi range are "
        "not counted (outside_homogeneous_range); ci95 from a parametric bootstrap (each estimate "
        "redrawn from a normal law of sd ci95/1.96)";
    j["bootstrap_draws"] = options.bootstrap_draws;
    for (const auto& [component, by_gdot, by_sqrtT] :
         {std::tuple{"yy", &Point::yy_gdot, &Point::yy_sqrtT}, std::tuple{"xx", &Point::xx_gdot, &Point::xx_sqrtT}}) {
      std::vector<double> s_gdot, s_sqrtT;
      // Same draws for both scalings' concave D (the scalings share D), so the difference of
      // the two spreads has a tighter interval than either.
      std::mt19937_64 rng_copy = rng;
      json c;
      c["shear_rate_scaling"] = spread_json(hom, concave, by_gdot, options.bootstrap_draws, rng, &s_gdot);
      c["temperature_scaling"] = spread_json(hom, concave, by_sqrtT, options.bootstrap_draws, rng_copy, &s_sqrtT);
      std::vector<double> diff;
      for (std::size_t k = 0; k < std::min(s_gdot.size(), s_sqrtT.size()); ++k) diff.push_back(s_gdot[k] - s_sqrtT[k]);
      std::sort(diff.begin(), diff.end());
      const double central = number(c["shear_rate_scaling"]["value"]) - number(c["temperature_scaling"]["value"]);
      double lo = nan, hi = nan, above = 0.0;
      if (!diff.empty()) {
        lo = diff[static_cast<std::size_t>(0.025 * static_cast<double>(diff.size() - 1))];
        hi = diff[static_cast<std::size_t>(0.975 * static_cast<double>(diff.size() - 1))];
        above = static_cast<double>(std::count_if(diff.begin(), diff.end(), [](double v) { return v > 0.0; })) /
                static_cast<double>(diff.size());
      }
      c["shear_minus_temperature"] = {{"value", finite_or_null(central)},
                                      {"ci95", finite_or_null(0.5 * (hi - lo))},
                                      {"bootstrap_2.5", finite_or_null(lo)},
                                      {"bootstrap_97.5", finite_or_null(hi)},
                                      {"fraction_of_draws_positive", above}};
      j[component] = c;
    }
    claims["spread"] = j;
  }
  {
    json j;
    j["formula"] = "D = d sqrt(pi T) / (8 (1 + e) phi g0(phi))";
    j["restitution"] = kt.restitution;
    j["phi_c"] = kt.phi_c;
    j["phi_f"] = kt.phi_f;
    for (ContactRdf rdf : rdfs) {
      const std::vector<double>& ratio = rdf == ContactRdf::carnahan_starling ? ratio_cs : ratio_div;
      json r;
      r["g0"] = std::string(rdf_formula(rdf));
      r["phi"] = ratio_phi;
      std::vector<json> values;
      for (double v : ratio) values.push_back(finite_or_null(v));
      r["ratio_measured_over_theory"] = values;
      // Least-squares slope of the ratio against phi with its 95% interval (n - 2 dof).
      std::vector<double> x, y;
      for (std::size_t i = 0; i < ratio.size(); ++i)
        if (std::isfinite(ratio[i])) {
          x.push_back(ratio_phi[i]);
          y.push_back(ratio[i]);
        }
      double slope = nan, slope_ci = nan;
      if (x.size() >= 3) {
        const double mx = mean(x), my = mean(y);
        double sxx = 0.0, sxy = 0.0;
        for (std::size_t i = 0; i < x.size(); ++i) {
          sxx += (x[i] - mx) * (x[i] - mx);
          sxy += (x[i] - mx) * (y[i] - my);
        }
        slope = sxy / sxx;
        double rss = 0.0;
        for (std::size_t i = 0; i < x.size(); ++i) {
          const double e = y[i] - my - slope * (x[i] - mx);
          rss += e * e;
        }
        slope_ci = student_t_975(x.size() - 2) * std::sqrt(rss / static_cast<double>(x.size() - 2) / sxx);
      }
      r["slope_vs_phi"] = to_json({slope, slope_ci});
      r["points"] = x.size();
      if (!x.empty()) {
        r["ratio_at_lowest_phi"] = {{"phi", x.front()}, {"value", y.front()}};
        r["ratio_at_highest_phi"] = {{"phi", x.back()}, {"value", y.back()}};
        r["ratio_max"] = *std::max_element(y.begin(), y.end());
      }
      j[std::string(rdf_name(rdf))] = r;
    }
    claims["kinetic_theory_yy"] = j;
  }
  {
    std::vector<double> a_hom, a_con;
    std::size_t within = 0;
    for (const Point& p : hom)
      if (std::isfinite(p.alpha_yy.value)) a_hom.push_back(p.alpha_yy.value);
    for (const Point& p : concave)
      if (std::isfinite(p.alpha_yy.value)) {
        a_con.push_back(p.alpha_yy.value);
        if (std::abs(p.alpha_yy.value - 1.0) <= 0.1) ++within;
      }
    json j = {{"homogeneous", summary_json(summarise(a_hom))}, {"concave", summary_json(summarise(a_con))}};
    // |alpha - 1| <= 0.1; the key has no dot so that dotted paths reach it.
    j["concave"]["fraction_near_1"] =
        a_con.empty() ? json(nullptr) : json(static_cast<double>(within) / static_cast<double>(a_con.size()));
    claims["alpha_yy"] = j;
  }
  {
    // Supplementary analysis: the streamwise exponent with either mean-flow correction, over
    // the fitted flowing layers of every concave run, and where the temperature gradient is
    // strong (d grad T / T > 0.5) or weak.
    json j;
    for (const char* comp : {"xx_instantaneous", "xx_time_averaged"}) {
      std::vector<double> all, strong, weak;
      for (const ConcaveCase& c : cases) {
        if (c.split) continue;
        for (const json& layer : c.diffusion["layers"]) {
          if (!selected(layer)) continue;
          const double a = at_path(layer, std::string("D.") + comp + ".alpha");
          const double grad = std::abs(number(layer["dgradT_over_T"]));
          if (!std::isfinite(a)) continue;
          all.push_back(a);
          if (std::isfinite(grad)) (grad > 0.5 ? strong : weak).push_back(a);
        }
      }
      j[comp] = {{"all", summary_json(summarise(all))},
                 {"strong_gradient", summary_json(summarise(strong))},
                 {"weak_gradient", summary_json(summarise(weak))}};
    }
    j["definition"] = "alpha over the concave layers used for the scalings; strong_gradient: |d grad T / T| > 0.5";
    claims["alpha_xx"] = j;
  }

  {
    // Fig. 2: centre against edge of each profile at profiles_phi. Centre: the flowing layer
    // nearest the mid-plane; edge: the first flowing layer not adjacent to a wall.
    json j = json::object();
    std::vector<double> t_ratio;
    for (const ConcaveCase* c : fig2) {
      const json& layers = c->diffusion["layers"];
      std::vector<const json*> flowing;
      for (std::size_t i = 0; i < layers.size(); ++i) {
        const bool wall = layers[i].value("wall", false);
        const bool next_to_wall = (i > 0 && layers[i - 1].value("wall", false)) ||
                                  (i + 1 < layers.size() && layers[i + 1].value("wall", false));
        if (!wall && !next_to_wall) flowing.push_back(&layers[i]);
      }
      if (flowing.size() < 3) continue;
      double z_mid = 0.5 * (number((*flowing.front())["z"]) + number((*flowing.back())["z"]));
      const json* centre = flowing.front();
      for (const json* l : flowing)
        if (std::abs(number((*l)["z"]) - z_mid) < std::abs(number((*centre)["z"]) - z_mid)) centre = l;
      const json& edge = *flowing.front();
      const double ratio = number((*centre)["T"]) / number(edge["T"]);
      t_ratio.push_back(ratio);
      j[c->key] = {{"g", c->g},
                   {"T_centre_over_T_edge", finite_or_null(ratio)},
                   {"phi_edge_minus_centre", finite_or_null(number(edge["phi"]) - number((*centre)["phi"]))},
                   {"shear_rate_centre_over_edge",
                    finite_or_null(number((*centre)["shear_rate"]) / number(edge["shear_rate"]))}};
    }
    json summary = {{"cases", j}, {"n", t_ratio.size()}};
    summary["T_ratio_largest_g_over_smallest_g"] =
        t_ratio.size() >= 2 ? finite_or_null(t_ratio.back() / t_ratio.front()) : json(nullptr);
    summary["definition"] =
        "centre: flowing layer nearest the mid-plane; edge: lowest flowing layer not adjacent to a wall";
    claims["profiles"] = summary;
  }

  json result;
  result["inputs"] = {{"homogeneous", json::array()}, {"concave", json::array()}};
  for (const auto& dir : options.homogeneous) result["inputs"]["homogeneous"].push_back(dir.string());
  for (const auto& dir : options.concave) result["inputs"]["concave"].push_back(dir.string());
  result["analysis_version"] = GRANULAR_VERSION;
  result["concave_xx_component"] = concave_xx;
  result["layer_selection"] =
      options.layers == "analysis"
          ? "used_for_scalings of diffusion.json (its used_for_scalings_rule)"
          : "fitted: every flowing layer not adjacent to a wall with D_yy and D_xx fitted, whatever its ci95";
  result["homogeneous"] = hom_json;
  result["concave"] = concave_json;
  result["split_runs"] = split_runs;
  result["counts"] = {{"homogeneous_runs", hom.size()},
                      {"concave_runs", cases.size()},
                      {"concave_split", split_runs.size()},
                      {"concave_layers_used", concave.size()}};
  result["claims"] = claims;
  // Written last: its presence means every table above is complete.
  write_atomically(out / "scaling.json", [&](std::ostream& o) { o << result.dump(2) << '\n'; });
  return result;
}

}  // namespace granular_analysis
