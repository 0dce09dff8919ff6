#include "granular_trajectory/h5md.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "granular_trajectory/disk.hpp"
#include "granular_trajectory/hdf5_util.hpp"
#include "granular_trajectory/input_error.hpp"

namespace granular::h5md {

namespace {

struct Element {
  const char* path;
  std::vector<hsize_t> dims;  // per frame, N replaced at run time
  bool per_particle;
};

// Every time-dependent element of the file; the order is the order of FrameView/ObservableSample.
std::vector<Element> elements(std::size_t n, std::size_t layers) {
  const hsize_t N = n;
  std::vector<Element> e = {
      {"/particles/all/box/lees_edwards_offset", {}, false},
      {"/particles/all/position", {N, 3}, true},
      {"/particles/all/nonaffine_displacement", {N}, true},
      {"/particles/all/velocity", {N, 3}, true},
      {"/particles/all/angular_velocity", {N, 3}, true},
      {"/observables/strain", {}, false},
      {"/observables/stress_contact", {3, 3}, false},
      {"/observables/stress_kinetic", {3, 3}, false},
      {"/observables/temperature", {}, false},
      {"/observables/kinetic_energy", {}, false},
      {"/observables/kinetic_energy_lab", {}, false},
      {"/observables/rotational_energy", {}, false},
      {"/observables/elastic_energy", {}, false},
      {"/observables/work_shear", {}, false},
      {"/observables/dissipated_normal", {}, false},
      {"/observables/dissipated_tangential", {}, false},
      {"/observables/dissipated_sliding", {}, false},
  };
  if (layers > 0) {
    e.push_back({"/observables/layer_stress_contact", {layers, 3, 3}, false});
    e.push_back({"/observables/work_walls", {}, false});
  }
  return e;
}

hid_t as_file(std::int64_t id) { return static_cast<hid_t>(id); }

// Reads the first `frames` frames of a dataset growing along its first dimension, a frame at a
// time (their checksums are verified by the read); the frames after them are not touched.
void read_leading_frames(hid_t f, const std::string& path, std::int64_t frames) {
  if (!hdf5::exists(f, path)) throw std::runtime_error("HDF5: missing dataset " + path);
  const hdf5::Handle ds{H5Dopen2(f, path.c_str(), H5P_DEFAULT), H5Dclose};
  const hdf5::Handle space{H5Dget_space(ds.get()), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (ds.get() < 0 || rank < 1) throw std::runtime_error("HDF5: cannot open " + path);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  if (static_cast<std::int64_t>(dims[0]) < frames)
    throw std::runtime_error(path + " holds " + std::to_string(dims[0]) + " frames, fewer than " +
                             std::to_string(frames));
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  count[0] = 1;
  hsize_t per_frame = 1;
  for (std::size_t d = 1; d < dims.size(); ++d) per_frame *= dims[d];
  std::vector<double> buffer(per_frame);
  const hdf5::Handle memory{H5Screate_simple(rank, count.data(), nullptr), H5Sclose};
  for (std::int64_t k = 0; k < frames; ++k) {
    start[0] = static_cast<hsize_t>(k);
    H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    if (H5Dread(ds.get(), H5T_NATIVE_DOUBLE, memory.get(), space.get(), H5P_DEFAULT, buffer.data()) < 0)
      throw std::runtime_error("frame " + std::to_string(k) + " of " + path + ": " + hdf5::failure_cause());
  }
}

}  // namespace

Writer::Writer(const std::filesystem::path& path, const RunInfo& info, std::span<const std::int64_t> id,
               std::span<const double> diameter, std::span<const double> mass,
               std::span<const std::int64_t> species)
    : path_(path), n_(id.size()), layers_(static_cast<std::size_t>(info.layers)) {
  require_space(path, 8 * 4 * n_ + info.scene_toml.size() + 64 * 1024, "the run description");
  hdf5::Handle created = hdf5::create_file(path.string());
  if (created.get() < 0)
    throw WriteError(path, "the run description", "cannot create the file: " + hdf5::failure_cause());
  const hid_t f = created.release();
  file_ = f;
  try {
    write_header(info, id, diameter, mass, species);
  } catch (const std::runtime_error& e) {
    abandon();
    if (dynamic_cast<const WriteError*>(&e)) throw;
    throw WriteError(path, "the run description", e.what());
  }
}

void Writer::abandon() {
  if (file_ >= 0) H5Fclose(as_file(file_));
  file_ = -1;
}

void Writer::write_header(const RunInfo& info, std::span<const std::int64_t> id, std::span<const double> diameter,
                          std::span<const double> mass, std::span<const std::int64_t> species) {
  const hid_t f = as_file(file_);

  {
    auto h5md = hdf5::create_group(f, "/h5md");
    const std::array<std::int32_t, 2> version{1, 1};
    hdf5::write_attr(h5md.get(), "version", std::span<const std::int32_t>(version));
    auto creator = hdf5::create_group(f, "/h5md/creator");
    hdf5::write_attr(creator.get(), "name", info.engine);
    hdf5::write_attr(creator.get(), "version", info.version);
    auto author = hdf5::create_group(f, "/h5md/author");
    hdf5::write_attr(author.get(), "name", std::string("granular-diffusion package"));
  }
  {
    auto par = hdf5::create_group(f, "/parameters");
    hdf5::write_attr(par.get(), "scene", info.scene_toml);
    hdf5::write_attr(par.get(), "scene_file", info.scene_file);
    hdf5::write_attr(par.get(), "version", info.version);
    hdf5::write_attr(par.get(), "engine", info.engine);
    hdf5::write_attr(par.get(), "flow", info.flow);
    hdf5::write_attr(par.get(), "seed", info.seed);
    hdf5::write_attr(par.get(), "threads", info.threads);
    if (!info.threads_choice.empty()) hdf5::write_attr(par.get(), "threads_choice", info.threads_choice);
    if (!info.kernel.empty()) hdf5::write_attr(par.get(), "kernel", info.kernel);
    hdf5::write_attr(par.get(), "N", static_cast<std::int64_t>(n_));
    hdf5::write_attr(par.get(), "shear_rate", info.shear_rate);
    hdf5::write_attr(par.get(), "dt", info.dt);
    hdf5::write_attr(par.get(), "phi", info.phi);
    hdf5::write_attr(par.get(), "complete", std::int64_t{0});
    if (layers_ > 0) {
      hdf5::write_attr(par.get(), "g", info.g);
      hdf5::write_attr(par.get(), "wall_velocity", info.wall_velocity);
      hdf5::write_attr(par.get(), "wall_thickness", info.wall_thickness);
      hdf5::write_attr(par.get(), "flow_height", info.flow_height);
      hdf5::write_attr(par.get(), "layer_thickness", info.layer_thickness);
    }
  }
  {
    auto box = hdf5::create_group(f, "/particles/all/box");
    hdf5::write_attr(box.get(), "dimension", std::int64_t{3});
    hdf5::write_attr_strings(box.get(), "boundary",
                             {"periodic", "periodic", layers_ > 0 ? "none" : "periodic"});
    hdf5::write_dataset(f, "/particles/all/box/edges", std::span<const double>(info.box), {3});
  }
  hdf5::write_dataset(f, "/particles/all/id", id, {n_});
  hdf5::write_dataset(f, "/particles/all/diameter", diameter, {n_});
  hdf5::write_dataset(f, "/particles/all/mass", mass, {n_});
  const std::vector<std::int64_t> no_species(species.empty() ? n_ : 0, 0);
  hdf5::write_dataset(f, "/particles/all/species", species.empty() ? std::span<const std::int64_t>(no_species) : species,
                      {n_});
  for (const auto& e : elements(n_, layers_)) {
    const std::string p = e.path;
    hdf5::create_extendible(f, p + "/step", H5T_NATIVE_INT64, {});
    hdf5::create_extendible(f, p + "/time", H5T_NATIVE_DOUBLE, {});
    hdf5::create_extendible(f, p + "/value", H5T_NATIVE_DOUBLE, e.dims);
  }
  flush();
}

Writer::Writer(const std::filesystem::path& path, std::int64_t frames_to_keep) : path_(path) {
  const hdf5::Handle fapl = hdf5::file_access();
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get());
  if (f < 0) throw std::runtime_error(path.string() + ": cannot open for resuming: " + hdf5::failure_cause());
  file_ = f;
  try {
    reopen(frames_to_keep);
  } catch (...) {
    abandon();
    throw;
  }
}

void Writer::reopen(std::int64_t frames_to_keep) {
  const hid_t f = as_file(file_);
  auto par = hdf5::open_group(f, "/parameters");
  n_ = static_cast<std::size_t>(hdf5::read_attr_int(par.get(), "N"));
  hdf5::write_attr(par.get(), "complete", std::int64_t{0});
  if (hdf5::exists(f, "/observables/layer_stress_contact")) {
    layers_ = static_cast<std::size_t>(std::llround(hdf5::read_doubles(f, "/particles/all/box/edges")[2] /
                                                    hdf5::read_attr_double(par.get(), "layer_thickness")));
  }
  for (const auto& e : elements(n_, layers_)) {
    const std::string p = e.path;
    for (const char* leaf : {"/step", "/time", "/value"}) hdf5::truncate_frames(f, p + leaf, frames_to_keep);
  }
  frames_ = frames_to_keep;
  flush();
}

Writer::~Writer() {
  if (file_ >= 0) H5Fclose(as_file(file_));
}

std::uintmax_t Writer::frame_bytes() const {
  // Ten doubles per particle (position, velocity, angular velocity, non-affine x), the
  // observables, a step and a time per element; a quarter more for HDF5's chunk records.
  const std::size_t doubles = 10 * n_ + 40 + 9 * layers_ + 2 * elements(n_, layers_).size();
  return static_cast<std::uintmax_t>(1.25 * 8.0 * static_cast<double>(doubles)) + 4096;
}

void Writer::append(const FrameView& frame, const ObservableSample& s) {
  const hid_t f = as_file(file_);
  const std::string what = "frame " + std::to_string(frames_ + 1);
  const auto check = [&](std::span<const double> a, std::size_t per, const char* element) {
    if (a.size() != per * n_) throw std::runtime_error(std::string("h5md: wrong size of ") + element);
  };
  check(frame.position, 3, "position");
  check(frame.nonaffine_displacement, 1, "nonaffine_displacement");
  check(frame.velocity, 3, "velocity");
  check(frame.angular_velocity, 3, "angular_velocity");
  if (s.layer_stress_contact.size() != 9 * layers_) throw std::runtime_error("h5md: wrong size of layer_stress_contact");
  std::vector<const double*> data{&frame.lees_edwards_offset,
                                           frame.position.data(),
                                           frame.nonaffine_displacement.data(),
                                           frame.velocity.data(),
                                           frame.angular_velocity.data(),
                                           &s.strain,
                                           s.stress_contact.data(),
                                           s.stress_kinetic.data(),
                                           &s.temperature,
                                           &s.kinetic_energy,
                                           &s.kinetic_energy_lab,
                                           &s.rotational_energy,
                                           &s.elastic_energy,
                                           &s.work_shear,
                                           &s.dissipated_normal,
                                           &s.dissipated_tangential,
                                           &s.dissipated_sliding};
  if (layers_ > 0) {
    data.push_back(s.layer_stress_contact.data());
    data.push_back(&s.work_walls);
  }
  // Refused before it starts when it cannot fit: a frame half written could leave the file's
  // records pointing beyond its end.
  require_space(path_, frame_bytes(), what);
  const auto list = elements(n_, layers_);
  try {
    for (std::size_t e = 0; e < list.size(); ++e) {
      const std::string p = list[e].path;
      hdf5::append_frame(f, p + "/step", H5T_NATIVE_INT64, &frame.step, frames_);
      hdf5::append_frame(f, p + "/time", H5T_NATIVE_DOUBLE, &frame.time, frames_);
      hdf5::append_frame(f, p + "/value", H5T_NATIVE_DOUBLE, data[e], frames_);
    }
  } catch (const std::runtime_error& e) {
    throw WriteError(path_, what, e.what());
  }
  ++frames_;
}

void Writer::set_attribute(const std::string& name, std::int64_t value) {
  auto par = hdf5::open_group(as_file(file_), "/parameters");
  hdf5::write_attr(par.get(), name, value);
}

void Writer::flush() {
  if (H5Fflush(as_file(file_), H5F_SCOPE_GLOBAL) < 0)
    throw WriteError(path_, "frame " + std::to_string(frames_), "HDF5 could not flush the file (is the disk full?)");
}

void Writer::sync() {
  flush();
  sync_file(path_, "frame " + std::to_string(frames_));
}

void Writer::mark_complete() {
  try {
    auto par = hdf5::open_group(as_file(file_), "/parameters");
    hdf5::write_attr(par.get(), "complete", std::int64_t{1});
  } catch (const std::runtime_error& e) {
    throw WriteError(path_, "the mark of a complete run", e.what());
  }
  sync();
}

void check_resumable(const std::filesystem::path& trajectory, const ResumeIdentity& expected) {
  const auto refuse = [&](const std::string& what) {
    throw InputError(trajectory,
                     "cannot resume: " + what + "; it is not the trajectory the checkpoint continues");
  };
  hdf5::Handle file = hdf5::open_file_readonly(trajectory.string());
  if (file.get() < 0)
    throw InputError(trajectory, "cannot resume, the trajectory is unreadable (truncated or damaged): " +
                                     hdf5::failure_cause());
  const hid_t f = file.get();
  try {
    const hdf5::Handle par = hdf5::open_group(f, "/parameters");
    if (hdf5::read_attr_string(par.get(), "scene") != expected.scene_toml)
      refuse("its scene (/parameters/scene) differs from the checkpoint's");
    const std::int64_t n = hdf5::read_attr_int(par.get(), "N");
    if (n != static_cast<std::int64_t>(expected.particles))
      refuse("it holds N = " + std::to_string(n) + " particles, the checkpoint " +
             std::to_string(expected.particles));
    const std::int64_t seed = hdf5::read_attr_int(par.get(), "seed");
    if (seed != expected.seed)
      refuse("its seed is " + std::to_string(seed) + ", the checkpoint's " + std::to_string(expected.seed));
    if (expected.threads > 0 && hdf5::has_attr(par.get(), "threads")) {
      const std::int64_t threads = hdf5::read_attr_int(par.get(), "threads");
      if (threads != expected.threads)
        refuse("it was written on " + std::to_string(threads) + " threads, the checkpoint on " +
               std::to_string(expected.threads));
    }
    std::size_t layers = 0;
    if (hdf5::exists(f, "/observables/layer_stress_contact/value")) {
      const hdf5::Handle ds{H5Dopen2(f, "/observables/layer_stress_contact/value", H5P_DEFAULT), H5Dclose};
      const hdf5::Handle space{H5Dget_space(ds.get()), H5Sclose};
      hsize_t dims[4] = {0, 0, 0, 0};
      if (H5Sget_simple_extent_ndims(space.get()) == 4) H5Sget_simple_extent_dims(space.get(), dims, nullptr);
      layers = static_cast<std::size_t>(dims[1]);
    }
    const std::vector<double> time = hdf5::read_doubles(f, "/particles/all/position/time");
    if (static_cast<std::int64_t>(time.size()) < expected.frames)
      refuse("it holds " + std::to_string(time.size()) + " frames, the checkpoint counts " +
             std::to_string(expected.frames));
    if (expected.frames > 0 && std::isfinite(expected.last_frame_time) &&
        time[static_cast<std::size_t>(expected.frames - 1)] != expected.last_frame_time)
      refuse("its frame " + std::to_string(expected.frames - 1) + " is at time " +
             std::to_string(time[static_cast<std::size_t>(expected.frames - 1)]) +
             ", the checkpoint's last frame at " + std::to_string(expected.last_frame_time));
    // Every kept value read back once: a damaged frame fails its checksum here, not after the
    // resumed run has appended to it.
    for (const char* fixed : {"/particles/all/id", "/particles/all/species"})
      (void)hdf5::read_int64s(f, fixed);
    for (const char* fixed : {"/particles/all/diameter", "/particles/all/mass", "/particles/all/box/edges"})
      (void)hdf5::read_doubles(f, fixed);
    for (const auto& e : elements(expected.particles, layers)) {
      const std::string p = e.path;
      read_leading_frames(f, p + "/step", expected.frames);
      read_leading_frames(f, p + "/time", expected.frames);
      read_leading_frames(f, p + "/value", expected.frames);
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw InputError(
        trajectory,
        std::string("cannot resume, the trajectory is unreadable (truncated or damaged): ") + e.what());
  }
}

Reader::Reader(const std::filesystem::path& path) {
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) throw std::runtime_error("not a readable HDF5 file");
}

Reader::~Reader() {
  if (file_ >= 0) H5Fclose(file_);
}

std::string Reader::parameter_string(const std::string& name) const {
  const hdf5::Handle par = hdf5::open_group(file_, "/parameters");
  return hdf5::read_attr_string(par.get(), name);
}

double Reader::parameter_double(const std::string& name) const {
  const hdf5::Handle par = hdf5::open_group(file_, "/parameters");
  return hdf5::read_attr_double(par.get(), name);
}

std::int64_t Reader::parameter_int(const std::string& name) const {
  const hdf5::Handle par = hdf5::open_group(file_, "/parameters");
  return hdf5::read_attr_int(par.get(), name);
}

std::vector<double> Reader::doubles(const std::string& dataset) const { return hdf5::read_doubles(file_, dataset); }

std::vector<std::int64_t> Reader::int64s(const std::string& dataset) const {
  return hdf5::read_int64s(file_, dataset);
}

std::vector<double> Reader::particle_frame(const std::string& element, std::size_t frame) const {
  return hdf5::read_frame(file_, "/particles/all/" + element + "/value", frame);
}

std::vector<double> Reader::observable(const std::string& name) const {
  return hdf5::read_doubles(file_, "/observables/" + name + "/value");
}

std::array<double, 3> Reader::box() const {
  const std::vector<double> edges = hdf5::read_doubles(file_, "/particles/all/box/edges");
  if (edges.size() != 3) throw std::runtime_error("/particles/all/box/edges does not hold 3 values");
  return {edges[0], edges[1], edges[2]};
}

std::vector<double> Reader::diameter() const { return hdf5::read_doubles(file_, "/particles/all/diameter"); }

std::size_t Reader::frames() const { return hdf5::read_doubles(file_, "/particles/all/position/time").size(); }

}  // namespace granular::h5md
