#include "synthetic_trajectory.hpp"

#include <hdf5.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

namespace granular_analysis::testing {

namespace {

class File {
 public:
  File(const std::filesystem::path& path, std::string omit)
      : id_(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)),
        omit_(std::move(omit)) {
    if (id_ < 0) throw std::runtime_error("cannot create " + path.string());
  }
  ~File() { H5Fclose(id_); }
  File(const File&) = delete;
  File& operator=(const File&) = delete;

  hid_t group(const std::string& path) {
    const hid_t link_properties = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(link_properties, 1);
    const hid_t g = H5Gcreate2(id_, path.c_str(), link_properties, H5P_DEFAULT, H5P_DEFAULT);
    H5Pclose(link_properties);
    return g;
  }

  void dataset(const std::string& path, const std::vector<hsize_t>& dims, hid_t type,
               const void* data) {
    if (path == omit_) return;
    const hid_t link_properties = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(link_properties, 1);
    const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    const hid_t set =
        H5Dcreate2(id_, path.c_str(), type, space, link_properties, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    H5Dclose(set);
    H5Sclose(space);
    H5Pclose(link_properties);
  }

  // A time-dependent element: step, time and value.
  void series(const std::string& path, const std::vector<hsize_t>& value_dims,
              const std::vector<double>& value, const std::vector<std::int64_t>& step,
              const std::vector<double>& time) {
    const std::vector<hsize_t> frame_dims{time.size()};
    dataset(path + "/step", frame_dims, H5T_NATIVE_INT64, step.data());
    dataset(path + "/time", frame_dims, H5T_NATIVE_DOUBLE, time.data());
    dataset(path + "/value", value_dims, H5T_NATIVE_DOUBLE, value.data());
  }

 private:
  hid_t id_;
  std::string omit_;
};

void attribute(hid_t object, const char* name, hid_t type, const void* value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attr, type, value);
  H5Aclose(attr);
  H5Sclose(space);
}

// Variable-length, as h5py and most writers produce.
void text_attribute(hid_t object, const char* name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  const char* data = value.c_str();
  attribute(object, name, type, &data);
  H5Tclose(type);
}

// Fixed-length, NUL padded: the reader must accept both string flavours.
void fixed_text_attribute(hid_t object, const char* name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 4);
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  std::string padded = value;
  padded.resize(value.size() + 4, '\0');
  attribute(object, name, type, padded.data());
  H5Tclose(type);
}

// /h5md with its version attribute [1, 1].
void write_h5md_version(File& file) {
  const hid_t h5md = file.group("/h5md");
  const int version[2] = {1, 1};
  const hsize_t two = 2;
  const hid_t space = H5Screate_simple(1, &two, nullptr);
  const hid_t attr = H5Acreate2(h5md, "version", H5T_NATIVE_INT, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attr, H5T_NATIVE_INT, version);
  H5Aclose(attr);
  H5Sclose(space);
  H5Gclose(h5md);
}

}  // namespace

void write_synthetic_trajectory(const std::filesystem::path& path, const SyntheticSpec& spec) {
  const std::size_t N = spec.N;
  const std::size_t F = spec.frames;
  const double dt = spec.frame_interval;
  const double gdot = spec.shear_rate;
  const double L = spec.L;
  std::mt19937_64 random(spec.seed);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, L);

  File file(path, spec.omit);
  write_h5md_version(file);
  {
    const hid_t parameters = file.group("/parameters");
    text_attribute(parameters, "scene", "[flow]\ntype = \"homogeneous_shear\"\n");
    text_attribute(parameters, "scene_file", "synthetic.toml");
    text_attribute(parameters, "version", "0.0.0-synthetic");
    const std::int64_t seed = static_cast<std::int64_t>(spec.seed);
    attribute(parameters, "seed", H5T_NATIVE_INT64, &seed);
    fixed_text_attribute(parameters, "flow", spec.flow);
    const std::int64_t n = static_cast<std::int64_t>(N);
    attribute(parameters, "N", H5T_NATIVE_INT64, &n);
    attribute(parameters, "shear_rate", H5T_NATIVE_DOUBLE, &gdot);
    const double step_dt = dt / static_cast<double>(spec.steps_per_frame);
    attribute(parameters, "dt", H5T_NATIVE_DOUBLE, &step_dt);
    // The particles' own solid fraction (unit spheres), as the readers require.
    const double phi = static_cast<double>(N) * std::numbers::pi / 6.0 / (L * L * L);
    attribute(parameters, "phi", H5T_NATIVE_DOUBLE, &phi);
    text_attribute(parameters, "engine", "synthetic");
    attribute(parameters, "complete", H5T_NATIVE_INT, &spec.complete);
    H5Gclose(parameters);
  }

  const double edges[3] = {L, L, L};
  file.dataset("/particles/all/box/edges", {3}, H5T_NATIVE_DOUBLE, edges);
  std::vector<std::int64_t> id(N);
  std::vector<double> diameter(N, 1.0);
  std::vector<double> mass(N, 1.0);
  for (std::size_t i = 0; i < N; ++i) id[i] = static_cast<std::int64_t>(i);
  file.dataset("/particles/all/id", {N}, H5T_NATIVE_INT64, id.data());
  file.dataset("/particles/all/diameter", {N}, H5T_NATIVE_DOUBLE, diameter.data());
  file.dataset("/particles/all/mass", {N}, H5T_NATIVE_DOUBLE, mass.data());

  std::vector<std::int64_t> step(F);
  std::vector<double> time(F);
  for (std::size_t f = 0; f < F; ++f) {
    step[f] = static_cast<std::int64_t>(spec.steps_per_frame * f);
    time[f] = static_cast<double>(f) * dt;
  }

  // Brownian walks; x_na and z share a Gaussian so that <dx_na dz> = 2 D_xz t.
  const double step_sd = std::sqrt(2.0 * spec.D * dt);
  const double rho_xz = spec.D_xz / spec.D;
  std::vector<double> position(F * N * 3);
  std::vector<double> nonaffine(F * N);
  std::vector<double> velocity(F * N * 3);
  std::vector<double> angular_velocity(F * N * 3, 0.0);
  std::vector<double> x_unwrapped(N);
  for (std::size_t i = 0; i < N; ++i) {
    x_unwrapped[i] = uniform(random);
    position[3 * i + 1] = uniform(random);
    position[3 * i + 2] = uniform(random);
  }
  for (std::size_t f = 0; f < F; ++f) {
    for (std::size_t i = 0; i < N; ++i) {
      double* r = &position[3 * (f * N + i)];
      if (f > 0) {
        const double* previous = &position[3 * ((f - 1) * N + i)];
        const double g_x = gaussian(random);
        const double g_y = gaussian(random);
        const double g_z = gaussian(random);
        const double dz = step_sd * g_z;
        const double dx = step_sd * (rho_xz * g_z + std::sqrt(1.0 - rho_xz * rho_xz) * g_x);
        nonaffine[f * N + i] = nonaffine[(f - 1) * N + i] + dx;
        x_unwrapped[i] += dx;
        r[1] = previous[1] + step_sd * g_y;
        r[2] = previous[2] + dz;
      }
      r[0] = x_unwrapped[i] - L * std::floor(x_unwrapped[i] / L);
      const double z_wrapped = r[2] - L * std::floor(r[2] / L);
      const double sd = std::sqrt(spec.T);
      double* v = &velocity[3 * (f * N + i)];
      v[0] =
          gdot * (z_wrapped - L / 2.0) + spec.mean_vx_drift_rate * time[f] + sd * gaussian(random);
      v[1] = sd * gaussian(random);
      v[2] = sd * gaussian(random);
    }
  }
  file.series("/particles/all/position", {F, N, 3}, position, step, time);
  file.series("/particles/all/nonaffine_displacement", {F, N}, nonaffine, step, time);
  file.series("/particles/all/velocity", {F, N, 3}, velocity, step, time);
  file.series("/particles/all/angular_velocity", {F, N, 3}, angular_velocity, step, time);
  std::vector<double> offset(F);
  for (std::size_t f = 0; f < F; ++f) {
    const double shift = gdot * L * time[f];
    offset[f] = shift - L * std::floor(shift / L);
  }
  file.series("/particles/all/box/lees_edwards_offset", {F}, offset, step, time);

  std::vector<double> strain(F);
  std::vector<double> contact(9 * F, 0.0);
  std::vector<double> kinetic(9 * F, 0.0);
  std::vector<double> temperature(F, spec.T);
  for (std::size_t f = 0; f < F; ++f) {
    strain[f] = gdot * time[f];
    // Small uncorrelated noise so that the block intervals are finite.
    const double noise = 1.0 + 0.02 * gaussian(random);
    double* c = &contact[9 * f];
    double* k = &kinetic[9 * f];
    c[0] = c[4] = c[8] = spec.p_contact * noise;
    c[2] = c[6] = -spec.mu_contact * spec.p_contact * noise;
    k[0] = k[4] = k[8] = spec.p_kinetic;
  }
  file.series("/observables/strain", {F}, strain, step, time);
  file.series("/observables/stress_contact", {F, 3, 3}, contact, step, time);
  file.series("/observables/stress_kinetic", {F, 3, 3}, kinetic, step, time);
  file.series("/observables/temperature", {F}, temperature, step, time);
}

double ConcaveSpec::u_of(double z) const {
  if (linear_profile) return wall_velocity * (z - z0()) / (H() / 2.0);
  return wall_velocity * std::tanh((z - z0()) / profile_width) /
         std::tanh(H() / (2.0 * profile_width));
}

namespace {

// /h5md and /parameters of the synthetic concave flow.
void write_concave_header(File& file, const ConcaveSpec& spec, std::size_t N, double shear_rate,
                          double step_dt, double phi) {
  write_h5md_version(file);
  {
    const hid_t parameters = file.group("/parameters");
    text_attribute(parameters, "scene", "[flow]\ntype = \"concave\"\n");
    text_attribute(parameters, "scene_file", "synthetic_concave.toml");
    text_attribute(parameters, "version", "0.0.0-synthetic");
    const std::int64_t seed = static_cast<std::int64_t>(spec.seed);
    attribute(parameters, "seed", H5T_NATIVE_INT64, &seed);
    fixed_text_attribute(parameters, "flow", "concave");
    const std::int64_t n = static_cast<std::int64_t>(N);
    attribute(parameters, "N", H5T_NATIVE_INT64, &n);
    attribute(parameters, "shear_rate", H5T_NATIVE_DOUBLE, &shear_rate);
    attribute(parameters, "dt", H5T_NATIVE_DOUBLE, &step_dt);
    attribute(parameters, "phi", H5T_NATIVE_DOUBLE, &phi);
    text_attribute(parameters, "engine", "synthetic");
    attribute(parameters, "complete", H5T_NATIVE_INT, &spec.complete);
    attribute(parameters, "g", H5T_NATIVE_DOUBLE, &spec.g);
    attribute(parameters, "wall_velocity", H5T_NATIVE_DOUBLE, &spec.wall_velocity);
    attribute(parameters, "wall_thickness", H5T_NATIVE_DOUBLE, &spec.wall_thickness);
    const double H = spec.H();
    attribute(parameters, "flow_height", H5T_NATIVE_DOUBLE, &H);
    attribute(parameters, "layer_thickness", H5T_NATIVE_DOUBLE, &spec.h);
    H5Gclose(parameters);
  }
}

// The observables of the synthetic concave flow: uniform contact and kinetic pressure, layer
// stresses with the body force's hydrostatic gradient and 2% noise (drawn from `random` through
// `gaussian`, which carries its state on from the particles).
void write_concave_observables(File& file, const ConcaveSpec& spec, double shear_rate,
                               const std::vector<std::int64_t>& step, const std::vector<double>& time,
                               std::mt19937_64& random, std::normal_distribution<double>& gaussian) {
  const std::size_t F = time.size();
  const double h = spec.h;
  const auto L = static_cast<std::size_t>(std::round(spec.Lz / h));
  const auto centre = [&](std::size_t l) { return (static_cast<double>(l) + 0.5) * h; };
  const double rho = 6.0 / std::numbers::pi;
  const double phi_nominal = static_cast<double>(spec.per_layer) * std::numbers::pi / 6.0 * 1.01 /
                             (spec.Lx * spec.Ly * h);
  std::vector<double> strain(F), temperature(F, spec.T), zeros(F, 0.0);
  std::vector<double> contact(9 * F, 0.0), kinetic(9 * F, 0.0), layers(9 * F * L, 0.0);
  for (std::size_t f = 0; f < F; ++f) {
    strain[f] = shear_rate * time[f];
    for (int a = 0; a < 3; ++a) {
      contact[9 * f + 4 * a] = spec.p_contact;
      kinetic[9 * f + 4 * a] = 0.01 * spec.p_contact;
    }
    for (std::size_t l = 0; l < L; ++l) {
      double* c = &layers[9 * (f * L + l)];
      const double p = spec.p_contact + rho * spec.g * phi_nominal * std::abs(centre(l) - spec.z0());
      const double noise = 1.0 + 0.02 * gaussian(random);
      c[0] = c[4] = c[8] = p * noise;
      c[2] = c[6] = -spec.mu_contact * spec.p_contact * noise;
    }
  }
  file.series("/observables/strain", {F}, strain, step, time);
  file.series("/observables/stress_contact", {F, 3, 3}, contact, step, time);
  file.series("/observables/stress_kinetic", {F, 3, 3}, kinetic, step, time);
  file.series("/observables/temperature", {F}, temperature, step, time);
  file.series("/observables/work_walls", {F}, zeros, step, time);
  file.series("/observables/layer_stress_contact", {F, L, 3, 3}, layers, step, time);
}

}  // namespace

void write_synthetic_concave_trajectory(const std::filesystem::path& path,
                                        const ConcaveSpec& spec) {
  const std::size_t F = spec.frames;
  const double dt = spec.frame_interval;
  const double h = spec.h;
  const auto L = static_cast<std::size_t>(std::round(spec.Lz / h));
  const auto centre = [&](std::size_t l) { return (static_cast<double>(l) + 0.5) * h; };
  const auto wall_layer = [&](std::size_t l) {
    return centre(l) < spec.wall_thickness || centre(l) > spec.Lz - spec.wall_thickness;
  };
  const auto open_layer = [&](std::size_t l) {
    return !wall_layer(l) && !(std::abs(centre(l) - spec.z0()) < spec.empty_half_width);
  };
  std::mt19937_64 random(spec.seed);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  // Particles: flowing first, then the walls.
  std::vector<std::int64_t> species;
  std::vector<std::size_t> layer;  // current layer (flowing), fixed layer (walls)
  std::vector<double> diameter;
  for (std::size_t l = 0; l < L; ++l)
    if (open_layer(l))
      for (std::size_t k = 0; k < spec.per_layer; ++k) {
        species.push_back(0);
        layer.push_back(l);
        diameter.push_back(0.9 + 0.2 * unit(random));
      }
  for (std::size_t l = 0; l < L; ++l)
    if (wall_layer(l))
      for (std::size_t k = 0; k < spec.wall_per_layer; ++k) {
        species.push_back(centre(l) < spec.z0() ? 1 : 2);
        layer.push_back(l);
        diameter.push_back(1.0);
      }
  const std::size_t N = species.size();
  std::vector<double> mass(N);
  std::vector<std::int64_t> id(N);
  for (std::size_t i = 0; i < N; ++i) {
    mass[i] = diameter[i] * diameter[i] * diameter[i];
    id[i] = static_cast<std::int64_t>(i);
  }

  File file(path, spec.omit);
  const double shear_rate = 2.0 * spec.wall_velocity / spec.H();
  double solid = 0.0;
  for (const double d : diameter) solid += std::numbers::pi / 6.0 * d * d * d;
  write_concave_header(file, spec, N, shear_rate, dt / 10.0, solid / (spec.Lx * spec.Ly * spec.Lz));
  const double edges[3] = {spec.Lx, spec.Ly, spec.Lz};
  file.dataset("/particles/all/box/edges", {3}, H5T_NATIVE_DOUBLE, edges);
  file.dataset("/particles/all/id", {N}, H5T_NATIVE_INT64, id.data());
  file.dataset("/particles/all/diameter", {N}, H5T_NATIVE_DOUBLE, diameter.data());
  file.dataset("/particles/all/mass", {N}, H5T_NATIVE_DOUBLE, mass.data());
  file.dataset("/particles/all/species", {N}, H5T_NATIVE_INT64, species.data());

  std::vector<std::int64_t> step(F);
  std::vector<double> time(F);
  for (std::size_t f = 0; f < F; ++f) {
    step[f] = static_cast<std::int64_t>(10 * f);
    time[f] = static_cast<double>(f) * dt;
  }
  const double window = time.back() - time.front();
  const double omega = 2.0 * std::numbers::pi / spec.u_period;
  // Mean x velocity of a particle at height z at time t.
  const auto mean_u = [&](double z, double t) {
    return spec.u_of(z) + spec.u_amplitude * std::sin(omega * t);
  };

  std::vector<double> position(F * N * 3);
  std::vector<double> velocity(F * N * 3);
  std::vector<double> angular_velocity(F * N * 3);
  std::vector<double> nonaffine(F * N);
  std::vector<double> x0(N);
  for (std::size_t i = 0; i < N; ++i) {
    double* r = &position[3 * i];
    x0[i] = spec.Lx * unit(random);
    r[0] = x0[i];
    r[1] = spec.Ly * unit(random);
    r[2] = species[i] == 0 ? (static_cast<double>(layer[i]) + unit(random)) * h : centre(layer[i]);
  }
  for (std::size_t f = 0; f < F; ++f) {
    const double t = time[f];
    const double T = spec.T * (1.0 + spec.T_growth * t / window);
    for (std::size_t i = 0; i < N; ++i) {
      double* r = &position[3 * (f * N + i)];
      double* v = &velocity[3 * (f * N + i)];
      double* w = &angular_velocity[3 * (f * N + i)];
      if (species[i] != 0) {
        const double V = species[i] == 1 ? -spec.wall_velocity : spec.wall_velocity;
        r[0] = x0[i] + V * t;
        if (f > 0) {
          r[1] = position[3 * ((f - 1) * N + i) + 1];
          r[2] = position[3 * ((f - 1) * N + i) + 2];
        }
        v[0] = V;
        v[1] = v[2] = w[0] = w[1] = w[2] = 0.0;
        nonaffine[f * N + i] = r[0] - x0[i];
        continue;
      }
      if (f > 0) {
        const double* previous = &position[3 * ((f - 1) * N + i)];
        r[0] = previous[0];
        r[1] = previous[1];
        r[2] = previous[2];
        const double z_previous = previous[2];
        if (unit(random) < spec.hop_probability) {
          const std::size_t target = unit(random) < 0.5 ? layer[i] - 1 : layer[i] + 1;
          if (target < L && open_layer(target)) {
            layer[i] = target;
            r[2] = (static_cast<double>(target) + unit(random)) * h;
          }
        } else if (unit(random) < spec.redraw_probability) {
          r[2] = (static_cast<double>(layer[i]) + unit(random)) * h;
        }
        const double D = spec.D_of_layer_centre(centre(layer[i]));
        const double step_sd = std::sqrt(2.0 * D * dt);
        r[0] += dt * (mean_u(z_previous, time[f - 1]) + mean_u(r[2], t)) / 2.0 +
                step_sd * gaussian(random);
        r[1] += step_sd * gaussian(random);
      }
      const double sd = std::sqrt(T);
      v[0] = mean_u(r[2], t) + sd * gaussian(random);
      v[1] = sd * gaussian(random);
      v[2] = sd * gaussian(random);
      for (int a = 0; a < 3; ++a) w[a] = 0.01 * gaussian(random);
      nonaffine[f * N + i] = r[0] - x0[i];
    }
  }
  file.series("/particles/all/position", {F, N, 3}, position, step, time);
  file.series("/particles/all/nonaffine_displacement", {F, N}, nonaffine, step, time);
  file.series("/particles/all/velocity", {F, N, 3}, velocity, step, time);
  file.series("/particles/all/angular_velocity", {F, N, 3}, angular_velocity, step, time);

  write_concave_observables(file, spec, shear_rate, step, time, random, gaussian);
}

namespace {

// An HDF5 file opened for writing, closed on scope exit.
class OpenFile {
 public:
  explicit OpenFile(const std::filesystem::path& path)
      : id_(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {
    if (id_ < 0) throw std::runtime_error("cannot open " + path.string());
  }
  ~OpenFile() { H5Fclose(id_); }
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;
  hid_t get() const { return id_; }

 private:
  hid_t id_;
};

hid_t open_dataset(const OpenFile& file, const std::string& dataset) {
  const hid_t set = H5Dopen2(file.get(), dataset.c_str(), H5P_DEFAULT);
  if (set < 0) throw std::runtime_error("no dataset " + dataset);
  return set;
}

std::vector<hsize_t> dims_of(hid_t space) {
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

void check_status(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("cannot " + what);
}

}  // namespace

void set_dataset_element(const std::filesystem::path& path, const std::string& dataset,
                         const std::vector<std::uint64_t>& index, double value) {
  const OpenFile file(path);
  const hid_t set = open_dataset(file, dataset);
  const hid_t space = H5Dget_space(set);
  const std::vector<hsize_t> point(index.begin(), index.end());
  herr_t status = point.size() == dims_of(space).size() ? 0 : -1;
  if (status >= 0) status = H5Sselect_elements(space, H5S_SELECT_SET, 1, point.data());
  const hsize_t one = 1;
  const hid_t memory = H5Screate_simple(1, &one, nullptr);
  if (status >= 0) status = H5Dwrite(set, H5T_NATIVE_DOUBLE, memory, space, H5P_DEFAULT, &value);
  H5Sclose(memory);
  H5Sclose(space);
  H5Dclose(set);
  check_status(status, "set an element of " + dataset);
}

void set_dataset_frame(const std::filesystem::path& path, const std::string& dataset,
                       std::uint64_t frame, double value) {
  const OpenFile file(path);
  const hid_t set = open_dataset(file, dataset);
  const hid_t space = H5Dget_space(set);
  std::vector<hsize_t> count = dims_of(space);
  std::vector<hsize_t> start(count.size(), 0);
  start.at(0) = frame;
  count[0] = 1;
  hsize_t size = 1;
  for (const hsize_t d : count) size *= d;
  const std::vector<double> values(size, value);
  herr_t status =
      H5Sselect_hyperslab(space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  const hid_t memory = H5Screate_simple(1, &size, nullptr);
  if (status >= 0)
    status = H5Dwrite(set, H5T_NATIVE_DOUBLE, memory, space, H5P_DEFAULT, values.data());
  H5Sclose(memory);
  H5Sclose(space);
  H5Dclose(set);
  check_status(status, "set a frame of " + dataset);
}

void repeat_first_frame(const std::filesystem::path& path, const std::string& dataset) {
  const OpenFile file(path);
  const hid_t set = open_dataset(file, dataset);
  const hid_t space = H5Dget_space(set);
  const std::vector<hsize_t> dims = dims_of(space);
  H5Sclose(space);
  hsize_t per_frame = 1;
  for (std::size_t k = 1; k < dims.size(); ++k) per_frame *= dims[k];
  std::vector<double> values(per_frame * dims.at(0));
  herr_t status = H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  for (std::size_t k = per_frame; k < values.size(); ++k) values[k] = values[k % per_frame];
  if (status >= 0)
    status = H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(set);
  check_status(status, "repeat the first frame of " + dataset);
}

namespace {

void replace_attribute(const std::filesystem::path& path, const std::string& object,
                       const std::string& name, hid_t type, const void* value) {
  const OpenFile file(path);
  const hid_t target = H5Oopen(file.get(), object.c_str(), H5P_DEFAULT);
  if (target < 0) throw std::runtime_error("no object " + object);
  if (H5Aexists(target, name.c_str()) > 0) H5Adelete(target, name.c_str());
  attribute(target, name.c_str(), type, value);
  H5Oclose(target);
}

}  // namespace

void set_real_attribute(const std::filesystem::path& path, const std::string& object,
                        const std::string& name, double value) {
  replace_attribute(path, object, name, H5T_NATIVE_DOUBLE, &value);
}

void set_integer_attribute(const std::filesystem::path& path, const std::string& object,
                           const std::string& name, std::int64_t value) {
  replace_attribute(path, object, name, H5T_NATIVE_INT64, &value);
}

void declare_larger_dataset(const std::filesystem::path& path, const std::string& dataset,
                            const std::vector<std::uint64_t>& declared) {
  const OpenFile file(path);
  const hid_t set = open_dataset(file, dataset);
  const hid_t type = H5Dget_type(set);
  const hid_t old_space = H5Dget_space(set);
  const std::vector<hsize_t> present = dims_of(old_space);
  H5Sclose(old_space);
  hsize_t size = 1;
  for (const hsize_t d : present) size *= d;
  std::vector<double> values(size);
  herr_t status = H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(set);
  check_status(status, "read " + dataset);
  const std::vector<hsize_t> dims(declared.begin(), declared.end());
  if (dims.size() != present.size())
    throw std::runtime_error("declare_larger_dataset: rank of " + dataset + " differs");
  check_status(H5Ldelete(file.get(), dataset.c_str(), H5P_DEFAULT), "unlink " + dataset);

  // One chunk per frame (the whole dataset if it has one dimension): the present data fills
  // the first chunks, the rest is never allocated.
  std::vector<hsize_t> chunk = present;
  if (chunk.size() > 1) chunk[0] = 1;
  const hid_t properties = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(properties, static_cast<int>(chunk.size()), chunk.data());
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t created =
      H5Dcreate2(file.get(), dataset.c_str(), type, space, H5P_DEFAULT, properties, H5P_DEFAULT);
  const std::vector<hsize_t> start(dims.size(), 0);
  status = created < 0 ? -1 : 0;
  if (status >= 0)
    status = H5Sselect_hyperslab(space, H5S_SELECT_SET, start.data(), nullptr, present.data(),
                                 nullptr);
  const hid_t memory = H5Screate_simple(1, &size, nullptr);
  if (status >= 0)
    status = H5Dwrite(created, H5T_NATIVE_DOUBLE, memory, space, H5P_DEFAULT, values.data());
  H5Sclose(memory);
  if (created >= 0) H5Dclose(created);
  H5Sclose(space);
  H5Pclose(properties);
  H5Tclose(type);
  check_status(status, "re-create " + dataset);
}

}  // namespace granular_analysis::testing
