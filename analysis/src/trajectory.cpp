#include "granular_analysis/trajectory.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <hdf5.h>

#include <cmath>
#include <utility>

#include "granular_analysis/error.hpp"

namespace granular_analysis {

namespace {

// Owns one HDF5 identifier; the close function depends on the kind of object.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// H5Lexists fails (rather than returning false) when an intermediate group is missing, so
// every prefix of the path is checked in turn.
bool path_exists(hid_t file, std::string_view path) {
  std::size_t next = 1;
  while (next <= path.size()) {
    const std::size_t slash = path.find('/', next);
    const std::string prefix(path.substr(0, slash));
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string_view::npos) break;
    next = slash + 1;
  }
  return true;
}

std::vector<std::size_t> dataset_shape(hid_t dataset) {
  const Handle space(H5Dget_space(dataset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return {dims.begin(), dims.end()};
}

std::string shape_text(const std::vector<std::size_t>& shape) {
  return fmt::format("[{}]", fmt::join(shape, "]["));
}

class AttributeReader {
 public:
  AttributeReader(const std::filesystem::path& file, hid_t object, std::string object_path)
      : file_(file), object_(object), object_path_(std::move(object_path)) {}

  bool has(const char* name) const { return H5Aexists(object_, name) > 0; }

  std::string text(const char* name) const {
    const Handle attribute = open(name);
    const Handle type(H5Aget_type(attribute.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_STRING) fail(name, "is not a string");
    if (H5Tis_variable_str(type.get()) > 0) {
      const Handle memory_type(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(memory_type.get(), H5T_VARIABLE);
      char* buffer = nullptr;
      if (H5Aread(attribute.get(), memory_type.get(), &buffer) < 0 || buffer == nullptr)
        fail(name, "cannot be read");
      std::string value(buffer);
      H5free_memory(buffer);
      return value;
    }
    std::string value(H5Tget_size(type.get()), '\0');
    if (H5Aread(attribute.get(), type.get(), value.data()) < 0) fail(name, "cannot be read");
    // Fixed-length strings are padded with NULs or spaces depending on the writer.
    value.erase(value.find_last_not_of(std::string("\0 ", 2)) + 1);
    return value;
  }

  double real(const char* name) const {
    double value = 0.0;
    read_number(name, H5T_NATIVE_DOUBLE, &value);
    return value;
  }

  std::int64_t integer(const char* name) const {
    std::int64_t value = 0;
    read_number(name, H5T_NATIVE_INT64, &value);
    return value;
  }

 private:
  Handle open(const char* name) const {
    if (!has(name)) fail(name, "is missing");
    return Handle(H5Aopen(object_, name, H5P_DEFAULT), H5Aclose);
  }

  void read_number(const char* name, hid_t memory_type, void* value) const {
    const Handle attribute = open(name);
    const Handle space(H5Aget_space(attribute.get()), H5Sclose);
    if (H5Sget_simple_extent_npoints(space.get()) != 1) fail(name, "is not a single value");
    const Handle type(H5Aget_type(attribute.get()), H5Tclose);
    const H5T_class_t type_class = H5Tget_class(type.get());
    if (type_class != H5T_INTEGER && type_class != H5T_FLOAT) fail(name, "is not a number");
    if (H5Aread(attribute.get(), memory_type, value) < 0) fail(name, "cannot be read");
  }

  [[noreturn]] void fail(const char* name, const char* problem) const {
    throw InputError(file_, fmt::format("attribute {} {} {}", object_path_, name, problem));
  }

  const std::filesystem::path& file_;
  hid_t object_;
  std::string object_path_;
};

constexpr const char* particles_group = "/particles/all";

}  // namespace

double wrap(double coordinate, double length) {
  const double wrapped = coordinate - length * std::floor(coordinate / length);
  // Rounding can map a tiny negative coordinate onto exactly `length`.
  return wrapped < length ? wrapped : 0.0;
}

Trajectory::Trajectory(const std::filesystem::path& path) : path_(path) {
  // The library's own error stack would print many lines per failure; failures are reported
  // through InputError instead.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);

  if (!std::filesystem::exists(path)) throw InputError(path, "no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path, "not an HDF5 file");
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) throw InputError(path, "cannot be opened as HDF5");

  try {
    if (!path_exists(file_, "/parameters")) throw InputError(path, "missing group /parameters");
    const Handle group(H5Gopen2(file_, "/parameters", H5P_DEFAULT), H5Gclose);
    const AttributeReader attributes(path, group.get(), "/parameters");
    // Checked first: a truncated run may lack anything else, and this is the real cause.
    if (attributes.integer("complete") != 1)
      throw InputError(path,
                       "incomplete trajectory (/parameters attribute complete != 1): the run was "
                       "interrupted or is still writing; resume or rerun it");
    parameters_.scene = attributes.text("scene");
    parameters_.version = attributes.text("version");
    parameters_.flow = attributes.text("flow");
    parameters_.engine = attributes.text("engine");
    parameters_.seed = attributes.integer("seed");
    parameters_.N = attributes.integer("N");
    parameters_.shear_rate = attributes.real("shear_rate");
    parameters_.phi = attributes.real("phi");
    if (parameters_.flow == "concave") {
      parameters_.g = attributes.real("g");
      parameters_.wall_velocity = attributes.real("wall_velocity");
      parameters_.wall_thickness = attributes.real("wall_thickness");
      parameters_.flow_height = attributes.real("flow_height");
      parameters_.layer_thickness = attributes.real("layer_thickness");
    }

    const std::string edges_path = std::string(particles_group) + "/box/edges";
    if (!path_exists(file_, edges_path)) throw InputError(path, "missing dataset " + edges_path);
    const Handle edges(H5Dopen2(file_, edges_path.c_str(), H5P_DEFAULT), H5Dclose);
    if (dataset_shape(edges.get()) != std::vector<std::size_t>{3})
      throw InputError(path, fmt::format("dataset {} has shape {}, expected [3]", edges_path,
                                         shape_text(dataset_shape(edges.get()))));
    H5Dread(edges.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, box_.data());
    if (!(box_.minCoeff() > 0.0))
      throw InputError(path, fmt::format("dataset {} holds non-positive edges", edges_path));

    // The position time axis defines the frames; every other element is checked against it.
    const std::string time_path = std::string(particles_group) + "/position/time";
    if (!path_exists(file_, time_path)) throw InputError(path, "missing dataset " + time_path);
    const Handle time(H5Dopen2(file_, time_path.c_str(), H5P_DEFAULT), H5Dclose);
    const std::vector<std::size_t> time_shape = dataset_shape(time.get());
    if (time_shape.size() != 1)
      throw InputError(path, fmt::format("dataset {} has shape {}, expected [F]", time_path,
                                         shape_text(time_shape)));
    time_.resize(time_shape[0]);
    H5Dread(time.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, time_.data());
    if (time_.size() < 2)
      throw InputError(path, fmt::format("{} holds {} frame(s), at least 2 are needed", time_path,
                                         time_.size()));
    if (parameters_.N <= 0)
      throw InputError(path,
                       fmt::format("/parameters attribute N = {} is not positive", parameters_.N));
    particles_ = static_cast<std::size_t>(parameters_.N);

    // Lags are counted in frames, which is only meaningful for equally spaced frames.
    frame_interval_ = window_time() / static_cast<double>(time_.size() - 1);
    if (!(frame_interval_ > 0.0))
      throw InputError(path, fmt::format("{} is not increasing", time_path));
    for (std::size_t f = 1; f < time_.size(); ++f) {
      const double interval = time_[f] - time_[f - 1];
      if (std::abs(interval - frame_interval_) > 1e-6 * frame_interval_)
        throw InputError(path, fmt::format("frames are not equally spaced: {} between frames {} "
                                           "and {}, mean interval {}",
                                           interval, f - 1, f, frame_interval_));
    }
  } catch (...) {
    H5Fclose(file_);
    throw;
  }
}

Trajectory::~Trajectory() { H5Fclose(file_); }

std::int64_t Trajectory::open_series(const std::string& path,
                                     const std::vector<std::size_t>& trailing) const {
  const std::string value_path = path + "/value";
  if (!path_exists(file_, value_path)) throw InputError(path_, "missing dataset " + value_path);
  const hid_t dataset = H5Dopen2(file_, value_path.c_str(), H5P_DEFAULT);
  if (dataset < 0) throw InputError(path_, "cannot open dataset " + value_path);
  std::vector<std::size_t> expected{frames()};
  expected.insert(expected.end(), trailing.begin(), trailing.end());
  const std::vector<std::size_t> shape = dataset_shape(dataset);
  if (shape != expected) {
    H5Dclose(dataset);
    throw InputError(path_,
                     fmt::format("dataset {} has shape {}, expected {} ({} frames)", value_path,
                                 shape_text(shape), shape_text(expected), frames()));
  }
  return dataset;
}

ParticleVectors Trajectory::frame_vectors(std::string_view element, std::size_t frame) const {
  const std::string path = fmt::format("{}/{}", particles_group, element);
  const Handle dataset(open_series(path, {particles_, 3}), H5Dclose);
  const Handle file_space(H5Dget_space(dataset.get()), H5Sclose);
  const hsize_t start[3] = {frame, 0, 0};
  const hsize_t count[3] = {1, particles_, 3};
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hsize_t memory_dims[2] = {particles_, 3};
  const Handle memory_space(H5Screate_simple(2, memory_dims, nullptr), H5Sclose);
  ParticleVectors vectors(particles_, 3);
  if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, memory_space.get(), file_space.get(), H5P_DEFAULT,
              vectors.data()) < 0)
    throw InputError(path_, fmt::format("cannot read frame {} of {}/value", frame, path));
  return vectors;
}

FrameSeries Trajectory::vector_component(std::string_view element, int axis) const {
  const std::string path = fmt::format("{}/{}", particles_group, element);
  const Handle dataset(open_series(path, {particles_, 3}), H5Dclose);
  const Handle file_space(H5Dget_space(dataset.get()), H5Sclose);
  const hsize_t start[3] = {0, 0, static_cast<hsize_t>(axis)};
  const hsize_t count[3] = {frames(), particles_, 1};
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hsize_t memory_dims[2] = {frames(), particles_};
  const Handle memory_space(H5Screate_simple(2, memory_dims, nullptr), H5Sclose);
  FrameSeries series(frames(), particles_);
  if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, memory_space.get(), file_space.get(), H5P_DEFAULT,
              series.data()) < 0)
    throw InputError(path_, fmt::format("cannot read {}/value", path));
  return series;
}

FrameSeries Trajectory::scalar_series(std::string_view element) const {
  const std::string path = fmt::format("{}/{}", particles_group, element);
  const Handle dataset(open_series(path, {particles_}), H5Dclose);
  FrameSeries series(frames(), particles_);
  if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, series.data()) < 0)
    throw InputError(path_, fmt::format("cannot read {}/value", path));
  return series;
}

std::vector<double> Trajectory::observable(std::string_view name) const {
  const std::string path = fmt::format("/observables/{}", name);
  const Handle dataset(open_series(path, {}), H5Dclose);
  std::vector<double> values(frames());
  if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw InputError(path_, fmt::format("cannot read {}/value", path));
  return values;
}

std::vector<Eigen::Matrix3d> Trajectory::observable_tensor(std::string_view name) const {
  const std::string path = fmt::format("/observables/{}", name);
  const Handle dataset(open_series(path, {3, 3}), H5Dclose);
  std::vector<double> values(9 * frames());
  if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw InputError(path_, fmt::format("cannot read {}/value", path));
  std::vector<Eigen::Matrix3d> tensors(frames());
  for (std::size_t f = 0; f < frames(); ++f)
    tensors[f] = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(&values[9 * f]);
  return tensors;
}

std::vector<std::vector<Eigen::Matrix3d>> Trajectory::observable_layer_tensors(
    std::string_view name, std::size_t layers) const {
  const std::string path = fmt::format("/observables/{}", name);
  const Handle dataset(open_series(path, {layers, 3, 3}), H5Dclose);
  std::vector<double> values(9 * layers * frames());
  if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw InputError(path_, fmt::format("cannot read {}/value", path));
  std::vector<std::vector<Eigen::Matrix3d>> tensors(frames(),
                                                    std::vector<Eigen::Matrix3d>(layers));
  for (std::size_t f = 0; f < frames(); ++f)
    for (std::size_t l = 0; l < layers; ++l)
      tensors[f][l] = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
          &values[9 * (f * layers + l)]);
  return tensors;
}

std::int64_t Trajectory::open_particle_dataset(std::string_view element) const {
  const std::string path = fmt::format("{}/{}", particles_group, element);
  if (!path_exists(file_, path)) throw InputError(path_, "missing dataset " + path);
  const hid_t dataset = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
  if (dataset < 0) throw InputError(path_, "cannot open dataset " + path);
  const std::vector<std::size_t> shape = dataset_shape(dataset);
  if (shape != std::vector<std::size_t>{particles_}) {
    H5Dclose(dataset);
    throw InputError(path_, fmt::format("dataset {} has shape {}, expected [{}] (N)", path,
                                        shape_text(shape), particles_));
  }
  return dataset;
}

std::vector<std::int64_t> Trajectory::particle_integers(std::string_view element) const {
  const Handle dataset(open_particle_dataset(element), H5Dclose);
  std::vector<std::int64_t> values(particles_);
  if (H5Dread(dataset.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw InputError(path_, fmt::format("cannot read {}/{}", particles_group, element));
  return values;
}

std::vector<double> Trajectory::particle_reals(std::string_view element) const {
  const Handle dataset(open_particle_dataset(element), H5Dclose);
  std::vector<double> values(particles_);
  if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw InputError(path_, fmt::format("cannot read {}/{}", particles_group, element));
  return values;
}

}  // namespace granular_analysis
