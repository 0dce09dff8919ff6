// claims.md and verdicts.md: the claims of claims.json as Markdown tables.
#include "granular_analysis/claims/claims.hpp"
#include "granular_analysis/core/common.hpp"

#include <fmt/format.h>

#include <map>
#include <string>
#include <vector>

namespace granular_analysis {

namespace {

using nlohmann::json;

std::string number(const json& v) {
  if (!v.is_number()) return "n/a";
  const double x = v.get<double>();
  return fmt::format("{:.3g}", x);
}

std::string threshold_text(const json& t) {
  if (!t.is_object()) return "n/a";
  const std::string kind = t["kind"];
  if (kind == "between") return fmt::format("{} to {}", number(t["lo"]), number(t["hi"]));
  return fmt::format("{} {}", kind == "greater than" ? ">" : "<", number(t["value"]));
}

std::string cell(std::string s) {
  std::ranges::replace(s, '|', '/');
  return s;
}

// An unresolved claim's power statement in words (power.hpp).
std::string power_text(const json& p) {
  if (!p.value("available", false)) return "no estimate to project";
  std::string out = fmt::format("points to {}", p["direction"].get<std::string>());
  if (p["flows_needed"].is_number())
    out += fmt::format("; 80%: {} flows", number(p["flows_needed"]));
  if (p["flows"].is_number()) out += fmt::format(" (now {})", number(p["flows"]));
  if (p.value("strain_can_decide", false))
    out += fmt::format("; or {}x the strain per flow", number(p["strain_factor_needed"]));
  else
    out += "; more strain alone cannot";
  if (p["noise_share"].is_number())
    out += fmt::format(" (measurement noise {:.0f}% of the variance)", 100.0 * p["noise_share"].get<double>());
  return out;
}

// The runs and layers a claim decided over layers rests on (its details' runs and points, with the
// other group's points of a two-group statistic); empty for the others.
std::string rests_on(const json& c) {
  const auto details = c.find("details");
  if (details == c.end() || !details->is_object()) return "";
  const auto runs = details->find("runs");
  const auto points = details->find("points");
  if (runs == details->end() || !runs->is_number() || points == details->end() || !points->is_number()) return "";
  double layers = points->get<double>();
  const auto other = details->find("points_other_group");
  if (other != details->end() && other->is_number()) layers += other->get<double>();
  return fmt::format("{:.0f} runs, {:.0f} layers", runs->get<double>(), layers);
}

}  // namespace

namespace {
// One row of the tables: a claim, its alternatives folded into its sensitivity.
struct ClaimRow {
  std::string id, parent, claim, paper, statistic, interval, threshold, verdict, needed, sensitivity;
  std::string scope;  // " (beyond the paper)" for a claim the paper does not make or test
  std::string rests_on;  // the runs and layers of a claim decided over layers (details.runs, .points)
};

std::vector<ClaimRow> claim_rows(const nlohmann::json& claims) {
  std::vector<ClaimRow> rows;
  const auto row = [](const json& c, const std::string& parent, const std::string& claim) {
    const json& s = c["statistic"];
    const std::string needed = c["power"].is_object() ? power_text(c["power"]) : "";
    // An exact number (a count, a ratio of stated parameters) has no interval; an estimate from
    // fewer than 3 runs gets none (paper/methods.md, section 9).
    std::string interval = "n/a";
    if (s["value"].is_number() && s["ci95"].is_number())
      interval = s["ci95"].get<double>() == 0.0 ? fmt::format("{} (exact)", number(s["value"]))
                                                : fmt::format("{} +- {}", number(s["value"]), number(s["ci95"]));
    else if (s["value"].is_number())
      interval = fmt::format("{} (no interval: fewer than 3 runs)", number(s["value"]));
    return ClaimRow{c["id"].get<std::string>(), parent, cell(claim), cell(c["paper"].get<std::string>()),
                    cell(s["name"].get<std::string>()), interval, threshold_text(c["threshold"]),
                    c["verdict"].get<std::string>(), needed, "",
                    c.contains("scope") ? " (" + c["scope"].get<std::string>() + ")" : "", rests_on(c)};
  };
  // A claim is one row, counted once: its alternatives (another g0, another convention) are its
  // sensitivity, said in its row, with their own verdicts in words, not as rows of their own.
  for (const json& c : claims) {
    const std::string id = c["id"].get<std::string>();
    ClaimRow r = row(c, id, c["claim"].get<std::string>());
    if (c.contains("alternatives"))
      for (const json& a : c["alternatives"]) {
        const json& s = a["statistic"];
        const std::string what = a.contains("variant") ? a["variant"].get<std::string>() : a.value("g0", std::string());
        r.sensitivity += fmt::format("{}with {}: {} = {} +- {} ({})", r.sensitivity.empty() ? "" : "; ", cell(what),
                                     cell(s["name"].get<std::string>()), number(s["value"]), number(s["ci95"]),
                                     a["verdict"].get<std::string>() == "not reproduced" ? "not met" : a["verdict"].get<std::string>() == "reproduced" ? "met" : "undecided");
      }
    rows.push_back(r);
  }
  return rows;
}
}  // namespace

std::string claims_table(const nlohmann::json& claims) {
  std::string out =
      "| claim | paper | statistic | 95% interval | threshold | verdict | what would decide it (80% power) | sensitivity |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const ClaimRow& r : claim_rows(claims))
    out += fmt::format("| `{}`: {} | {} | {} | {} | {} | **{}** | {} | {} |\n", r.id, r.claim, r.paper, r.statistic,
                       r.interval, r.threshold, r.verdict, r.needed, r.sensitivity);
  return out;
}

std::string verdict_table(const nlohmann::json& claims, const nlohmann::json& answer, const std::string& answer_label,
                          const std::string& tier_label) {
  if (!answer.is_array() || answer.empty()) return verdict_table(claims);
  std::map<std::string, ClaimRow> answer_rows;
  for (const ClaimRow& r : claim_rows(answer)) answer_rows.emplace(r.id, r);
  std::string out = fmt::format(
      "The package's answer: {}. This build: {}. A claim whose verdicts differ is marked.\n\n"
      "| claim | verdict: the package's answer | statistic (95% interval) | verdict: this build | statistic (95% "
      "interval) | rests on (this build) | what would decide it (80% power) | sensitivity |\n"
      "|------|-----|-------|-----|-------|-----|----------|----------|\n",
      answer_label, tier_label);
  for (const ClaimRow& r : claim_rows(claims)) {
    const auto a = answer_rows.find(r.id);
    const bool in_answer = a != answer_rows.end();
    const bool differs = in_answer && a->second.verdict != r.verdict;
    out += fmt::format("| [`{}`](#claim-{}){}{} | {} | {} = {} | {} | {} = {} | {} | {} | {} |\n", r.id, r.parent,
                       r.scope, differs ? ", verdicts differ" : "", in_answer ? a->second.verdict : "n/a",
                       in_answer ? a->second.statistic : "", in_answer ? a->second.interval : "", r.verdict,
                       r.statistic, r.interval, r.rests_on, in_answer && !a->second.needed.empty() ? a->second.needed : r.needed,
                       in_answer && !a->second.sensitivity.empty() ? a->second.sensitivity : r.sensitivity);
  }
  return out;
}

std::string verdict_table(const nlohmann::json& claims) {
  std::string out =
      "| claim | verdict | statistic | 95% interval | threshold | rests on | what would decide it (80% power) | "
      "sensitivity |\n"
      "|------|-----|------|-----|----|-----|----------|----------|\n";
  for (const ClaimRow& r : claim_rows(claims))
    out += fmt::format("| [`{}`](#claim-{}){} | **{}** | {} | {} | {} | {} | {} | {} |\n", r.id, r.parent, r.scope,
                       r.verdict, r.statistic, r.interval, r.threshold, r.rests_on, r.needed, r.sensitivity);
  return out;
}

}  // namespace granular_analysis
