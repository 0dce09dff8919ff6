// The design study of the slope claims (figures/figD/README.md): the pilots' leverage in the
// bulk layers, the variance of the slope from the tier's flows, and the flows that decide the
// claims with 80% probability, chosen by the rule fixed before the pilots ran.
#include "design.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "granular_analysis/claims/power.hpp"
#include "granular_analysis/claims/scaling_claims.hpp"
#include "granular_analysis/core/common.hpp"
#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/output.hpp"

namespace granular_analysis {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// The production run of a chosen flow (the rule): preparation and window, in strain.
constexpr double production_prepare = 60.0, production_measure = 60.0;
constexpr std::size_t minimum_new_flows = 30;
// The amendment (figures/figD/README.md), before any production flow ran: at most this many flows
// per candidate, and no candidate with fewer bulk layers in its pilot (the edge of the split).
constexpr std::size_t maximum_per_candidate = 3;
constexpr std::size_t minimum_bulk_layers = 5;
constexpr double target_distance = 0.5;  // |b - 1/2| of either physical hypothesis (b = 0 or 1)
constexpr double pilot_prepare = 40.0;    // figures/figD/design.cmake

struct Candidate {
  std::string name;
  double phi = nan, H = nan, g = nan, seed = nan, N = nan;
  bool split = false;
  std::size_t layers = 0;
  double mean_x = nan, leverage_raw = nan, noise = nan, leverage = nan;
  double cost_s = nan;  // core-seconds of a production run on this machine
  std::vector<std::pair<double, double>> x_of_z;  // (z - z0, x) of the bulk layers
  std::size_t chosen = 0;
};

double column(const json& doc, const char* key, std::size_t i) {
  if (!doc.contains(key) || !doc[key].is_array() || i >= doc[key].size() || !doc[key][i].is_number()) return nan;
  return doc[key][i].get<double>();
}

// timing.txt: the steps and the particle-steps per second of each phase.
struct Phase {
  double steps = nan, speed = nan;
};
std::map<std::string, Phase> phases(const fs::path& file) {
  std::map<std::string, Phase> out;
  std::ifstream in(file);
  std::string line;
  const std::regex re(R"(phase=(\w+) steps=([0-9]+).*particle_steps_per_s=([0-9.eE+-]+))");
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, re)) out[m[1].str()] = {std::stod(m[2].str()), std::stod(m[3].str())};
  }
  return out;
}

Candidate read_pilot(const fs::path& dir, const Reference& ref) {
  Candidate c;
  c.name = dir.filename().string();
  const json p = read_json(dir / "profiles.json");
  c.split = p.value("split_into_blocks", false) || fs::exists(dir / "split_into_blocks");
  c.N = p.value("N", nan);
  c.g = p.value("g", nan);
  c.seed = p.value("seed", nan);
  c.H = p.value("flow_height", nan);
  const double wall = p.value("wall_thickness", nan);
  std::smatch m;
  const std::regex re(R"(^pilot_phi([0-9]{3})_H)");
  if (std::regex_search(c.name, m, re)) c.phi = std::stod(m[1].str()) / 1000.0;
  const double z0 = c.H / 2.0 + wall;
  const double t = p.contains("statistics") ? p["statistics"].value("student_t", 1.96) : 1.96;
  const std::size_t n = p.contains("z") && p["z"].is_array() ? p["z"].size() : 0;
  std::vector<double> x, var;
  for (std::size_t i = 0; i < n && !c.split; ++i) {
    const auto wall_at = [&](std::size_t k) {
      const json& w = p["wall"][k];
      return w.is_boolean() ? w.get<bool>() : (w.is_number() && w.get<double>() == 1.0);
    };
    const bool is_wall = wall_at(i);
    const bool next_to_wall = (i > 0 && wall_at(i - 1)) || (i + 1 < n && wall_at(i + 1));
    const double z = column(p, "z", i);
    if (is_wall || next_to_wall || !(c.H / 2.0 - std::abs(z - z0) > 2.0)) continue;
    const double T = column(p, "T", i), gd = std::abs(column(p, "shear_rate", i)), phi = column(p, "phi", i);
    const double theta = reference_theta(ref, phi);
    if (!(T > 0.0) || !(gd > 0.0) || !(theta > 0.0)) continue;
    const double xi = 0.5 * std::log(T / (theta * gd * gd * d * d));
    const double se_T = column(p, "T_ci95", i) / t / T, se_g = column(p, "shear_rate_ci95", i) / t / gd;
    x.push_back(xi);
    var.push_back(0.25 * se_T * se_T + se_g * se_g);
    c.x_of_z.emplace_back(z - z0, xi);
  }
  c.layers = x.size();
  if (x.size() >= 2) {
    c.mean_x = mean(x);
    double s = 0.0, v = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      s += (x[i] - c.mean_x) * (x[i] - c.mean_x);
      v += (1.0 - 1.0 / static_cast<double>(x.size())) * var[i];
    }
    c.leverage_raw = s;
    c.noise = v;
    c.leverage = std::max(0.0, s - v);
  }
  // The production run's cost from the pilot's own phases (timing.txt): its preparation's steps per
  // strain (design_pilot_prepare = 40 strain) and the speeds of both phases.
  const auto ph = phases(dir / "timing.txt");
  if (ph.contains("prepare") && ph.contains("measure")) {
    const double steps_per_strain = ph.at("prepare").steps / pilot_prepare;
    c.cost_s = c.N * steps_per_strain *
               (production_prepare / ph.at("prepare").speed + production_measure / ph.at("measure").speed);
  }
  return c;
}


// The variance model of one component: E u_r^2 = a S_r + c S_r^2, non-negative least squares.
struct VarianceModel {
  double a = 0.0, c = 0.0;
  std::vector<double> leverage;  // the tier's runs
  double variance(const std::vector<double>& S) const {
    double num = 0.0, den = 0.0;
    for (const double s : S) {
      num += a * s + c * s * s;
      den += s;
    }
    return den > 0.0 ? num / (den * den) : nan;
  }
};

VarianceModel fit_model(const SlopeScores& scores) {
  VarianceModel m;
  double s11 = 0.0, s12 = 0.0, s22 = 0.0, b1 = 0.0, b2 = 0.0;
  for (const SlopeRunScore& r : scores.runs) {
    if (!(r.leverage > 0.0)) continue;
    m.leverage.push_back(r.leverage);
    const double S = r.leverage, u2 = r.score * r.score;
    s11 += S * S;
    s12 += S * S * S;
    s22 += S * S * S * S;
    b1 += u2 * S;
    b2 += u2 * S * S;
  }
  const double det = s11 * s22 - s12 * s12;
  if (det > 0.0) {
    m.a = (b1 * s22 - b2 * s12) / det;
    m.c = (s11 * b2 - s12 * b1) / det;
  }
  if (!(det > 0.0) || m.a < 0.0 || m.c < 0.0) {
    const double a_only = s11 > 0.0 ? b1 / s11 : 0.0, c_only = s22 > 0.0 ? b2 / s22 : 0.0;
    // The one-parameter fit with the smaller residual.
    double ra = 0.0, rc = 0.0;
    for (const SlopeRunScore& r : scores.runs) {
      if (!(r.leverage > 0.0)) continue;
      const double u2 = r.score * r.score;
      ra += std::pow(u2 - a_only * r.leverage, 2);
      rc += std::pow(u2 - c_only * r.leverage * r.leverage, 2);
    }
    m.a = ra <= rc ? a_only : 0.0;
    m.c = ra <= rc ? 0.0 : c_only;
  }
  return m;
}

// The probability that the slope's interval is decided at distance `distance` from 1/2, with the
// flows' leverages, the degrees of freedom scaled from today's (dof_now over G_now runs).
double decision_power(const VarianceModel& m, const std::vector<double>& S, double distance, double dof_now,
                      double flows_now) {
  const double var = m.variance(S);
  const double G = static_cast<double>(S.size());
  const double dof = std::isfinite(dof_now) && flows_now > 1.0 ? std::max(1.0, dof_now * (G - 1.0) / (flows_now - 1.0)) : G - 1.0;
  return decision_probability(distance, std::sqrt(var), dof, G, 0.0, G, 1.0);
}

}  // namespace

json design_study(const std::vector<fs::path>& pilots, const ClaimInputs& in,
                  double budget_core_hours, const fs::path& out_dir, std::string& markdown) {
  if (pilots.empty()) return nullptr;
  const Quantity comps[2] = {Quantity::yy_gdot, Quantity::xx_gdot};
  const char* names[2] = {"yy", "xx"};
  VarianceModel model[2];
  double dof_now[2] = {nan, nan}, estimate[2] = {nan, nan};
  std::string ref_id;
  // The design rests on the tier's own flows: once the chosen flows have run and joined the
  // inputs, the study still makes the same choice.
  ClaimInputs tier = in;
  ScalingBasis tier_basis;
  if (in.basis) {
    tier_basis = *in.basis;
    std::erase_if(tier_basis.concave_L20, [](const ScaledPoint& p) { return p.flows != "tier"; });
    tier.basis = &tier_basis;
  }
  std::erase_if(tier.concave, [](const ScaledPoint& p) { return p.flows != "tier"; });
  for (int k = 0; k < 2; ++k) {
    const SlopeScores sc = slope_run_scores(tier, comps[k]);
    ref_id = sc.reference;
    model[k] = fit_model(sc);
    const json c = temperature_slope_claim(tier, names[k]);
    dof_now[k] = c["statistic"]["dof"].is_number() ? c["statistic"]["dof"].get<double>() : nan;
    estimate[k] = c["statistic"]["value"].is_number() ? c["statistic"]["value"].get<double>() : nan;
  }
  const Reference* ref = in.basis ? in.basis->find(ref_id) : nullptr;
  if (!ref) throw InputError(out_dir, "the design study needs the headline reference " + ref_id);
  std::vector<Candidate> cands;
  for (const fs::path& dir : pilots) cands.push_back(read_pilot(dir, *ref));
  // By name, so that the choice and the seeds it gives the flows do not depend on the order in
  // which the pilots are listed.
  std::ranges::sort(cands, {}, &Candidate::name);
  const double flows_now = static_cast<double>(model[0].leverage.size());
  // Greedy choice (figures/figD/README.md, the rule).
  std::vector<double> S[2] = {model[0].leverage, model[1].leverage};
  double spent = 0.0;
  const double budget_s = budget_core_hours * 3600.0;
  json order = json::array();
  const auto worst_power = [&](const std::vector<double>* set, double distance) {
    double p = 1.0;
    for (int k = 0; k < 2; ++k) p = std::min(p, decision_power(model[k], set[k], distance, dof_now[k], flows_now));
    return p;
  };
  std::size_t added = 0;
  while (true) {
    const double p_now = worst_power(S, target_distance);
    if (added >= minimum_new_flows && p_now >= power_target) break;
    int best = -1;
    double best_gain = 0.0;
    const double J = std::max(model[0].variance(S[0]), model[1].variance(S[1]));
    for (std::size_t c = 0; c < cands.size(); ++c) {
      const Candidate& cd = cands[c];
      if (cd.split || !(cd.leverage > 0.0) || !(cd.cost_s > 0.0) || spent + cd.cost_s > budget_s) continue;
      if (cd.chosen >= maximum_per_candidate || cd.layers < minimum_bulk_layers) continue;
      double Jn = 0.0;
      for (int k = 0; k < 2; ++k) {
        std::vector<double> t = S[k];
        t.push_back(cd.leverage);
        Jn = std::max(Jn, model[k].variance(t));
      }
      const double gain = (J - Jn) / cd.cost_s;
      if (gain > best_gain) {
        best_gain = gain;
        best = static_cast<int>(c);
      }
    }
    if (best < 0) break;  // the budget, or no candidate helps
    Candidate& cd = cands[static_cast<std::size_t>(best)];
    ++cd.chosen;
    ++added;
    spent += cd.cost_s;
    for (int k = 0; k < 2; ++k) S[k].push_back(cd.leverage);
    order.push_back({{"flow", added},
                     {"candidate", cd.name},
                     {"core_hours", spent / 3600.0},
                     {"power_either_hypothesis", {{"yy", decision_power(model[0], S[0], target_distance, dof_now[0], flows_now)},
                                                  {"xx", decision_power(model[1], S[1], target_distance, dof_now[1], flows_now)}}},
                     {"power_at_present_estimate",
                      {{"yy", decision_power(model[0], S[0], std::abs(estimate[0] - 0.5), dof_now[0], flows_now)},
                       {"xx", decision_power(model[1], S[1], std::abs(estimate[1] - 0.5), dof_now[1], flows_now)}}}});
  }
  // The 20 d replication: the six distinct chosen candidates of largest leverage.
  std::vector<const Candidate*> chosen;
  for (const Candidate& c : cands)
    if (c.chosen > 0) chosen.push_back(&c);
  std::ranges::sort(chosen, [](const Candidate* a, const Candidate* b) { return a->leverage > b->leverage; });
  std::vector<std::string> wide;
  for (std::size_t k = 0; k < chosen.size() && k < 6; ++k) wide.push_back(chosen[k]->name);

  json cj = json::array();
  for (const Candidate& c : cands)
    cj.push_back({{"name", c.name},
                  {"phi", finite_or_null(c.phi)},
                  {"H", finite_or_null(c.H)},
                  {"g", finite_or_null(c.g)},
                  {"seed", finite_or_null(c.seed)},
                  {"particles", finite_or_null(c.N)},
                  {"split_into_blocks", c.split},
                  {"bulk_layers", c.layers},
                  {"mean_x", finite_or_null(c.mean_x)},
                  {"leverage", finite_or_null(c.leverage)},
                  {"leverage_with_noise", finite_or_null(c.leverage_raw)},
                  {"pilot_noise", finite_or_null(c.noise)},
                  {"production_core_hours", finite_or_null(c.cost_s / 3600.0)},
                  {"chosen", c.chosen},
                  {"replicated_in_20d", std::ranges::find(wide, c.name) != wide.end()}});
  json models = json::object();
  for (int k = 0; k < 2; ++k) {
    double mean_S = 0.0;
    for (const double x : model[k].leverage) mean_S += x / static_cast<double>(model[k].leverage.size());
    models[names[k]] = {{"a", model[k].a}, {"c", model[k].c}, {"tier_runs", model[k].leverage.size()},
                        {"tier_mean_leverage", mean_S}, {"present_estimate", finite_or_null(estimate[k])},
                        {"present_dof", finite_or_null(dof_now[k])},
                        {"power_now_either_hypothesis",
                         decision_power(model[k], model[k].leverage, target_distance, dof_now[k], flows_now)}};
  }
  const json out = {{"reference", ref_id},
                    {"rule", "figures/figD/README.md: flows added one at a time, each the candidate with the largest "
                             "reduction of the larger component's var(b) per core-hour, until both components reach 80% "
                             "probability of a decided interval if b were 0 or 1, with at least 30 flows, within the budget; "
                             "amended before any production flow ran: at most 3 flows per candidate, candidates with 5 bulk "
                             "layers or more in their pilot"},
                    {"maximum_per_candidate", maximum_per_candidate},
                    {"minimum_bulk_layers", minimum_bulk_layers},
                    {"budget_core_hours", budget_core_hours},
                    {"spent_core_hours", spent / 3600.0},
                    {"new_flows", added},
                    {"variance_model", models},
                    {"candidates", cj},
                    {"order", order},
                    {"replicated_in_20d", wide}};
  // Tables: candidates, x against height, power against the number of new flows; the chosen flows
  // as CMake for figures/figD/chosen.cmake.
  write_atomically(out_dir / "design_candidates.dat", [&](std::ostream& o) {
    o << "# design study: index phi H g leverage production_core_hours chosen mean_x split\n";
    int k = 0;
    for (const Candidate& c : cands)
      o << fmt::format("{} {:.3f} {:g} {:g} {:.6g} {:.6g} {} {:.6g} {}\n", ++k, c.phi, c.H, c.g, c.leverage,
                       c.cost_s / 3600.0, c.chosen, c.mean_x, c.split ? 1 : 0);
  });
  write_atomically(out_dir / "design_x.dat", [&](std::ostream& o) {
    o << "# design study: per candidate (blocks in the order of design_candidates.dat), (z - z0)/(H/2) and x of its "
         "bulk layers\n";
    bool first = true;
    for (const Candidate& c : cands) {
      if (!first) o << "\n\n";
      first = false;
      o << "# " << c.name << '\n';
      for (const auto& [z, x] : c.x_of_z) o << fmt::format("{:.6g} {:.6g}\n", z / (c.H / 2.0), x);
      if (c.x_of_z.empty()) o << "nan nan\n";
    }
  });
  write_atomically(out_dir / "design_power.dat", [&](std::ostream& o) {
    o << "# design study: new flows, core-hours, power (b = 0 or 1) yy xx, power at the present estimate yy xx\n";
    o << fmt::format("0 0 {:.6g} {:.6g} {:.6g} {:.6g}\n", models["yy"]["power_now_either_hypothesis"].get<double>(),
                     models["xx"]["power_now_either_hypothesis"].get<double>(),
                     decision_power(model[0], model[0].leverage, std::abs(estimate[0] - 0.5), dof_now[0], flows_now),
                     decision_power(model[1], model[1].leverage, std::abs(estimate[1] - 0.5), dof_now[1], flows_now));
    for (const json& r : order)
      o << fmt::format("{} {:.6g} {:.6g} {:.6g} {:.6g} {:.6g}\n", r["flow"].get<int>(), r["core_hours"].get<double>(),
                       r["power_either_hypothesis"]["yy"].get<double>(), r["power_either_hypothesis"]["xx"].get<double>(),
                       r["power_at_present_estimate"]["yy"].get<double>(), r["power_at_present_estimate"]["xx"].get<double>());
  });
  write_atomically(out_dir / "design.gp", [&](std::ostream& o) {
    o << "# granular-analysis scaling --design-pilots: the blocks of design_x.dat\n";
    o << fmt::format("n_design = {}\narray design_name[{}]\narray design_chosen[{}]\narray design_split[{}]\n", cands.size(),
                     std::max<std::size_t>(cands.size(), 1), std::max<std::size_t>(cands.size(), 1),
                     std::max<std::size_t>(cands.size(), 1));
    for (std::size_t k = 0; k < cands.size(); ++k)
      o << fmt::format("design_name[{0}] = \"{1}\"\ndesign_chosen[{0}] = {2}\ndesign_split[{0}] = {3}\n", k + 1,
                       cands[k].name, cands[k].chosen, cands[k].split ? 1 : 0);
    o << fmt::format("design_new_flows = {}\n", added);
  });
  write_atomically(out_dir / "design_chosen.cmake", [&](std::ostream& o) {
    o << "# Written by granular-analysis scaling --design-pilots (design.json): the flows the design rule chose,\n"
         "# <phi>:<H>:<g>:<seed>, and the six run again in the 20 d cell.\nset(design_chosen\n";
    int seed = 1000;
    for (const Candidate& c : cands)
      for (std::size_t k = 0; k < c.chosen; ++k) o << fmt::format("    {:.2f}:{:g}:{:g}:{}\n", c.phi, c.H, c.g, ++seed);
    o << ")\nset(design_L20\n";
    for (const std::string& w : wide) o << "    " << w << '\n';
    o << ")\n";
  });
  markdown += fmt::format("### The design study (figures/figD/README.md)\n\nReference {}; variance of the slope from the "
                          "tier's {} runs: yy a = {:.3g}, c = {:.3g}; xx a = {:.3g}, c = {:.3g}.\n\n",
                          ref_id, model[0].leverage.size(), model[0].a, model[0].c, model[1].a, model[1].c);
  markdown += "| candidate | phi | H | g | bulk layers | mean x | leverage | core-hours | chosen |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const Candidate& c : cands)
    markdown += fmt::format("| {} | {:.2f} | {:g} | {:g} | {} | {} | {} | {:.3f} | {} |\n", c.name, c.phi, c.H, c.g,
                            c.layers, c.split ? "split" : fmt::format("{:.3f}", c.mean_x),
                            c.split ? "-" : fmt::format("{:.4f}", c.leverage), c.cost_s / 3600.0, c.chosen);
  markdown += fmt::format("\n{} new flows, {:.2f} core-hours of {:.2f}; run again in the 20 d cell: {}.\n\n", added,
                          spent / 3600.0, budget_core_hours, fmt::join(wide, ", "));
  return out;
}

}  // namespace granular_analysis
