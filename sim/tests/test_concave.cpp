// Concave flow: rigid particle walls, the body force pattern, the initial state taken from a
// homogeneous-shear trajectory, and the split into two solid blocks.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "granular_sim/concave.hpp"
#include "granular_sim/run.hpp"
#include "granular_sim/scene.hpp"
#include "granular_sim/system.hpp"
#include "granular_sim/units.hpp"
#include "trajectory_reader.hpp"

namespace {

namespace fs = std::filesystem;
using granular::testing::TrajectoryFile;

std::vector<std::string> short_concave(std::vector<std::string> extra = {}) {
  std::vector<std::string> set = {"cell.size=[6,6,12]", "run.strain_compress=0.2", "run.strain_homogeneous=0.2",
                                  "run.strain_prepare=0.2", "run.strain_measure=0.3", "run.sample_every=0.05"};
  set.insert(set.end(), extra.begin(), extra.end());
  return set;
}

TEST(Concave, BodyForcePushesTowardsTheWalls) {
  granular::System s;
  s.contact = granular::make_contact_params(1.0, 2.0 / 7.0, 0.5, 0.7, granular::DampingConvention::lammps);
  s.cell = {{10.0, 10.0, 20.0}, 0.0, 0.0, false};
  const granular::BodyForce body_force{1e-3, 10.0};
  body_force.install(s);
  s.dt = 0.05;
  s.p.resize(2);
  s.p.set_radius(0, 0.5);
  s.p.set_radius(1, 0.55);
  s.p.x = {5.0, 5.0, 12.0, 5.0, 5.0, 7.0};
  s.compute_forces();
  for (int k = 0; k < 100; ++k) s.advance();
  EXPECT_NEAR(s.p.v[2], 1e-3 * 100 * s.dt, 1e-12);   // above z0: pushed up, independent of mass
  EXPECT_NEAR(s.p.v[5], -1e-3 * 100 * s.dt, 1e-12);  // below z0: pushed down
}

// Energy-budget residual of a sphere dropped onto a wall particle that moves at 0.01 + U along x
// and drags it by friction, with U added to the sphere's velocity too, after `steps` steps
// (the sphere still slides at the end).
double carried_sphere_residual(double U, int steps) {
  granular::System s;
  s.contact = granular::make_contact_params(1.0, 2.0 / 7.0, 0.5, 0.7, granular::DampingConvention::lammps);
  s.cell = {{10.0, 10.0, 20.0}, 0.0, 0.0, false};
  const granular::BodyForce body_force{1e-3, 15.0};
  body_force.install(s);
  s.dt = 0.02 * granular::contact_time(1.0, granular::reference_m_eff, s.contact.gamma_n_reference);
  s.p.resize(2);
  s.p.set_radius(0, 0.5);
  s.p.set_radius(1, 0.5);
  s.p.x = {5.0, 5.0, 1.0, 5.0, 5.0, 1.995};
  s.p.make_wall(0, 1, 0.01 + U);
  s.p.v[3] = U;
  const auto energy = [&] {
    const granular::StateSummary sum = granular::summarize(s);
    return sum.kinetic_energy_lab + sum.rotational_energy + s.elastic_energy() -
           s.p.mass[1] * body_force.g * std::abs(s.p.x[5] - body_force.z0);
  };
  s.compute_forces();
  const double e0 = energy();
  for (int k = 0; k < steps; ++k) s.advance();
  s.settle_dissipation();
  const granular::EnergyBudget& b = s.budget;
  EXPECT_GT(std::abs(s.p.f[0]), 1e-4);  // still sliding: the wall force has not settled
  return energy() - e0 + b.dissipated_normal + b.dissipated_tangential + b.dissipated_sliding - b.work_walls;
}

TEST(Concave, WallWorkDoesNotDependOnTheFrame) {
  // A uniform velocity added to everything changes the work of the walls and the kinetic energy,
  // not the physics: the residual of the budget must stay the same.
  const double r0 = carried_sphere_residual(0.0, 25);
  EXPECT_LT(std::abs(r0), 1e-6);
  EXPECT_NEAR(carried_sphere_residual(0.05, 25), r0, 1e-12);
  EXPECT_NEAR(carried_sphere_residual(-0.05, 25), r0, 1e-12);
}

TEST(Concave, WallsMoveRigidlyAndConfineTheFlow) {
  const auto out = fs::path(GRANULAR_TEST_OUT) / "concave_walls";
  const auto scene = granular::load_scene(GRANULAR_SCENES "/concave_flow.toml", short_concave());
  granular::run_scene(scene, {out, false, true});
  const TrajectoryFile f(out / "trajectory.h5");
  ASSERT_TRUE(f.ok());
  const auto species = granular::hdf5::read_int64s(f.id(), "/particles/all/species");
  const auto x = f.doubles("/particles/all/position/value");
  const auto v = f.doubles("/particles/all/velocity/value");
  const auto w = f.doubles("/particles/all/angular_velocity/value");
  const auto t = f.doubles("/particles/all/position/time");
  const std::size_t n = species.size(), frames = t.size();
  const double V = scene.wall_velocity();
  EXPECT_NEAR(V, 0.5 * 1e-3 * 8.0, 1e-15);
  std::size_t walls[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) ++walls[species[i]];
  EXPECT_GT(walls[1], 0u);
  EXPECT_GT(walls[2], 0u);
  for (std::size_t i = 0; i < n; ++i) {
    const double z0 = x[3 * i + 2];
    for (std::size_t fr = 0; fr < frames; ++fr) {
      const std::size_t k = 3 * (fr * n + i);
      if (species[i] == 0) {
        EXPECT_GT(x[k + 2], 0.0);
        EXPECT_LT(x[k + 2], 12.0);
        continue;
      }
      const double u = species[i] == 1 ? -V : V;
      EXPECT_EQ(v[k], u);
      EXPECT_EQ(v[k + 1], 0.0);
      EXPECT_EQ(v[k + 2], 0.0);
      EXPECT_EQ(w[k] * w[k] + w[k + 1] * w[k + 1] + w[k + 2] * w[k + 2], 0.0);
      EXPECT_EQ(x[k + 2], z0);
      EXPECT_NEAR(x[k] - x[3 * i], u * (t[fr] - t[0]), 1e-9);
      if (species[i] == 1) {
        EXPECT_LT(z0, 2.0);
      } else {
        EXPECT_GE(z0, 10.0);
      }
    }
  }
  auto par = granular::hdf5::open_group(f.id(), "/parameters");
  EXPECT_EQ(granular::hdf5::read_attr_int(par.get(), "split_into_blocks"), 0);
  EXPECT_EQ(f.observable("layer_stress_contact").size(), frames * 12 * 9);
}

TEST(Concave, InitialStateFromHomogeneousTrajectory) {
  const auto hs = fs::path(GRANULAR_TEST_OUT) / "concave_initial_hs";
  granular::run_scene(granular::load_scene(GRANULAR_SCENES "/homogeneous_shear.toml",
                                           {"cell.size=[6,6,12]", "run.strain_compress=0.2", "run.strain_prepare=0.2",
                                            "run.strain_measure=0.1", "run.sample_every=0.05"}),
                      {hs, false, true});
  const auto from = "initial.from=\"" + (hs / "trajectory.h5").string() + "\"";
  const auto out = fs::path(GRANULAR_TEST_OUT) / "concave_initial";
  granular::run_scene(granular::load_scene(GRANULAR_SCENES "/concave_flow.toml", short_concave({from})),
                      {out, false, true});
  const TrajectoryFile a(hs / "trajectory.h5"), b(out / "trajectory.h5");
  EXPECT_EQ(a.doubles("/particles/all/diameter"), b.doubles("/particles/all/diameter"));

  // A homogeneous state of another cell is refused before anything runs.
  const auto other = fs::path(GRANULAR_TEST_OUT) / "concave_initial_other";
  EXPECT_THROW(
      {
        try {
          granular::run_scene(
              granular::load_scene(GRANULAR_SCENES "/concave_flow.toml", short_concave({from, "cell.size=[6,6,14]"})),
              {other, false, true});
        } catch (const granular::SceneError& e) {
          EXPECT_NE(std::string(e.what()).find("differs from cell.size"), std::string::npos) << e.what();
          throw;
        }
      },
      granular::SceneError);
}

TEST(Concave, StrongBodyForceSplitsIntoTwoBlocks) {
  const auto out = fs::path(GRANULAR_TEST_OUT) / "concave_split";
  const auto scene = granular::load_scene(GRANULAR_SCENES "/concave_flow.toml",
                                          short_concave({"flow.g=2e-4", "particles.phi=0.45", "run.strain_prepare=1.5"}));
  EXPECT_THROW(granular::run_scene(scene, {out, false, true}), granular::FlowSplit);
  const TrajectoryFile f(out / "trajectory.h5");
  auto par = granular::hdf5::open_group(f.id(), "/parameters");
  EXPECT_EQ(granular::hdf5::read_attr_int(par.get(), "split_into_blocks"), 1);
}

}  // namespace
