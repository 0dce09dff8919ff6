#include "granular_analysis/concave/profiles.hpp"
#include "granular_analysis/core/provenance.hpp"
#include "granular_analysis/core/scene_values.hpp"
#include "granular_analysis/core/common.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/fit.hpp"

namespace granular_analysis {

namespace {

constexpr std::size_t min_window_frames = 8;

// The local mean (mean velocity, z - z_l = 0) about which the moments are centred.
Eigen::Vector4d local_mean(const LayerMoments& m) {
  Eigen::Vector4d c = Eigen::Vector4d::Zero();
  c.head<3>() = m.s1.head<3>() / m.n;
  return c;
}

// sum w (q - c)(q - c)^T from the raw sums.
Eigen::Matrix4d centred(double weight, const Eigen::Vector4d& first, const Eigen::Matrix4d& second,
                        const Eigen::Vector4d& c) {
  return second - c * first.transpose() - first * c.transpose() + weight * c * c.transpose();
}

// v' = (v - <v>) - gdot (z - z_l) e_x as a linear map of q - c.
Eigen::Matrix<double, 3, 4> peculiar_map(double gdot) {
  Eigen::Matrix<double, 3, 4> J = Eigen::Matrix<double, 3, 4>::Zero();
  J.leftCols<3>().setIdentity();
  J(0, 3) = -gdot;
  return J;
}

// Layer l's temperature about each frame's own mean (Profile::T): the centred second moments of
// every frame with two or more particles, over 3 sum_f (n_f - 1).
double frame_local_temperature(const LayerSamples& samples, std::size_t begin, std::size_t end,
                               std::size_t l, double gdot) {
  const Eigen::Matrix<double, 3, 4> J = peculiar_map(gdot);
  double sum = 0.0, dof = 0.0;
  for (std::size_t f = begin; f < end; ++f) {
    const LayerMoments& m = samples.frames[f][l].flowing;
    if (m.n < 2.0) continue;
    const Eigen::Matrix4d C = centred(m.n, m.s1, m.s2, m.s1 / m.n);
    sum += (J * C * J.transpose()).trace();
    dof += m.n - 1.0;
  }
  // A block moving rigidly has no agitation: the centred sums then cancel to rounding, of
  // either sign.
  return dof > 0.0 ? std::max(0.0, sum) / (3.0 * dof) : nan;
}

double sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

// The member of Profile behind each output column, in output order.
struct Field {
  const char* name;
  std::vector<double> Profile::*member;
  const char* description;
};

const std::vector<Field>& profile_fields() {
  static const std::vector<Field> fields = {
      {"population", &Profile::population,
       "mean number of flowing particles whose centre is in the layer"},
      {"u", &Profile::u, "mean v_x of the flowing particles in the layer"},
      {"shear_rate", &Profile::shear_rate,
       "du/dz, central differences of the layer u's, one-sided at the ends of the flowing "
       "layers"},
      {"T", &Profile::T,
       "<|v - u(z_i)|^2>/3 per frame, u(z_i) = <v>_frame + shear_rate_l (z_i - <z>_frame) e_x "
       "(gradient expansion, Artoni & Richard, PRE 91, 032202 (2015)) about the frame's own "
       "layer mean; sum over frames / 3 sum (n_frame - 1)"},
      {"T_window_mean", &Profile::T_window_mean,
       "the same expansion about the window's layer mean velocity (includes the fluctuations in "
       "time of the layer mean)"},
      {"T_uncorrected", &Profile::T_uncorrected,
       "<|v - <v>_l|^2>/3 about the window's layer mean, no gradient expansion"},
      {"phi", &Profile::phi, "solid fraction, exact sphere-slab volumes of every particle"},
      {"phi_flowing", &Profile::phi_flowing, "solid fraction of the flowing particles only"},
      {"sigma_xx", &Profile::sigma_xx, "total stress (contact + kinetic), compressive positive"},
      {"sigma_yy", &Profile::sigma_yy, "total stress"},
      {"sigma_zz", &Profile::sigma_zz, "total stress"},
      {"sigma_xz", &Profile::sigma_xz, "total stress"},
      {"pressure", &Profile::pressure, "trace/3 of the total stress"},
      {"inertial_number", &Profile::inertial_number, "|shear_rate| d / sqrt(pressure/rho)"},
      {"dT_dz", &Profile::dT_dz, "dT/dz, differences as for shear_rate"},
      {"dgradT_over_T", &Profile::dgradT_over_T, "d |dT/dz| / T"},
      {"sigma_contact_xx", &Profile::sigma_contact_xx,
       "/observables/layer_stress_contact, mean over the frames"},
      {"sigma_contact_yy", &Profile::sigma_contact_yy, "contact stress"},
      {"sigma_contact_zz", &Profile::sigma_contact_zz, "contact stress"},
      {"sigma_contact_xz", &Profile::sigma_contact_xz, "contact stress"},
      {"sigma_kinetic_xx", &Profile::sigma_kinetic_xx,
       "sum over the flowing particles in the layer of m v'v' / layer volume, mean over the "
       "frames; v' relative to the gradient-expanded local mean"},
      {"sigma_kinetic_yy", &Profile::sigma_kinetic_yy, "kinetic stress"},
      {"sigma_kinetic_zz", &Profile::sigma_kinetic_zz, "kinetic stress"},
      {"sigma_kinetic_xz", &Profile::sigma_kinetic_xz, "kinetic stress"},
      {"dsigma_zz_dz", &Profile::dsigma_zz_dz,
       "d sigma_zz / dz, central differences over the flowing layers"},
      {"body_force", &Profile::body_force, "phi_flowing rho g sign(z - z0)"},
  };
  return fields;
}

// Per-layer 95% half-widths of one field from the profiles of the blocks.
std::vector<double> field_ci95(const std::vector<Profile>& blocks, std::vector<double> Profile::*member,
                               std::size_t layers) {
  std::vector<double> ci(layers);
  std::vector<double> values(blocks.size());
  for (std::size_t l = 0; l < layers; ++l) {
    for (std::size_t b = 0; b < blocks.size(); ++b) values[b] = (blocks[b].*member)[l];
    ci[l] = ci95_of_blocks(values);  // NaN if any block lacks the value
  }
  return ci;
}

struct WindowPart {
  Profile profile;
  std::vector<Profile> blocks;
  std::size_t block_count = 0;
};

// The profile of window frames [begin, end) and of `block_count` contiguous blocks of them.
WindowPart window_part(const LayerSamples& samples, std::size_t begin, std::size_t end,
                       std::size_t block_count) {
  WindowPart part;
  part.profile = profile_of(samples, begin, end);
  const FrameBlocks blocks = split_frames(end - begin, block_count);
  part.block_count = block_count;
  for (std::size_t b = 0; b < blocks.count(); ++b)
    part.blocks.push_back(
        profile_of(samples, begin + blocks.owned_begin(b), begin + blocks.owned_end(b)));
  return part;
}

nlohmann::json array_json(const std::vector<double>& values) {
  nlohmann::json a = nlohmann::json::array();
  for (const double v : values) a.push_back(finite_or_null(v));
  return a;
}

}  // namespace

double spherical_cap_volume(double radius, double height) {
  const double c = std::clamp(height, 0.0, 2.0 * radius);
  return std::numbers::pi * c * c * (3.0 * radius - c) / 3.0;
}

double sphere_slab_volume(double centre, double radius, double lo, double hi) {
  if (!(hi > lo)) return 0.0;
  const double sphere = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  // Caps beyond each plane; when the sphere lies wholly beyond one plane that cap is the
  // whole sphere and the other is empty.
  const double above = spherical_cap_volume(radius, centre + radius - hi);
  const double below = spherical_cap_volume(radius, lo - (centre - radius));
  return std::max(0.0, sphere - above - below);
}

std::size_t LayerGeometry::index(double z) const {
  const double l = std::floor(z / h);
  if (!(l > 0.0)) return 0;
  return std::min(count - 1, static_cast<std::size_t>(l));
}

LayerGeometry layer_geometry(const Trajectory& trajectory) {
  const RunInfo& run = trajectory.parameters();
  if (run.flow != "concave")
    throw InputError(trajectory.path(),
                     fmt::format("layer profiles need the concave flow (/parameters flow = "
                                 "\"concave\"), this is \"{}\"",
                                 run.flow));
  LayerGeometry geometry;
  geometry.Lx = trajectory.box().x();
  geometry.Ly = trajectory.box().y();
  geometry.Lz = trajectory.box().z();
  geometry.h = run.layer_thickness;
  geometry.wall_thickness = run.wall_thickness;
  geometry.z0 = geometry.Lz / 2.0;
  geometry.g = run.g;
  geometry.wall_velocity = run.wall_velocity;
  if (!(geometry.h > 0.0))
    throw InputError(trajectory.path(),
                     fmt::format("/parameters attribute layer_thickness = {} is not positive",
                                 geometry.h));
  const double layers = std::round(geometry.Lz / geometry.h);
  if (layers < 1.0 || std::abs(layers * geometry.h - geometry.Lz) > 1e-9 * geometry.Lz)
    throw InputError(trajectory.path(),
                     fmt::format("layer_thickness {} does not divide the cell height Lz = {}",
                                 geometry.h, geometry.Lz));
  geometry.count = static_cast<std::size_t>(layers);
  if (!(geometry.wall_thickness >= 0.0) || 2.0 * geometry.wall_thickness >= geometry.Lz)
    throw InputError(trajectory.path(),
                     fmt::format("/parameters attribute wall_thickness = {} leaves no flowing "
                                 "region in Lz = {}",
                                 geometry.wall_thickness, geometry.Lz));
  if (!std::isfinite(geometry.g) || !std::isfinite(geometry.wall_velocity))
    throw InputError(trajectory.path(), "/parameters attributes g and wall_velocity must be finite");
  return geometry;
}

void LayerMoments::add(const Eigen::Vector3d& velocity, double dz, double particle_mass) {
  Eigen::Vector4d q;
  q << velocity, dz;
  n += 1.0;
  s1 += q;
  s2.noalias() += q * q.transpose();
  mass += particle_mass;
  m1 += particle_mass * q;
  m2.noalias() += particle_mass * q * q.transpose();
}

LayerMoments& LayerMoments::operator+=(const LayerMoments& other) {
  n += other.n;
  s1 += other.s1;
  s2 += other.s2;
  mass += other.mass;
  m1 += other.m1;
  m2 += other.m2;
  return *this;
}

Eigen::Vector3d mean_velocity(const LayerMoments& moments) {
  if (!(moments.n > 0.0)) return Eigen::Vector3d::Constant(nan);
  return moments.s1.head<3>() / moments.n;
}

double layer_temperature(const LayerMoments& moments, double gdot) {
  if (!(moments.n > 0.0)) return nan;
  const Eigen::Matrix<double, 3, 4> J = peculiar_map(gdot);
  const Eigen::Matrix4d C = centred(moments.n, moments.s1, moments.s2, local_mean(moments));
  return std::max(0.0, (J * C * J.transpose()).trace()) / (3.0 * moments.n);
}

Eigen::Matrix3d kinetic_stress_sum(const LayerMoments& moments, double gdot) {
  if (!(moments.n > 0.0)) return Eigen::Matrix3d::Zero();
  const Eigen::Matrix<double, 3, 4> J = peculiar_map(gdot);
  const Eigen::Matrix4d C = centred(moments.mass, moments.m1, moments.m2, local_mean(moments));
  return J * C * J.transpose();
}

std::vector<double> layer_gradient(const std::vector<double>& values,
                                   const std::vector<bool>& usable, double h) {
  const std::size_t count = values.size();
  const auto ok = [&](std::size_t l) { return usable[l] && std::isfinite(values[l]); };
  std::vector<double> gradient(count, nan);
  for (std::size_t l = 0; l < count; ++l) {
    if (!ok(l)) continue;
    const bool below = l > 0 && ok(l - 1);
    const bool above = l + 1 < count && ok(l + 1);
    if (below && above)
      gradient[l] = (values[l + 1] - values[l - 1]) / (2.0 * h);
    else if (above)
      gradient[l] = (values[l + 1] - values[l]) / h;
    else if (below)
      gradient[l] = (values[l] - values[l - 1]) / h;
  }
  return gradient;
}

LayerSamples sample_layers(const Trajectory& trajectory, double from_strain) {
  LayerSamples samples;
  samples.geometry = layer_geometry(trajectory);
  samples.from_strain = from_strain;
  const LayerGeometry& geometry = samples.geometry;
  const std::size_t L = geometry.count;
  const std::size_t N = trajectory.particles();

  // The static and per-layer datasets first: a file lacking them fails before the long read.
  const std::vector<std::int64_t> species = trajectory.particle_integers("species");
  for (std::size_t i = 0; i < N; ++i)
    if (species[i] < 0 || species[i] > 2)
      throw InputError(trajectory.path(),
                       fmt::format("/particles/all/species holds {} for particle {}; expected 0 "
                                   "(flowing), 1 (bottom wall) or 2 (top wall)",
                                   species[i], i));
  if (std::ranges::none_of(species, [](std::int64_t s) { return s == 0; }))
    throw InputError(trajectory.path(), "/particles/all/species: no flowing particle (species 0)");
  const std::vector<double> diameter = trajectory.particle_reals("diameter");
  const std::vector<double> mass = trajectory.particle_reals("mass");
  const std::vector<std::vector<Eigen::Matrix3d>> contact =
      trajectory.observable_layer_tensors("layer_stress_contact", L);
  const std::vector<double> strain = trajectory.observable("strain");

  std::size_t first = 0;
  while (first < trajectory.frames() && !(strain[first] >= from_strain)) ++first;
  const std::size_t n = trajectory.frames() - first;
  if (n < min_window_frames)
    throw InputError(trajectory.path(),
                     fmt::format("the averaging window (strain >= {}) holds {} frame(s), at least "
                                 "{} are needed; the run reaches strain {:.6g}",
                                 from_strain, n, min_window_frames, strain.back()));
  samples.first_frame = first;
  samples.frames.resize(n, std::vector<LayerFrame>(L));
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t f = first + k;
    samples.time.push_back(trajectory.time()[f]);
    samples.strain.push_back(strain[f]);
    const ParticleVectors position = trajectory.frame_vectors("position", f);
    const ParticleVectors velocity = trajectory.frame_vectors("velocity", f);
    std::vector<LayerFrame>& layers = samples.frames[k];
    for (std::size_t l = 0; l < L; ++l) layers[l].contact = contact[f][l];
    for (std::size_t i = 0; i < N; ++i) {
      const auto row = static_cast<Eigen::Index>(i);
      const double z = position(row, 2);
      const double radius = diameter[i] / 2.0;
      const bool flowing = species[i] == 0;
      // Every layer the sphere reaches gets the volume of the sphere inside it.
      const std::size_t lo = geometry.index(z - radius);
      const std::size_t hi = geometry.index(z + radius);
      for (std::size_t l = lo; l <= hi; ++l) {
        const double volume = sphere_slab_volume(z, radius, static_cast<double>(l) * geometry.h,
                                                 static_cast<double>(l + 1) * geometry.h);
        layers[l].solid_volume += volume;
        if (flowing) layers[l].flowing_volume += volume;
      }
      if (flowing) {
        const std::size_t l = geometry.index(z);
        layers[l].flowing.add(velocity.row(row).transpose(), z - geometry.centre(l), mass[i]);
      }
    }
  }
  return samples;
}

Profile profile_of(const LayerSamples& samples, std::size_t begin, std::size_t end) {
  const LayerGeometry& geometry = samples.geometry;
  const std::size_t L = geometry.count;
  const double frames = static_cast<double>(end - begin);
  const double volume = geometry.volume();

  std::vector<LayerMoments> moments(L);
  std::vector<double> solid(L, 0.0);
  std::vector<double> flowing_solid(L, 0.0);
  std::vector<Eigen::Matrix3d> contact(L, Eigen::Matrix3d::Zero());
  for (std::size_t f = begin; f < end; ++f)
    for (std::size_t l = 0; l < L; ++l) {
      const LayerFrame& frame = samples.frames[f][l];
      moments[l] += frame.flowing;
      solid[l] += frame.solid_volume;
      flowing_solid[l] += frame.flowing_volume;
      contact[l] += frame.contact;
    }

  std::vector<bool> flowing_layer(L);
  for (std::size_t l = 0; l < L; ++l) flowing_layer[l] = !geometry.wall(l);

  Profile p;
  p.population.resize(L);
  p.u.resize(L);
  p.phi.resize(L);
  p.phi_flowing.resize(L);
  for (std::size_t l = 0; l < L; ++l) {
    p.population[l] = moments[l].n / frames;
    p.u[l] = mean_velocity(moments[l])(0);
    p.phi[l] = solid[l] / (volume * frames);
    p.phi_flowing[l] = flowing_solid[l] / (volume * frames);
  }
  p.shear_rate = layer_gradient(p.u, flowing_layer, geometry.h);

  const auto resize_all = [&](std::initializer_list<std::vector<double>*> fields) {
    for (auto* field : fields) field->assign(L, nan);
  };
  resize_all({&p.T, &p.T_window_mean, &p.T_uncorrected, &p.sigma_xx, &p.sigma_yy, &p.sigma_zz, &p.sigma_xz,
              &p.sigma_contact_xx, &p.sigma_contact_yy, &p.sigma_contact_zz, &p.sigma_contact_xz,
              &p.sigma_kinetic_xx, &p.sigma_kinetic_yy, &p.sigma_kinetic_zz, &p.sigma_kinetic_xz,
              &p.pressure, &p.inertial_number, &p.dgradT_over_T, &p.body_force});
  for (std::size_t l = 0; l < L; ++l) {
    // Wall layers have no shear rate of their own; any flowing particle there gets the layer
    // mean only.
    const double gdot = std::isfinite(p.shear_rate[l]) ? p.shear_rate[l] : 0.0;
    p.T[l] = frame_local_temperature(samples, begin, end, l, gdot);
    p.T_window_mean[l] = layer_temperature(moments[l], gdot);
    p.T_uncorrected[l] = layer_temperature(moments[l], 0.0);
    const Eigen::Matrix3d kinetic = kinetic_stress_sum(moments[l], gdot) / (volume * frames);
    const Eigen::Matrix3d contact_mean = contact[l] / frames;
    const Eigen::Matrix3d total = contact_mean + kinetic;
    p.sigma_contact_xx[l] = contact_mean(0, 0);
    p.sigma_contact_yy[l] = contact_mean(1, 1);
    p.sigma_contact_zz[l] = contact_mean(2, 2);
    p.sigma_contact_xz[l] = contact_mean(0, 2);
    p.sigma_kinetic_xx[l] = kinetic(0, 0);
    p.sigma_kinetic_yy[l] = kinetic(1, 1);
    p.sigma_kinetic_zz[l] = kinetic(2, 2);
    p.sigma_kinetic_xz[l] = kinetic(0, 2);
    p.sigma_xx[l] = total(0, 0);
    p.sigma_yy[l] = total(1, 1);
    p.sigma_zz[l] = total(2, 2);
    p.sigma_xz[l] = total(0, 2);
    p.pressure[l] = total.trace() / 3.0;
    if (p.pressure[l] > 0.0 && std::isfinite(p.shear_rate[l]))
      p.inertial_number[l] = std::abs(p.shear_rate[l]) * d / std::sqrt(p.pressure[l] / rho);
    p.body_force[l] = flowing_layer[l] ? p.phi_flowing[l] * rho * geometry.g *
                                             sign(geometry.centre(l) - geometry.z0)
                                       : nan;
  }
  p.dT_dz = layer_gradient(p.T, flowing_layer, geometry.h);
  for (std::size_t l = 0; l < L; ++l)
    if (p.T[l] > 0.0) p.dgradT_over_T[l] = d * std::abs(p.dT_dz[l]) / p.T[l];
  p.dsigma_zz_dz = layer_gradient(p.sigma_zz, flowing_layer, geometry.h);
  return p;
}

std::vector<std::vector<double>> instantaneous_layer_velocity(const LayerSamples& samples) {
  std::vector<std::vector<double>> u(samples.size(), std::vector<double>(samples.geometry.count));
  for (std::size_t f = 0; f < samples.size(); ++f)
    for (std::size_t l = 0; l < samples.geometry.count; ++l)
      u[f][l] = mean_velocity(samples.frames[f][l].flowing)(0);
  return u;
}

nlohmann::json window_json(const Trajectory& trajectory, const LayerSamples& samples) {
  const double window_time = samples.time.back() - samples.time.front();
  return {{"from_strain", finite_or_null(samples.from_strain)},
          {"first_frame", samples.first_frame},
          {"last_frame", samples.first_frame + samples.size() - 1},
          {"frames", samples.size()},
          {"frame_interval", trajectory.frame_interval()},
          {"time_first", samples.time.front()},
          {"time_last", samples.time.back()},
          {"strain_first", samples.strain.front()},
          {"strain_last", samples.strain.back()},
          {"window_time", window_time},
          {"window_strain", samples.strain.back() - samples.strain.front()}};
}

namespace {

// The columns of profiles.dat: the layer geometry, then every field with its block interval.
std::vector<ProfileColumn> profile_columns(const LayerGeometry& geometry, const WindowPart& whole) {
  const std::size_t L = geometry.count;
  std::vector<ProfileColumn> columns;
  std::vector<double> layer_index(L), z(L), wall(L);
  for (std::size_t l = 0; l < L; ++l) {
    layer_index[l] = static_cast<double>(l);
    z[l] = geometry.centre(l);
    wall[l] = geometry.wall(l) ? 1.0 : 0.0;
  }
  columns.push_back({"layer", layer_index, {}, "layer index l, covering [l h, (l+1) h)"});
  columns.push_back({"z", z, {}, "layer centre (l + 1/2) h"});
  columns.push_back(
      {"wall", wall, {}, "1 for a wall layer (centre within wall_thickness of an end), else 0"});
  for (const Field& field : profile_fields())
    columns.push_back({field.name, whole.profile.*(field.member),
                       field_ci95(whole.blocks, field.member, L), field.description});
  return columns;
}

// profiles.json's run, window and layers, every column with its interval, and the block method.
nlohmann::json profile_summary(const Trajectory& trajectory, const LayerSamples& samples,
                               const std::vector<ProfileColumn>& columns, std::size_t B) {
  const LayerGeometry& geometry = samples.geometry;
  const std::size_t L = geometry.count;
  nlohmann::json s = provenance(trajectory);
  s["window"] = window_json(trajectory, samples);
  s["layers"] = {{"count", L},
                 {"thickness", geometry.h},
                 {"wall_thickness", geometry.wall_thickness},
                 {"z0", geometry.z0},
                 {"rule",
                  "layer l covers [l h, (l+1) h); wall layers have their centre within "
                  "wall_thickness of either end, the others are flowing"}};
  nlohmann::json wall_flags = nlohmann::json::array();
  for (std::size_t l = 0; l < L; ++l) wall_flags.push_back(geometry.wall(l));
  nlohmann::json descriptions;
  for (const ProfileColumn& column : columns) {
    descriptions[column.name] = column.description;
    if (column.name == "wall") {
      s["wall"] = wall_flags;
      continue;
    }
    s[column.name] = array_json(column.values);
    if (!column.ci95.empty()) s[column.name + "_ci95"] = array_json(column.ci95);
  }
  s["columns"] = descriptions;
  s["statistics"] = {
      {"method",
       "B contiguous blocks of frames; each block's profile is computed like the window's "
       "(its own u, shear rate and local means); ci95 = t_{B-1,0.975} sd_blocks / sqrt(B)"},
      {"blocks", B},
      {"block_frames", samples.size() / B},
      {"student_t", student_t_975(B - 1)}};
  return s;
}

// The quantities the stationarity rules test.
bool tested_for_stationarity(const Field& field) {
  const std::string name = field.name;
  return name == "u" || name == "T" || name == "phi";
}

// The quantity furthest from stationarity so far, and the line that names it.
struct StationarityWorst {
  double value = -1.0;
  std::string text;
};

// A statistic's largest value over the flowing layers and the layer where it is reached.
struct LayerMaximum {
  double value = nan;
  std::size_t layer = 0;
};

// The largest normalised difference between the two halves' values a and b of one quantity.
LayerMaximum max_halves_difference(const LayerGeometry& geometry, const std::vector<double>& a,
                                   const std::vector<double>& b, const std::vector<double>& ci_a,
                                   const std::vector<double>& ci_b, double resolution) {
  LayerMaximum largest;
  for (std::size_t l = 0; l < geometry.count; ++l) {
    if (geometry.wall(l)) continue;
    if (!std::isfinite(a[l]) || !std::isfinite(b[l]) || !std::isfinite(ci_a[l]) ||
        !std::isfinite(ci_b[l]))
      continue;
    // A layer frozen solid has intervals at the round-off of its positions: differences below
    // stationarity_resolution of the value are not resolved, whatever the interval.
    const double scale =
        std::max(std::hypot(ci_a[l], ci_b[l]), resolution * std::max(std::abs(a[l]), std::abs(b[l])));
    const double difference = std::abs(a[l] - b[l]);
    const double stat = scale > 0.0 ? difference / scale
                                    : (difference == 0.0
                                           ? 0.0
                                           : std::numeric_limits<double>::infinity());
    if (!(stat <= largest.value)) {
      largest.value = stat;
      largest.layer = l;
    }
  }
  return largest;
}

// Stationarity: the two halves of the window, each with its own blocks. Writes the halves rule
// and one entry per tested quantity into `stationarity`; true if every quantity passes.
bool halves_rule_passes(const LayerSamples& samples, std::size_t B, const ProfilesOptions& options,
                        nlohmann::json& stationarity, StationarityWorst& worst) {
  const LayerGeometry& geometry = samples.geometry;
  const std::size_t L = geometry.count;
  const std::size_t n = samples.size();
  const std::size_t half = n / 2;
  const std::size_t B_half = std::max<std::size_t>(2, std::min(B / 2, half - 1));
  const WindowPart first = window_part(samples, 0, half, B_half);
  const WindowPart second = window_part(samples, half, n, B_half);
  stationarity["halves_rule"] = fmt::format(
      "per quantity, the max over flowing layers of |a - b| / sqrt(ci_a^2 + ci_b^2), a and b the "
      "values of the first and second halves of the window, ci their 95% block half-widths "
      "({} blocks per half; at least {:g} of the value, the resolution of a layer frozen solid); "
      "stationary if every max is below {}",
      B_half, options.stationarity_resolution, options.stationarity_threshold);
  stationarity["threshold"] = options.stationarity_threshold;
  stationarity["trend_threshold"] = options.trend_threshold;
  stationarity["halves"] = {
      {"first", {{"frames", half}, {"strain_first", samples.strain.front()},
                 {"strain_last", samples.strain[half - 1]}}},
      {"second", {{"frames", n - half}, {"strain_first", samples.strain[half]},
                  {"strain_last", samples.strain.back()}}}};
  bool passed = true;
  for (const Field& field : profile_fields()) {
    if (!tested_for_stationarity(field)) continue;
    const std::string name = field.name;
    const std::vector<double>& a = first.profile.*(field.member);
    const std::vector<double>& b = second.profile.*(field.member);
    const LayerMaximum largest =
        max_halves_difference(geometry, a, b, field_ci95(first.blocks, field.member, L),
                              field_ci95(second.blocks, field.member, L),
                              options.stationarity_resolution);
    const bool ok = std::isfinite(largest.value) && largest.value < options.stationarity_threshold;
    passed = passed && ok;
    stationarity[name] = {{"max_normalised_difference", finite_or_null(largest.value)},
                          {"layer", largest.layer},
                          {"z", geometry.centre(largest.layer)},
                          {"first_half", finite_or_null(a[largest.layer])},
                          {"second_half", finite_or_null(b[largest.layer])},
                          {"below_threshold", ok}};
    if (!std::isfinite(largest.value) || largest.value > worst.value) {
      worst.value = std::isfinite(largest.value) ? largest.value : std::numeric_limits<double>::infinity();
      worst.text = fmt::format("{} differs by {:.3g} combined ci95 between the halves at z = {}",
                               name, largest.value, geometry.centre(largest.layer));
    }
  }
  return passed;
}

// The centre time of each of the window's B blocks.
std::vector<double> block_centre_times(const LayerSamples& samples, std::size_t B) {
  std::vector<double> block_time(B);
  const FrameBlocks blocks = split_frames(samples.size(), B);
  for (std::size_t b = 0; b < B; ++b)
    block_time[b] = (samples.time[blocks.owned_begin(b)] + samples.time[blocks.owned_end(b) - 1]) / 2.0;
  return block_time;
}

// The largest trend ratio |t| / t_975 of one quantity over the flowing layers, with the change
// over the window of the layer where it is reached.
struct LayerTrendMaximum {
  LayerMaximum ratio;
  double change = nan;
};

LayerTrendMaximum max_layer_trend(const LayerSamples& samples, const std::vector<Profile>& blocks,
                                  std::vector<double> Profile::*member,
                                  const std::vector<double>& block_time, double t_trend,
                                  double resolution) {
  const LayerGeometry& geometry = samples.geometry;
  const std::size_t B = blocks.size();
  LayerTrendMaximum largest;
  for (std::size_t l = 0; l < geometry.count && B > 2; ++l) {
    if (geometry.wall(l)) continue;
    std::vector<double> values(B);
    bool finite = true;
    for (std::size_t b = 0; b < B; ++b) {
      values[b] = (blocks[b].*member)[l];
      finite = finite && std::isfinite(values[b]);
    }
    if (!finite) continue;
    const LineFit line = fit_line(block_time, values);
    double residual = 0.0, spread = 0.0;
    const double t_mean = mean(block_time);
    for (std::size_t b = 0; b < B; ++b) {
      const double r = values[b] - line.intercept - line.slope * block_time[b];
      residual += r * r;
      spread += (block_time[b] - t_mean) * (block_time[b] - t_mean);
    }
    const double se = std::sqrt(residual / static_cast<double>(B - 2) / spread);
    const double window = samples.time.back() - samples.time.front();
    const bool resolved = std::abs(line.slope) * window > resolution * std::abs(mean(values));
    const double ratio = !resolved ? 0.0
                         : se > 0.0 ? std::abs(line.slope) / se / t_trend
                                    : std::numeric_limits<double>::infinity();
    if (!(ratio <= largest.ratio.value)) {
      largest.ratio.value = ratio;
      largest.ratio.layer = l;
      largest.change = line.slope * (samples.time.back() - samples.time.front());
    }
  }
  return largest;
}

// Trend: a steady drift inflates the half-window block intervals as much as it separates the
// halves (for a linear drift and 4 blocks per half the statistic above stays near 1.4), so
// the window's block values are also regressed on time. Writes the trend rule and one entry per
// tested quantity into `stationarity`; true if every quantity passes.
bool trend_rule_passes(const LayerSamples& samples, const WindowPart& whole, std::size_t B,
                       const ProfilesOptions& options, bool halves_passed,
                       nlohmann::json& stationarity, StationarityWorst& worst) {
  const LayerGeometry& geometry = samples.geometry;
  const std::vector<double> block_time = block_centre_times(samples, B);
  const double t_trend = B > 2 ? student_t_975(B - 2) : nan;
  stationarity["trend_rule"] = fmt::format(
      "per quantity and flowing layer, least-squares slope of the {} block values against the "
      "block centre time, t = slope / standard error ({} degrees of freedom); the max over "
      "flowing layers of |t| / t_{{{},0.975}} ({:.4g}) must be below {} (about 1% false alarms on "
      "stationary data with 8 blocks); a change over the window below {:g} of the value is not "
      "resolved and counts as none",
      B, B - 2, B - 2, t_trend, options.trend_threshold, options.stationarity_resolution);
  bool passed = true;
  for (const Field& field : profile_fields()) {
    if (!tested_for_stationarity(field)) continue;
    const std::string name = field.name;
    const LayerTrendMaximum largest = max_layer_trend(samples, whole.blocks, field.member, block_time,
                                                  t_trend, options.stationarity_resolution);
    const double max_ratio = largest.ratio.value;
    const bool ok = std::isfinite(max_ratio) && max_ratio < options.trend_threshold;
    passed = passed && ok;
    stationarity["trend"][name] = {{"max_t_over_t975", finite_or_null(max_ratio)},
                                   {"layer", largest.ratio.layer},
                                   {"z", geometry.centre(largest.ratio.layer)},
                                   {"change_over_window", finite_or_null(largest.change)},
                                   {"below_threshold", ok}};
    if (!ok && halves_passed && (!std::isfinite(max_ratio) || max_ratio > worst.value)) {
      worst.value = std::isfinite(max_ratio) ? max_ratio : std::numeric_limits<double>::infinity();
      worst.text = fmt::format(
          "{} drifts by {:.3g} over the window at z = {}, |t| = {:.3g} t_975", name, largest.change,
          geometry.centre(largest.ratio.layer), max_ratio);
    }
  }
  return passed;
}

struct StationarityVerdict {
  nlohmann::json summary;  // profiles.json "stationarity"
  bool stationary = true;
  std::string worst;       // names the quantity furthest from stationarity
};

// Both stationarity rules on the window (whole: the window's profile and its B blocks).
StationarityVerdict assess_stationarity(const LayerSamples& samples, const WindowPart& whole,
                                        std::size_t B, const ProfilesOptions& options) {
  StationarityVerdict verdict;
  nlohmann::json& stationarity = verdict.summary;
  StationarityWorst worst;
  const bool halves_passed = halves_rule_passes(samples, B, options, stationarity, worst);
  const bool trend_passed =
      trend_rule_passes(samples, whole, B, options, halves_passed, stationarity, worst);
  const bool stationary = halves_passed && trend_passed;
  stationarity["halves_passed"] = halves_passed;
  stationarity["trend_passed"] = trend_passed;
  stationarity["stationary"] = stationary;
  stationarity["stationary_rule"] = "stationary = both the halves rule and the trend rule pass";
  stationarity["worst"] = stationary ? nlohmann::json(nullptr) : nlohmann::json(worst.text);
  verdict.stationary = stationary;
  verdict.worst = worst.text;
  return verdict;
}

struct CentreVerdict {
  nlohmann::json summary;  // profiles.json "centre"
  bool split_into_blocks = false;
  double centre_phi = 0.0;  // the emptiest centre layer's phi
};

// Two solid blocks: an empty centre. One empty layer is enough to part the two blocks, so the
// emptiest of the centre layers decides (their mean would hide a gap of one or two layers
// between dense neighbours).
CentreVerdict assess_centre(const LayerGeometry& geometry, const Profile& p,
                            const ProfilesOptions& options) {
  double centre_phi = 0.0, emptiest_phi = std::numeric_limits<double>::infinity();
  double centre_population = 0.0, emptiest_population = std::numeric_limits<double>::infinity();
  std::size_t centre_layers = 0;
  for (std::size_t l = 0; l < geometry.count; ++l)
    if (!geometry.wall(l) && std::abs(geometry.centre(l) - geometry.z0) < options.centre_half_width) {
      centre_phi += p.phi[l];
      centre_population += p.population[l];
      emptiest_phi = std::min(emptiest_phi, p.phi[l]);
      emptiest_population = std::min(emptiest_population, p.population[l]);
      ++centre_layers;
    }
  if (centre_layers > 0) {
    centre_phi /= static_cast<double>(centre_layers);
    centre_population /= static_cast<double>(centre_layers);
  }
  CentreVerdict verdict;
  verdict.centre_phi = centre_layers > 0 ? emptiest_phi : 0.0;
  verdict.split_into_blocks = centre_layers > 0 && (emptiest_phi < options.split_phi ||
                                                    emptiest_population < options.split_population);
  verdict.summary = {
      {"rule", fmt::format("the flowing layers with |z - z0| < {} d; the flow has split into two "
                           "solid blocks if one of them has phi < {} or a population < {}",
                           options.centre_half_width, options.split_phi, options.split_population)},
      {"layers", centre_layers},
      {"phi", centre_phi},
      {"population", centre_population},
      {"emptiest_phi", centre_layers > 0 ? nlohmann::json(emptiest_phi) : nlohmann::json(nullptr)},
      {"emptiest_population",
       centre_layers > 0 ? nlohmann::json(emptiest_population) : nlohmann::json(nullptr)}};
  return verdict;
}

// The first and last flowing (not wall) layer.
struct FlowingLayers {
  std::size_t first = 0;
  std::size_t last = 0;
};

FlowingLayers flowing_layers(const LayerGeometry& geometry) {
  const std::size_t L = geometry.count;
  FlowingLayers range{L, 0};
  for (std::size_t l = 0; l < L; ++l)
    if (!geometry.wall(l)) {
      range.first = std::min(range.first, l);
      range.last = std::max(range.last, l);
    }
  return range;
}

// Local z-momentum balance: per layer away from the walls and the mid-plane, the relative
// deviation of d sigma_zz/dz from the body force; the layers, their max and mean |deviation|.
void add_local_z_balance(nlohmann::json& balance, const LayerGeometry& geometry, const Profile& p,
                         FlowingLayers flowing) {
  const std::size_t L = geometry.count;
  nlohmann::json rel_layers = nlohmann::json::array();
  double max_rel = nan, sum_rel = 0.0;
  std::size_t rel_count = 0;
  for (std::size_t l = flowing.first + 1; l + 1 <= flowing.last && l < L; ++l) {
    if (std::abs(geometry.centre(l) - geometry.z0) < geometry.h) continue;
    const double bf = p.body_force[l];
    const double gradient = p.dsigma_zz_dz[l];
    if (!std::isfinite(bf) || !std::isfinite(gradient) || bf == 0.0) continue;
    const double rel = (gradient - bf) / std::abs(bf);
    rel_layers.push_back(
        {{"layer", l}, {"z", geometry.centre(l)}, {"dsigma_zz_dz", gradient}, {"body_force", bf},
         {"relative_deviation", rel}});
    if (!(std::abs(rel) <= max_rel)) max_rel = std::abs(rel);
    sum_rel += std::abs(rel);
    ++rel_count;
  }
  balance["layers"] = rel_layers;
  balance["max_abs_relative_deviation"] = finite_or_null(max_rel);
  balance["mean_abs_relative_deviation"] =
      rel_count > 0 ? nlohmann::json(sum_rel / static_cast<double>(rel_count)) : nullptr;
}

// Integrated z-momentum balance between layers outer and inner: sigma_zz(inner) - sigma_zz(outer)
// against the trapezoid integral of the body force; null for an empty or invalid span.
nlohmann::json integrated_z_balance(const LayerGeometry& geometry, const Profile& p,
                                    std::size_t outer, std::size_t inner) {
  const std::size_t L = geometry.count;
  if (outer >= L || inner >= L || outer == inner) return nullptr;
  const std::size_t lo = std::min(outer, inner), hi = std::max(outer, inner);
  double integral = 0.0;
  for (std::size_t l = lo; l < hi; ++l)
    integral += geometry.h * (p.body_force[l] + p.body_force[l + 1]) / 2.0;
  // Integral from z_outer to z_inner; reversed for the upper half.
  if (outer > inner) integral = -integral;
  const double delta = p.sigma_zz[inner] - p.sigma_zz[outer];
  return {{"z_outer", geometry.centre(outer)},
          {"z_inner", geometry.centre(inner)},
          {"delta_sigma_zz", finite_or_null(delta)},
          {"integrated_body_force", finite_or_null(integral)},
          {"relative_deviation",
           finite_or_null(integral != 0.0 ? (delta - integral) / std::abs(integral) : nan)}};
}

// The integrated balance of each half, from the layer next to the wall-adjacent one to the
// layer next to z0.
void add_integrated_z_balance(nlohmann::json& balance, const LayerGeometry& geometry,
                              const Profile& p, FlowingLayers flowing) {
  std::size_t below_centre = flowing.first, above_centre = flowing.last;
  for (std::size_t l = flowing.first; l <= flowing.last; ++l) {
    if (geometry.centre(l) < geometry.z0) below_centre = l;
    if (geometry.centre(l) > geometry.z0) {
      above_centre = l;
      break;
    }
  }
  balance["lower_half"] = integrated_z_balance(geometry, p, flowing.first + 1, below_centre);
  balance["upper_half"] = integrated_z_balance(geometry, p, flowing.last - 1, above_centre);
}

// x-momentum: sigma_xz uniform over the flowing layers with particles; its mean and the largest
// relative deviation from it.
void add_sigma_xz_uniformity(nlohmann::json& balance, const Profile& p, FlowingLayers flowing) {
  double xz_mean = 0.0;
  std::size_t xz_count = 0;
  for (std::size_t l = flowing.first; l <= flowing.last; ++l)
    if (p.population[l] > 0.0 && std::isfinite(p.sigma_xz[l])) {
      xz_mean += p.sigma_xz[l];
      ++xz_count;
    }
  xz_mean = xz_count > 0 ? xz_mean / static_cast<double>(xz_count) : nan;
  double xz_dev = nan;
  for (std::size_t l = flowing.first; l <= flowing.last; ++l)
    if (p.population[l] > 0.0 && std::isfinite(p.sigma_xz[l])) {
      const double dev = std::abs(p.sigma_xz[l] - xz_mean) / std::abs(xz_mean);
      if (!(dev <= xz_dev)) xz_dev = dev;
    }
  balance["sigma_xz_mean"] = finite_or_null(xz_mean);
  balance["sigma_xz_max_relative_deviation"] = finite_or_null(xz_dev);
}

// Momentum balance: d sigma_zz/dz = phi rho g sign(z - z0), sigma_xz uniform.
nlohmann::json momentum_balance(const LayerGeometry& geometry, const Profile& p,
                                FlowingLayers flowing) {
  nlohmann::json balance;
  balance["rule"] =
      "z-momentum: d sigma_zz/dz (central differences of the layer sigma_zz) against the body "
      "force phi_flowing rho g sign(z - z0), over the flowing layers not adjacent to a wall layer "
      "and whose stencil does not straddle the mid-plane (|z - z0| >= h); relative deviation "
      "(d sigma_zz/dz - body force) / |body force|. Integrated form per half: sigma_zz(inner) - "
      "sigma_zz(outer) against the trapezoid integral of the body force between the layer next to "
      "the wall-adjacent one and the layer next to z0. x-momentum: sigma_xz uniform over the "
      "flowing layers with particles, max |sigma_xz - mean| / |mean|.";
  add_local_z_balance(balance, geometry, p, flowing);
  add_integrated_z_balance(balance, geometry, p, flowing);
  add_sigma_xz_uniformity(balance, p, flowing);
  return balance;
}

// Global inertial numbers.
void add_global_inertial_numbers(nlohmann::json& s, const RunInfo& run, const Profile& p,
                                 FlowingLayers flowing) {
  const double V = run.wall_velocity;
  const double H = run.flow_height;
  double p_mean = 0.0;
  std::size_t p_count = 0;
  for (std::size_t l = flowing.first; l <= flowing.last; ++l)
    if (p.population[l] > 0.0 && std::isfinite(p.pressure[l])) {
      p_mean += p.pressure[l];
      ++p_count;
    }
  p_mean = p_count > 0 ? p_mean / static_cast<double>(p_count) : nan;
  const double I_formula = run.g > 0.0 && H > 0.0 ? V * d / (H * std::sqrt(run.g * H)) : nan;
  const double I_measured = p_mean > 0.0 ? (2.0 * V / H) * d / std::sqrt(p_mean / rho) : nan;
  s["pressure_mean"] = finite_or_null(p_mean);
  s["I_global_formula"] = finite_or_null(I_formula);
  s["I_global_measured"] = finite_or_null(I_measured);
  s["I_global_note"] =
      "I_global_formula = V d / (H sqrt(g H)) (the paper's global inertial number); "
      "I_global_measured = (2V/H) d / sqrt(pressure_mean/rho), pressure_mean the mean pressure "
      "over the flowing layers with particles. With 2V/H = 1e-3 (V = 8e-3, H = 16) the formula "
      "gives 0.04 to 0.4 for g = 1e-5 .. 1e-7, about 3.5 below the paper's stated 0.14 to 1.4.";
}

// A run started from initial.tile = [nx, ny] copies of a smaller state (particle c N0 + i is copy
// c of particle i): how far the copies have parted, at the first and the last frame of the
// window. Correlation of the transverse and vertical velocities of each flowing particle with
// those of its copies (0 for independent copies, 1 for copies moving in step), and the rms
// distance between a particle and its copy beyond the copy's cell shift (nearest periodic
// image). Null for a run that did not start from copies.
nlohmann::json tiling_decorrelation(const Trajectory& trajectory) {
  toml::table scene;
  try {
    scene = toml::parse(trajectory.parameters().scene_toml);
  } catch (const toml::parse_error&) {
    return nullptr;
  }
  const double tx = scene_number(scene, SceneKey::initial_tile, 0), ty = scene_number(scene, SceneKey::initial_tile, 1);
  if (!std::isfinite(tx) || !std::isfinite(ty) || std::isfinite(scene_number(scene, SceneKey::initial_tile, 2)))
    return nullptr;
  const auto nx = static_cast<std::size_t>(tx);
  const auto ny = static_cast<std::size_t>(ty);
  const std::size_t copies = nx * ny;
  const std::size_t N = trajectory.particles();
  if (copies < 2 || N % copies != 0) return nullptr;
  const std::size_t n0 = N / copies;
  const Eigen::Vector3d& box = trajectory.box();
  const std::vector<std::int64_t> species = trajectory.particle_integers("species");
  const auto at_frame = [&](std::size_t f) {
    const ParticleVectors x = trajectory.frame_vectors("position", f);
    const ParticleVectors v = trajectory.frame_vectors("velocity", f);
    double s[2][5] = {};  // per axis y, z: sum a, sum b, sum a^2, sum b^2, sum ab
    double d2 = 0.0, pairs = 0.0;
    for (std::size_t c = 1; c < copies; ++c) {
      const double shift[2] = {box.x() / static_cast<double>(nx) * static_cast<double>(c % nx),
                               box.y() / static_cast<double>(ny) * static_cast<double>(c / nx)};
      for (std::size_t i = 0; i < n0; ++i) {
        if (species[i] != 0) continue;
        const auto a = static_cast<Eigen::Index>(i);
        const auto b = static_cast<Eigen::Index>(c * n0 + i);
        for (int k = 0; k < 2; ++k) {
          const double va = v(a, k + 1), vb = v(b, k + 1);
          s[k][0] += va;
          s[k][1] += vb;
          s[k][2] += va * va;
          s[k][3] += vb * vb;
          s[k][4] += va * vb;
        }
        for (int k = 0; k < 3; ++k) {
          double dx = x(b, k) - x(a, k) - (k < 2 ? shift[k] : 0.0);
          if (k < 2) dx = std::remainder(dx, box[k]);
          d2 += dx * dx;
        }
        pairs += 1.0;
      }
    }
    const auto corr = [&](const double* t) {
      const double ma = t[0] / pairs, mb = t[1] / pairs;
      const double va = t[2] / pairs - ma * ma, vb = t[3] / pairs - mb * mb;
      return (t[4] / pairs - ma * mb) / std::sqrt(va * vb);
    };
    return nlohmann::json{{"velocity_correlation_y", finite_or_null(corr(s[0]))},
                          {"velocity_correlation_z", finite_or_null(corr(s[1]))},
                          {"rms_distance_to_copy", finite_or_null(std::sqrt(d2 / pairs))}};
  };
  const std::size_t F = trajectory.frames();
  return {{"copies", copies},
          {"particles_per_copy", n0},
          {"first_frame", at_frame(0)},
          {"last_frame", at_frame(F - 1)},
          {"definition", "pairs of a flowing particle of the first copy and its image in every other copy: "
                         "correlation coefficient of v_y and of v_z over the pairs, rms distance between "
                         "the two beyond the copy's cell shift (nearest periodic image in x and y)"}};
}

}  // namespace

ProfilesResult analyse_profiles(const Trajectory& trajectory, const LayerSamples& samples,
                                const ProfilesOptions& options) {
  const LayerGeometry& geometry = samples.geometry;
  const std::size_t n = samples.size();
  const std::size_t B = std::min(options.max_blocks, n - 1);
  const WindowPart whole = window_part(samples, 0, n, B);
  const Profile& p = whole.profile;

  ProfilesResult result;
  result.profile = p;
  result.columns = profile_columns(geometry, whole);
  nlohmann::json& s = result.summary;
  s = profile_summary(trajectory, samples, result.columns, B);

  const StationarityVerdict stationarity = assess_stationarity(samples, whole, B, options);
  s["stationarity"] = stationarity.summary;
  s["stationary"] = stationarity.stationary;
  result.stationary = stationarity.stationary;
  result.stationarity_summary = stationarity.worst;

  const CentreVerdict centre = assess_centre(geometry, p, options);
  result.centre_phi = centre.centre_phi;
  result.split_into_blocks = centre.split_into_blocks;
  s["split_into_blocks"] = result.split_into_blocks;
  s["centre"] = centre.summary;

  const FlowingLayers flowing = flowing_layers(geometry);
  s["momentum_balance"] = momentum_balance(geometry, p, flowing);
  add_global_inertial_numbers(s, trajectory.parameters(), p, flowing);
  if (const nlohmann::json tiling = tiling_decorrelation(trajectory); !tiling.is_null()) s["tiling"] = tiling;
  return result;
}

}  // namespace granular_analysis
