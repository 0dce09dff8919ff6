// Every claim's statistic can land on either side (paper/methods.md, section 9): for each claim of
// claims.json a synthetic input that reproduces it and one that does not (or, for the claim built
// from the paper's own formula, one that finds the paper consistent and one that does not). A
// statistic fixed to one side (an absolute value, an identity without D) fails one of the pair.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "granular_analysis/claims/claims.hpp"
#include "granular_analysis/claims/kinetic_theory.hpp"
#include "granular_analysis/claims/scaling_claims.hpp"
#include "granular_analysis/core/statistics.hpp"

using namespace granular_analysis;

namespace {

double theta_of(double phi) { return 0.3 * std::exp(-20.0 * (phi - 0.55)); }  // T/(gdot d)^2
constexpr double gh = 1e-3;

// A world whose every claim of the paper holds: homogeneous shear with D = k gdot d^2 (D_xx = 1.5
// D_yy, k growing as phi falls), kinetic theory under-predicting D by a factor growing with phi;
// 8 concave runs at phi 0.55 with S-shaped, hotter and more dilute centres as g grows, layers whose
// D follows d sqrt(T) (D = k gdot_l d^2 e^x), diffusive MSDs, D_xy = 0, a time-averaged excess that
// the layer-mean fluctuation predicts, eddy lengths that grow with the gradient, local I and time
// scales in the paper's ranges, every run stationary and the largest g split.
struct World {
  double slope_b = 1.0;                 // D = k gdot d^2 exp(b x)
  double hom_k_scale = 1.0;             // homogeneous D_yy/(gdot d^2) at phi 0.55 relative to 0.03
  double aniso = std::log(1.5);         // ln(D_xx / D_yy) in both flows
  double dilute_slope = -25.0;          // d ln k / d phi
  double kt_factor = 3.0;               // measured / kinetic theory at the densest run
  double kt_slope = 10.0;               // d (measured/KT) / d phi
  double alpha_yy = 1.0, alpha_xx_i = 1.0, alpha_xx_ii_strong = 1.3, alpha_xx_ii_weak = 1.0;
  double dxy = 0.0;
  double excess_predicted_fraction = 1.0;
  double eddy_slope = 0.3;
  double I_scale = 1.0;                 // local I: 4e-2 .. 5 when 1
  double tau_gamma_min = 500.0;         // 1/gdot_l of the fastest layer
  double centre_T_ratio = 3.0, centre_phi_drop = 0.05, share_growth = 0.2;
  double max_gradient = 1.0;            // d grad(T)/T of the strongest layer
  bool one_unstationary = false;
  bool split_largest_g = true, unsplit_after_split = false;
  // Which scaling departs from the homogeneous curve, and where: the shear-rate one in the strong
  // runs (the paper), the shear-rate one in the weak runs, or the temperature one in the strong runs.
  enum class Departs { shear_strong, shear_weak, temperature_strong } departs = Departs::shear_strong;
  double protocol_failing = -1;         // >= 0: a paper-protocol run, stationary unless 1
};

ClaimInputs build(const World& w, std::uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double t3 = student_t_975(3);
  ClaimInputs in;
  in.tier = "test";
  in.concave_measure_strain = 25.0;
  in.homogeneous_measure_strain = 50.0;
  in.shear_rate_homogeneous = gh;
  in.kinetic_theory.restitution = 0.7;
  const auto with_ci = [&](double v, double rel = 0.01) { return ClaimEstimate{v, rel * t3 * v}; };
  const std::vector<double> phis = {0.49, 0.51, 0.53, 0.55, 0.57, 0.587};
  for (std::size_t j = 0; j < phis.size(); ++j) {
    const double phi = phis[j];
    const double k = 0.03 * std::exp(w.dilute_slope * (phi - 0.55));
    // Kinetic theory: make the measured D/(d sqrt T) = ratio(phi) x KT with ratio growing in phi.
    const double T = theta_of(phi) * gh * gh;
    const double kt = kinetic_theory_D_over_d_sqrtT(ContactRdf::torquato, phi, in.kinetic_theory);
    const double ratio = w.kt_factor + w.kt_slope * (phi - 0.587);
    const double D_kt = ratio * kt * std::sqrt(T);
    // The dilute branch follows k, the dense one kinetic theory times the ratio; the run at 0.55
    // carries the scale of k_homogeneous (D, D/gdot and D/sqrt(T) together, T unchanged).
    const double D = (phi >= 0.54 ? D_kt : k * gh) * (std::abs(phi - 0.55) < 1e-9 ? w.hom_k_scale : 1.0);
    ScaledPoint p;
    p.cluster = fmt::format("hom{}", j);
    p.phi = phi;
    p.student_t = t3;
    p.D_yy = p.D_yy_intercept = with_ci(D);
    p.D_xx = p.D_xx_intercept = with_ci(std::exp(w.aniso) * D);
    p.yy_gdot = with_ci(D / gh);
    p.xx_gdot = with_ci(std::exp(w.aniso) * D / gh);
    p.yy_sqrtT = with_ci(D / std::sqrt(T));
    p.xx_sqrtT = with_ci(std::exp(w.aniso) * D / std::sqrt(T));
    p.alpha_yy = {1.0, 0.02};
    p.alpha_xx_instantaneous = p.alpha_xx_time_averaged = {1.05, 0.02};
    in.homogeneous.push_back(p);
  }
  const auto noisy = [&](double truth, double sd) { return ClaimEstimate{truth * (1.0 + sd * normal(rng)), t3 * sd * truth}; };
  // The concave layers against the reference the claims build from these runs (whole cell, 10 d).
  const auto ref = whole_cell_reference(in.homogeneous, "wc10");
  const auto curve = [&](double phi, Quantity q) { return ref->at_phi(phi, claim_nan, claim_nan, q, FitForm::origin).H; };
  const std::vector<double> gs = {1e-7, 1e-7, 1e-6, 1e-6, 3e-6, 3e-6, 5e-6, 5e-6};
  for (std::size_t r = 0; r < gs.size(); ++r) {
    const double g = gs[r];
    const bool strong_run = g >= 3e-6;
    ConcaveRun run;
    run.key = fmt::format("phi550_g{:.0e}_r{}", g, r);
    run.phi_mean = 0.55;
    run.g = g;
    run.wall_velocity = 8e-3;
    run.flow_height = 16.0;
    run.measure_strain = 25.0;
    run.prepare_strain = 40.0;
    run.stationary = !(w.one_unstationary && r == 2);
    const double growth = strong_run ? 1.0 : 0.0;
    for (int l = 0; l < 10; ++l) {
      const double z = 3.5 + 1.4 * l;  // 3.5 .. 16.1, centre near 10
      const double from_centre = std::abs(z - 10.0) / 6.5;  // 0 at the centre, 1 at the edge
      // Profile claims: the centre hotter and more dilute, the central half faster, in the strong runs.
      ProfileLayer pl;
      pl.z = z;
      pl.used = true;
      const double share = 0.5 + w.share_growth * growth * (g / 5e-6);
      const double zn = (z - 10.0) / 8.0;
      pl.u = {run.wall_velocity * (zn < 0 ? -1.0 : 1.0) * std::pow(std::abs(zn), share > 0.5 ? 0.6 : 1.0) *
                  (1.0 + (share - 0.5)),
              1e-6};
      pl.T = {1e-7 * (1.0 + (w.centre_T_ratio - 1.0) * growth * (1.0 - from_centre)), 1e-9};
      pl.phi = {0.56 - w.centre_phi_drop * growth * (1.0 - from_centre), 0.002};
      pl.shear_rate = {1.0 / w.tau_gamma_min * (0.3 + 0.7 * (1.0 - from_centre)), 1e-5 / w.tau_gamma_min};
      pl.pressure = {1e-4 * (1.0 + from_centre), 1e-6};
      pl.dgradT_over_T = {w.max_gradient * (strong_run ? from_centre : 0.2 * from_centre), 0.02};
      // Local I from 4e-2 (the densest layer of the weakest run) to 5 (the centre of the strongest).
      const double I = w.I_scale * (r == 0 && l == 0 ? 4e-2 : (r + 1 == gs.size() && l == 5 ? 5.0 : 0.3));
      pl.inertial_number = {I, 0.01 * I};
      run.layers.push_back(pl);
      // Scaling points.
      ScaledPoint p;
      p.cluster = run.key;
      p.chain = fmt::format("chain{}", r % 3);
      p.g = g;
      p.z = z;
      p.z0 = 10.0;
      p.wall_distance = 8.0 - std::abs(z - 10.0);
      p.student_t = t3;
      p.tau_lo = 1.0;
      p.tau_hi = 3.0;
      p.dgradT_over_T = p.dgradT_over_T_window = pl.dgradT_over_T.value;
      p.sqrtT_ratio_window = 1.0;
      // Layer phi inside the reference's nodes away from 0.55 (where k_homogeneous's scale sits).
      p.phi = 0.555 + 0.025 * unit(rng);
      const double gdot = 3e-4 + 1.7e-3 * unit(rng);
      const double x = 0.6 * unit(rng);
      // y = ln(D/(gdot d^2 k)) = b x + off_g and ln(D/(d sqrt T)) - ln(ref) = (b - 1) x + off_T.
      const bool where = w.departs == World::Departs::shear_weak ? (!strong_run && l < 5) : (strong_run && l < 5);
      const bool t_world = w.departs == World::Departs::temperature_strong;
      const double off_g = where && !t_world ? 0.4 : 0.0;
      const double b = t_world ? 0.0 : w.slope_b;
      const double theta = reference_theta(*ref, p.phi);
      const double T = theta * gdot * gdot * std::exp(2.0 * x);
      const double Dyy = curve(p.phi, Quantity::yy_gdot) * gdot * std::exp(b * x + off_g);
      const double off_T_needed = where && t_world ? 0.4 : 0.0;
      p.T = noisy(T, 0.01);
      p.T_window = p.T;
      p.shear_rate = noisy(gdot, 0.02);
      const double e = 1.0 + 0.04 * normal(rng);
      const double ex = std::exp(w.aniso);
      p.D_yy = p.D_yy_intercept = {Dyy * e, t3 * 0.04 * Dyy};
      p.D_xx = p.D_xx_intercept = {ex * Dyy * e, t3 * 0.04 * ex * Dyy};
      p.D_xy = {w.dxy * Dyy, 0.02 * Dyy};
      p.yy_gdot = {p.D_yy.value / p.shear_rate.value, p.D_yy.ci95 / p.shear_rate.value};
      p.xx_gdot = {p.D_xx.value / p.shear_rate.value, p.D_xx.ci95 / p.shear_rate.value};
      // D/(d sqrt T): in the temperature world it departs by 0.4 where the shear-rate one would.
      const double tf = std::exp(off_T_needed) / std::sqrt(p.T.value);
      p.yy_sqrtT = {p.D_yy.value * tf, p.D_yy.ci95 * tf};
      p.xx_sqrtT = {p.D_xx.value * tf, p.D_xx.ci95 * tf};
      p.alpha_yy = {w.alpha_yy + 0.01 * normal(rng), 0.05};
      p.alpha_xx_instantaneous = {w.alpha_xx_i + 0.01 * normal(rng), 0.05};
      const bool strong_layer = std::abs(p.dgradT_over_T) > 0.5;
      p.alpha_xx_time_averaged = {(strong_layer ? w.alpha_xx_ii_strong : w.alpha_xx_ii_weak) + 0.01 * normal(rng), 0.05};
      const double excess = 0.5 * p.D_xx.value;
      p.D_xx_excess_measured = {excess * (1.0 + 0.05 * normal(rng)), 0.1 * excess};
      p.D_xx_excess_predicted = {w.excess_predicted_fraction * excess * (1.0 + 0.05 * normal(rng)), 0.1 * excess};
      p.xi_xx_along_x = {0.4 + w.eddy_slope * std::abs(p.dgradT_over_T) + 0.01 * normal(rng), 0.02};
      p.xi_yy_along_y = {0.3, 0.02};
      p.half_cell = 5.0;
      p.inertial_number = I;
      if (run.stationary) in.concave.push_back(p);
    }
    in.runs.push_back(run);
  }
  if (w.split_largest_g) {
    ConcaveRun split;
    split.key = "phi550_g1e-05";
    split.phi_mean = 0.55;
    split.g = 1e-5;
    split.split = true;
    split.wall_velocity = 8e-3;
    split.flow_height = 16.0;
    in.runs.push_back(split);
    if (w.unsplit_after_split) {
      ConcaveRun later = in.runs.front();
      later.key = "phi550_g2e-05";
      later.g = 2e-5;
      in.runs.push_back(later);
    }
  }
  return in;
}

std::map<std::string, std::string> verdicts(const ClaimInputs& in) {
  std::map<std::string, std::string> out;
  for (const nlohmann::json& c : evaluate_claims(in)) out[c["id"]] = c["verdict"];
  return out;
}

std::string statistic_of(const ClaimInputs& in, const std::string& id) {
  for (const nlohmann::json& c : evaluate_claims(in))
    if (c["id"] == id) return c["statistic"].dump() + (c.contains("parts") ? c["parts"].dump() : "");
  return "";
}

// The claims of the world that holds, and for each claim the change that turns it around.
struct Turn {
  std::string id;
  std::function<void(World&)> against;
  std::string expect_against = "not reproduced";
};

const std::vector<Turn>& turns() {
  static const std::vector<Turn> t = {
      {"s_shaped_profiles", [](World& w) { w.centre_T_ratio = 0.3; }},
      {"strong_temperature_gradients", [](World& w) { w.max_gradient = 0.1; }},
      {"k_homogeneous", [](World& w) { w.hom_k_scale = 10.0; }},
      {"anisotropy_xx_gt_yy", [](World& w) { w.aniso = -std::log(1.5); }},
      {"dilute_growth", [](World& w) { w.dilute_slope = 25.0; }},
      {"diffusivity_follows_temperature_yy", [](World& w) { w.slope_b = 0.0; }},
      {"diffusivity_follows_temperature_xx", [](World& w) { w.slope_b = 0.0; }},
      {"shear_scaling_fails_with_gradient", [](World& w) { w.departs = World::Departs::shear_weak; }},
      {"temperature_scaling_better_yy", [](World& w) { w.departs = World::Departs::temperature_strong; }},
      {"temperature_scaling_better_xx", [](World& w) { w.departs = World::Departs::temperature_strong; }},
      {"kinetic_theory_ratio", [](World& w) { w.kt_factor = 10.0; }},
      {"alpha_yy_diffusive", [](World& w) { w.alpha_yy = 1.5; }},
      {"Dxy_zero", [](World& w) { w.dxy = 0.5; }},
      {"alpha_xx_instantaneous_diffusive", [](World& w) { w.alpha_xx_i = 1.5; }},
      {"alpha_xx_time_averaged_superdiffusive_with_gradient",
       [](World& w) { w.alpha_xx_ii_strong = 0.9; w.alpha_xx_ii_weak = 1.2; }},
      {"time_averaged_excess_from_layer_mean_fluctuation", [](World& w) { w.excess_predicted_fraction = 0.0; }},
      {"eddy_length_grows_with_gradient", [](World& w) { w.eddy_slope = -0.3; }},
      {"local_inertial_numbers", [](World& w) { w.I_scale = 0.05; }},
      {"time_scale_separation", [](World& w) { w.tau_gamma_min = 50.0; }},
      {"stationarity", [](World& w) { w.one_unstationary = true; }},
      {"split_above_some_g", [](World& w) { w.unsplit_after_split = true; }},
  };
  return t;
}

}  // namespace

TEST(ClaimsBothWays, TheWorldThatHoldsReproducesEveryMeasuredClaim) {
  const auto v = verdicts(build(World{}));
  for (const Turn& t : turns()) EXPECT_EQ(v.at(t.id), "reproduced") << t.id << ": " << statistic_of(build(World{}), t.id);
}

TEST(ClaimsBothWays, EachClaimTurnsWhenItsPhysicsDoes) {
  for (const Turn& t : turns()) {
    World w;
    t.against(w);
    const auto v = verdicts(build(w));
    EXPECT_EQ(v.at(t.id), t.expect_against) << t.id;
  }
}

TEST(ClaimsBothWays, TheFormulaClaimIsConsistentOrNotByThePapersOwnNumbers) {
  // With the paper's protocol (2V/H = 1e-3, H = 16) its formula gives 0.28 of its stated I_glob:
  // inconsistent; with a wall velocity 3.54 times larger it would give the stated range.
  ClaimInputs in = build(World{});
  EXPECT_EQ(verdicts(in).at("inertial_number_ranges"), "inconsistent");
  for (ConcaveRun& r : in.runs) r.wall_velocity *= 1.0 / 0.2823;
  EXPECT_EQ(verdicts(in).at("inertial_number_ranges"), "reproduced");
}

TEST(ClaimsBothWays, AStatisticFixedToOneSideIsCaught) {
  // The mutation the pair guards against: the shear-rate claim's statistic in absolute value (as a
  // within-flow form once was) cannot reach "not reproduced" in the world where it must.
  World w;
  w.departs = World::Departs::shear_weak;
  for (const nlohmann::json& c : evaluate_claims(build(w))) {
    if (c["id"] != "shear_scaling_fails_with_gradient") continue;
    const ClaimEstimate s{c["statistic"]["value"].get<double>(), c["statistic"]["ci95"].get<double>()};
    EXPECT_EQ(verdict(s, Threshold::greater_than(0.0)), "not reproduced");
    EXPECT_NE(verdict({std::abs(s.value), s.ci95}, Threshold::greater_than(0.0)), "not reproduced");
  }
}
