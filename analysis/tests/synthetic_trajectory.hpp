#pragma once
// Writes small trajectory.h5 files in the layout of sim/TRAJECTORY.md with known statistics,
// independently of the simulation's writer, so that the analysis is tested against exact
// inputs.
#include <cstdint>
#include <filesystem>
#include <string>

namespace granular_analysis::testing {

struct SyntheticSpec {
  std::size_t N = 200;
  std::size_t frames = 400;
  double frame_interval = 1.0;
  double L = 10.0;  // cubic cell
  double shear_rate = 0.05;
  // Brownian displacements: x_na, y, z each with diffusivity D; x_na correlated with z so that
  // <dx_na dz> = 2 D_xz t.
  double D = 0.02;
  double D_xz = -0.005;
  // Velocities: imposed profile + drift(t) e_x + Gaussian fluctuations of variance T per axis.
  double T = 0.25;
  double mean_vx_drift_rate = 0.0;  // the mean x velocity grows by this much per time unit
  // Stress tensors (compressive positive): contact = p_contact (I + off-diagonal xz = -mu_contact)
  double p_contact = 1.0;
  double mu_contact = 0.3;
  double p_kinetic = 0.1;
  std::string flow = "homogeneous_shear";
  int complete = 1;
  std::string omit;  // an HDF5 dataset path left out of the file
  std::uint64_t seed = 12345;
};

void write_synthetic_trajectory(const std::filesystem::path& path, const SyntheticSpec& spec);

}  // namespace granular_analysis::testing
