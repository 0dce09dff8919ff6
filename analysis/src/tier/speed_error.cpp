#include "granular_analysis/tier/speed_error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <toml++/toml.h>

#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/output.hpp"
#include "granular_analysis/core/scene_values.hpp"

namespace granular_analysis {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The compared quantities, in the units that make runs at different shear rates comparable
// (d = m = 1, see sim/README.md): T/(gdot d)^2, p/(gdot^2 d^2) and D/(gdot d^2).
struct RunQuantity {
  const char* name;
  double value = 0.0, ci95 = 0.0;
};

struct Run {
  std::string name;
  fs::path dir;
  double shear_rate = 0.0, dt_over_tc = 0.0, cell = 0.0, strain_prepare = 0.0, strain_measure = 0.0,
         sample_every = 0.0;
  double particle_steps = 0.0, wall_s = 0.0;
  std::int64_t N = 0;
  std::vector<RunQuantity> q;  // T, p, D_yy, D_xx
};

double number_at(const json& j, const json::json_pointer& ptr, const fs::path& file) {
  if (!j.contains(ptr) || !j.at(ptr).is_number())
    throw InputError(file, fmt::format("no number at '{}'", ptr.to_string()));
  return j.at(ptr).get<double>();
}

double required_scene_number(const toml::table& scene, SceneKey key, const fs::path& file) {
  const double v = scene_number(scene, key);
  if (std::isfinite(v)) return v;
  throw InputError(file, fmt::format("the recorded scene has no number {}", scene_key_path(key)));
}

Run read_run(const std::string& name, const fs::path& dir) {
  Run r;
  r.name = name;
  r.dir = dir;
  const fs::path jfile = dir / "diffusion.json";
  const json j = read_json(jfile);
  if (j.value("flow", std::string()) != "homogeneous_shear")
    throw InputError(jfile, "not a homogeneous-shear analysis");
  toml::table scene;
  try {
    scene = toml::parse(j.at("scene").get<std::string>());
  } catch (const std::exception& e) {
    throw InputError(jfile, std::string("the recorded scene does not parse: ") + e.what());
  }
  r.shear_rate = required_scene_number(scene, SceneKey::flow_shear_rate, jfile);
  r.dt_over_tc = required_scene_number(scene, SceneKey::run_dt_over_tc, jfile);
  r.strain_prepare = required_scene_number(scene, SceneKey::run_strain_prepare, jfile);
  r.strain_measure = required_scene_number(scene, SceneKey::run_strain_measure, jfile);
  r.sample_every = required_scene_number(scene, SceneKey::run_sample_every, jfile);
  if (const double L = scene_number(scene, SceneKey::cell_size, 0); std::isfinite(L)) r.cell = L;
  r.N = j.value("N", std::int64_t{0});

  const double g = r.shear_rate;
  using ptr = json::json_pointer;
  r.q.push_back({"T", number_at(j, ptr("/T"), jfile) / (g * g), number_at(j, ptr("/T_ci95"), jfile) / (g * g)});
  r.q.push_back({"p", number_at(j, ptr("/pressure"), jfile) / (g * g),
                 number_at(j, ptr("/pressure_ci95"), jfile) / (g * g)});
  for (const char* c : {"yy", "xx"})
    r.q.push_back({c[0] == 'y' ? "D_yy" : "D_xx", number_at(j, ptr(fmt::format("/D/{}/value", c)), jfile) / g,
                   number_at(j, ptr(fmt::format("/D/{}/ci95", c)), jfile) / g});

  // Cost: every phase of the run, from the timing lines granular-sim appends to timing.txt.
  const fs::path tfile = dir / "timing.txt";
  std::ifstream in(tfile);
  if (!in) throw InputError(tfile, "cannot open (written by granular-sim run)");
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    if (line.rfind("timing ", 0) != 0) continue;
    std::istringstream words(line);
    std::string word;
    double steps = -1.0, particles = -1.0, wall = -1.0;
    while (words >> word) {
      const auto eq = word.find('=');
      if (eq == std::string::npos) continue;
      const std::string key = word.substr(0, eq), value = word.substr(eq + 1);
      try {
        if (key == "steps") steps = std::stod(value);
        if (key == "particles") particles = std::stod(value);
        if (key == "wall_s") wall = std::stod(value);
      } catch (const std::exception&) {
        throw InputError(tfile, fmt::format("malformed value in '{}'", line));
      }
    }
    if (steps < 0 || particles < 0 || wall < 0) throw InputError(tfile, fmt::format("malformed line '{}'", line));
    r.particle_steps += steps * particles;
    r.wall_s += wall;
    ++lines;
  }
  if (lines == 0) throw InputError(tfile, "no timing lines");
  return r;
}

// The runs named NAME=FOLDER, in the order given.
std::vector<Run> read_cases(const std::vector<std::string>& specs) {
  std::vector<Run> runs;
  for (const std::string& spec : specs) {
    const auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
      throw std::invalid_argument(fmt::format("--case '{}': expected NAME=FOLDER", spec));
    runs.push_back(read_run(spec.substr(0, eq), spec.substr(eq + 1)));
  }
  return runs;
}

// A run's settings and cost as written in speed_vs_error.json.
json run_settings_json(const Run& r) {
  return json{{"folder", r.dir.string()},   {"N", r.N},
              {"cell", r.cell},             {"shear_rate", r.shear_rate},
              {"tau_gamma_over_tau_s", 1.0 / r.shear_rate},
              {"dt_over_tc", r.dt_over_tc}, {"strain_prepare", r.strain_prepare},
              {"strain_measure", r.strain_measure}, {"sample_every", r.sample_every},
              {"particle_steps", r.particle_steps}, {"wall_s", r.wall_s}};
}

// The comment lines at the top of speed_vs_error.dat.
std::string speed_error_table_header(const Run& ref) {
  std::ostringstream header;
  header << "# speed against error: each run compared with the reference run " << ref.dir.string() << "\n"
         << "# errors: rel = x/x_ref - 1 of T/(gdot d)^2, p/(gdot^2 d^2), D_yy/(gdot d^2), D_xx/(gdot d^2), each\n"
         << "# followed by its ci95 (both runs' 95% intervals combined)\n"
         << "# index name cell dt_over_tc tau_gamma_over_tau_s strain_prepare strain_measure sample_every "
            "particle_steps wall_s cost_fraction T T_ci95 p p_ci95 D_yy D_yy_ci95 D_xx D_xx_ci95 max_abs within\n";
  return header.str();
}

// One run against the reference: its entry in speed_vs_error.json and its row of the table.
struct Comparison {
  json entry;
  std::string row;
  bool within = false;
};

Comparison compare_with_reference(const Run& run, std::size_t index, const Run& ref, double tolerance) {
  Comparison comparison;
  json& c = comparison.entry;
  c = run_settings_json(run);
  c["cost_fraction"] = run.particle_steps / ref.particle_steps;
  double worst = 0.0, worst_ci = 0.0;
  std::string row = fmt::format("{} {} {:g} {:g} {:g} {:g} {:g} {:g} {:.6g} {:.4g} {:.4g}", index, run.name, run.cell,
                                run.dt_over_tc, 1.0 / run.shear_rate, run.strain_prepare, run.strain_measure,
                                run.sample_every, run.particle_steps, run.wall_s,
                                run.particle_steps / ref.particle_steps);
  for (std::size_t k = 0; k < ref.q.size(); ++k) {
    const RunQuantity& a = run.q[k];
    const RunQuantity& b = ref.q[k];
    const double rel = a.value / b.value - 1.0;
    const double ci = std::hypot(a.ci95 / b.value, a.value * b.ci95 / (b.value * b.value));
    // within: the deviation is at most the tolerance; resolved: the interval is narrower than
    // the tolerance, so that a deviation of that size would have been seen.
    c["errors"][a.name] = {{"rel", rel},
                           {"ci95", ci},
                           {"value", a.value},
                           {"value_ci95", a.ci95},
                           {"within_tolerance", std::abs(rel) <= tolerance},
                           {"resolved_at_tolerance", ci < tolerance},
                           {"significant", std::abs(rel) > ci}};
    row += fmt::format(" {:.4f} {:.4f}", rel, ci);
    worst = std::max(worst, std::abs(rel));
    worst_ci = std::max(worst_ci, ci);
  }
  const bool within = worst <= tolerance;
  c["max_abs_rel"] = worst;
  c["max_ci95"] = worst_ci;
  c["within_tolerance"] = within;
  // The deviation is measured, not just consistent with zero, only if the intervals are
  // narrower than the tolerance.
  c["resolved_at_tolerance"] = worst_ci < tolerance;
  comparison.row = row + fmt::format(" {:.4f} {}\n", worst, within ? 1 : 0);
  comparison.within = within;
  return comparison;
}

// Per quantity: the cheapest run within the tolerance among those whose interval resolves it
// (out: speed_vs_error.json with the runs' "cases").
json cheapest_resolved_json(const json& out, const std::vector<Run>& runs, const Run& ref) {
  json cheapest;
  for (std::size_t k = 0; k < ref.q.size(); ++k) {
    const char* q = ref.q[k].name;
    const Run* best = nullptr;
    for (const Run& run : runs) {
      const json& e = out.at("cases").at(run.name).at("errors").at(q);
      if (e["within_tolerance"].get<bool>() && e["resolved_at_tolerance"].get<bool>() &&
          (!best || run.particle_steps < best->particle_steps))
        best = &run;
    }
    if (best) {
      const json& e = out.at("cases").at(best->name).at("errors").at(q);
      cheapest[q] = {{"name", best->name},
                     {"cost_fraction", best->particle_steps / ref.particle_steps},
                     {"rel", e["rel"]},
                     {"ci95", e["ci95"]}};
    } else {
      cheapest[q] = nullptr;
    }
  }
  return cheapest;
}

// The cheapest run within the tolerance on all four quantities, null if none is.
json cheapest_within_json(const Run* cheapest, const json& out, const Run& ref) {
  if (!cheapest) return nullptr;
  return {{"name", cheapest->name},
          {"particle_steps", cheapest->particle_steps},
          {"cost_fraction", cheapest->particle_steps / ref.particle_steps},
          {"max_abs_rel", out.at("cases").at(cheapest->name).at("max_abs_rel")},
          {"max_ci95", out.at("cases").at(cheapest->name).at("max_ci95")}};
}

// The table and the cheapest runs, on standard output.
void print_speed_error_summary(const std::string& table, const json& out, const Run* cheapest,
                               const Run& ref, double tolerance) {
  std::cout << table;
  if (cheapest)
    std::cout << fmt::format("cheapest run within {:g}%: {} at {:.3g} of the reference cost (largest |error| {:.3f}, "
                             "largest ci95 {:.3f})\n",
                             100.0 * tolerance, cheapest->name, cheapest->particle_steps / ref.particle_steps,
                             out.at("cases").at(cheapest->name).at("max_abs_rel").get<double>(),
                             out.at("cases").at(cheapest->name).at("max_ci95").get<double>());
  else
    std::cout << fmt::format("no run is within {:g}% of the reference on all four quantities\n",
                             100.0 * tolerance);
  for (const auto& [q, e] : out.at("cheapest_resolved_within_tolerance").items()) {
    if (e.is_null())
      std::cout << fmt::format("{}: no run resolves {:g}% (every 95% interval is wider)\n", q, 100.0 * tolerance);
    else
      std::cout << fmt::format("{}: cheapest run within {:g}% with a narrower 95% interval: {} at {:.3g} of the "
                               "reference cost ({:+.3f} +- {:.3f})\n",
                               q, 100.0 * tolerance, e["name"].get<std::string>(),
                               e["cost_fraction"].get<double>(), e["rel"].get<double>(), e["ci95"].get<double>());
  }
}

}  // namespace

void run_speed_error(const SpeedErrorOptions& options) {
  const Run ref = read_run("reference", options.reference);
  const std::vector<Run> runs = read_cases(options.cases);

  json out;
  out["tolerance"] = options.tolerance;
  out["quantities"] = "T/(gdot d)^2, p/(gdot^2 d^2) (d = m = 1), D_yy and D_xx /(gdot d^2)";
  out["error_definition"] =
      "rel = x/x_ref - 1; ci95 = sqrt((ci_x/x_ref)^2 + (x ci_ref/x_ref^2)^2), the 95% intervals of both runs combined";
  out["reference"] = run_settings_json(ref);
  for (std::size_t k = 0; k < ref.q.size(); ++k)
    out["reference"]["values"][ref.q[k].name] = {{"value", ref.q[k].value}, {"ci95", ref.q[k].ci95}};

  std::string table = speed_error_table_header(ref);
  const Run* cheapest = nullptr;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const Run& run = runs[r];
    const Comparison comparison = compare_with_reference(run, r, ref, options.tolerance);
    out["cases"][run.name] = comparison.entry;
    table += comparison.row;
    if (comparison.within && (!cheapest || run.particle_steps < cheapest->particle_steps)) cheapest = &run;
  }
  out["cheapest_resolved_within_tolerance"] = cheapest_resolved_json(out, runs, ref);
  out["cheapest_within_tolerance"] = cheapest_within_json(cheapest, out, ref);

  create_output_directory(options.out_dir);
  write_atomically(options.out_dir / "speed_vs_error.dat", [&](std::ostream& o) { o << table; });
  write_json(options.out_dir / "speed_vs_error.json", out);
  print_speed_error_summary(table, out, cheapest, ref, options.tolerance);
}

}  // namespace granular_analysis
