// granular-check: pass/fail checks of analysis summaries (diffusion.json and alike).
//
//   granular-check compare A.json B.json --tolerances TOL.toml [--mutate]   peer validation
//   granular-check values  A.json        --tolerances TOL.toml [--mutate]   against references
//
// TOL.toml lists [[quantity]] tables (see ctest/validation_homogeneous.toml):
//   path       dotted JSON path of the value, e.g. "D.yy.value", "mu"; a claim's parts and
//              alternatives by name ("claims.X.parts.T_centre_over_edge.value"), other
//              array elements by index ("u.4")                                   (required)
//   name       label printed instead of the path                                (optional)
//   relative   allowed |difference| as a fraction: of the mean magnitude |A+B|/2 (compare) or
//              of |reference| (values)
//   absolute   allowed |difference|
//   ci95       dotted path of the value's 95% half-width; "auto" = path with its last element
//              replaced by "ci95". compare: band sqrt(ci_A^2 + ci_B^2); values: band ci_A
//   ci_factor  multiplies the ci95 band (default 1)
//   reference  values mode: reference value (needed unless min/max are given)
//   min, max   values mode: inclusive bounds on the value (checked in addition to the band)
//   expect     a string the JSON value at `path` must equal exactly (e.g. "reproduced"); in
//              compare mode both A and B must equal it. Not combined with the numeric keys.
//   mutations  --mutate: the perturbations of the value that the check must reject (below)
// The allowed band is the largest of the relative, absolute and ci95 bands that are given.
// Every quantity is printed on one line (PASS/FAIL, values, difference, band); exit code 0 if all
// pass, 1 if any fails, 2 for unusable input (missing file, path, or malformed tolerance table).
//
// --mutate: can every check fail? The normal check runs first; then, for every quantity
// separately, the measured value (values: A; compare: B, with A unchanged) is replaced by each of
// the quantity's mutations and only that quantity's check is evaluated again, with the band, the
// ci95 half-widths and the bounds of the unmutated input. `mutations` is an array of strings:
//   "negate"        x -> -x                 "halve"          x -> x/2
//   "double"        x -> 2x                 "add:<number>"   x -> x + number
//   "set:<number>"  x -> number
// Default: ["negate", "halve"]. A quantity whose natural value is near zero (a deviation from a
// balance, a velocity at the mid-plane of an antisymmetric profile) needs an additive mutation
// that stands for the smallest physical error the check is meant to catch, justified in the
// table's comment. Each part of a quantity's check (its band, its min, its max) must reject at
// least one of its mutations: a bound that none of them crosses (min = 0 on an RMS or an absolute
// value) cannot fail, and is reported as UNTESTED like an accepted mutation. An `expect` string
// is replaced by a different string ("mutated"). One line per quantity and mutation
// (REJECTED/ACCEPTED, the mutated value, the band or bounds), one UNTESTED line per such bound,
// then a summary line. Exit codes with --mutate, for CTest's WILL_FAIL ("the perturbed input
// fails the check"):
//   1  the unmutated check passes, every mutation of every quantity is rejected and every bound
//      rejects at least one of them
//   0  otherwise: a mutation is accepted or a bound rejects none (a check that cannot fail), the
//      unmutated check fails, or the input is unusable (the reason is printed)
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "granular_trajectory/input_error.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using granular::InputError;

struct Mutation {
  enum class Kind { negate, halve, twice, add, set };
  Kind kind = Kind::negate;
  double number = 0.0;
  std::string text;  // as written in the table

  double apply(double x) const {
    switch (kind) {
      case Kind::negate:
        return -x;
      case Kind::halve:
        return 0.5 * x;
      case Kind::twice:
        return 2.0 * x;
      case Kind::add:
        return x + number;
      case Kind::set:
        return number;
    }
    return x;
  }
};

struct Quantity {
  std::string path;
  std::string name;
  std::optional<double> relative, absolute, reference, min, max;
  std::optional<std::string> ci95, expect;
  double ci_factor = 1.0;
  std::vector<Mutation> mutations;
};

std::optional<Mutation> parse_mutation(const std::string& text) {
  Mutation m;
  m.text = text;
  if (text == "negate") {
    m.kind = Mutation::Kind::negate;
    return m;
  }
  if (text == "halve") {
    m.kind = Mutation::Kind::halve;
    return m;
  }
  if (text == "double") {
    m.kind = Mutation::Kind::twice;
    return m;
  }
  const auto colon = text.find(':');
  if (colon == std::string::npos) return std::nullopt;
  const std::string_view op(text.data(), colon);
  if (op == "add")
    m.kind = Mutation::Kind::add;
  else if (op == "set")
    m.kind = Mutation::Kind::set;
  else
    return std::nullopt;
  const char* first = text.data() + colon + 1;
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;  // from_chars refuses a leading '+'
  auto [end, ec] = std::from_chars(first, last, m.number);
  if (first == last || ec != std::errc() || end != last || !std::isfinite(m.number)) return std::nullopt;
  return m;
}

std::vector<Mutation> default_mutations() { return {*parse_mutation("negate"), *parse_mutation("halve")}; }

json load_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot be opened");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path, fmt::format("not valid JSON ({})", e.what()));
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

// The names of an array's elements when every element is an object with a string "name" (the
// parts of a claim) or else a string "id" (the alternatives of a claim); empty otherwise.
std::vector<std::string> element_names(const json& array) {
  for (const char* field : {"name", "id"}) {
    std::vector<std::string> names;
    for (const json& e : array) {
      if (!e.is_object() || !e.contains(field) || !e[field].is_string()) break;
      names.push_back(e[field].get<std::string>());
    }
    if (!array.empty() && names.size() == array.size()) return names;
  }
  return {};
}

// A dotted path: object keys; in an array of named elements (element_names) the name, which a
// position may not stand for; in any other array the index.
const json& node_at(const json& doc, const std::string& path, const fs::path& file) {
  const json* node = &doc;
  for (const auto& key : split_path(path)) {
    if (node->is_object()) {
      auto it = node->find(key);
      if (it == node->end())
        throw InputError(file, fmt::format("no value at '{}' (missing '{}')", path, key));
      node = &*it;
    } else if (node->is_array()) {
      const std::vector<std::string> names = element_names(*node);
      const bool numeric = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) { return c >= '0' && c <= '9'; });
      if (!names.empty()) {
        const auto it = std::find(names.begin(), names.end(), key);
        if (it == names.end())
          throw InputError(file, fmt::format("'{}': {} (its elements are named: {})", path,
                                             numeric ? fmt::format("'{}' is a position, name the element", key)
                                                     : fmt::format("no element named '{}'", key),
                                             fmt::join(names, ", ")));
        node = &(*node)[static_cast<std::size_t>(it - names.begin())];
        continue;
      }
      if (!numeric) throw InputError(file, fmt::format("'{}' indexes an array with '{}'", path, key));
      const std::size_t index = std::stoul(key);
      if (index >= node->size())
        throw InputError(file, fmt::format("'{}' index {} out of range", path, index));
      node = &(*node)[index];
    } else {
      throw InputError(file, fmt::format("no value at '{}' ('{}' is not an object)", path, key));
    }
  }
  return *node;
}

// NaN for null (the analyses write null for a value they could not compute).
double lookup(const json& doc, const std::string& path, const fs::path& file) {
  const json& node = node_at(doc, path, file);
  if (node.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!node.is_number()) throw InputError(file, fmt::format("'{}' is not a number", path));
  return node.get<double>();
}

std::string lookup_string(const json& doc, const std::string& path, const fs::path& file) {
  const json& node = node_at(doc, path, file);
  if (!node.is_string())
    throw InputError(file, fmt::format("'{}' is not a string (the table expects one)", path));
  return node.get<std::string>();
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
    throw InputError(path, fmt::format("not valid TOML ({})", e.description()));
  }
  const toml::array* list = table["quantity"].as_array();
  if (!list || list->empty()) throw InputError(path, "no [[quantity]] tables");
  std::vector<Quantity> out;
  std::size_t index = 0;
  for (const auto& node : *list) {
    ++index;
    const toml::table* t = node.as_table();
    auto where = [&](const std::string& what) {
      return InputError(path, fmt::format("quantity #{}: {}", index, what));
    };
    if (!t) throw where("not a table");
    for (const auto& [key, _] : *t) {
      static const std::vector<std::string> known = {"path",      "name",   "relative", "absolute",
                                                     "reference", "min",    "max",      "ci95",
                                                     "ci_factor", "expect", "mutations"};
      if (std::find(known.begin(), known.end(), std::string(key.str())) == known.end())
        throw where(fmt::format("unknown key '{}'", key.str()));
    }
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
    if (const toml::node* n = t->get("expect")) {
      auto s = n->value<std::string>();
      if (!s) throw where("'expect' must be a string");
      q.expect = *s;
      for (const char* key :
           {"relative", "absolute", "reference", "min", "max", "ci95", "ci_factor", "mutations"})
        if (t->contains(key)) throw where(fmt::format("'expect' cannot be combined with '{}'", key));
    }
    if (const toml::node* n = t->get("mutations")) {
      const toml::array* a = n->as_array();
      if (!a) throw where("'mutations' must be an array of strings");
      if (a->empty()) throw where("'mutations' is empty");
      for (const auto& item : *a) {
        auto s = item.value<std::string>();
        if (!s) throw where("'mutations' must be an array of strings");
        auto m = parse_mutation(*s);
        if (!m)
          throw where(
              fmt::format("mutation '{}' is not one of negate, halve, double, "
                          "add:<number>, set:<number>",
                          *s));
        q.mutations.push_back(*m);
      }
    } else {
      q.mutations = default_mutations();
    }
    const bool band = q.relative || q.absolute || q.ci95;
    if (q.expect) {
      // a string comparison: no band, no bounds
    } else if (values_mode) {
      if (!q.reference && !q.min && !q.max)
        throw where("values mode needs 'reference', 'min'/'max' or 'expect'");
      if (q.reference && !band) throw where("'reference' needs 'relative', 'absolute' or 'ci95'");
    } else if (!band) {
      throw where("needs 'relative', 'absolute', 'ci95' or 'expect'");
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

// One quantity, read from the input: what the check and its mutations need.
struct Prepared {
  const Quantity* q = nullptr;
  double a = 0.0, b = 0.0;     // values (b: compare mode only)
  std::string text_a, text_b;  // expect strings
  double band = 0.0;           // compare, or values with a reference
  std::string ci_text;
};

// The parts of a check a value can violate: a quantity passes when it violates none.
enum Criterion : unsigned { kNotFinite = 1, kBand = 2, kMin = 4, kMax = 8 };

// The parts a quantity's check consists of (compare: the band; values: band, min, max as given).
unsigned criteria(const Prepared& p, bool compare_mode) {
  const Quantity& q = *p.q;
  if (compare_mode) return kBand;
  return (q.reference ? kBand : 0u) | (q.min ? kMin : 0u) | (q.max ? kMax : 0u);
}

unsigned violations_compare(const Prepared& p, double b) {
  if (!std::isfinite(p.a) || !std::isfinite(b) || !std::isfinite(p.band)) return kNotFinite;
  return std::abs(p.a - b) > p.band ? kBand : 0u;
}

unsigned violations_values(const Prepared& p, double a) {
  const Quantity& q = *p.q;
  if (!std::isfinite(a) || (q.reference && !std::isfinite(p.band))) return kNotFinite;
  unsigned v = 0;
  if (q.reference && std::abs(a - *q.reference) > p.band) v |= kBand;
  if (q.min && a < *q.min) v |= kMin;
  if (q.max && a > *q.max) v |= kMax;
  return v;
}

std::string describe_criteria(const Quantity& q, unsigned v) {
  std::vector<std::string> parts;
  if (v & kNotFinite) parts.emplace_back("not finite");
  if (v & kBand) parts.emplace_back("outside the band");
  if (v & kMin) parts.push_back(fmt::format("below min={:g}", *q.min));
  if (v & kMax) parts.push_back(fmt::format("above max={:g}", *q.max));
  std::string s;
  for (std::size_t i = 0; i < parts.size(); ++i) s += (i ? ", " : "") + parts[i];
  return s;
}

std::string name_criteria(const Quantity& q, unsigned v) {
  std::vector<std::string> parts;
  if (v & kBand) parts.emplace_back("band");
  if (v & kMin) parts.push_back(fmt::format("min={:g}", *q.min));
  if (v & kMax) parts.push_back(fmt::format("max={:g}", *q.max));
  std::string s;
  for (std::size_t i = 0; i < parts.size(); ++i) s += (i ? ", " : "") + parts[i];
  return s;
}

bool expect_passes(const Quantity& q, const std::string& s) { return s == *q.expect; }

std::string values_detail(const Prepared& p, double a) {
  const Quantity& q = *p.q;
  std::string detail;
  if (q.reference)
    detail = fmt::format(" reference={:<12.6g} diff={:<+12.4g} allowed=±{:<10.4g} [{}]", *q.reference,
                         a - *q.reference, p.band, describe_band(q)) +
             p.ci_text;
  if (q.min) detail += fmt::format(" min={:g}", *q.min);
  if (q.max) detail += fmt::format(" max={:g}", *q.max);
  return detail;
}

std::string compare_detail(const Prepared& p, double b) {
  return fmt::format("A={:<12.6g} B={:<12.6g} A-B={:<+12.4g} allowed=±{:<10.4g} [{}]", p.a, b, p.a - b,
                     p.band, describe_band(*p.q));
}

std::string mutated_string(const std::string& expect) {
  return expect == "mutated" ? "mutated again" : "mutated";
}

struct MutationResult {
  int accepted = 0;  // mutations that pass the check
  int untested = 0;  // bounds or bands that reject none of their quantity's mutations
};

// The mutation pass over prepared quantities.
MutationResult run_mutations(const std::vector<Prepared>& prepared, bool compare_mode) {
  fmt::print("mutations ({}):\n", compare_mode ? "B replaced, A unchanged" : "value replaced");
  int total = 0;
  std::vector<std::string> accepted, untested;
  auto report = [&](const Prepared& p, const std::string& what, const std::string& reason,
                    const std::string& detail) {
    ++total;
    if (reason.empty()) accepted.push_back(fmt::format("{} ({})", p.q->name, what));
    fmt::print("{} {:<18} {:<12} {}{}\n", reason.empty() ? "ACCEPTED" : "REJECTED", p.q->name, what, detail,
               reason.empty() ? std::string() : " -- " + reason);
  };
  for (const auto& p : prepared) {
    const Quantity& q = *p.q;
    if (q.expect) {
      const std::string s = mutated_string(*q.expect);
      report(p, "string", expect_passes(q, s) ? std::string() : "differs from expect",
             fmt::format("{}=\"{}\" expect=\"{}\"", compare_mode ? "B" : "value", s, *q.expect));
      continue;
    }
    unsigned violated = 0;
    for (const auto& m : q.mutations) {
      if (compare_mode) {
        const double b = m.apply(p.b);
        const unsigned v = violations_compare(p, b);
        violated |= v;
        report(p, m.text, describe_criteria(q, v), compare_detail(p, b));
      } else {
        const double a = m.apply(p.a);
        const unsigned v = violations_values(p, a);
        violated |= v;
        report(p, m.text, describe_criteria(q, v), fmt::format("value={:<12.6g}{}", a, values_detail(p, a)));
      }
    }
    // A bound that no mutation crosses cannot fail for them (min = 0 on an absolute value).
    const unsigned never = criteria(p, compare_mode) & ~violated;
    if (never && !(violated & kNotFinite)) {
      untested.push_back(fmt::format("{} ({})", q.name, name_criteria(q, never)));
      fmt::print("UNTESTED {:<18} {} rejects none of the mutations\n", q.name, name_criteria(q, never));
    }
  }
  MutationResult r;
  r.accepted = static_cast<int>(accepted.size());
  r.untested = static_cast<int>(untested.size());
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
    return s;
  };
  fmt::print("{} of {} mutations rejected over {} quantities{}{}\n", total - r.accepted, total,
             prepared.size(), accepted.empty() ? std::string() : "; accepted: " + join(accepted),
             untested.empty() ? std::string() : "; rejecting none: " + join(untested));
  return r;
}

// Exit code of a run: without --mutate 0 (all pass) or 1; with --mutate 1 only if every check
// passes, every mutation is rejected and every bound rejects at least one mutation.
int finish(const std::vector<Prepared>& prepared, int failures, bool compare_mode, bool mutate) {
  if (!mutate) return failures ? 1 : 0;
  const MutationResult r = run_mutations(prepared, compare_mode);
  if (failures) {
    fmt::print("mutation check not conclusive: the unmutated check fails ({} of {} quantities)\n", failures,
               prepared.size());
    return 0;
  }
  if (r.accepted || r.untested) {
    std::vector<std::string> why;
    if (r.accepted)
      why.push_back(fmt::format("{} mutation{} accepted", r.accepted, r.accepted == 1 ? " is" : "s are"));
    if (r.untested)
      why.push_back(fmt::format("{} bound{} reject{} no mutation", r.untested, r.untested == 1 ? "" : "s",
                                r.untested == 1 ? "s" : ""));
    fmt::print("mutation check failed: {} (a check that cannot fail)\n",
               why.size() == 2 ? why[0] + ", " + why[1] : why[0]);
    return 0;
  }
  fmt::print("mutation check passed: every mutation is rejected (exit 1)\n");
  return 1;
}

int run_compare(const fs::path& a_path, const fs::path& b_path, const fs::path& tol_path, bool mutate) {
  const json a = load_json(a_path), b = load_json(b_path);
  const auto quantities = load_tolerances(tol_path, false);
  fmt::print("granular-check compare{}\n  A = {}\n  B = {}\n  tolerances = {}\n", mutate ? " --mutate" : "",
             a_path.string(), b_path.string(), tol_path.string());
  std::vector<Prepared> prepared;
  for (const auto& q : quantities) {
    Prepared p;
    p.q = &q;
    if (q.expect) {
      p.text_a = lookup_string(a, q.path, a_path);
      p.text_b = lookup_string(b, q.path, b_path);
    } else {
      p.a = lookup(a, q.path, a_path);
      p.b = lookup(b, q.path, b_path);
      if (q.relative) p.band = std::max(p.band, *q.relative * 0.5 * std::abs(p.a + p.b));
      if (q.absolute) p.band = std::max(p.band, *q.absolute);
      if (q.ci95) {
        const std::string cp = ci_path(q);
        const double ca = lookup(a, cp, a_path), cb = lookup(b, cp, b_path);
        p.band = std::max(p.band, q.ci_factor * std::hypot(ca, cb));
        p.ci_text = fmt::format(" (ci95 A {:.4g}, B {:.4g})", ca, cb);
      }
    }
    prepared.push_back(std::move(p));
  }
  int failures = 0;
  for (const auto& p : prepared) {
    const Quantity& q = *p.q;
    bool pass = false;
    if (q.expect) {
      pass = p.text_a == *q.expect && p.text_b == *q.expect;
      fmt::print("{} {:<18} A=\"{}\" B=\"{}\" expect=\"{}\"\n", pass ? "PASS" : "FAIL", q.name, p.text_a,
                 p.text_b, *q.expect);
    } else {
      pass = violations_compare(p, p.b) == 0;
      fmt::print("{} {:<18} {}{}\n", pass ? "PASS" : "FAIL", q.name, compare_detail(p, p.b), p.ci_text);
    }
    if (!pass) ++failures;
  }
  fmt::print("{} of {} quantities within tolerance\n", quantities.size() - failures, quantities.size());
  return finish(prepared, failures, true, mutate);
}

int run_values(const fs::path& a_path, const fs::path& tol_path, bool mutate) {
  const json a = load_json(a_path);
  const auto quantities = load_tolerances(tol_path, true);
  fmt::print("granular-check values{}\n  A = {}\n  tolerances = {}\n", mutate ? " --mutate" : "",
             a_path.string(), tol_path.string());
  std::vector<Prepared> prepared;
  for (const auto& q : quantities) {
    Prepared p;
    p.q = &q;
    if (q.expect) {
      p.text_a = lookup_string(a, q.path, a_path);
    } else {
      p.a = lookup(a, q.path, a_path);
      if (q.reference) {
        if (q.relative) p.band = std::max(p.band, *q.relative * std::abs(*q.reference));
        if (q.absolute) p.band = std::max(p.band, *q.absolute);
        if (q.ci95) {
          const double ca = lookup(a, ci_path(q), a_path);
          p.band = std::max(p.band, q.ci_factor * ca);
          p.ci_text = fmt::format(" (ci95 {:.4g})", ca);
        }
      }
    }
    prepared.push_back(std::move(p));
  }
  int failures = 0;
  for (const auto& p : prepared) {
    const Quantity& q = *p.q;
    bool pass = false;
    if (q.expect) {
      pass = expect_passes(q, p.text_a);
      fmt::print("{} {:<18} value=\"{}\" expect=\"{}\"\n", pass ? "PASS" : "FAIL", q.name, p.text_a,
                 *q.expect);
    } else {
      pass = violations_values(p, p.a) == 0;
      fmt::print("{} {:<18} value={:<12.6g}{}\n", pass ? "PASS" : "FAIL", q.name, p.a, values_detail(p, p.a));
    }
    if (!pass) ++failures;
  }
  fmt::print("{} of {} quantities within bounds\n", quantities.size() - failures, quantities.size());
  return finish(prepared, failures, false, mutate);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Checks of granular-analysis summaries against a peer run or reference values"};
  app.require_subcommand(1);
  fs::path a, b, tol;
  bool mutate = false;
  const std::string mutate_help =
      "also replace each measured value by its mutations, which the check must reject; exit 1 if "
      "it passes, rejects them all and each bound rejects one, 0 otherwise";
  auto* compare = app.add_subcommand("compare", "peer validation: A and B agree within tolerances");
  compare->add_option("A", a, "first summary (JSON)")->required();
  compare->add_option("B", b, "second summary (JSON)")->required();
  compare->add_option("--tolerances", tol, "tolerance table (TOML)")->required();
  compare->add_flag("--mutate", mutate, mutate_help);
  auto* values = app.add_subcommand("values", "A against reference values and bounds");
  values->add_option("A", a, "summary (JSON)")->required();
  values->add_option("--tolerances", tol, "reference values and bounds (TOML)")->required();
  values->add_flag("--mutate", mutate, mutate_help);
  // With --mutate, unusable input exits 0: to CTest's WILL_FAIL, not a rejected mutation.
  const bool mutate_requested =
      std::any_of(argv + 1, argv + argc, [](const char* s) { return std::string_view(s) == "--mutate"; });
  const int input_error = mutate_requested ? 0 : 2;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "granular-check: " << e.what() << " (see --help)\n";
    return input_error;
  }
  try {
    if (compare->parsed()) return run_compare(a, b, tol, mutate);
    return run_values(a, tol, mutate);
  } catch (const InputError& e) {
    std::cerr << "granular-check: " << e.what() << '\n';
    if (mutate) std::cout << "mutation check not possible: unusable input (exit 0)" << std::endl;
    return input_error;
  } catch (const std::exception& e) {
    std::cerr << "granular-check: internal error: " << e.what() << '\n';
    return mutate_requested ? 0 : 1;
  }
}
