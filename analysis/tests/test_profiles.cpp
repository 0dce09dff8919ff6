#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>

#include "granular_analysis/core/error.hpp"
#include "granular_analysis/concave/profiles.hpp"
#include "granular_analysis/core/trajectory.hpp"
#include "synthetic_trajectory.hpp"
#include "temporary_path.hpp"

using namespace granular_analysis;
using granular_analysis::testing::ConcaveSpec;
using granular_analysis::testing::temporary_path;
using granular_analysis::testing::write_synthetic_concave_trajectory;

namespace {

constexpr double pi = std::numbers::pi;

double sphere_volume(double R) { return 4.0 / 3.0 * pi * R * R * R; }

// Volume of the sphere between two planes by Simpson's rule on the disc areas.
double slab_volume_by_quadrature(double c, double R, double lo, double hi) {
  const double a = std::max(lo, c - R), b = std::min(hi, c + R);
  if (b <= a) return 0.0;
  const int n = 2000;
  const double step = (b - a) / n;
  const auto area = [&](double z) { return pi * std::max(0.0, R * R - (z - c) * (z - c)); };
  double sum = area(a) + area(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * area(a + i * step);
  return sum * step / 3.0;
}

}  // namespace

TEST(SphereSlab, PlaneSplitsASphereIntoTwoCapsSummingToTheSphere) {
  const double R = 0.55, c = 3.2;
  for (const double offset : {-0.55, -0.4, -0.1, 0.0, 0.2, 0.5, 0.55}) {
    const double plane = c + offset;
    const double below = sphere_slab_volume(c, R, 0.0, plane);
    const double above = sphere_slab_volume(c, R, plane, 10.0);
    EXPECT_NEAR(below + above, sphere_volume(R), 1e-14) << offset;
    // Each part is a cap: the one above the plane has height R - offset.
    EXPECT_NEAR(above, spherical_cap_volume(R, R - offset), 1e-14) << offset;
    EXPECT_NEAR(below, spherical_cap_volume(R, R + offset), 1e-14) << offset;
  }
  EXPECT_NEAR(spherical_cap_volume(R, R), sphere_volume(R) / 2.0, 1e-15);
  EXPECT_NEAR(spherical_cap_volume(R, 2.0 * R), sphere_volume(R), 1e-15);
}

TEST(SphereSlab, AgreesWithQuadratureAndLayersSumToTheSphere) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double R = 0.45 + 0.1 * uniform(random);
    const double c = 1.0 + 3.0 * uniform(random);
    const double lo = 0.5 + 3.0 * uniform(random);
    const double hi = lo + 1.5 * uniform(random);
    EXPECT_NEAR(sphere_slab_volume(c, R, lo, hi), slab_volume_by_quadrature(c, R, lo, hi), 1e-10);
    double total = 0.0;
    for (int l = 0; l < 6; ++l) total += sphere_slab_volume(c, R, l * 1.0, (l + 1) * 1.0);
    EXPECT_NEAR(total, sphere_volume(R), 1e-13);
  }
  EXPECT_EQ(sphere_slab_volume(5.0, 0.5, 0.0, 4.5), 0.0);  // wholly above
  EXPECT_EQ(sphere_slab_volume(5.0, 0.5, 5.5, 7.0), 0.0);  // wholly below
  EXPECT_NEAR(sphere_slab_volume(5.0, 0.5, 4.0, 6.0), sphere_volume(0.5), 1e-15);
}

// A linear profile u = u0 + gdot (z - z_l) sampled at evenly spaced heights in a layer of
// thickness h: the layer-mean temperature sees gdot^2 <dz^2> / 3, the gradient-expanded one
// nothing. For heights uniform in the layer <dz^2> = h^2/12: <|v - u_l|^2> is inflated by
// gdot^2 h^2/12 and T = <.>/3 by gdot^2 h^2/36 (paper/methods.md, "Granular temperature").
TEST(GradientExpansion, RemovesTheExactExcessOfALinearProfile) {
  const double h = 1.0, gdot = 0.3, u0 = 0.7;
  const int n = 1000;
  LayerMoments moments;
  double sum_dz2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const double dz = ((k + 0.5) / n - 0.5) * h;
    sum_dz2 += dz * dz;
    moments.add(Eigen::Vector3d(u0 + gdot * dz, 0.0, 0.0), dz, 1.0);
  }
  const double mean_dz2 = sum_dz2 / n;
  EXPECT_NEAR(mean_dz2, h * h / 12.0 * (1.0 - 1.0 / (double(n) * n)), 1e-15);
  EXPECT_NEAR(layer_temperature(moments, gdot), 0.0, 1e-15);
  EXPECT_NEAR(layer_temperature(moments, 0.0), gdot * gdot * mean_dz2 / 3.0, 1e-15);
  EXPECT_NEAR(layer_temperature(moments, 0.0), gdot * gdot * h * h / 36.0, 1e-8);
  // The streamwise component alone: <(v_x - u_l)^2> = gdot^2 h^2 / 12.
  EXPECT_NEAR(kinetic_stress_sum(moments, 0.0)(0, 0) / n, gdot * gdot * h * h / 12.0, 1e-8);
  EXPECT_NEAR(kinetic_stress_sum(moments, gdot)(0, 0), 0.0, 1e-12);
  EXPECT_NEAR(mean_velocity(moments)(0), u0, 1e-14);
}

TEST(GradientExpansion, RecoversTheTemperatureOfNoisyUniformSamples) {
  const double h = 1.0, gdot = 0.2, T = 0.0025;
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  std::normal_distribution<double> gaussian(0.0, std::sqrt(T));
  LayerMoments moments;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double dz = h * uniform(random);
    moments.add(Eigen::Vector3d(0.1 + gdot * dz + gaussian(random), 0.03 + gaussian(random),
                                gaussian(random)),
                dz, 2.0);
  }
  // Standard error of T from n samples: T sqrt(2/(3n)).
  const double se = T * std::sqrt(2.0 / (3.0 * n));
  EXPECT_NEAR(layer_temperature(moments, gdot), T, 4.0 * se);
  EXPECT_NEAR(layer_temperature(moments, 0.0) - layer_temperature(moments, gdot),
              gdot * gdot * h * h / 36.0, 0.05 * gdot * gdot * h * h / 36.0);
  // Kinetic stress: sum of m v'v' = m n T on the diagonal.
  const Eigen::Matrix3d kinetic = kinetic_stress_sum(moments, gdot);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(kinetic(a, a) / (2.0 * n), T, 6.0 * se);
  EXPECT_NEAR(kinetic(0, 2) / (2.0 * n), 0.0, 6.0 * se);
}

TEST(LayerGradient, CentralInsideOneSidedAtTheEndsOfTheUsableLayers) {
  const std::vector<double> values{100.0, 1.0, 4.0, 9.0, 16.0, -3.0};
  const std::vector<bool> usable{false, true, true, true, true, false};
  const std::vector<double> gradient = layer_gradient(values, usable, 0.5);
  EXPECT_TRUE(std::isnan(gradient[0]));
  EXPECT_DOUBLE_EQ(gradient[1], (4.0 - 1.0) / 0.5);
  EXPECT_DOUBLE_EQ(gradient[2], (9.0 - 1.0) / 1.0);
  EXPECT_DOUBLE_EQ(gradient[3], (16.0 - 4.0) / 1.0);
  EXPECT_DOUBLE_EQ(gradient[4], (16.0 - 9.0) / 0.5);
  EXPECT_TRUE(std::isnan(gradient[5]));
}

namespace {

// One synthetic concave run with a linear velocity profile, analysed once.
class LinearConcaveProfiles : public ::testing::Test {
 protected:
  static ConcaveSpec spec() {
    ConcaveSpec s;
    s.linear_profile = true;
    s.wall_velocity = 0.8;  // gdot = 2V/H = 0.1: T excess gdot^2 h^2/36 = 11% of T
    s.T = 0.0025;
    s.frames = 201;
    s.per_layer = 60;
    // Particles keep their layer (hops between layers make the populations wander on a time
    // longer than the window) but often redraw their height in it, so that the layer mean
    // heights, and u, do not wander either (correlation time ~2 frames, much shorter than a block).
    s.hop_probability = 0.0;
    s.redraw_probability = 0.5;
    // A body force large next to the 2% noise of the synthetic contact stress.
    s.g = 1e-2;
    return s;
  }
  static void SetUpTestSuite() {
    path_ = new std::filesystem::path(temporary_path("linear_concave.h5"));
    write_synthetic_concave_trajectory(*path_, spec());
    trajectory_ = new Trajectory(*path_);
    samples_ = new LayerSamples(sample_layers(*trajectory_));
    result_ = new ProfilesResult(analyse_profiles(*trajectory_, *samples_, {}));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete samples_;
    delete trajectory_;
    std::filesystem::remove(*path_);
    delete path_;
  }
  static const ProfileColumn& column(const std::string& name) {
    for (const ProfileColumn& c : result_->columns)
      if (c.name == name) return c;
    throw std::runtime_error("no column " + name);
  }

  static std::filesystem::path* path_;
  static Trajectory* trajectory_;
  static LayerSamples* samples_;
  static ProfilesResult* result_;
};

std::filesystem::path* LinearConcaveProfiles::path_ = nullptr;
Trajectory* LinearConcaveProfiles::trajectory_ = nullptr;
LayerSamples* LinearConcaveProfiles::samples_ = nullptr;
ProfilesResult* LinearConcaveProfiles::result_ = nullptr;

}  // namespace

TEST_F(LinearConcaveProfiles, LayersAndWallFlags) {
  const LayerGeometry& geometry = samples_->geometry;
  EXPECT_EQ(geometry.count, 20u);
  const nlohmann::json& wall = result_->summary["wall"];
  for (std::size_t l = 0; l < 20; ++l)
    EXPECT_EQ(wall[l].get<bool>(), l < 2 || l >= 18) << l;
  EXPECT_DOUBLE_EQ(result_->summary["z"][0].get<double>(), 0.5);
  EXPECT_EQ(samples_->size(), 201u);
  EXPECT_FALSE(result_->split_into_blocks);
  EXPECT_TRUE(result_->stationary) << result_->stationarity_summary;
}

TEST_F(LinearConcaveProfiles, VelocityShearRateAndCorrectedTemperature) {
  const ConcaveSpec s = spec();
  const double gdot = 2.0 * s.wall_velocity / s.H();
  const ProfileColumn& u = column("u");
  const ProfileColumn& rate = column("shear_rate");
  const ProfileColumn& T = column("T");
  const ProfileColumn& T0 = column("T_uncorrected");
  // Heights are fixed while a particle stays in a layer, so each layer's mean height offset
  // (about h/sqrt(12 per_layer)) shifts u by gdot times it and the shear rate by a few percent.
  int covered = 0, layers = 0;
  double excess_sum = 0.0;
  for (std::size_t l = 2; l < 18; ++l) {
    const double z = samples_->geometry.centre(l);
    EXPECT_NEAR(u.values[l], gdot * (z - s.z0()), 0.1 * gdot) << l;
    EXPECT_NEAR(rate.values[l], gdot, 0.1 * gdot) << l;
    EXPECT_GT(T.ci95[l], 0.0);
    EXPECT_LT(T.ci95[l], 0.05 * s.T);
    covered += std::abs(T.values[l] - s.T) < T.ci95[l];
    ++layers;
    EXPECT_NEAR(T.values[l], s.T, 3.0 * T.ci95[l]) << l;
    // The naive layer mean is inflated by gdot^2 var(z - z_l) / 3 ~ gdot^2 h^2 / 36.
    const double excess = T0.values[l] - T.values[l];
    EXPECT_NEAR(excess, gdot * gdot / 36.0, 0.35 * gdot * gdot / 36.0) << l;
    excess_sum += excess;
  }
  EXPECT_NEAR(excess_sum / layers, gdot * gdot / 36.0, 0.1 * gdot * gdot / 36.0);
  EXPECT_GE(covered, layers * 3 / 4);
}

TEST_F(LinearConcaveProfiles, SolidFractionFromExactVolumes) {
  // No sphere leaves [0, Lz): the layer volumes add up to the particle volume.
  const std::vector<double> diameter = trajectory_->particle_reals("diameter");
  double volume = 0.0;
  for (const double di : diameter) volume += pi * di * di * di / 6.0;
  const LayerGeometry& geometry = samples_->geometry;
  double sum = 0.0;
  for (const double phi : column("phi").values) sum += phi * geometry.volume();
  EXPECT_NEAR(sum, volume, 1e-9 * volume);
  // Wall layers: 40 unit spheres per layer of volume 100.
  EXPECT_NEAR(column("phi_flowing").values[0], 0.0, 1e-15);
  EXPECT_GT(column("phi").values[0], 0.0);
  double population = 0.0;
  for (const double n : column("population").values) population += n;
  EXPECT_NEAR(population, 16.0 * static_cast<double>(spec().per_layer), 1e-9);
}

TEST_F(LinearConcaveProfiles, StressIsContactPlusKinetic) {
  const ConcaveSpec s = spec();
  for (std::size_t l = 2; l < 18; ++l) {
    const double kinetic = column("sigma_kinetic_zz").values[l];
    const double expected = column("population").values[l] * 1.01 * s.T / samples_->geometry.volume();
    EXPECT_NEAR(kinetic, expected, 0.1 * expected) << l;
    EXPECT_NEAR(column("sigma_zz").values[l], column("sigma_contact_zz").values[l] + kinetic, 1e-12);
    EXPECT_NEAR(column("sigma_xz").values[l], -s.mu_contact * s.p_contact, 0.01);
    const double p = column("pressure").values[l];
    EXPECT_NEAR(column("inertial_number").values[l],
                std::abs(column("shear_rate").values[l]) / std::sqrt(p * pi / 6.0), 1e-12);
  }
  const nlohmann::json& balance = result_->summary["momentum_balance"];
  EXPECT_LT(std::abs(balance["lower_half"]["relative_deviation"].get<double>()), 0.2);
  EXPECT_LT(std::abs(balance["upper_half"]["relative_deviation"].get<double>()), 0.2);
  EXPECT_LT(balance["sigma_xz_max_relative_deviation"].get<double>(), 0.05);
  const double I_formula = s.wall_velocity / (s.H() * std::sqrt(s.g * s.H()));
  EXPECT_NEAR(result_->summary["I_global_formula"].get<double>(), I_formula, 1e-12);
}

TEST(ConcaveProfiles, EmptyCentreIsTwoSolidBlocks) {
  ConcaveSpec spec;
  spec.frames = 40;
  spec.per_layer = 10;
  spec.empty_half_width = 3.0;
  const auto path = temporary_path("split.h5");
  write_synthetic_concave_trajectory(path, spec);
  const Trajectory trajectory(path);
  const ProfilesResult result = analyse_profiles(trajectory, sample_layers(trajectory), {});
  EXPECT_TRUE(result.split_into_blocks);
  EXPECT_EQ(result.centre_phi, 0.0);
  EXPECT_TRUE(result.summary["split_into_blocks"].get<bool>());
  std::filesystem::remove(path);
}

TEST(ConcaveProfiles, WindowFromStrain) {
  ConcaveSpec spec;
  spec.frames = 40;
  spec.per_layer = 5;
  const auto path = temporary_path("window.h5");
  write_synthetic_concave_trajectory(path, spec);
  const Trajectory trajectory(path);
  const double gdot = trajectory.parameters().shear_rate;
  const LayerSamples samples = sample_layers(trajectory, 10.0 * gdot);
  EXPECT_EQ(samples.first_frame, 10u);
  EXPECT_EQ(samples.size(), 30u);
  EXPECT_NEAR(samples.strain.front(), 10.0 * gdot, 1e-12);
  try {
    sample_layers(trajectory, 35.0 * gdot);
    ADD_FAILURE() << "a window of 5 frames was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 8 are needed"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(ConcaveProfiles, MissingDatasetsAreNamed) {
  for (const std::string missing :
       {"/observables/layer_stress_contact/value", "/particles/all/species",
        "/particles/all/diameter"}) {
    ConcaveSpec spec;
    spec.frames = 12;
    spec.per_layer = 2;
    spec.wall_per_layer = 2;
    spec.omit = missing;
    const auto path = temporary_path("missing.h5");
    write_synthetic_concave_trajectory(path, spec);
    try {
      const Trajectory trajectory(path);  // the particles' datasets are refused at opening
      sample_layers(trajectory);
      ADD_FAILURE() << "no error without " << missing;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("missing dataset " + missing), std::string::npos)
          << e.what();
    }
    std::filesystem::remove(path);
  }
}
