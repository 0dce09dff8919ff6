// Energy budget and momentum of a sheared run: what the Lees-Edwards boundaries put in must
// come out as kinetic, rotational and elastic energy or be dissipated by the contacts.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "granular_sim/run.hpp"
#include "granular_sim/scene.hpp"
#include "trajectory_reader.hpp"

namespace {

std::filesystem::path run_small(const std::string& name, std::vector<std::string> extra) {
  const auto out = std::filesystem::path(GRANULAR_TEST_OUT) / name;
  std::vector<std::string> set = {"cell.size=[8,8,8]", "run.strain_compress=0.3", "run.strain_prepare=0.5",
                                  "run.strain_measure=1.0", "run.sample_every=0.1"};
  set.insert(set.end(), extra.begin(), extra.end());
  const auto scene = granular::load_scene(GRANULAR_SCENES "/homogeneous_shear.toml", set);
  granular::run_scene(scene, {out, false, true});
  return out / "trajectory.h5";
}

double budget_residual(const granular::testing::TrajectoryFile& f, double* work) {
  auto last = [&](const char* name) { return f.observable(name).back(); };
  auto first = [&](const char* name) { return f.observable(name).front(); };
  double energy_change = 0.0;
  for (const char* e : {"kinetic_energy_lab", "rotational_energy", "elastic_energy"})
    energy_change += last(e) - first(e);
  *work = last("work_shear");
  const double dissipated = last("dissipated_normal") + last("dissipated_tangential") + last("dissipated_sliding");
  return energy_change - (*work - dissipated);
}

TEST(EnergyBudget, ClosesInShearedRun) {
  const granular::testing::TrajectoryFile f(run_small("budget", {}));
  ASSERT_TRUE(f.ok());
  double work = 0.0;
  const double residual = budget_residual(f, &work);
  EXPECT_GT(work, 0.0);
  RecordProperty("relative_residual", std::to_string(residual / work));
  std::printf("energy budget: work %.6g, residual %.3g (relative %.3g)\n", work, residual, residual / work);
  EXPECT_LT(std::abs(residual), 1e-3 * work);
  // every channel dissipates
  EXPECT_GT(f.observable("dissipated_normal").back(), 0.0);
  EXPECT_GT(f.observable("dissipated_tangential").back(), 0.0);
  EXPECT_GT(f.observable("dissipated_sliding").back(), 0.0);
}

}  // namespace
