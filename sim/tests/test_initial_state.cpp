// An initial state loaded with initial.from is checked before the run: overlapping pairs and
// particles that are not inside the cell (non-finite coordinates) are a SceneError (exit 2) naming
// the file and the particle index.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

#include "granular/hdf5_util.hpp"
#include "granular/run.hpp"
#include "granular/scene.hpp"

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
