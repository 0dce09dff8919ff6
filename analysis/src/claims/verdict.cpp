// The verdict rule of every claim (analysis/README.md, paper/methods.md section 9): a statistic's
// 95% interval against its threshold, the verdict of a claim from those of its parts, the claim
// object of claims.json and the power statement of an unresolved claim (power.hpp).
#include "granular_analysis/claims/claims.hpp"
#include "granular_analysis/core/common.hpp"

#include <algorithm>
#include <cmath>

#include "granular_analysis/claims/estimators.hpp"
#include "granular_analysis/claims/power.hpp"

namespace granular_analysis {

using estimators::z975;

namespace {

using nlohmann::json;

}  // namespace

// The standard error behind a 95% half-width of B blocks (t = t_{B-1,0.975}).
double standard_error(const ClaimEstimate& e, double t) {
  return e.ci95 / (std::isfinite(t) && t > 0.0 ? t : z975);
}

namespace {

// Signed distance of the value from the nearest threshold, positive on the paper's side.
double margin(double value, const Threshold& t) {
  switch (t.kind) {
    case Threshold::Kind::above: return value - t.value;
    case Threshold::Kind::below: return t.value - value;
    case Threshold::Kind::inside: return std::min(value - t.lo, t.hi - value);
  }
  return nan;
}

json part_json(const ClaimPart& p, double measure_strain) {
  json j = {{"name", p.name},
            {"value", finite_or_null(p.statistic.value)},
            {"ci95", finite_or_null(p.statistic.ci95)},
            {"dof", finite_or_null(p.statistic.dof)},
            {"method", p.method},
            {"threshold", threshold_json(p.threshold)},
            {"verdict", part_verdict(p)}};
  if (part_verdict(p) == "unresolved") j["power"] = power_json(power_of(p), measure_strain);
  if (p.formula_only) j["formula_only"] = true;
  if (!p.details.empty()) j["details"] = p.details;
  return j;
}

}  // namespace

std::string part_verdict(const ClaimPart& p) {
  const std::string v = verdict(p.statistic, p.threshold);
  return p.formula_only && v == "not reproduced" ? "inconsistent" : v;
}

// The claim object: the verdict of its parts (all reproduced / any not reproduced / else
// unresolved), the part that decides it as `statistic`, and `power` for an unresolved claim.
json claim_json(const ClaimText& text, const std::vector<ClaimPart>& parts, const std::string& tier,
                double measure_strain, json details) {
  std::vector<std::string> verdicts;
  for (const ClaimPart& p : parts) verdicts.push_back(part_verdict(p));
  std::string overall = "reproduced";
  if (parts.empty() || std::ranges::find(verdicts, "unresolved") != verdicts.end())
    overall = "unresolved";
  if (std::ranges::find(verdicts, "inconsistent") != verdicts.end()) overall = "inconsistent";
  if (std::ranges::find(verdicts, "not reproduced") != verdicts.end()) overall = "not reproduced";

  // The deciding part: the first not reproduced; the unresolved one that needs the most data;
  // for a reproduced claim the one with the smallest margin in units of its interval.
  std::size_t decide = 0;
  double worst = -1.0;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    if (verdicts[k] != overall) continue;
    double score = 0.0;
    if (overall == "not reproduced" || overall == "inconsistent") {
      decide = k;
      break;
    }
    if (overall == "unresolved") {
      const PowerStatement p = power_of(parts[k]);
      score = p.available ? 1.0 - p.probability_now : 2.0;
    } else {
      const double m = margin(parts[k].statistic.value, parts[k].threshold);
      score = parts[k].statistic.ci95 > 0.0 ? parts[k].statistic.ci95 / m : 0.0;
    }
    if (score > worst) {
      worst = score;
      decide = k;
    }
  }
  json j = {{"id", text.id}, {"claim", text.claim}, {"paper", text.paper}};
  if (!parts.empty()) {
    const ClaimPart& p = parts[decide];
    j["statistic"] = {{"name", p.name},
                      {"value", finite_or_null(p.statistic.value)},
                      {"ci95", finite_or_null(p.statistic.ci95)},
                      {"dof", finite_or_null(p.statistic.dof)},
                      {"method", p.method}};
    j["threshold"] = threshold_json(p.threshold);
  } else {
    j["statistic"] = {{"name", "none"}, {"value", nullptr}, {"ci95", nullptr},
                      {"method", "no data in this tier"}};
    j["threshold"] = nullptr;
  }
  j["verdict"] = overall;
  j["tier"] = tier;
  if (parts.size() > 1) {
    j["parts"] = json::array();
    for (const ClaimPart& p : parts) j["parts"].push_back(part_json(p, measure_strain));
  }
  // An unresolved claim: the power rule for its deciding part (power.hpp); every part's own in
  // `parts`.
  if (overall == "unresolved" && !parts.empty())
    j["power"] = power_json(power_of(parts[decide]), measure_strain);
  else
    j["power"] = nullptr;
  if (!details.empty()) j["details"] = details;
  return j;
}

std::string verdict(const ClaimEstimate& s, const Threshold& t) {
  if (!std::isfinite(s.value) || !std::isfinite(s.ci95) || s.ci95 < 0.0) return "unresolved";
  const double lo = s.value - s.ci95, hi = s.value + s.ci95;
  switch (t.kind) {
    case Threshold::Kind::above:
      if (lo > t.value) return "reproduced";
      if (hi < t.value) return "not reproduced";
      return "unresolved";
    case Threshold::Kind::below:
      if (hi < t.value) return "reproduced";
      if (lo > t.value) return "not reproduced";
      return "unresolved";
    case Threshold::Kind::inside:
      if (lo > t.lo && hi < t.hi) return "reproduced";
      if (hi < t.lo || lo > t.hi) return "not reproduced";
      return "unresolved";
  }
  return "unresolved";
}

nlohmann::json threshold_json(const Threshold& t) {
  switch (t.kind) {
    case Threshold::Kind::above:
      return {{"kind", "greater than"}, {"value", t.value}};
    case Threshold::Kind::below:
      return {{"kind", "less than"}, {"value", t.value}};
    case Threshold::Kind::inside:
      return {{"kind", "between"}, {"lo", t.lo}, {"hi", t.hi}};
  }
  return nullptr;
}

}  // namespace granular_analysis
