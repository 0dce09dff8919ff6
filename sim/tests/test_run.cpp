// Whole runs through the scene interface: the trajectory file read back with the HDF5 library
// (layout, completeness), determinism, and conservation of the peculiar momentum.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "granular_sim/run.hpp"
#include "granular_sim/scene.hpp"
#include "trajectory_reader.hpp"

namespace {

namespace fs = std::filesystem;
using granular::testing::TrajectoryFile;

fs::path run_tiny(const std::string& name, std::vector<std::string> extra = {}) {
  const auto out = fs::path(GRANULAR_TEST_OUT) / name;
  std::vector<std::string> set = {"cell.size=[6,6,6]", "run.strain_compress=0.2", "run.strain_prepare=0.2",
                                  "run.strain_measure=0.2", "run.sample_every=0.05"};
  set.insert(set.end(), extra.begin(), extra.end());
  granular::run_scene(granular::load_scene(GRANULAR_SCENES "/homogeneous_shear.toml", set), {out, false, true});
  return out / "trajectory.h5";
}

TEST(Trajectory, H5mdLayoutReadsBack) {
  const TrajectoryFile f(run_tiny("layout"));
  ASSERT_TRUE(f.ok());
  const hid_t id = f.id();
  for (const char* g : {"/h5md", "/h5md/creator", "/h5md/author", "/parameters", "/particles/all/box", "/observables"})
    EXPECT_TRUE(granular::hdf5::exists(id, g)) << g;
  const std::int64_t n = f.parameter_int("N");
  EXPECT_EQ(f.parameter_int("complete"), 1);
  EXPECT_EQ(static_cast<std::int64_t>(f.doubles("/particles/all/diameter").size()), n);
  const auto edges = f.doubles("/particles/all/box/edges");
  ASSERT_EQ(edges.size(), 3u);
  EXPECT_DOUBLE_EQ(edges[0], 6.0);
  const auto pos = f.doubles("/particles/all/position/value");
  const auto time = f.doubles("/particles/all/position/time");
  const std::size_t frames = time.size();
  EXPECT_EQ(frames, 5u);  // first frame + 0.2 / 0.05
  EXPECT_EQ(pos.size(), frames * n * 3);
  for (const char* e : {"velocity", "angular_velocity"})
    EXPECT_EQ(f.doubles(std::string("/particles/all/") + e + "/value").size(), frames * n * 3) << e;
  EXPECT_EQ(f.doubles("/particles/all/nonaffine_displacement/value").size(), frames * n);
  EXPECT_EQ(f.observable("stress_contact").size(), frames * 9);
  EXPECT_EQ(f.doubles("/observables/temperature/time"), time);
  // x is wrapped into the cell, the diameters are within the scene's range
  for (std::size_t k = 0; k < pos.size(); k += 3) {
    EXPECT_GE(pos[k], 0.0);
    EXPECT_LT(pos[k], 6.0);
  }
  for (double d : f.doubles("/particles/all/diameter")) {
    EXPECT_GE(d, 0.9);
    EXPECT_LE(d, 1.1);
  }
  auto par = granular::hdf5::open_group(id, "/parameters");
  EXPECT_NE(granular::hdf5::read_attr_string(par.get(), "scene").find("shear_rate"), std::string::npos);
  EXPECT_EQ(granular::hdf5::read_attr_string(par.get(), "version"), GRANULAR_VERSION);
  const double phi = granular::hdf5::read_attr_double(par.get(), "phi");
  EXPECT_NEAR(phi, 0.55, 0.01);
  // the stress is an interval average, finite already at the first frame
  for (double v : f.observable("stress_contact")) EXPECT_TRUE(std::isfinite(v));
}

TEST(Trajectory, SameSeedIsBitIdenticalOtherSeedDiffers) {
  const auto a = TrajectoryFile(run_tiny("det_a")).doubles("/particles/all/position/value");
  const auto b = TrajectoryFile(run_tiny("det_b")).doubles("/particles/all/position/value");
  const auto c = TrajectoryFile(run_tiny("det_c", {"particles.seed=2"})).doubles("/particles/all/position/value");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == c);
}

TEST(Trajectory, PeculiarMomentumIsConserved) {
  const TrajectoryFile f(run_tiny("momentum"));
  const auto x = f.doubles("/particles/all/position/value");
  const auto v = f.doubles("/particles/all/velocity/value");
  const auto m = f.doubles("/particles/all/mass");
  const std::size_t n = m.size(), frames = x.size() / (3 * n);
  const double gdot = 1e-3, Lz = 6.0;
  for (std::size_t fr = 0; fr < frames; ++fr) {
    double p[3] = {0, 0, 0}, scale = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = 3 * (fr * n + i);
      const double z = x[k + 2] - Lz * std::floor(x[k + 2] / Lz);
      const double vp[3] = {v[k] - gdot * (z - 0.5 * Lz), v[k + 1], v[k + 2]};
      for (int d = 0; d < 3; ++d) {
        p[d] += m[i] * vp[d];
        scale += m[i] * std::abs(vp[d]);
      }
    }
    for (int d = 0; d < 3; ++d) EXPECT_LT(std::abs(p[d]), 1e-9 * scale) << "frame " << fr << " component " << d;
  }
}

}  // namespace
