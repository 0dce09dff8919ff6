#pragma once
// Concave flow (trajectory/TRAJECTORY.md "Concave flow"): profiles across layers of thickness h normal
// to z. Per layer: mean streamwise velocity, local shear rate, granular temperature with the
// gradient-expansion correction, solid fraction from exact sphere-slab volumes, stress (layer
// contact stress observable + kinetic part from the frames), inertial number; block confidence
// intervals, the stationarity check, the two-solid-blocks detection and the momentum balance.
#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granular_analysis/core/statistics.hpp"
#include "granular_analysis/core/trajectory.hpp"

namespace granular_analysis {

// Volume of a spherical cap of height `height` (0 .. 2 radius) cut from a sphere:
// pi height^2 (3 radius - height) / 3.
double spherical_cap_volume(double radius, double height);

// Volume of the part of a sphere (centre height `centre`, radius `radius`) with lo <= z <= hi:
// the sphere minus the caps beyond each plane.
double sphere_slab_volume(double centre, double radius, double lo, double hi);

struct LayerGeometry {
  double Lx = 0.0;
  double Ly = 0.0;
  double Lz = 0.0;
  double h = 1.0;  // layer thickness
  std::size_t count = 0;
  double wall_thickness = 0.0;
  double z0 = 0.0;  // mid-plane, Lz / 2
  double g = 0.0;   // body-force acceleration on the flowing particles, m g sign(z - z0)
  double wall_velocity = 0.0;

  // Layer l covers [l h, (l + 1) h).
  double centre(std::size_t l) const { return (static_cast<double>(l) + 0.5) * h; }
  double volume() const { return Lx * Ly * h; }
  // A wall layer has its centre inside one of the two walls (the wall_thickness at each end).
  bool wall(std::size_t l) const {
    return centre(l) < wall_thickness || centre(l) > Lz - wall_thickness;
  }
  // The layer holding height z; heights outside [0, Lz) are put in the end layers.
  std::size_t index(double z) const;
};

// The layers of a concave trajectory. InputError if the flow is not "concave" or the layer
// thickness does not divide Lz.
LayerGeometry layer_geometry(const Trajectory& trajectory);

// Sums over a set of particles of 1, q and q q^T for q = (v_x, v_y, v_z, z - z_l), unweighted
// (temperature) and weighted by the mass (kinetic stress). Sums over frames are sums of these.
struct LayerMoments {
  double n = 0.0;
  Eigen::Vector4d s1 = Eigen::Vector4d::Zero();
  Eigen::Matrix4d s2 = Eigen::Matrix4d::Zero();
  double mass = 0.0;
  Eigen::Vector4d m1 = Eigen::Vector4d::Zero();
  Eigen::Matrix4d m2 = Eigen::Matrix4d::Zero();

  void add(const Eigen::Vector3d& velocity, double dz, double particle_mass);
  LayerMoments& operator+=(const LayerMoments& other);
};

// Unweighted mean velocity; NaN for an empty set.
Eigen::Vector3d mean_velocity(const LayerMoments& moments);

// Granular temperature <|v - u(z_i)|^2> / 3 about the local mean velocity expanded linearly in
// the layer, u(z_i) = <v> + gdot (z_i - z_l) e_x (gradient-expansion correction: R. Artoni and
// P. Richard, Phys. Rev. E 91, 032202 (2015)). gdot = 0 gives the layer-mean ("uncorrected")
// temperature. NaN for an empty set.
double layer_temperature(const LayerMoments& moments, double gdot);

// sum_i m_i v'_i v'_i^T with v' the velocity relative to the same local mean as
// layer_temperature.
Eigen::Matrix3d kinetic_stress_sum(const LayerMoments& moments, double gdot);

// Derivative along the layers by central differences, one-sided where a neighbour is not
// usable (usable[l] false or value NaN); NaN where neither neighbour is usable or usable[l] is
// false.
std::vector<double> layer_gradient(const std::vector<double>& values,
                                   const std::vector<bool>& usable, double h);

// One layer in one frame.
struct LayerFrame {
  LayerMoments flowing;           // flowing particles (species 0) whose centre is in the layer
  double solid_volume = 0.0;      // sphere volume inside the layer, every particle
  double flowing_volume = 0.0;    // the same, flowing particles only
  Eigen::Matrix3d contact = Eigen::Matrix3d::Zero();  // /observables/layer_stress_contact
};

// Everything the profiles need from the frames of a measuring window.
struct LayerSamples {
  LayerGeometry geometry;
  std::size_t first_frame = 0;  // trajectory index of window frame 0
  double from_strain = -std::numeric_limits<double>::infinity();
  std::vector<double> time;     // per window frame
  std::vector<double> strain;   // per window frame
  std::vector<std::vector<LayerFrame>> frames;  // [window frame][layer]

  std::size_t size() const { return frames.size(); }
};

// Reads the frames whose strain (/observables/strain) is >= from_strain. InputError for a
// missing dataset (species, layer_stress_contact, ...) or fewer than 8 frames in the window.
LayerSamples sample_layers(const Trajectory& trajectory,
                           double from_strain = -std::numeric_limits<double>::infinity());

// One value per layer (NaN where undefined, e.g. no flowing particle in the layer).
struct Profile {
  std::vector<double> population;  // mean number of flowing particles in the layer
  std::vector<double> u;
  std::vector<double> shear_rate;
  // Granular temperature, one definition for both flows: per frame, <|v - u(z_i)|^2>/3 about the
  // frame's own mean velocity of the set (here the layer) expanded linearly in z with the
  // window's shear rate, u(z_i) = <v>_f + gdot_l (z_i - <z>_f) e_x; summed over the frames and
  // divided by 3 sum_f (n_f - 1) (each frame's mean takes one degree of freedom per component).
  std::vector<double> T;
  // The same expansion about the window's mean velocity of the layer instead of each frame's:
  // it also counts the fluctuations in time of the layer mean.
  std::vector<double> T_window_mean;
  std::vector<double> T_uncorrected;  // about the window mean, no gradient expansion
  std::vector<double> phi;          // all particles (walls included)
  std::vector<double> phi_flowing;  // flowing particles only (the body force acts on these)
  std::vector<double> sigma_xx, sigma_yy, sigma_zz, sigma_xz;
  std::vector<double> sigma_contact_xx, sigma_contact_yy, sigma_contact_zz, sigma_contact_xz;
  std::vector<double> sigma_kinetic_xx, sigma_kinetic_yy, sigma_kinetic_zz, sigma_kinetic_xz;
  std::vector<double> pressure;
  std::vector<double> inertial_number;
  std::vector<double> dT_dz;
  std::vector<double> dgradT_over_T;
  std::vector<double> dsigma_zz_dz;  // central differences over the flowing layers
  std::vector<double> body_force;    // phi_flowing rho g sign(z - z0)
};

// Profile of the window frames [begin, end).
Profile profile_of(const LayerSamples& samples, std::size_t begin, std::size_t end);

// Mean v_x of the flowing particles of each layer in each window frame, NaN where empty.
// [window frame][layer].
std::vector<std::vector<double>> instantaneous_layer_velocity(const LayerSamples& samples);

// A named per-layer array, with its block interval if it has one.
struct ProfileColumn {
  std::string name;
  std::vector<double> values;
  std::vector<double> ci95;  // empty when no interval is meaningful (layer, z, wall)
  std::string description;
};

struct ProfilesOptions {
  std::size_t max_blocks = 8;
  double stationarity_threshold = 2.0;
  // Trend rule: max over flowing layers of |t| / t_{B-2,0.975} below this. With the default 8
  // blocks (6 degrees of freedom) and ~14 layers x 3 quantities, 3 gives a false-alarm rate of
  // about 1% on stationary data (2 would give about 20%).
  double trend_threshold = 3.0;
  // Relative differences and drifts below this are not resolved (a layer frozen solid moves at
  // the round-off of its positions, so its block intervals vanish).
  double stationarity_resolution = 1e-6;
  double split_phi = 0.05;          // centre solid fraction below this: two solid blocks
  double split_population = 1.0;    // or fewer flowing particles than this per centre layer
  double centre_half_width = 2.0;   // centre layers: |z - z0| < this (in d)
};

struct ProfilesResult {
  nlohmann::json summary;  // profiles.json (keys in analysis/README.md)
  std::vector<ProfileColumn> columns;
  Profile profile;
  bool split_into_blocks = false;
  double centre_phi = 0.0;
  bool stationary = true;
  std::string stationarity_summary;  // one line naming the worst quantity
};

ProfilesResult analyse_profiles(const Trajectory& trajectory, const LayerSamples& samples,
                                const ProfilesOptions& options);

// The averaging window of a profile (its frames, strains and times).
nlohmann::json window_json(const Trajectory& trajectory, const LayerSamples& samples);

}  // namespace granular_analysis
