#include "granular_sim/scene.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <toml++/toml.h>

namespace granular {

std::string_view flow_name(Flow flow) { return flow == Flow::concave ? "concave" : "homogeneous_shear"; }

std::optional<Flow> flow_from_name(std::string_view name) {
  if (name == "homogeneous_shear") return Flow::homogeneous_shear;
  if (name == "concave") return Flow::concave;
  return std::nullopt;
}

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

enum class Kind { number, integer, string, vec2, vec3 };

struct Key;

// What a setter needs besides the node: the file name for messages and the checked readers.
struct KeyReader {
  const std::string& file;
  SceneError error(const std::string& what) const { return SceneError(file + ": " + what); }
  double number(const Key& k, const toml::node* n) const;
};

// Stores the (type-checked) value of a key into the scene, with its own range checks.
using Setter = void (*)(Scene&, const KeyReader&, const Key&, const toml::node*);

// One row per scene key: its path, type, range and help text, and where its value goes.
struct Key {
  const char* path;
  Kind kind;
  double min, max;
  bool min_open, max_open;  // exclusive bounds
  const char* help;
  Setter set;
  std::vector<std::string> choices = {};
  const char* only_for = nullptr;  // a flow.kind the key belongs to; nullptr: every flow
};

// The setter of a plain number key: the member of Scene it fills.
template <double Scene::*member>
void set_number(Scene& s, const KeyReader& r, const Key& k, const toml::node* n) {
  s.*member = r.number(k, n);
}

void set_flow(Scene& s, const KeyReader&, const Key&, const toml::node* n) {
  s.flow = *flow_from_name(*n->value<std::string>());
}

void set_cell_size(Scene& s, const KeyReader& r, const Key& k, const toml::node* n) {
  for (int d = 0; d < 3; ++d) s.cell_size[d] = r.number(k, n->as_array()->get(d));
}

std::string range_text(const Key& k);
void set_seed(Scene& s, const KeyReader& r, const Key& k, const toml::node* n);
void set_diameter_range(Scene& s, const KeyReader& r, const Key& k, const toml::node* n);

void set_damping(Scene& s, const KeyReader&, const Key&, const toml::node* n) {
  s.damping = *n->value<std::string>() == "exact" ? DampingConvention::exact : DampingConvention::lammps;
}

void set_initial_from(Scene& s, const KeyReader&, const Key&, const toml::node* n) {
  s.initial_from = *n->value<std::string>();
}

void set_initial_tile(Scene& s, const KeyReader& r, const Key& k, const toml::node* n) {
  for (int d = 0; d < 2; ++d) {
    const double v = r.number(k, n->as_array()->get(d));
    if (v != std::floor(v)) throw r.error(fmt::format("{} must hold two whole numbers in {}", k.path, range_text(k)));
    s.initial_tile[d] = static_cast<int>(v);
  }
}

const std::vector<Key>& keys() {
  static const std::vector<Key> k = {
      {"flow.kind", Kind::string, 0, 0, false, false, "flow configuration", set_flow,
       {std::string(flow_name(Flow::homogeneous_shear)), std::string(flow_name(Flow::concave))}},
      {"flow.shear_rate", Kind::number, 0, 0.1, true, false,
       "imposed shear rate gdot (1/tau_s); concave flow: the global 2V/H", set_number<&Scene::shear_rate>},
      {"flow.g", Kind::number, 0, 1e-2, false, false, "concave flow: body-force acceleration g", set_number<&Scene::g>, {}, "concave"},
      {"flow.wall_thickness", Kind::number, 0, 10, true, false,
       "concave flow: thickness of each particle wall (d)", set_number<&Scene::wall_thickness>, {}, "concave"},
      {"flow.layer_thickness", Kind::number, 0, 10, true, false,
       "concave flow: thickness of the layers that collect the contact stress (d)", set_number<&Scene::layer_thickness>, {}, "concave"},
      {"initial.from", Kind::string, 0, 0, false, false,
       "concave flow: trajectory.h5 whose last frame is the initial state: a homogeneous shear of the same cell "
       "(walls assigned by height), or a concave flow (a continuation, walls kept) (\"\" = prepare it here)", set_initial_from,
       {}, "concave"},
      {"initial.tile", Kind::vec2, 1, 10, false, false,
       "concave flow: copies of the initial.from state along x and y ([1, 1]: the state as it is; cell.size x and y "
       "must be the file's times these; copies after the first get velocity perturbations of 1e-6 of the rms "
       "velocity, seeded by particles.seed, so that they part)", set_initial_tile, {}, "concave"},
      {"run.strain_homogeneous", Kind::number, 0, 1e5, false, false,
       "concave flow: homogeneous shear before the walls and the body force are switched on (when initial.from = \"\")", set_number<&Scene::strain_homogeneous>,
       {}, "concave"},
      {"cell.size", Kind::vec3, 4, 1000, false, false, "cell edges [Lx, Ly, Lz] in d", set_cell_size},
      {"particles.phi", Kind::number, 0, 0.7, true, false, "target solid fraction", set_number<&Scene::phi>},
      {"particles.phi_insert", Kind::number, 0, 0.3, true, false,
       "solid fraction of the random loose insertion", set_number<&Scene::phi_insert>},
      {"particles.seed", Kind::integer, 0, 9.0e15, false, false, "random seed", set_seed},
      {"particles.diameter_range", Kind::vec2, 0.1, 10, false, false,
       "[d_min, d_max], uniform number distribution", set_diameter_range},
      {"contact.k_n", Kind::number, 0, inf, true, true, "normal stiffness", set_number<&Scene::k_n>},
      {"contact.kt_over_kn", Kind::number, 0, 10, false, false, "tangential over normal stiffness", set_number<&Scene::kt_over_kn>},
      {"contact.restitution", Kind::number, 0, 1, true, false, "normal restitution e_n", set_number<&Scene::restitution>},
      {"contact.friction", Kind::number, 0, 10, false, false, "sliding friction coefficient mu", set_number<&Scene::friction>},
      {"contact.damping", Kind::string, 0, 0, false, false,
       "damping convention: lammps (one gamma_n from the d-d pair) or exact (per pair)", set_damping,
       {"lammps", "exact"}},
      {"neighbour.skin", Kind::number, 0, 1, true, false, "Verlet-list skin in d", set_number<&Scene::skin>},
      {"run.dt_over_tc", Kind::number, 0, 0.5, true, false,
       "timestep as a fraction of the d-d contact time", set_number<&Scene::dt_over_tc>},
      {"run.strain_compress", Kind::number, 0, 1e4, true, false,
       "shear strain over which the cell is compressed to phi", set_number<&Scene::strain_compress>},
      {"run.strain_prepare", Kind::number, 0, 1e5, false, false,
       "shear strain at fixed volume before the measuring window", set_number<&Scene::strain_prepare>},
      {"run.strain_measure", Kind::number, 0, 1e5, true, false, "length of the measuring window", set_number<&Scene::strain_measure>},
      {"run.sample_every", Kind::number, 0, 1e3, true, false, "strain between frames", set_number<&Scene::sample_every>},
      {"run.energy_tolerance", Kind::number, 0, 1, true, false,
       "largest |energy-budget residual| / energy turned over in the measuring window before the run is stopped", set_number<&Scene::energy_tolerance>},
  };
  return k;
}

std::string range_text(const Key& k) {
  if (k.kind == Kind::string && k.choices.empty()) return "a string";
  if (!k.choices.empty()) {
    std::string s = "one of";
    for (const auto& c : k.choices) s += " \"" + c + "\"";
    return s;
  }
  auto num = [](double v) { return v == inf ? std::string("inf") : fmt::format("{:g}", v); };
  return fmt::format("{}{}, {}{}", k.min_open ? "(" : "[", num(k.min), num(k.max), k.max_open ? ")" : "]");
}

bool in_range(const Key& k, double v) {
  if (!std::isfinite(v)) return false;
  const bool lo = k.min_open ? v > k.min : v >= k.min;
  const bool hi = k.max_open ? v < k.max : v <= k.max;
  return lo && hi;
}

double KeyReader::number(const Key& k, const toml::node* n) const {
  std::optional<double> v = n->value<double>();
  if (!v || n->is_string() || n->is_boolean()) throw error(fmt::format("{} must be a number in {}", k.path, range_text(k)));
  if (!in_range(k, *v)) throw error(fmt::format("{} = {:g} is outside {}", k.path, *v, range_text(k)));
  return *v;
}

void set_seed(Scene& s, const KeyReader& r, const Key& k, const toml::node* n) {
  if (!n->is_integer()) throw r.error(fmt::format("{} must be an integer in {}", k.path, range_text(k)));
  s.seed = *n->value<std::int64_t>();
  if (!in_range(k, static_cast<double>(s.seed)))
    throw r.error(fmt::format("{} = {} is outside {}", k.path, s.seed, range_text(k)));
}

void set_diameter_range(Scene& s, const KeyReader& r, const Key& k, const toml::node* n) {
  for (int d = 0; d < 2; ++d) s.diameter_range[d] = r.number(k, n->as_array()->get(d));
  if (s.diameter_range[0] > s.diameter_range[1])
    throw r.error(fmt::format("{} must be [d_min, d_max] with d_min <= d_max", k.path));
}

const toml::node* find(const toml::table& t, std::string_view path) {
  return t.at_path(path).node();
}

// Inserts value at "section.key", creating the section.
void set_path(toml::table& t, const std::string& path, toml::node&& value) {
  const auto dot = path.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == path.size() ||
      path.find('.', dot + 1) != std::string::npos)
    throw SceneError(fmt::format("--set {}: expected section.key=value", path));
  const std::string section = path.substr(0, dot), key = path.substr(dot + 1);
  auto* sec = t.get_as<toml::table>(section);
  if (!sec) {
    t.insert_or_assign(section, toml::table{});
    sec = t.get_as<toml::table>(section);
  }
  sec->insert_or_assign(key, std::move(value));
}

void apply_override(toml::table& t, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos)
    throw SceneError(fmt::format("--set {}: expected section.key=value", assignment));
  const std::string path = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  try {
    toml::table parsed = toml::parse("v = " + text);
    set_path(t, path, std::move(*parsed.get("v")));
  } catch (const toml::parse_error&) {
    set_path(t, path, toml::value<std::string>(text));  // a bare word: take it as a string
  }
}

}  // namespace

Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  const std::string fname = file.string();
  const KeyReader reader{fname};
  const auto err = [&](const std::string& what) { return reader.error(what); };
  toml::table t;
  if (std::filesystem::is_directory(file)) throw err("is a folder, not a scene file");
  try {
    t = toml::parse_file(fname);
  } catch (const toml::parse_error& e) {
    if (!std::filesystem::exists(file)) throw err("cannot open the scene file");
    throw err(fmt::format("line {}: {}", e.source().begin.line, e.description()));
  }
  for (const auto& o : overrides) {
    try {
      apply_override(t, o);
    } catch (const SceneError& e) {
      throw err(e.what());
    }
  }

  // The flow kind decides which keys belong to the scene.
  std::string kind;
  if (const auto* n = find(t, "flow.kind"); n && n->is_string()) kind = *n->value<std::string>();
  const auto applies = [&](const Key& k) { return k.only_for == nullptr || kind == k.only_for; };
  const auto is_flow_specific = [&](const std::string& path) {
    for (const auto& k : keys())
      if (path == k.path) return k.only_for != nullptr;
    return false;
  };

  // Unknown sections and keys.
  for (auto&& [section, node] : t) {
    const auto* sec = node.as_table();
    if (!sec) throw err(fmt::format("'{}' must be a [section]", section.str()));
    for (auto&& [key, value] : *sec) {
      const std::string path = fmt::format("{}.{}", section.str(), key.str());
      bool known = false;
      for (const auto& k : keys()) known = known || (path == k.path && applies(k));
      if (!known)
        throw err(fmt::format("unknown key {}{} (see granular-sim keys)", path,
                              is_flow_specific(path) ? fmt::format(" for flow.kind = \"{}\"", kind) : ""));
    }
  }

  Scene s;
  s.file = fname;
  for (const auto& k : keys()) {
    if (!applies(k)) continue;
    const toml::node* n = find(t, k.path);
    if (!n) throw err(fmt::format("missing key {} ({}, {})", k.path, k.help, range_text(k)));
    switch (k.kind) {
      case Kind::string: {
        const auto v = n->value<std::string>();
        if (!n->is_string()) throw err(fmt::format("{} must be a string, {}", k.path, range_text(k)));
        bool ok = k.choices.empty();
        for (const auto& c : k.choices) ok = ok || *v == c;
        if (!ok) throw err(fmt::format("{} = \"{}\" is not {}", k.path, *v, range_text(k)));
        break;
      }
      case Kind::vec2:
      case Kind::vec3: {
        const std::size_t want = k.kind == Kind::vec2 ? 2 : 3;
        const auto* a = n->as_array();
        if (!a || a->size() != want)
          throw err(fmt::format("{} must be an array of {} numbers in {}", k.path, want, range_text(k)));
        break;
      }
      default:
        break;
    }
    k.set(s, reader, k, n);
  }
  if (s.sample_every > s.strain_measure)
    throw err(fmt::format("run.sample_every = {:g} must not exceed run.strain_measure = {:g}", s.sample_every,
                          s.strain_measure));
  if (s.flow == Flow::concave) {
    const double H = s.cell_size[2] - 2.0 * s.wall_thickness;
    if (H < 4.0)
      throw err(fmt::format("cell.size z = {:g} leaves a flow height {:g} < 4 d between walls of flow.wall_thickness = {:g}",
                            s.cell_size[2], H, s.wall_thickness));
    // A whole number of layers, to the rounding of the division (relative for many thin layers,
    // which check_scene_feasible then weighs against the memory they need).
    const double layers = s.cell_size[2] / s.layer_thickness;
    if (std::abs(layers - std::round(layers)) > 1e-9 * std::max(1.0, layers))
      throw err(fmt::format("flow.layer_thickness = {:g} must divide the cell height {:g}", s.layer_thickness,
                            s.cell_size[2]));
    if (!s.initial_from.empty() && !std::filesystem::exists(s.initial_from))
      throw err(fmt::format("initial.from = \"{}\": no such file", s.initial_from));
    if (s.initial_from.empty() && (s.initial_tile[0] != 1 || s.initial_tile[1] != 1))
      throw err(fmt::format("initial.tile = [{}, {}] needs a state to copy: initial.from is \"\"",
                            s.initial_tile[0], s.initial_tile[1]));
  }
  // Above random close packing the compression jams before the target: the run would stop on
  // an overlap blamed on the timestep.
  constexpr double phi_rcp = 0.64;
  if (s.phi > phi_rcp)
    throw err(fmt::format("particles.phi = {:g} is above random close packing, about {:g} for diameters uniform in "
                          "[{:g}, {:g}] d: the compression cannot reach it (allowed: particles.phi <= {:g})",
                          s.phi, phi_rcp, s.diameter_range[0], s.diameter_range[1], phi_rcp));
  if (s.phi_insert >= s.phi)
    throw err(fmt::format("particles.phi_insert = {:g} must be below particles.phi = {:g}", s.phi_insert, s.phi));

  std::ostringstream out;
  out << t;
  s.resolved_toml = out.str();
  return s;
}

std::string describe_scene_keys() {
  std::string out;
  for (const auto& k : keys())
    out += fmt::format("  {:<24} {} ({}){}\n", k.path, k.help, range_text(k),
                       k.only_for ? fmt::format(" [flow.kind = {}]", k.only_for) : "");
  return out;
}

}  // namespace granular
