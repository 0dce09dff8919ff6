#include "granular_trajectory/checked_reader.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "granular_trajectory/hdf5_util.hpp"
#include "granular_trajectory/input_error.hpp"

namespace granular::h5md {

namespace {

using hdf5::Handle;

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

constexpr std::uint64_t saturated = std::numeric_limits<std::uint64_t>::max();

// a * b, or `saturated` when the product does not fit.
std::uint64_t saturating_product(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > saturated / a) return saturated;
  return a * b;
}

std::uint64_t elements_of(const std::vector<std::size_t>& shape) {
  std::uint64_t elements = 1;
  for (const std::size_t d : shape) elements = saturating_product(elements, d);
  return elements;
}

std::string bytes_text(std::uint64_t bytes) {
  if (bytes == saturated) return "more than 2^64 bytes";
  const auto b = static_cast<double>(bytes);
  if (b >= 1e9) return fmt::format("{:.3g} GB", b / 1e9);
  if (b >= 1e6) return fmt::format("{:.3g} MB", b / 1e6);
  if (b >= 1e3) return fmt::format("{:.3g} kB", b / 1e3);
  return fmt::format("{} bytes", bytes);
}

std::uint64_t physical_memory() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page_size > 0)
    return saturating_product(static_cast<std::uint64_t>(pages),
                              static_cast<std::uint64_t>(page_size));
  return std::uint64_t{1} << 40;
}

// Index of the first value that is not finite, or `count`. Blocks without one are scanned
// without branching, so that the check costs little next to the read.
std::size_t first_not_finite(const double* values, std::size_t count) {
  constexpr std::size_t block = 4096;
  for (std::size_t begin = 0; begin < count; begin += block) {
    const std::size_t end = std::min(count, begin + block);
    bool finite = true;
    for (std::size_t k = begin; k < end; ++k) finite &= std::isfinite(values[k]);
    if (!finite)
      for (std::size_t k = begin; k < end; ++k)
        if (!std::isfinite(values[k])) return k;
  }
  return count;
}

// A (frame, particle) table read from the file: refused at its first value that is not finite.
void refuse_not_finite_series(const std::filesystem::path& file, const std::string& value_path,
                              const double* values, std::size_t frames, std::size_t particles) {
  const std::size_t count = frames * particles;
  if (const std::size_t k = first_not_finite(values, count); k < count)
    throw InputError(file, fmt::format("{}: frame {}, particle {}: not finite ({})", value_path,
                                       k / particles, k % particles, values[k]));
}

const char* tensor_component(std::size_t k) {
  static constexpr const char* names[9] = {"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"};
  return names[k];
}

// One frame [N][3] of a per-particle vector dataset.
bool read_frame(hid_t dataset, std::size_t frame, std::size_t particles, double* out) {
  const Handle file_space(H5Dget_space(dataset), H5Sclose);
  const hsize_t start[3] = {frame, 0, 0};
  const hsize_t count[3] = {1, particles, 3};
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hsize_t memory_dims[2] = {particles, 3};
  const Handle memory_space(H5Screate_simple(2, memory_dims, nullptr), H5Sclose);
  return H5Dread(dataset, H5T_NATIVE_DOUBLE, memory_space.get(), file_space.get(), H5P_DEFAULT,
                 out) >= 0;
}

// True when every row of the [N][3] frame equals the first one.
bool all_at_one_point(const double* r, std::size_t particles) {
  if (particles < 2) return false;
  for (std::size_t i = 1; i < particles; ++i)
    if (r[3 * i] != r[0] || r[3 * i + 1] != r[1] || r[3 * i + 2] != r[2]) return false;
  return true;
}

[[noreturn]] void refuse_degenerate(const std::filesystem::path& file, const std::string& dataset,
                                    std::size_t frame, const double* r) {
  throw InputError(file, fmt::format("{}: frame {}: every particle is at the same position ({}, "
                                     "{}, {}); degenerate frame",
                                     dataset, frame, r[0], r[1], r[2]));
}

}  // namespace

CheckedReader::CheckedReader(const std::filesystem::path& path)
    : path_(path), memory_limit_(physical_memory()) {
  hdf5::quiet_error_stack();  // failures are reported through InputError

  if (!std::filesystem::exists(path)) throw InputError(path, "no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path, "not an HDF5 file");
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) throw InputError(path, "cannot be opened as HDF5");

  try {
    if (!hdf5::exists(file_, "/parameters")) throw InputError(path, "missing group /parameters");
    const Handle group(H5Gopen2(file_, "/parameters", H5P_DEFAULT), H5Gclose);
    const AttributeReader attributes(path, group.get(), "/parameters");
    // Checked first: a truncated run may lack anything else, and this is the real cause.
    if (attributes.integer("complete") != 1)
      throw InputError(path,
                       "incomplete trajectory (/parameters attribute complete != 1): the run was "
                       "interrupted or is still writing; resume or rerun it");
    run_.scene_toml = attributes.text("scene");
    run_.version = attributes.text("version");
    run_.flow = attributes.text("flow");
    run_.engine = attributes.text("engine");
    run_.seed = attributes.integer("seed");
    const std::int64_t N = attributes.integer("N");
    run_.shear_rate = attributes.real("shear_rate");
    run_.phi = attributes.real("phi");
    const auto require_finite = [&](const char* name, double value) {
      if (!std::isfinite(value))
        throw InputError(path,
                         fmt::format("/parameters attribute {} = {} is not finite", name, value));
    };
    require_finite("shear_rate", run_.shear_rate);
    if (!(run_.phi > 0.0 && run_.phi < 1.0))
      throw InputError(path, fmt::format("/parameters attribute phi = {} is not in (0, 1)",
                                         run_.phi));
    // Not used by the analyses, so optional; checked when present.
    if (attributes.has("dt")) {
      const double dt = attributes.real("dt");
      require_finite("dt", dt);
      run_.dt = dt;
      if (!(dt > 0.0))
        throw InputError(path, fmt::format("/parameters attribute dt = {} is not positive", dt));
    }
    if (run_.flow == "concave") {
      run_.g = attributes.real("g");
      run_.wall_velocity = attributes.real("wall_velocity");
      run_.wall_thickness = attributes.real("wall_thickness");
      run_.flow_height = attributes.real("flow_height");
      run_.layer_thickness = attributes.real("layer_thickness");
      require_finite("g", run_.g);
      require_finite("wall_velocity", run_.wall_velocity);
      require_finite("wall_thickness", run_.wall_thickness);
      require_finite("flow_height", run_.flow_height);
      require_finite("layer_thickness", run_.layer_thickness);
    }

    const std::string edges_path = std::string(particles_group) + "/box/edges";
    if (!hdf5::exists(file_, edges_path)) throw InputError(path, "missing dataset " + edges_path);
    const Handle edges(H5Dopen2(file_, edges_path.c_str(), H5P_DEFAULT), H5Dclose);
    if (dataset_shape(edges.get()) != std::vector<std::size_t>{3})
      throw InputError(path, fmt::format("dataset {} has shape {}, expected [3]", edges_path,
                                         shape_text(dataset_shape(edges.get()))));
    check_stored(edges.get(), edges_path, {3});
    if (H5Dread(edges.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, run_.box.data()) < 0)
      throw InputError(path, "cannot read " + edges_path);
    for (int a = 0; a < 3; ++a) {
      const char axis = "xyz"[a];
      if (!std::isfinite(run_.box[a]))
        throw InputError(path, fmt::format("{}: edge {} = {} is not finite", edges_path, axis,
                                           run_.box[a]));
      if (!(run_.box[a] > 0.0))
        throw InputError(path, fmt::format("{}: edge {} = {} is not positive", edges_path, axis,
                                           run_.box[a]));
    }

    // The position time axis defines the frames; every other element is checked against it.
    const std::string time_path = std::string(particles_group) + "/position/time";
    if (!hdf5::exists(file_, time_path)) throw InputError(path, "missing dataset " + time_path);
    const Handle time(H5Dopen2(file_, time_path.c_str(), H5P_DEFAULT), H5Dclose);
    const std::vector<std::size_t> time_shape = dataset_shape(time.get());
    if (time_shape.size() != 1)
      throw InputError(path, fmt::format("dataset {} has shape {}, expected [F]", time_path,
                                         shape_text(time_shape)));
    check_stored(time.get(), time_path, time_shape);
    check_allocation(time_path, time_shape[0], sizeof(double));
    time_.resize(time_shape[0]);
    if (H5Dread(time.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, time_.data()) < 0)
      throw InputError(path, "cannot read " + time_path);
    if (time_.size() < 2)
      throw InputError(path, fmt::format("{} holds {} frame(s), at least 2 are needed", time_path,
                                         time_.size()));
    if (const std::size_t f = first_not_finite(time_.data(), time_.size()); f < time_.size())
      throw InputError(path, fmt::format("{}: frame {}: not finite ({})", time_path, f, time_[f]));
    for (std::size_t f = 1; f < time_.size(); ++f)
      if (!(time_[f] > time_[f - 1]))
        throw InputError(path, fmt::format("{}: frame {}: time {} is not after the time {} of "
                                           "frame {}; the time axis must increase",
                                           time_path, f, time_[f], time_[f - 1], f - 1));
    if (N <= 0)
      throw InputError(path, fmt::format("/parameters attribute N = {} is not positive", N));
    particles_ = static_cast<std::size_t>(N);

    // Lags are counted in frames, which is only meaningful for equally spaced frames.
    frame_interval_ = window_time() / static_cast<double>(time_.size() - 1);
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

CheckedReader::~CheckedReader() { H5Fclose(file_); }

void CheckedReader::check_stored(std::int64_t dataset, const std::string& path,
                              const std::vector<std::size_t>& shape) const {
  if (stored_.contains(path)) return;
  const Handle type(H5Dget_type(dataset), H5Tclose);
  const std::uint64_t element_size = H5Tget_size(type.get());
  const std::uint64_t declared = saturating_product(elements_of(shape), element_size);
  std::uint64_t stored = H5Dget_storage_size(dataset);
  const Handle properties(H5Dget_create_plist(dataset), H5Pclose);
  if (H5Pget_layout(properties.get()) == H5D_CHUNKED && H5Pget_nfilters(properties.get()) > 0) {
    // Compressed chunks store less than they hold: count the stored chunks instead.
    std::vector<hsize_t> chunk(shape.size(), 1);
    H5Pget_chunk(properties.get(), static_cast<int>(chunk.size()), chunk.data());
    const Handle space(H5Dget_space(dataset), H5Sclose);
    hsize_t chunks = 0;
    if (H5Dget_num_chunks(dataset, space.get(), &chunks) < 0) chunks = 0;
    const std::vector<std::size_t> chunk_shape(chunk.begin(), chunk.end());
    stored = saturating_product(saturating_product(chunks, elements_of(chunk_shape)), element_size);
  }
  if (stored < declared)
    throw InputError(path_, fmt::format("{}: declares shape {} ({}) but stores {}; the data is "
                                        "missing (truncated or never written)",
                                        path, shape_text(shape), bytes_text(declared),
                                        bytes_text(stored)));
  stored_.insert(path);
}

void CheckedReader::check_allocation(const std::string& path, std::uint64_t elements,
                                  std::uint64_t element_size) const {
  const std::uint64_t bytes = saturating_product(elements, element_size);
  if (bytes > memory_limit_)
    throw InputError(path_, fmt::format("{}: reading it needs {} of memory, more than the limit "
                                        "of {}",
                                        path, bytes_text(bytes), bytes_text(memory_limit_)));
}

std::int64_t CheckedReader::open_series(const std::string& path,
                                     const std::vector<std::size_t>& trailing) const {
  const std::string value_path = path + "/value";
  if (!hdf5::exists(file_, value_path)) throw InputError(path_, "missing dataset " + value_path);
  const hid_t dataset = H5Dopen2(file_, value_path.c_str(), H5P_DEFAULT);
  if (dataset < 0) throw InputError(path_, "cannot open dataset " + value_path);
  std::vector<std::size_t> expected{frames()};
  expected.insert(expected.end(), trailing.begin(), trailing.end());
  const std::vector<std::size_t> shape = dataset_shape(dataset);
  try {
    if (shape != expected)
      throw InputError(path_,
                       fmt::format("dataset {} has shape {}, expected {} ({} frames)", value_path,
                                   shape_text(shape), shape_text(expected), frames()));
    check_stored(dataset, value_path, shape);
  } catch (...) {
    H5Dclose(dataset);
    throw;
  }
  return dataset;
}

void CheckedReader::frame_vectors(std::string_view element, std::size_t frame, const Buffer& out) const {
  const std::string path = fmt::format("{}/{}", particles_group, element);
  const std::string value_path = path + "/value";
  const Handle dataset(open_series(path, {particles_, 3}), H5Dclose);
  check_allocation(value_path, saturating_product(particles_, 3), sizeof(double));
  double* vectors = out(particles_, 3);
  if (!read_frame(dataset.get(), frame, particles_, vectors))
    throw InputError(path_, fmt::format("cannot read frame {} of {}", frame, value_path));
  const std::size_t count = 3 * particles_;
  if (const std::size_t k = first_not_finite(vectors, count); k < count)
    throw InputError(path_, fmt::format("{}: frame {}, particle {}: not finite ({})", value_path,
                                        frame, k / 3, vectors[k]));
  if (element == "position" && all_at_one_point(vectors, particles_))
    refuse_degenerate(path_, value_path, frame, vectors);
}

void CheckedReader::vector_component(std::string_view element, int axis, const Buffer& out) const {
  const std::string path = fmt::format("{}/{}", particles_group, element);
  const std::string value_path = path + "/value";
  const Handle dataset(open_series(path, {particles_, 3}), H5Dclose);
  check_allocation(value_path, saturating_product(frames(), particles_), sizeof(double));
  const Handle file_space(H5Dget_space(dataset.get()), H5Sclose);
  const hsize_t start[3] = {0, 0, static_cast<hsize_t>(axis)};
  const hsize_t count[3] = {frames(), particles_, 1};
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hsize_t memory_dims[2] = {frames(), particles_};
  const Handle memory_space(H5Screate_simple(2, memory_dims, nullptr), H5Sclose);
  double* series = out(frames(), particles_);
  if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, memory_space.get(), file_space.get(), H5P_DEFAULT,
              series) < 0)
    throw InputError(path_, fmt::format("cannot read {}", value_path));
  refuse_not_finite_series(path_, value_path, series, frames(), particles_);
  if (element == "position" && particles_ >= 2) {
    // One component alike for every particle is only a candidate: the frame is degenerate when
    // the other two are alike as well.
    std::vector<double> frame_positions;
    for (std::size_t f = 0; f < frames(); ++f) {
      const double* row = series + f * particles_;
      if (!std::all_of(row + 1, row + particles_, [&](double v) { return v == row[0]; })) continue;
      frame_positions.resize(3 * particles_);
      if (!read_frame(dataset.get(), f, particles_, frame_positions.data()))
        throw InputError(path_, fmt::format("cannot read frame {} of {}", f, value_path));
      if (all_at_one_point(frame_positions.data(), particles_))
        refuse_degenerate(path_, value_path, f, frame_positions.data());
    }
  }
}

void CheckedReader::scalar_series(std::string_view element, const Buffer& out) const {
  const std::string path = fmt::format("{}/{}", particles_group, element);
  const std::string value_path = path + "/value";
  const Handle dataset(open_series(path, {particles_}), H5Dclose);
  check_allocation(value_path, saturating_product(frames(), particles_), sizeof(double));
  double* series = out(frames(), particles_);
  if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, series) < 0)
    throw InputError(path_, fmt::format("cannot read {}", value_path));
  refuse_not_finite_series(path_, value_path, series, frames(), particles_);
}

std::vector<double> CheckedReader::observable(std::string_view name) const {
  const std::string path = fmt::format("/observables/{}", name);
  const std::string value_path = path + "/value";
  const Handle dataset(open_series(path, {}), H5Dclose);
  check_allocation(value_path, frames(), sizeof(double));
  std::vector<double> values(frames());
  if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw InputError(path_, fmt::format("cannot read {}", value_path));
  if (const std::size_t f = first_not_finite(values.data(), values.size()); f < values.size())
    throw InputError(path_,
                     fmt::format("{}: frame {}: not finite ({})", value_path, f, values[f]));
  return values;
}

std::vector<double> CheckedReader::observable_tensor(std::string_view name) const {
  const std::string path = fmt::format("/observables/{}", name);
  const std::string value_path = path + "/value";
  const Handle dataset(open_series(path, {3, 3}), H5Dclose);
  // The raw values and the caller's tensors.
  check_allocation(value_path, saturating_product(18, frames()), sizeof(double));
  std::vector<double> values(9 * frames());
  if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw InputError(path_, fmt::format("cannot read {}", value_path));
  if (const std::size_t k = first_not_finite(values.data(), values.size()); k < values.size())
    throw InputError(path_, fmt::format("{}: frame {}, component {}: not finite ({})", value_path,
                                        k / 9, tensor_component(k % 9), values[k]));
  return values;
}

std::vector<double> CheckedReader::observable_layer_tensors(std::string_view name, std::size_t layers) const {
  const std::string path = fmt::format("/observables/{}", name);
  const std::string value_path = path + "/value";
  const Handle dataset(open_series(path, {layers, 3, 3}), H5Dclose);
  check_allocation(value_path, saturating_product(saturating_product(18, layers), frames()),
                   sizeof(double));
  std::vector<double> values(9 * layers * frames());
  if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw InputError(path_, fmt::format("cannot read {}", value_path));
  if (const std::size_t k = first_not_finite(values.data(), values.size()); k < values.size())
    throw InputError(path_, fmt::format("{}: frame {}, layer {}, component {}: not finite ({})",
                                        value_path, k / (9 * layers), k / 9 % layers,
                                        tensor_component(k % 9), values[k]));
  return values;
}

std::int64_t CheckedReader::open_particle_dataset(std::string_view element) const {
  const std::string path = fmt::format("{}/{}", particles_group, element);
  if (!hdf5::exists(file_, path)) throw InputError(path_, "missing dataset " + path);
  const hid_t dataset = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
  if (dataset < 0) throw InputError(path_, "cannot open dataset " + path);
  const std::vector<std::size_t> shape = dataset_shape(dataset);
  try {
    if (shape != std::vector<std::size_t>{particles_})
      throw InputError(path_, fmt::format("dataset {} has shape {}, expected [{}] (N)", path,
                                          shape_text(shape), particles_));
    check_stored(dataset, path, shape);
    check_allocation(path, particles_, sizeof(double));
  } catch (...) {
    H5Dclose(dataset);
    throw;
  }
  return dataset;
}

std::vector<std::int64_t> CheckedReader::particle_integers(std::string_view element) const {
  const Handle dataset(open_particle_dataset(element), H5Dclose);
  std::vector<std::int64_t> values(particles_);
  if (H5Dread(dataset.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw InputError(path_, fmt::format("cannot read {}/{}", particles_group, element));
  if (element == "species")
    for (std::size_t i = 0; i < particles_; ++i)
      if (values[i] < 0 || values[i] > 2)
        throw InputError(path_, fmt::format("{}/species: particle {}: species {}, expected 0 "
                                            "(flowing), 1 (bottom wall) or 2 (top wall)",
                                            particles_group, i, values[i]));
  return values;
}

std::vector<double> CheckedReader::particle_reals(std::string_view element) const {
  const Handle dataset(open_particle_dataset(element), H5Dclose);
  std::vector<double> values(particles_);
  if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw InputError(path_, fmt::format("cannot read {}/{}", particles_group, element));
  if (const std::size_t i = first_not_finite(values.data(), values.size()); i < values.size())
    throw InputError(path_, fmt::format("{}/{}: particle {}: not finite ({})", particles_group,
                                        element, i, values[i]));
  if (element == "mass" || element == "diameter")
    for (std::size_t i = 0; i < particles_; ++i)
      if (!(values[i] > 0.0))
        throw InputError(path_, fmt::format("{}/{}: particle {}: not positive ({})",
                                            particles_group, element, i, values[i]));
  return values;
}

}  // namespace granular::h5md
