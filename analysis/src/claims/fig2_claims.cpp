// The claims of Fig. 2 (concave-flow profiles) and of the steady flows it shows: the S-shaped
// profile, the strong temperature gradients, stationarity and the split into two blocks.
#include "granular_analysis/claims/figure_claims.hpp"
#include "granular_analysis/core/common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "granular_analysis/claims/estimators.hpp"
#include "granular_analysis/claims/scaling_claims.hpp"
#include "granular_analysis/core/statistics.hpp"

namespace granular_analysis::figure_claims {

using nlohmann::json;
using namespace estimators;

// The runs at profiles_phi, not split, by increasing g.
std::vector<const ConcaveRun*> profile_runs(const ClaimInputs& in) {
  std::vector<const ConcaveRun*> runs;
  for (const ConcaveRun& r : in.runs)
    if (std::abs(r.phi_mean - in.profiles_phi) < 1e-6 && r.measured() && r.layers.size() >= 3)
      runs.push_back(&r);
  std::ranges::sort(runs, [](auto* a, auto* b) { return a->g < b->g; });
  return runs;
}

// Centre: the layer nearest the middle of the flowing layers; edge: the lowest.
const ProfileLayer& centre_layer(const ConcaveRun& r) {
  const double mid = 0.5 * (r.layers.front().z + r.layers.back().z);
  const ProfileLayer* best = &r.layers.front();
  for (const ProfileLayer& l : r.layers)
    if (std::abs(l.z - mid) < std::abs(best->z - mid)) best = &l;
  return *best;
}

// The share of the wall-to-wall velocity difference taken up by the central half of the flow:
// (u(z0 + H/4) - u(z0 - H/4)) / (2 V), 1/2 for a linear profile and towards 1 for an S-shaped
// one; u linear between the two layers around each height.
ClaimEstimate central_share(const ConcaveRun& r) {
  const double z0 = 0.5 * (r.layers.front().z + r.layers.back().z);
  const auto u_at = [&](double z) -> ClaimEstimate {
    for (std::size_t k = 0; k + 1 < r.layers.size(); ++k) {
      const ProfileLayer& a = r.layers[k];
      const ProfileLayer& b = r.layers[k + 1];
      if (z < a.z || z > b.z) continue;
      const double w = (z - a.z) / (b.z - a.z);
      return {(1.0 - w) * a.u.value + w * b.u.value,
              std::hypot((1.0 - w) * a.u.ci95, w * b.u.ci95)};
    }
    return {};
  };
  const ClaimEstimate hi = u_at(z0 + r.flow_height / 4.0);
  const ClaimEstimate lo = u_at(z0 - r.flow_height / 4.0);
  const double span = 2.0 * r.wall_velocity;
  return {(hi.value - lo.value) / span, std::hypot(hi.ci95, lo.ci95) / span};
}

json s_shaped_profiles(const ClaimInputs& in) {
  const ClaimText text{
      "s_shaped_profiles",
      "As g grows the velocity profile of the concave flow turns S-shaped (the central half of "
      "the flow takes a growing share of the wall-to-wall velocity difference), with a hotter and "
      "more dilute centre",
      "Fig. 2 and its discussion (phi ~ 0.55, g = 1e-7 to 3e-6)"};
  const auto runs = profile_runs(in);
  std::vector<ClaimPart> parts;
  if (runs.size() >= 2) {
    const ConcaveRun& big = *runs.back();
    const ConcaveRun& small = *runs.front();
    const ProfileLayer& c = centre_layer(big);
    const ProfileLayer& e = big.layers.front();
    const std::string where =
        fmt::format("phi_mean {}, g = {:g} (the largest stationary unsplit g)", big.phi_mean, big.g);
    const ClaimEstimate s_big = central_share(big), s_small = central_share(small);
    parts.push_back({"central_share_largest_minus_smallest_g",
                     {s_big.value - s_small.value, std::hypot(s_big.ci95, s_small.ci95)},
                     Threshold::greater_than(0.0),
                     fmt::format("(u(z0 + H/4) - u(z0 - H/4)) / (2 V) at g = {:g} ({:.3f}) minus at "
                                 "g = {:g} ({:.3f}); 1/2 for a linear profile",
                                 big.g, s_big.value, small.g, s_small.value)});
    parts.push_back({"T_centre_over_edge", ratio(c.T, e.T), Threshold::greater_than(1.0),
                     "granular temperature of the layer nearest the mid-plane over that of the "
                     "lowest flowing layer not next to a wall, " + where});
    parts.push_back({"phi_edge_minus_centre",
                     {e.phi.value - c.phi.value, std::hypot(e.phi.ci95, c.phi.ci95)},
                     Threshold::greater_than(0.0), "solid fraction, same layers, " + where});
  }
  return claim_json(text, parts, in.tier, in.concave_measure_strain);
}

json strong_temperature_gradients(const ClaimInputs& in) {
  const ClaimText text{"strong_temperature_gradients",
                       "In the most heterogeneous concave flows the temperature gradient is strong: "
                       "d grad(T)/T of order 1 (taken as between 0.5 and 2)",
                       "Fig. 2 discussion: d grad T / T ~ 1 in the most heterogeneous cases"};
  const ProfileLayer* best = nullptr;
  const ConcaveRun* where = nullptr;
  for (const ConcaveRun& r : in.runs) {
    if (!r.measured()) continue;
    for (const ProfileLayer& l : r.layers)
      if (l.used && std::isfinite(l.dgradT_over_T.value) &&
          (!best || l.dgradT_over_T.value > best->dgradT_over_T.value)) {
        best = &l;
        where = &r;
      }
  }
  std::vector<ClaimPart> parts;
  if (best)
    parts.push_back({"max_dgradT_over_T", best->dgradT_over_T, Threshold::between(0.5, 2.0),
                     fmt::format("largest d grad(T)/T over the layers of the scalings of the "
                                 "stationary concave runs (here {}, z = {}); interval of that "
                                 "layer (the largest of noisy values is biased upwards)",
                                 where->key, best->z)});
  return claim_json(text, parts, in.tier, in.concave_measure_strain);
}

json stationarity(const ClaimInputs& in) {
  const ClaimText text{
      "stationarity",
      "The measured concave flows are stationary over their measuring windows (the halves and "
      "trend rules of the profiles pass for every unsplit run)",
      "Numerical methods: a preparation of ~1e4 strain (locally > 1e3) gives a stationary state"};
  std::size_t unsplit = 0, not_stationary = 0;
  json failing = json::array(), extended = json::array();
  // The tier's runs and those in the paper's 20 d cell (keys L20_...).
  std::vector<ConcaveRun> runs = in.runs;
  if (in.basis)
    for (ConcaveRun r : in.basis->runs_L20) {
      r.key = "L20_" + r.key;
      runs.push_back(r);
    }
  for (const ConcaveRun& r : runs) {
    if (r.extensions > 0)
      extended.push_back({{"run", r.key},
                          {"windows_turned_into_preparation", r.extensions},
                          {"preparation_added_strain", finite_or_null(r.extensions * r.extension_strain)},
                          {"stationary_now", r.stationary}});
    if (r.split) continue;
    ++unsplit;
    if (!r.stationary) {
      ++not_stationary;
      failing.push_back({{"run", r.key}, {"worst", r.stationarity}});
    }
  }
  // The paper's statement is about its protocol (a preparation of about 1e4 strain): where the tier
  // holds runs prepared that way, they decide the claim; the tier's own protocol (20 to 80 strain per
  // g, continued in g, extended when a window fails) is reported beside it.
  json protocol = json::array();
  std::size_t protocol_unsplit = 0, protocol_failing = 0;
  if (in.basis)
    for (const ConcaveRun& r : in.basis->protocol_runs) {
      // The local strain of the preparation in the slowest-sheared flowing layer (the paper: > 1e3).
      double slowest = nan;
      for (const ProfileLayer& l : r.layers)
        if (std::isfinite(l.shear_rate.value) && !(std::abs(l.shear_rate.value) >= slowest))
          slowest = std::abs(l.shear_rate.value);
      const double global_rate = 2.0 * r.wall_velocity / r.flow_height;
      protocol.push_back({{"run", r.key}, {"split_into_blocks", r.split}, {"stationary", r.stationary},
                          {"worst", r.stationarity}, {"windows_turned_into_preparation", r.extensions},
                          {"preparation_strain", finite_or_null(r.prepare_strain)},
                          {"smallest_local_preparation_strain", finite_or_null(r.prepare_strain * slowest / global_rate)}});
      if (r.split) continue;
      ++protocol_unsplit;
      if (!r.stationary) ++protocol_failing;
    }
  std::vector<ClaimPart> parts;
  const bool paper_protocol = protocol_unsplit > 0;
  if (paper_protocol)
    parts.push_back({"paper_protocol_runs_not_stationary", {static_cast<double>(protocol_failing), 0.0},
                     Threshold::less_than(0.5),
                     fmt::format("of {} unsplit run(s) prepared over the paper's global strain of 1e4 at their g "
                                 "(the tier's runs that failed its own protocol), those whose profiles fail the "
                                 "stationarity rules",
                                 protocol_unsplit)});
  else if (unsplit > 0)
    parts.push_back({"runs_not_stationary", {static_cast<double>(not_stationary), 0.0},
                     Threshold::less_than(0.5),
                     fmt::format("unsplit concave runs whose profiles fail the stationarity rules, of {}; this "
                                 "tier has no run prepared as the paper prepared its states, so the count tests "
                                 "the package's protocol (20 to 80 strain per g), not the paper's (1e4)",
                                 unsplit)});
  return claim_json(text, parts, in.tier, in.concave_measure_strain,
                    {{"not_stationary", failing},
                     {"unsplit_runs", unsplit},
                     {"prepared_longer", extended},
                     {"reading", paper_protocol ? "the paper's protocol decides; the package's is reported apart"
                                                : "the package's protocol (no run of the paper's)"},
                     {"package_protocol", {{"unsplit_runs", unsplit}, {"not_stationary", not_stationary}}},
                     {"paper_protocol", protocol},
                     {"rule", "a run whose window fails the rules is prepared longer: the window becomes "
                              "preparation and a new one is measured (figures/run_case.cmake; up to 3 times in "
                              "the resolved tier, none in the small tier, whose budget is the test time)"}});
}

json split_above_some_g(const ClaimInputs& in) {
  const ClaimText text{
      "split_above_some_g",
      "Above a g that depends on phi the centre of the concave flow empties and the system "
      "splits into two solid blocks",
      "Fig. 2 discussion: above a certain g the central zone is empty of particles"};
  std::map<double, std::vector<const ConcaveRun*>> by_phi;
  for (const ConcaveRun& r : in.runs) by_phi[r.phi_mean].push_back(&r);
  std::size_t splitting = 0, contradicting = 0;
  json per_phi = json::object();
  for (auto& [phi, runs] : by_phi) {
    std::ranges::sort(runs, [](auto* a, auto* b) { return a->g < b->g; });
    double first_split = nan;
    bool unsplit_after_split = false;
    for (const ConcaveRun* r : runs) {
      if (r->split && !std::isfinite(first_split)) first_split = r->g;
      if (!r->split && std::isfinite(first_split)) unsplit_after_split = true;
    }
    const bool monotone_split = std::isfinite(first_split) && !unsplit_after_split && !runs.front()->split;
    splitting += monotone_split;
    contradicting += unsplit_after_split;
    per_phi[fmt::format("{:.3f}", phi)] = {{"g_values", runs.size()},
                                           {"smallest_split_g", finite_or_null(first_split)},
                                           {"unsplit_above_a_split", unsplit_after_split}};
  }
  // A count decides only when some phi splits (reproduced) or a split is followed by an unsplit
  // run at larger g (not reproduced); no split at all leaves the claim open.
  std::vector<ClaimPart> parts;
  json j;
  if (splitting > 0 || contradicting > 0) {
    parts.push_back({"phi_with_a_split_above_a_g", {static_cast<double>(contradicting > 0 ? 0 : splitting), 0.0},
                     Threshold::greater_than(0.5),
                     "mean solid fractions whose runs are unsplit up to some g and split above it "
                     "(0 if a split is followed by an unsplit run at a larger g)"});
    j = claim_json(text, parts, in.tier, in.concave_measure_strain, {{"per_phi", per_phi}});
  } else {
    j = claim_json(text, parts, in.tier, in.concave_measure_strain, {{"per_phi", per_phi}});
    j["needed"] = {{"data_factor", nullptr},
                   {"basis", "no run of this tier splits: a larger g (or a smaller phi) is needed "
                             "to see where the split starts"}};
  }
  return j;
}

}  // namespace granular_analysis::figure_claims
