// import-lammps on the hand-written homogeneous-shear dump ctest/data/import_lammps/tiny.dump
// (with tiny_stress.txt and tiny_deck.lmp, the inputs of the ctest step import_lammps.tiny): the
// imported trajectory.h5 against values computed by hand from the dump and the parameter line.
//
// Parameter line of tiny_stress.txt: N = 2, gdot = 0.1, dt = 0.01, nsample = 10, seed = 7.
// Frames at steps 100, 110, 120 (10 = nsample apart), times step * dt = 1.0, 1.1, 1.2, strains
// gdot * time = 0.10, 0.11, 0.12. Triclinic box of frame 0: "0 5.5 0 / 0 4.0 1.5 / 0 4.0 0"
// lists the bounding box and the tilts xy = 0, xz = 1.5, yz = 0; the bounding box spans
// [min(0, xy, xz, xy + xz), Lx + max(...)] = [0, Lx + 1.5], so Lx = 5.5 - 1.5 = 4, Ly = Lz = 4,
// xlo = ylo = zlo = 0. Frames 1 and 2: xhi 5.54, 5.58 with xz 1.54, 1.58 (the tilt grows by
// gdot * nsample * dt * Lz = 0.04 per frame), Lx = 4 again. Lees-Edwards offset = xz mod Lx:
// 1.5, 1.54, 1.58.
//
// Atoms, sorted by id (id 1 -> particle 0, id 2 -> particle 1), the same values in every frame:
//   id 1: x 5.0  y 1.0  z 3.5  image (0, 0, 0)   v (0.36, 0.00,  0.01)  f_vpa 0.01
//   id 2: x 0.2  y 3.9  z 4.1  image (0, -1, 1)  v (0.41, 0.02, -0.01)  f_vpa 0.00
// Conventions of the importer (its header comment, trajectory/TRAJECTORY.md):
//   z_r = z - zlo; k = floor(z_r / Lz) images to move down into [0, Lz); z_w = z_r - k Lz;
//   x = (x - xlo - k xz) wrapped into [0, Lx)      (the image k boundaries below is shifted by
//                                                   -k xz: the Lees-Edwards x shift)
//   y = y - ylo + iy Ly,   z = z_r + iz Lz           (unwrapped with the image flags)
//   v_x(lab) = (v_x - gdot z_r) + gdot (z_w - Lz/2) (peculiar velocity about LAMMPS's profile
//                                                   gdot (z - zlo), then this package's profile)
// Particle 0: z_r = 3.5, k = 0, z_w = 3.5: x = 5.0 wrapped = 1.0, y = 1.0, z = 3.5;
//   v'_x = 0.36 - 0.35 = 0.01, v_x = 0.01 + 0.1 (3.5 - 2) = 0.16.
// Particle 1: z = 4.1 lies above the top boundary: z_r = 4.1, k = 1, z_w = 0.1;
//   x = 0.2 - 1.5 = -1.3, wrapped 2.7 (frame 0); 0.2 - 1.54 + 4 = 2.66, 0.2 - 1.58 + 4 = 2.62;
//   y = 3.9 - 4 = -0.1; z = 4.1 + 1 * 4 = 8.1;
//   v'_x = 0.41 - 0.41 = 0, v_x = 0 + 0.1 (0.1 - 2) = -0.19: the velocity shift of the image
//   below, -gdot Lz = -0.4, on top of the -gdot Lz/2 = -0.2 between the two streaming profiles.
//   Check of the image relation: the wrapped point plus one image up is (2.7 + xz, 0.1 + Lz) =
//   (4.2, 4.1), and 4.2 mod Lx = 0.2, the dumped x.
// Non-affine displacement: 0 at frame 0, then the running sum of f_vpa * nsample * dt =
//   f_vpa * 0.1: particle 0: 0.001, 0.002; particle 1: 0, 0.
// Temperature: <|v'|^2>/3 with v' = (0.01, 0, 0.01) and (0, 0.02, -0.01): (2e-4 + 5e-4)/6.
// Stress: the rows of tiny_stress.txt, pc = (xx 1, yy 2, zz 3, xy 0.4, xz -0.5, yz 0.6),
//   pk = (0.01, 0.02, 0.03, 0.004, -0.005, 0.006).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "granular_lammps/import.hpp"
#include "granular_analysis/core/trajectory.hpp"
#include "temporary_path.hpp"

namespace {

namespace fs = std::filesystem;
const fs::path kImportData = GRANULAR_IMPORT_DATA;
constexpr double kTol = 1e-12;

fs::path import_tiny() {
  const fs::path out = granular_analysis::testing::temporary_path("tiny");
  granular_lammps::ImportLammpsOptions o;
  o.dumps = {kImportData / "tiny.dump"};
  o.stress = kImportData / "tiny_stress.txt";
  o.deck = kImportData / "tiny_deck.lmp";
  o.out_dir = out;
  granular_lammps::import_lammps(o);
  return out / "trajectory.h5";
}

// A 1-D double dataset, read with the HDF5 C API (the reader has no accessor for the box group).
std::vector<double> read_doubles(const fs::path& file, const std::string& dataset) {
  std::vector<double> out;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) {
    ADD_FAILURE() << file << ": cannot be opened";
    return out;
  }
  const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
  if (d >= 0) {
    const hid_t space = H5Dget_space(d);
    if (H5Sget_simple_extent_ndims(space) == 1) {
      hsize_t n = 0;
      H5Sget_simple_extent_dims(space, &n, nullptr);
      out.resize(n);
      if (H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) out.clear();
    }
    H5Sclose(space);
    H5Dclose(d);
  }
  H5Fclose(f);
  if (out.empty()) ADD_FAILURE() << file << ": no 1-D dataset " << dataset;
  return out;
}

TEST(ImportLammpsHomogeneous, RunDescriptionAndFrameAxis) {
  const granular_analysis::Trajectory t(import_tiny());
  EXPECT_EQ(t.parameters().flow, "homogeneous_shear");
  EXPECT_EQ(t.parameters().engine, "lammps");
  EXPECT_EQ(t.parameters().seed, 7);
  EXPECT_EQ(t.particles(), 2u);
  EXPECT_DOUBLE_EQ(t.parameters().shear_rate, 0.1);
  // solid fraction: pi/6 (1^3 + 0.9^3) / 4^3
  EXPECT_NEAR(t.parameters().phi, std::numbers::pi / 6.0 * 1.729 / 64.0, kTol);
  EXPECT_DOUBLE_EQ(t.box()(0), 4.0);
  EXPECT_DOUBLE_EQ(t.box()(1), 4.0);
  EXPECT_DOUBLE_EQ(t.box()(2), 4.0);
  ASSERT_EQ(t.frames(), 3u);
  ASSERT_EQ(t.particles(), 2u);
  EXPECT_NEAR(t.time()[0], 1.0, kTol);
  EXPECT_NEAR(t.time()[2], 1.2, kTol);
  const auto strain = t.observable("strain");
  ASSERT_EQ(strain.size(), 3u);
  EXPECT_NEAR(strain[0], 0.10, kTol);
  EXPECT_NEAR(strain[1], 0.11, kTol);
  EXPECT_NEAR(strain[2], 0.12, kTol);
}

TEST(ImportLammpsHomogeneous, PositionsWrappedInTheLeesEdwardsFrame) {
  const granular_analysis::Trajectory t(import_tiny());
  const auto x0 = t.frame_vectors("position", 0);
  EXPECT_NEAR(x0(0, 0), 1.0, kTol);  // 5.0 wrapped into [0, 4)
  EXPECT_NEAR(x0(0, 1), 1.0, kTol);
  EXPECT_NEAR(x0(0, 2), 3.5, kTol);
  EXPECT_NEAR(x0(1, 0), 2.7, kTol);   // 0.2 - xz (1.5), wrapped
  EXPECT_NEAR(x0(1, 1), -0.1, kTol);  // 3.9 + (-1) * 4
  EXPECT_NEAR(x0(1, 2), 8.1, kTol);   // 4.1 + 1 * 4
  // the shift follows the tilt of each frame; particle 0 (k = 0) is not shifted
  const auto x1 = t.frame_vectors("position", 1);
  const auto x2 = t.frame_vectors("position", 2);
  EXPECT_NEAR(x1(1, 0), 2.66, kTol);
  EXPECT_NEAR(x2(1, 0), 2.62, kTol);
  EXPECT_NEAR(x2(0, 0), 1.0, kTol);
  EXPECT_NEAR(x2(1, 2), 8.1, kTol);
}

TEST(ImportLammpsHomogeneous, LeesEdwardsOffsetIsTheTiltModuloLx) {
  const fs::path file = import_tiny();
  const auto offset = read_doubles(file, "/particles/all/box/lees_edwards_offset/value");
  ASSERT_EQ(offset.size(), 3u);
  EXPECT_NEAR(offset[0], 1.5, kTol);
  EXPECT_NEAR(offset[1], 1.54, kTol);
  EXPECT_NEAR(offset[2], 1.58, kTol);
  // The wrapped position of particle 1 plus one image up (x + offset, z_w + Lz) is the dumped
  // point: (2.7 + 1.5) mod 4 = 0.2.
  const granular_analysis::Trajectory t(file);
  const auto x0 = t.frame_vectors("position", 0);
  EXPECT_NEAR(std::fmod(x0(1, 0) + offset[0], 4.0), 0.2, kTol);
}

TEST(ImportLammpsHomogeneous, LabVelocitiesInThisPackagesStreamingProfile) {
  const granular_analysis::Trajectory t(import_tiny());
  for (std::size_t frame = 0; frame < 3; ++frame) {
    const auto v = t.frame_vectors("velocity", frame);
    EXPECT_NEAR(v(0, 0), 0.16, kTol);  // 0.36 - 0.1 * 3.5 + 0.1 * (3.5 - 2)
    EXPECT_NEAR(v(0, 1), 0.0, kTol);
    EXPECT_NEAR(v(0, 2), 0.01, kTol);
    EXPECT_NEAR(v(1, 0), -0.19, kTol);  // 0.41 - 0.1 * 4.1 + 0.1 * (0.1 - 2)
    EXPECT_NEAR(v(1, 1), 0.02, kTol);
    EXPECT_NEAR(v(1, 2), -0.01, kTol);
  }
  const auto w = t.frame_vectors("angular_velocity", 0);
  EXPECT_NEAR(w(0, 2), 0.2, kTol);
  EXPECT_NEAR(w(1, 0), 0.1, kTol);
  // temperature from the peculiar velocities (0.01, 0, 0.01) and (0, 0.02, -0.01)
  const auto temperature = t.observable("temperature");
  ASSERT_EQ(temperature.size(), 3u);
  EXPECT_NEAR(temperature[0], 7.0e-4 / 6.0, kTol);
}

TEST(ImportLammpsHomogeneous, NonaffineDisplacementIsTheRunningSumOfVpa) {
  const granular_analysis::Trajectory t(import_tiny());
  const auto na = t.scalar_series("nonaffine_displacement");
  ASSERT_EQ(na.rows(), 3);
  ASSERT_EQ(na.cols(), 2);
  EXPECT_DOUBLE_EQ(na(0, 0), 0.0);
  EXPECT_NEAR(na(1, 0), 0.001, kTol);
  EXPECT_NEAR(na(2, 0), 0.002, kTol);
  EXPECT_DOUBLE_EQ(na(2, 1), 0.0);
}

TEST(ImportLammpsHomogeneous, StressRowsAsSymmetricTensors) {
  const granular_analysis::Trajectory t(import_tiny());
  const auto contact = t.observable_tensor("stress_contact");
  const auto kinetic = t.observable_tensor("stress_kinetic");
  ASSERT_EQ(contact.size(), 3u);
  ASSERT_EQ(kinetic.size(), 3u);
  EXPECT_DOUBLE_EQ(contact[0](0, 0), 1.0);
  EXPECT_DOUBLE_EQ(contact[0](1, 1), 2.0);
  EXPECT_DOUBLE_EQ(contact[0](2, 2), 3.0);
  EXPECT_DOUBLE_EQ(contact[0](0, 1), 0.4);
  EXPECT_DOUBLE_EQ(contact[0](1, 0), 0.4);
  EXPECT_DOUBLE_EQ(contact[0](0, 2), -0.5);
  EXPECT_DOUBLE_EQ(contact[0](2, 0), -0.5);
  EXPECT_DOUBLE_EQ(contact[0](1, 2), 0.6);
  EXPECT_DOUBLE_EQ(kinetic[2](2, 2), 0.03);
  EXPECT_DOUBLE_EQ(kinetic[2](2, 0), -0.005);
}

}  // namespace
