// The scaling collection (granular-analysis scaling) and the kinetic-theory diffusivity, against
// values worked out by hand from their formulas.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "granular_analysis/core/error.hpp"
#include "granular_analysis/claims/kinetic_theory.hpp"
#include "granular_analysis/tier/scaling.hpp"
#include "granular_analysis/core/scene_values.hpp"
#include "temporary_path.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace granular_analysis;

// The typed scene access: numbers, array components, integers read as numbers, NaN when absent.
TEST(SceneValues, ReadsTheKeysOfARecordedScene) {
  using granular_analysis::SceneKey;
  using granular_analysis::scene_number;
  const toml::table scene = toml::parse(
      "[cell]\nsize = [10, 12, 20]\n[particles]\nphi = 0.55\n[flow]\nshear_rate = 0.001\n[lammps]\nen = 0.7\n");
  EXPECT_DOUBLE_EQ(scene_number(scene, SceneKey::cell_size, 0), 10.0);
  EXPECT_DOUBLE_EQ(scene_number(scene, SceneKey::cell_size, 2), 20.0);
  EXPECT_TRUE(std::isnan(scene_number(scene, SceneKey::cell_size, 3)));
  EXPECT_DOUBLE_EQ(scene_number(scene, SceneKey::particles_phi), 0.55);
  EXPECT_DOUBLE_EQ(scene_number(scene, SceneKey::flow_shear_rate), 0.001);
  EXPECT_DOUBLE_EQ(scene_number(scene, SceneKey::lammps_en), 0.7);
  EXPECT_TRUE(std::isnan(scene_number(scene, SceneKey::flow_g)));
  EXPECT_TRUE(std::isnan(scene_number(scene, SceneKey::particles_phi, 1)));  // not an array
  for (const auto& k : granular_analysis::scene_keys) EXPECT_EQ(granular_analysis::scene_key_path(k.key), k.path);
}

TEST(KineticTheory, CarnahanStarlingAtHalfPacking) {
  // g0(0.5) = 0.75 / 0.125 = 6; D* = sqrt(pi) / (8 * 1.7 * 0.5 * 6).
  EXPECT_DOUBLE_EQ(contact_rdf(ContactRdf::carnahan_starling, 0.5), 6.0);
  EXPECT_NEAR(kinetic_theory_D_over_d_sqrtT(ContactRdf::carnahan_starling, 0.5),
              std::sqrt(std::numbers::pi) / 40.8, 1e-15);
}

TEST(KineticTheory, DivergingFormJoinsCarnahanStarlingAndDivergesAtPhiC) {
  const KineticTheory kt;
  const double below = contact_rdf(ContactRdf::diverging, kt.phi_f - 1e-12, kt);
  const double above = contact_rdf(ContactRdf::diverging, kt.phi_f + 1e-12, kt);
  EXPECT_NEAR(below, above, 1e-9);
  // Halfway between phi_f and phi_c the diverging g0 is twice its value at phi_f.
  EXPECT_NEAR(contact_rdf(ContactRdf::diverging, 0.5 * (kt.phi_f + kt.phi_c), kt),
              2.0 * contact_rdf(ContactRdf::carnahan_starling, kt.phi_f, kt), 1e-9);
  EXPECT_TRUE(std::isnan(contact_rdf(ContactRdf::diverging, kt.phi_c, kt)));
  EXPECT_TRUE(std::isnan(kinetic_theory_D_over_d_sqrtT(ContactRdf::carnahan_starling, 0.0)));
}

TEST(Scaling, InterpolatesLinearlyInsideTheRangeOnly) {
  const std::vector<double> x{0.5, 0.55, 0.6}, y{1.0, 2.0, 4.0};
  EXPECT_DOUBLE_EQ(interpolate_linear(x, y, 0.525), 1.5);
  EXPECT_DOUBLE_EQ(interpolate_linear(x, y, 0.6), 4.0);
  EXPECT_DOUBLE_EQ(interpolate_linear(x, y, 0.5), 1.0);
  EXPECT_TRUE(std::isnan(interpolate_linear(x, y, 0.49)));
}

namespace {

json estimate(double v, double ci) { return {{"value", v}, {"ci95", ci}}; }

json homogeneous(double phi, double Dyy, double Dxx, double T, double restitution = 0.7) {
  const double gdot = 1e-3;
  auto component = [&](double D) {
    return json{{"value", D},
                {"ci95", 0.1 * D},
                {"alpha", 1.0},
                {"alpha_ci95", 0.02},
                {"D_over_gdot_d2", estimate(D / gdot, 0.1 * D / gdot)},
                {"D_over_d_sqrtT", estimate(D / std::sqrt(T), 0.1 * D / std::sqrt(T))}};
  };
  return {{"flow", "homogeneous_shear"}, {"phi", phi}, {"T", T}, {"shear_rate", gdot}, {"seed", 1},
          {"statistics", {{"student_t", 2.3646}}},
          {"scene", fmt::format("[contact]\nrestitution = {}\n", restitution)},
          {"D", {{"yy", component(Dyy)}, {"xx", component(Dxx)}}}};
}

json concave_layer(int index, double phi, double Dyy, double Dxx, double T, double gdot, bool used) {
  auto component = [&](double D) {
    return json{{"value", D},
                {"ci95", 0.1 * D},
                {"alpha", 1.05},
                {"alpha_ci95", 0.05},
                {"D_over_gdot_d2", estimate(D / gdot, 0.1 * D / gdot)},
                {"D_over_d_sqrtT", estimate(D / std::sqrt(T), 0.1 * D / std::sqrt(T))}};
  };
  return {{"layer", index}, {"z", index + 0.5}, {"wall", false}, {"phi", phi}, {"u", 0.0},
          {"T", T}, {"shear_rate", gdot}, {"dgradT_over_T", 0.1}, {"used_for_scalings", used},
          {"D", {{"yy", component(Dyy)}, {"xx_instantaneous", component(Dxx)},
                 {"xx_time_averaged", component(Dxx)}}}};
}

void write(const fs::path& file, const json& doc) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << doc.dump(1);
}

}  // namespace

TEST(Scaling, CollectsRunsAndQuantifiesTheClaims) {
  const fs::path root = granular_analysis::testing::temporary_path("scaling");
  fs::remove_all(root);
  // Homogeneous: D/(gdot d^2) = 1 and 2 at phi 0.5 and 0.6, T = 1e-6 (sqrt T = gdot).
  write(root / "h1/diffusion.json", homogeneous(0.5, 2e-3, 3e-3, 1e-6));
  write(root / "h2/diffusion.json", homogeneous(0.6, 1e-3, 2e-3, 1e-6));
  // Concave at phi 0.55: D/(gdot d^2) = 3 against a homogeneous 1.5 (ln 2 off); with the same T
  // as the homogeneous runs the temperature scaling is off by ln 2 as well, unless T is 4x
  // larger (sqrt 2x): then D/(d sqrt T) = 1.5e-3/1e-3 = 1.5, on the curve.
  json concave = {{"flow", "concave"},
                  {"scene", "[flow]\ng = 2e-06\n[particles]\nphi = 0.55\n"},
                  {"phi", 0.55}, {"seed", 1}, {"flow_height", 16.0}, {"window", json::object()},
                  {"statistics", {{"student_t", 2.3646}}},
                  {"split_into_blocks", false},
                  {"stationary", true},
                  {"layers", {concave_layer(9, 0.55, 3e-3, 4e-3, 4e-6, 1e-3, true),
                              concave_layer(10, 0.55, 3e-3, 4e-3, 4e-6, 1e-3, false)}}};
  write(root / "c1/diffusion.json", concave);
  json split = {{"flow", "concave"},
                {"scene", "[flow]\ng = 1e-05\n[particles]\nphi = 0.55\n"},
                {"phi", 0.55}, {"seed", 1}, {"flow_height", 16.0}, {"window", json::object()},
                {"split_into_blocks", true},
                {"layers", json::array()}};
  write(root / "c2/diffusion.json", split);

  ScalingOptions options;
  options.homogeneous = {root / "h2", root / "h1"};
  options.concave = {root / "c1", root / "c2"};
  options.out_dir = root / "out";
  options.tier = "test";
  const json s = run_scaling(options);

  EXPECT_TRUE(fs::exists(root / "out/scaling.json"));
  EXPECT_TRUE(fs::exists(root / "out/concave.dat"));
  EXPECT_EQ(s["counts"]["concave_layers_used"], 1);
  EXPECT_EQ(s["split_runs"].size(), 1u);
  EXPECT_EQ(s["split_runs"][0]["case"], "phi550_g1e-05");
  EXPECT_TRUE(s["concave"].contains("phi550_g2e-06"));
  // The concave layer is ln 2 off the shear-rate curve and on the temperature curve: the excess
  // (squared log deviation less its own noise variance) of the shear-rate scaling is
  // ln(2)^2 - var, with var = (0.1/t)^2 from the layer plus that of the interpolated curve, t the
  // Student quantile of the documents' blocks (statistics.student_t).
  const json& yy = s["claims"]["temperature_scaling_better_yy"]["details"];
  const double z = 2.3646;
  const double var_point = std::pow(0.1 / z, 2);
  const double var_curve = (0.25 * std::pow(0.2 / z, 2) + 0.25 * std::pow(0.1 / z, 2)) / (1.5 * 1.5);
  EXPECT_NEAR(yy["shear_rate_scaling"]["mean_excess"].get<double>(),
              std::log(2.0) * std::log(2.0) - var_point - var_curve, 1e-9);
  EXPECT_EQ(yy["temperature_scaling"]["points"].get<int>(), 1);
  EXPECT_EQ(s["claims"]["anisotropy_xx_gt_yy"]["id"], "anisotropy_xx_gt_yy");
  EXPECT_EQ(s["claims"].size(), 22u);  // the paper's 20 and two beyond it
  for (const auto& [id, claim] : s["claims"].items()) {
    const std::string v = claim["verdict"];
    EXPECT_TRUE(v == "reproduced" || v == "not reproduced" || v == "unresolved" || v == "inconsistent") << id;
    EXPECT_EQ(claim["tier"], "test");
  }
  EXPECT_TRUE(fs::exists(root / "out/claims.json"));
  EXPECT_TRUE(fs::exists(root / "out/claims.md"));
  // The split run is the only one at g = 1e-5: a split above the unsplit g = 2e-6.
  EXPECT_EQ(s["claims"]["split_above_some_g"]["verdict"], "reproduced");
  fs::remove_all(root);
}

// The kinetic theory takes e_n from the runs' scenes: 0.7 in both runs gives the same table as
// --restitution 0.7; runs of different restitutions are refused unless it is given.
TEST(Scaling, KineticTheoryRestitutionComesFromTheScenes) {
  const fs::path root = granular_analysis::testing::temporary_path("scaling_restitution");
  fs::remove_all(root);
  write(root / "h1/diffusion.json", homogeneous(0.50, 2e-3, 4e-3, 1e-4));
  write(root / "h2/diffusion.json", homogeneous(0.55, 1e-3, 2e-3, 4e-5));
  write(root / "h3/diffusion.json", homogeneous(0.57, 8e-4, 1.6e-3, 3e-5, 0.8));
  ScalingOptions options;
  options.homogeneous = {root / "h1", root / "h2"};
  options.out_dir = root / "from_scenes";
  run_scaling(options);
  ScalingOptions given = options;
  given.kinetic_theory.restitution = 0.7;
  given.out_dir = root / "given";
  run_scaling(given);
  const auto text = [](const fs::path& f) {
    std::ifstream in(f);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(text(root / "from_scenes/kinetic_theory.dat"), text(root / "given/kinetic_theory.dat"));
  options.homogeneous.push_back(root / "h3");
  EXPECT_THROW(run_scaling(options), InputError);
  given.homogeneous = options.homogeneous;
  EXPECT_NO_THROW(run_scaling(given));
  fs::remove_all(root);
}

// A document with a value missing or of another type is refused in one line naming the file and
// the key, not read as NaN (a phi written as a string, a D without its value).
TEST(Scaling, MistypedOrMissingValueIsAnInputError) {
  const fs::path root = granular_analysis::testing::temporary_path("scaling_keys");
  fs::remove_all(root);
  write(root / "h1/diffusion.json", homogeneous(0.5, 2e-3, 3e-3, 1e-6));
  json bad = homogeneous(0.6, 1e-3, 2e-3, 1e-6);
  bad["phi"] = "0.6";
  write(root / "h2/diffusion.json", bad);
  ScalingOptions options;
  options.homogeneous = {root / "h1", root / "h2"};
  options.out_dir = root / "out";
  try {
    run_scaling(options);
    ADD_FAILURE() << "a phi written as a string was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("phi is string"), std::string::npos) << e.what();
  }
  bad["phi"] = 0.6;
  bad["D"]["yy"].erase("value");
  write(root / "h2/diffusion.json", bad);
  try {
    run_scaling(options);
    ADD_FAILURE() << "a D without its value was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no key D.yy.value"), std::string::npos) << e.what();
  }
}

TEST(Scaling, MissingRunFolderIsAnInputError) {
  ScalingOptions options;
  options.homogeneous = {"/nonexistent/run"};
  options.out_dir = granular_analysis::testing::temporary_path("out");
  EXPECT_THROW(run_scaling(options), InputError);
}
