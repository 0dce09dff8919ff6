// granular-check: pass/fail checks of analysis summaries (diffusion.json and alike).
//
//   granular-check compare A.json B.json --tolerances TOL.toml   peer validation of two runs
//   granular-check values  A.json        --tolerances TOL.toml   one run against reference values
//
// TOL.toml lists [[quantity]] tables (see ctest/validation_homogeneous.toml):
//   path       dotted JSON path of the value, e.g. "D.yy.value", "mu"            (required)
//   name       label printed instead of the path                                (optional)
//   relative   allowed |difference| as a fraction: of the mean magnitude |A+B|/2 (compare) or
//              of |reference| (values)
//   absolute   allowed |difference|
//   ci95       dotted path of the value's 95% half-width; "auto" = path with its last element
//              replaced by "ci95". compare: band sqrt(ci_A^2 + ci_B^2); values: band ci_A
//   ci_factor  multiplies the ci95 band (default 1)
//   reference  values mode: reference value (needed unless min/max are given)
//   min, max   values mode: inclusive bounds on the value (checked in addition to the band)
// The allowed band is the largest of the relative, absolute and ci95 bands that are given.
// Every quantity is printed on one line (PASS/FAIL, values, difference, band); exit code 0 if all
// pass, 1 if any fails, 2 for unusable input (missing file, path, or malformed tolerance table).
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Quantity {
  std::string path;
  std::string name;
  std::optional<double> relative, absolute, reference, min, max;
  std::optional<std::string> ci95;
  double ci_factor = 1.0;
};

json load_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot be opened", path.string()));
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(fmt::format("{}: not valid JSON ({})", path.string(), e.what()));
  }
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    auto dot = path.find('.', start);
    out.push_back(path.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return out;
}

// NaN for null (the analyses write null for a value they could not compute).
double lookup(const json& doc, const std::string& path, const fs::path& file) {
  const json* node = &doc;
  for (const auto& key : split_path(path)) {
    if (node->is_object()) {
      auto it = node->find(key);
      if (it == node->end())
        throw InputError(fmt::format("{}: no value at '{}' (missing '{}')", file.string(), path, key));
      node = &*it;
    } else if (node->is_array()) {
      std::size_t index = 0;
      try {
        index = std::stoul(key);
      } catch (...) {
        throw InputError(fmt::format("{}: '{}' indexes an array with '{}'", file.string(), path, key));
      }
      if (index >= node->size())
        throw InputError(fmt::format("{}: '{}' index {} out of range", file.string(), path, index));
      node = &(*node)[index];
    } else {
      throw InputError(fmt::format("{}: no value at '{}' ('{}' is not an object)", file.string(),
                                   path, key));
    }
  }
  if (node->is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!node->is_number())
    throw InputError(fmt::format("{}: '{}' is not a number", file.string(), path));
  return node->get<double>();
}

std::string ci_path(const Quantity& q) {
  if (!q.ci95) return {};
  if (*q.ci95 != "auto") return *q.ci95;
  auto dot = q.path.rfind('.');
  return dot == std::string::npos ? q.path + "_ci95" : q.path.substr(0, dot) + ".ci95";
}

std::vector<Quantity> load_tolerances(const fs::path& path, bool values_mode) {
  toml::table table;
  try {
    table = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}: not valid TOML ({})", path.string(), e.description()));
  }
  const toml::array* list = table["quantity"].as_array();
  if (!list || list->empty())
    throw InputError(fmt::format("{}: no [[quantity]] tables", path.string()));
  std::vector<Quantity> out;
  std::size_t index = 0;
  for (const auto& node : *list) {
    ++index;
    const toml::table* t = node.as_table();
    auto where = [&](const std::string& what) {
      return InputError(fmt::format("{}: quantity #{}: {}", path.string(), index, what));
    };
    if (!t) throw where("not a table");
    Quantity q;
    auto p = (*t)["path"].value<std::string>();
    if (!p || p->empty()) throw where("missing 'path'");
    q.path = *p;
    q.name = (*t)["name"].value_or(q.path);
    auto number = [&](const char* key) -> std::optional<double> {
      const toml::node* n = t->get(key);
      if (!n) return std::nullopt;
      if (auto v = n->value<double>()) return *v;
      throw where(fmt::format("'{}' is not a number", key));
    };
    q.relative = number("relative");
    q.absolute = number("absolute");
    q.reference = number("reference");
    q.min = number("min");
    q.max = number("max");
    if (auto f = number("ci_factor")) q.ci_factor = *f;
    if (const toml::node* n = t->get("ci95")) {
      auto s = n->value<std::string>();
      if (!s) throw where("'ci95' must be a path string or \"auto\"");
      q.ci95 = *s;
    }
    for (const auto& [key, _] : *t) {
      static const std::vector<std::string> known = {"path",      "name", "relative", "absolute",
                                                     "reference", "min",  "max",      "ci95",
                                                     "ci_factor"};
      if (std::find(known.begin(), known.end(), std::string(key.str())) == known.end())
        throw where(fmt::format("unknown key '{}'", key.str()));
    }
    const bool band = q.relative || q.absolute || q.ci95;
    if (values_mode) {
      if (!q.reference && !q.min && !q.max)
        throw where("values mode needs 'reference' or 'min'/'max'");
      if (q.reference && !band) throw where("'reference' needs 'relative', 'absolute' or 'ci95'");
    } else if (!band) {
      throw where("needs 'relative', 'absolute' or 'ci95'");
    }
    out.push_back(std::move(q));
  }
  return out;
}

std::string describe_band(const Quantity& q) {
  std::vector<std::string> parts;
  if (q.relative) parts.push_back(fmt::format("{:g}% rel", 100.0 * *q.relative));
  if (q.absolute) parts.push_back(fmt::format("{:g} abs", *q.absolute));
  if (q.ci95)
    parts.push_back(q.ci_factor == 1.0 ? std::string("ci95") : fmt::format("{:g}*ci95", q.ci_factor));
  std::string s;
  for (std::size_t i = 0; i < parts.size(); ++i) s += (i ? " | " : "") + parts[i];
  return s;
}

int run_compare(const fs::path& a_path, const fs::path& b_path, const fs::path& tol_path) {
  const json a = load_json(a_path), b = load_json(b_path);
  const auto quantities = load_tolerances(tol_path, false);
  fmt::print("granular-check compare\n  A = {}\n  B = {}\n  tolerances = {}\n", a_path.string(),
             b_path.string(), tol_path.string());
  int failures = 0;
  for (const auto& q : quantities) {
    const double va = lookup(a, q.path, a_path), vb = lookup(b, q.path, b_path);
    const double diff = va - vb;
    double band = 0.0;
    if (q.relative) band = std::max(band, *q.relative * 0.5 * std::abs(va + vb));
    if (q.absolute) band = std::max(band, *q.absolute);
    std::string ci_text;
    if (q.ci95) {
      const std::string cp = ci_path(q);
      const double ca = lookup(a, cp, a_path), cb = lookup(b, cp, b_path);
      band = std::max(band, q.ci_factor * std::hypot(ca, cb));
      ci_text = fmt::format(" (ci95 A {:.4g}, B {:.4g})", ca, cb);
    }
    const bool pass = std::isfinite(va) && std::isfinite(vb) && std::isfinite(band) &&
                      std::abs(diff) <= band;
    if (!pass) ++failures;
    fmt::print("{} {:<18} A={:<12.6g} B={:<12.6g} A-B={:<+12.4g} allowed=±{:<10.4g} [{}]{}\n",
               pass ? "PASS" : "FAIL", q.name, va, vb, diff, band, describe_band(q), ci_text);
  }
  fmt::print("{} of {} quantities within tolerance\n", quantities.size() - failures,
             quantities.size());
  return failures ? 1 : 0;
}

int run_values(const fs::path& a_path, const fs::path& tol_path) {
  const json a = load_json(a_path);
  const auto quantities = load_tolerances(tol_path, true);
  fmt::print("granular-check values\n  A = {}\n  tolerances = {}\n", a_path.string(),
             tol_path.string());
  int failures = 0;
  for (const auto& q : quantities) {
    const double va = lookup(a, q.path, a_path);
    bool pass = std::isfinite(va);
    std::string detail;
    if (q.reference) {
      double band = 0.0;
      if (q.relative) band = std::max(band, *q.relative * std::abs(*q.reference));
      if (q.absolute) band = std::max(band, *q.absolute);
      if (q.ci95) {
        const double ca = lookup(a, ci_path(q), a_path);
        band = std::max(band, q.ci_factor * ca);
        detail += fmt::format(" (ci95 {:.4g})", ca);
      }
      const double diff = va - *q.reference;
      pass = pass && std::isfinite(band) && std::abs(diff) <= band;
      detail = fmt::format(" reference={:<12.6g} diff={:<+12.4g} allowed=±{:<10.4g} [{}]",
                           *q.reference, diff, band, describe_band(q)) + detail;
    }
    if (q.min) {
      pass = pass && va >= *q.min;
      detail += fmt::format(" min={:g}", *q.min);
    }
    if (q.max) {
      pass = pass && va <= *q.max;
      detail += fmt::format(" max={:g}", *q.max);
    }
    if (!pass) ++failures;
    fmt::print("{} {:<18} value={:<12.6g}{}\n", pass ? "PASS" : "FAIL", q.name, va, detail);
  }
  fmt::print("{} of {} quantities within bounds\n", quantities.size() - failures,
             quantities.size());
  return failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Checks of granular-analysis summaries against a peer run or reference values"};
  app.require_subcommand(1);
  fs::path a, b, tol;
  auto* compare = app.add_subcommand("compare", "peer validation: A and B agree within tolerances");
  compare->add_option("A", a, "first summary (JSON)")->required();
  compare->add_option("B", b, "second summary (JSON)")->required();
  compare->add_option("--tolerances", tol, "tolerance table (TOML)")->required();
  auto* values = app.add_subcommand("values", "A against reference values and bounds");
  values->add_option("A", a, "summary (JSON)")->required();
  values->add_option("--tolerances", tol, "reference values and bounds (TOML)")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "granular-check: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    if (compare->parsed()) return run_compare(a, b, tol);
    return run_values(a, tol);
  } catch (const InputError& e) {
    std::cerr << "granular-check: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "granular-check: internal error: " << e.what() << '\n';
    return 1;
  }
}
