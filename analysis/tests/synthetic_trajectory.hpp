#pragma once
// Writes small trajectory.h5 files in the layout of trajectory/TRAJECTORY.md with known statistics,
// independently of the simulation's writer, so that the analysis is tested against exact
// inputs.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace granular_analysis::testing {

struct SyntheticSpec {
  std::size_t N = 200;
  std::size_t frames = 400;
  double frame_interval = 1.0;
  std::size_t steps_per_frame = 10;  // the timestep is frame_interval / steps_per_frame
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

// A concave-flow trajectory (trajectory/TRAJECTORY.md "Concave flow") with known layer statistics:
// rigid walls of particles (species 1 and 2) in the wall layers moving at -V and +V, flowing
// particles (species 0) in the other layers. A flowing particle keeps its height while it stays
// in a layer and hops to a neighbouring flowing layer (new random height in it) with a fixed
// probability per frame, so its trajectory is made of pieces of known length. Inside a layer:
// x and y Brownian with diffusivity D_l, x advected by the mean velocity u(z, t) at the
// particle's own height (integrated with the trapezoid rule between frames, over its heights at
// both frames, as the analysis does); velocities are the mean velocity at the particle's height
// plus Gaussian fluctuations of variance T per axis.
struct ConcaveSpec {
  double Lx = 10.0;
  double Ly = 10.0;
  double Lz = 20.0;
  double h = 1.0;  // layer thickness
  double wall_thickness = 2.0;
  std::size_t per_layer = 40;       // flowing particles per flowing layer at the start
  std::size_t wall_per_layer = 40;  // wall particles per wall layer
  std::size_t frames = 601;
  double frame_interval = 1.0;
  double wall_velocity = 0.08;  // V
  double g = 1e-3;
  // Mean velocity at height z: u(z) = V tanh((z - z0)/width) / tanh(H/(2 width)), or with
  // linear_profile u(z) = V (z - z0) / (H/2) (shear rate 2 V / H inside every layer).
  double profile_width = 3.0;
  bool linear_profile = false;
  // Coherent fluctuation of every layer's mean velocity: + amplitude sin(2 pi t / period).
  double u_amplitude = 0.0;
  double u_period = 400.0;
  // D_l = D (1 + D_centre_excess (1 - |z_l - z0| / (H/2))).
  double D = 0.02;
  double D_centre_excess = 0.5;
  double T = 0.01;  // tau = lag sqrt(T)/d = 1 at 10 frames
  double T_growth = 0.0;  // T(t) = T (1 + T_growth t / window): not stationary
  double hop_probability = 1.0 / 300.0;
  // Per frame, a new random height inside the same layer (populations stay fixed).
  double redraw_probability = 0.0;
  double empty_half_width = 0.0;  // no flowing particle with |z_l - z0| < this
  // Layer contact stress: p_contact + rho g phi_nominal |z_l - z0| on the diagonal (momentum
  // balance), xz = -mu_contact p_contact, 2% noise.
  double p_contact = 1.0;
  double mu_contact = 0.3;
  int complete = 1;
  std::string omit;  // an HDF5 dataset path left out of the file
  std::uint64_t seed = 2024;

  double H() const { return Lz - 2.0 * wall_thickness; }
  double z0() const { return Lz / 2.0; }
  double D_of_layer_centre(double z) const {
    return D * (1.0 + D_centre_excess * (1.0 - std::abs(z - z0()) / (H() / 2.0)));
  }
  double u_of(double z) const;
};

void write_synthetic_concave_trajectory(const std::filesystem::path& path,
                                        const ConcaveSpec& spec);

// Defects injected into a written file, one at a time, for the tests of the reader's checks.
// Sets one element (index: one entry per dimension) of a numeric dataset.
void set_dataset_element(const std::filesystem::path& path, const std::string& dataset,
                         const std::vector<std::uint64_t>& index, double value);
// Sets every element of one frame (first index) of a numeric dataset.
void set_dataset_frame(const std::filesystem::path& path, const std::string& dataset,
                       std::uint64_t frame, double value);
// Replaces a numeric attribute of `object` by a scalar of the same kind (real or integer).
void set_real_attribute(const std::filesystem::path& path, const std::string& object,
                        const std::string& name, double value);
void set_integer_attribute(const std::filesystem::path& path, const std::string& object,
                           const std::string& name, std::int64_t value);
// Copies frame 0 of a dataset into every other frame (particles that never move).
void repeat_first_frame(const std::filesystem::path& path, const std::string& dataset);
// Re-creates a dataset, chunked, with the shape `declared` (no dimension smaller than now) but
// only its present data stored: a file that declares more than it holds.
void declare_larger_dataset(const std::filesystem::path& path, const std::string& dataset,
                            const std::vector<std::uint64_t>& declared);

}  // namespace granular_analysis::testing
