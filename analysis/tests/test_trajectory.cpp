#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/trajectory.hpp"
#include "synthetic_trajectory.hpp"
#include "temporary_path.hpp"

using namespace granular_analysis;
using granular_analysis::testing::SyntheticSpec;
using granular_analysis::testing::temporary_path;

namespace {

// The message of the InputError thrown by `read`, or "" if nothing was thrown.
template <typename Read>
std::string input_error_of(Read&& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

SyntheticSpec small_homogeneous_spec() {
  SyntheticSpec spec;
  spec.N = 10;
  spec.frames = 12;
  return spec;
}

}  // namespace

TEST(Trajectory, ReadsParametersBoxAndFrames) {
  const auto path = temporary_path("good.h5");
  granular_analysis::testing::write_synthetic_trajectory(path, small_homogeneous_spec());
  const Trajectory trajectory(path);
  EXPECT_EQ(trajectory.parameters().flow, "homogeneous_shear");  // fixed-length string
  EXPECT_EQ(trajectory.parameters().engine, "synthetic");        // variable-length string
  EXPECT_EQ(trajectory.particles(), 10u);
  EXPECT_DOUBLE_EQ(trajectory.parameters().shear_rate, 0.05);
  EXPECT_EQ(trajectory.frames(), 12u);
  EXPECT_EQ(trajectory.particles(), 10u);
  EXPECT_DOUBLE_EQ(trajectory.frame_interval(), 1.0);
  EXPECT_DOUBLE_EQ(trajectory.box().z(), 10.0);
  const ParticleVectors r = trajectory.frame_vectors("position", 3);
  const FrameSeries z = trajectory.vector_component("position", 2);
  EXPECT_EQ(z.rows(), 12);
  EXPECT_DOUBLE_EQ(z(3, 7), r(7, 2));
  EXPECT_EQ(trajectory.observable_tensor("stress_kinetic").at(5)(1, 1), 0.1);
  EXPECT_DOUBLE_EQ(trajectory.observable("strain").at(4), 0.05 * 4.0);
  EXPECT_DOUBLE_EQ(trajectory.time().back(), 11.0);
  std::filesystem::remove(path);
}

TEST(Trajectory, RefusesIncompleteRun) {
  SyntheticSpec spec = small_homogeneous_spec();
  spec.complete = 0;
  const auto path = temporary_path("incomplete.h5");
  granular_analysis::testing::write_synthetic_trajectory(path, spec);
  const std::string message = input_error_of([&] { Trajectory trajectory(path); });
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_NE(message.find("incomplete trajectory"), std::string::npos) << message;
  EXPECT_NE(message.find("complete"), std::string::npos) << message;
  std::filesystem::remove(path);
}

TEST(Trajectory, NamesAMissingDataset) {
  for (const std::string missing :
       {"/particles/all/nonaffine_displacement/value", "/observables/stress_contact/value",
        "/particles/all/velocity/value"}) {
    SyntheticSpec spec = small_homogeneous_spec();
    spec.omit = missing;
    const auto path = temporary_path("missing.h5");
    granular_analysis::testing::write_synthetic_trajectory(path, spec);
    // The velocities are checked at opening, the other two when read.
    const std::string message = input_error_of([&] {
      const Trajectory trajectory(path);
      trajectory.scalar_series("nonaffine_displacement");
      trajectory.observable_tensor("stress_contact");
      trajectory.frame_vectors("velocity", 0);
    });
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find("missing dataset " + missing), std::string::npos) << message;
    std::filesystem::remove(path);
  }
}

TEST(Trajectory, NamesAMissingFrameAxisAtOpening) {
  SyntheticSpec spec = small_homogeneous_spec();
  spec.omit = "/particles/all/position/time";
  const auto path = temporary_path("no_time.h5");
  granular_analysis::testing::write_synthetic_trajectory(path, spec);
  const std::string message = input_error_of([&] { Trajectory trajectory(path); });
  EXPECT_NE(message.find("missing dataset /particles/all/position/time"), std::string::npos)
      << message;
  std::filesystem::remove(path);
}

TEST(Trajectory, RefusesFilesThatAreNotTrajectories) {
  const auto absent = temporary_path("absent.h5");
  EXPECT_NE(input_error_of([&] { Trajectory trajectory(absent); }).find("no such file"),
            std::string::npos);
  const auto text = temporary_path("text.h5");
  std::ofstream(text) << "not a trajectory\n";
  EXPECT_NE(input_error_of([&] { Trajectory trajectory(text); }).find("not an HDF5 file"),
            std::string::npos);
  std::filesystem::remove(text);
}

TEST(Wrap, MapsIntoTheCell) {
  EXPECT_DOUBLE_EQ(wrap(-0.5, 10.0), 9.5);
  EXPECT_DOUBLE_EQ(wrap(23.0, 10.0), 3.0);
  EXPECT_GE(wrap(-1e-17, 10.0), 0.0);
  EXPECT_LT(wrap(-1e-17, 10.0), 10.0);
}
