// An initial state loaded with initial.from is checked before the run: overlapping pairs and
// particles that are not inside the cell (non-finite coordinates) are a SceneError (exit 2) naming
// the file and the particle index.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

#include "granular_trajectory/h5md.hpp"
#include "granular_trajectory/hdf5_util.hpp"
#include "granular_sim/initial_state.hpp"
#include "granular_sim/run.hpp"
#include "granular_sim/scene.hpp"

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> short_run = {"cell.size=[6,6,12]", "run.strain_compress=0.2", "run.strain_prepare=0.1",
                                            "run.strain_measure=0.1", "run.sample_every=0.05"};

// Output folder of the running test (CTest runs the tests as separate processes at once).
fs::path test_dir() {
  return fs::path(GRANULAR_TEST_OUT) / ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

// A homogeneous-shear trajectory of the concave test cell, made once per test.
const fs::path& homogeneous_state() {
  static const fs::path file = [] {
    const auto out = test_dir() / "homogeneous";
    granular::run_scene(granular::load_scene(GRANULAR_SCENES "/homogeneous_shear.toml", short_run), {out, false, true});
    return out / "trajectory.h5";
  }();
  return file;
}

// A copy of the state whose last frame has `edit` applied to its positions.
template <class Edit>
fs::path edited_copy(const std::string& name, Edit edit) {
  fs::create_directories(test_dir());
  const auto copy = test_dir() / (name + ".h5");
  fs::copy_file(homogeneous_state(), copy, fs::copy_options::overwrite_existing);
  granular::hdf5::Handle f{H5Fopen(copy.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose};
  const std::string path = "/particles/all/position/value";
  std::vector<double> x = granular::hdf5::read_doubles(f.get(), path);
  const std::size_t n = granular::hdf5::read_doubles(f.get(), "/particles/all/diameter").size();
  const std::size_t frames = x.size() / (3 * n);
  edit(&x[3 * n * (frames - 1)]);
  granular::hdf5::write_dataset(f.get(), path, std::span<const double>(x), {frames, n, 3});
  return copy;
}

std::string load_error(const fs::path& from) {
  std::vector<std::string> set = {"cell.size=[6,6,12]", "run.strain_prepare=0.1", "run.strain_measure=0.1",
                                  "run.sample_every=0.05", "initial.from=\"" + from.string() + "\""};
  try {
    granular::run_scene(granular::load_scene(GRANULAR_SCENES "/concave_flow.toml", set),
                        {test_dir() / "concave", false, true});
  } catch (const granular::SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(InitialState, UntouchedStateRuns) { EXPECT_EQ(load_error(homogeneous_state()), ""); }

TEST(InitialState, OverlappingPairIsRejected) {
  // particle 7 moved to 0.05 d from particle 3: an overlap of about one diameter; any other
  // pair with 7 overlaps by less than the limit, since its partner keeps its distance to 3
  const auto file = edited_copy("overlap", [](double* x) {
    x[3 * 7] = x[3 * 3] + 0.05;
    x[3 * 7 + 1] = x[3 * 3 + 1];
    x[3 * 7 + 2] = x[3 * 3 + 2];
  });
  const std::string e = load_error(file);
  EXPECT_NE(e.find("overlap.h5\": particles 3 and 7 overlap by "), std::string::npos) << e;
  EXPECT_NE(e.find("(limit 0.2)"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

TEST(InitialState, ParticleOutsideTheCellIsRejected) {
  const auto file = edited_copy("outside", [](double* x) { x[3 * 11 + 2] = std::numeric_limits<double>::infinity(); });
  const std::string e = load_error(file);
  EXPECT_NE(e.find("outside.h5\": particle 11 is not inside the cell"), std::string::npos) << e;
  const auto nan = edited_copy("nan", [](double* x) { x[3 * 5] = std::numeric_limits<double>::quiet_NaN(); });
  EXPECT_NE(load_error(nan).find("particle 5 is not inside the cell"), std::string::npos) << load_error(nan);
}

}  // namespace

// initial.tile = [2, 3]: the state copied along x and y, copy c of particle i at index c N0 + i,
// shifted by whole cells; copies after the first part by their small velocity perturbation.
TEST(InitialState, TiledCopiesAreShiftedAndPerturbed) {
  const granular::h5md::Reader f(homogeneous_state());
  std::vector<std::string> set = {"cell.size=[12,18,12]", "initial.tile=[2,3]",
                                  "initial.from=\"" + homogeneous_state().string() + "\""};
  const granular::Scene scene = granular::load_scene(GRANULAR_SCENES "/concave_flow.toml", set);
  const granular::StoredFrame frame = granular::read_last_frame(f, scene);
  const std::size_t n0 = f.diameter().size();
  ASSERT_EQ(frame.copies, 6);
  ASSERT_EQ(frame.diameter.size(), 6 * n0);
  std::vector<double> x0 = f.particle_frame("position", f.frames() - 1);
  const std::vector<double> v0 = f.particle_frame("velocity", f.frames() - 1);
  granular::wrap_into_cell(x0, {6.0, 6.0, 12.0});
  double largest_kick = 0.0, rms = 0.0;
  for (const double v : v0) rms += v * v;
  rms = std::sqrt(rms / static_cast<double>(v0.size()));
  for (std::size_t c = 0; c < 6; ++c)
    for (std::size_t i = 0; i < n0; ++i) {
      const std::size_t j = c * n0 + i;
      EXPECT_EQ(frame.diameter[j], f.diameter()[i]);
      EXPECT_NEAR(frame.x[3 * j], x0[3 * i] + 6.0 * static_cast<double>(c % 2), 1e-12);
      EXPECT_NEAR(frame.x[3 * j + 1], x0[3 * i + 1] + 6.0 * static_cast<double>(c / 2), 1e-12);
      EXPECT_EQ(frame.x[3 * j + 2], x0[3 * i + 2]);
      for (int d = 0; d < 3; ++d) {
        const double kick = std::abs(frame.v[3 * j + d] - v0[3 * i + d]);
        if (c == 0) {
          EXPECT_EQ(kick, 0.0);
        }
        largest_kick = std::max(largest_kick, kick);
      }
    }
  EXPECT_GT(largest_kick, 0.0);
  EXPECT_LT(largest_kick, 1e-5 * rms);
  // A cell that is not the file's times the tile is refused.
  set[0] = "cell.size=[12,12,12]";
  const granular::Scene wrong = granular::load_scene(GRANULAR_SCENES "/concave_flow.toml", set);
  EXPECT_THROW(granular::read_last_frame(f, wrong), std::runtime_error);
}
