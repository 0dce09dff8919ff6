#include "granular_trajectory/checked_reader.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <utility>

#include "granular_trajectory/folder_lock.hpp"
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

  // An integer attribute stored as a real (1.5 for complete) is refused, not truncated.
  std::int64_t integer(const char* name) const {
    {
      const Handle attribute = open(name);
      const Handle type(H5Aget_type(attribute.get()), H5Tclose);
      if (H5Tget_class(type.get()) == H5T_FLOAT) {
        const double value = real(name);
        throw InputError(file_, fmt::format("attribute {} {} = {} is stored as a real number, not an integer",
                                            object_path_, name, value));
      }
    }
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

// One frame [N][3] of a per-particle vector dataset; "" or why the read failed (taken from the
// library's error stack before any other call clears it).
std::string read_frame(hid_t dataset, std::size_t frame, std::size_t particles, double* out) {
  const Handle file_space(H5Dget_space(dataset), H5Sclose);
  const hsize_t start[3] = {frame, 0, 0};
  const hsize_t count[3] = {1, particles, 3};
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hsize_t memory_dims[2] = {particles, 3};
  const Handle memory_space(H5Screate_simple(2, memory_dims, nullptr), H5Sclose);
  if (H5Dread(dataset, H5T_NATIVE_DOUBLE, memory_space.get(), file_space.get(), H5P_DEFAULT, out) < 0)
    return hdf5::failure_cause();
  return "";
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

const char* class_name(H5T_class_t c) {
  switch (c) {
    case H5T_INTEGER:
      return "integer";
    case H5T_FLOAT:
      return "floating-point";
    case H5T_STRING:
      return "string";
    default:
      return "non-numeric";
  }
}

// The groups directly under `group` (the observables).
std::vector<std::string> child_names(hid_t file, const char* group) {
  std::vector<std::string> names;
  if (!hdf5::exists(file, group)) return names;
  const Handle g(H5Gopen2(file, group, H5P_DEFAULT), H5Gclose);
  if (g.get() < 0) return names;
#if H5_VERSION_GE(1, 12, 0)
  H5Literate2(
      g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info2_t*, void* data) -> herr_t {
#else
  H5Literate(
      g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
#endif
        static_cast<std::vector<std::string>*>(data)->emplace_back(name);
        return 0;
      },
      &names);
  return names;
}

// Observables an engine may leave without a value (NaN): the energy budget, which LAMMPS does
// not report (lammps/README.md).
bool budget_observable(std::string_view name) {
  return name == "elastic_energy" || name == "work_shear" || name == "work_walls" ||
         name == "dissipated_normal" || name == "dissipated_tangential" || name == "dissipated_sliding";
}

// How far a coordinate may move between two frames `interval` apart when no particle is faster
// than `speed` at either frame: four times that (the speed between frames is not recorded) and
// one diameter.
double largest_move(double interval, double speed) { return 4.0 * interval * speed + 1.0; }

}  // namespace

CheckedReader::CheckedReader(const std::filesystem::path& path)
    : path_(path), memory_limit_(physical_memory()) {
  hdf5::quiet_error_stack();  // failures are reported through InputError

  if (!std::filesystem::exists(path)) throw InputError(path, "no such file");
  if (std::filesystem::is_directory(path)) throw InputError(path, "is a folder, not a trajectory file");
  // A run still writing the file holds its folder: say so rather than call the file damaged.
  const std::optional<FolderHolder> writer =
      folder_holder(path.parent_path().empty() ? "." : path.parent_path());
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    if (writer)
      throw InputError(path,
                       "is being written by another process (" + writer->text() + "); wait for it to end");
    throw InputError(path, "not an HDF5 file");
  }
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) {
    if (writer)
      throw InputError(path,
                       "is being written by another process (" + writer->text() + "); wait for it to end");
    throw InputError(path, "cannot be opened as HDF5 (" + hdf5::failure_cause() + ")");
  }

  try {
    if (!hdf5::exists(file_, "/parameters")) throw InputError(path, "missing group /parameters");
    const Handle group(H5Gopen2(file_, "/parameters", H5P_DEFAULT), H5Gclose);
    const AttributeReader attributes(path, group.get(), "/parameters");
    // Checked first: a truncated run may lack anything else, and this is the real cause.
    const std::int64_t complete = attributes.integer("complete");
    if (complete != 0 && complete != 1)
      throw InputError(path, fmt::format("/parameters attribute complete = {} is not 0 or 1", complete));
    if (complete != 1)
      throw InputError(path,
                       writer ? "incomplete trajectory (/parameters attribute complete = 0): it is still "
                                "being written by " +
                                    writer->text() + "; wait for it to end"
                              : std::string("incomplete trajectory (/parameters attribute complete = 0): the "
                                            "run was interrupted; continue it with granular-sim run ... "
                                            "--resume, or rerun it"));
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
    check_class(edges.get(), edges_path, H5T_FLOAT);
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
    check_class(time.get(), time_path, H5T_FLOAT);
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
    validate_particles();
    validate_time_axes();
    validate_observables();
    validate_frames();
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
    check_class(dataset, value_path, H5T_FLOAT);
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
  if (const std::string why = read_frame(dataset.get(), frame, particles_, vectors); !why.empty())
    throw InputError(path_, fmt::format("cannot read frame {} of {}: {}", frame, value_path, why));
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
      if (const std::string why = read_frame(dataset.get(), f, particles_, frame_positions.data());
          !why.empty())
        throw InputError(path_, fmt::format("cannot read frame {} of {}: {}", f, value_path, why));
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
    check_class(dataset, path, element == "id" || element == "species" ? H5T_INTEGER : H5T_FLOAT);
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

void CheckedReader::check_class(std::int64_t dataset, const std::string& path, int expected) const {
  const Handle type(H5Dget_type(dataset), H5Tclose);
  const H5T_class_t c = H5Tget_class(type.get());
  if (c != static_cast<H5T_class_t>(expected))
    throw InputError(path_, fmt::format("dataset {} stores {} values, expected {} values", path,
                                        class_name(c), class_name(static_cast<H5T_class_t>(expected))));
}

void CheckedReader::validate_particles() {
  const std::size_t n = particles_;
  const std::vector<double> diameter = particle_reals("diameter");
  const std::vector<double> mass = particle_reals("mass");
  for (std::size_t i = 0; i < n; ++i) {
    const double d3 = diameter[i] * diameter[i] * diameter[i];
    if (!(std::abs(mass[i] - d3) <= 1e-6 * d3))
      throw InputError(path_,
                       fmt::format("{}/mass: particle {}: mass {} is not its diameter^3 = {} (the density "
                                   "6/pi of the package's units: a sphere of diameter d has mass d^3)",
                                   particles_group, i, mass[i], d3));
  }
  const std::vector<std::int64_t> id = particle_integers("id");
  std::vector<std::size_t> holder(n, n);
  for (std::size_t i = 0; i < n; ++i) {
    if (id[i] < 0 || id[i] >= static_cast<std::int64_t>(n))
      throw InputError(path_, fmt::format("{}/id: particle {}: id {} is outside [0, {}] (N = {})",
                                          particles_group, i, id[i], n - 1, n));
    const auto k = static_cast<std::size_t>(id[i]);
    if (holder[k] < n)
      throw InputError(path_, fmt::format("{}/id: particles {} and {} both have id {}; ids must be unique",
                                          particles_group, holder[k], i, id[i]));
    holder[k] = i;
  }
  const bool concave = run_.flow == "concave";
  if (concave || hdf5::exists(file_, std::string(particles_group) + "/species")) {
    const std::vector<std::int64_t> species = particle_integers("species");
    if (!concave)
      for (std::size_t i = 0; i < n; ++i)
        if (species[i] != 0)
          throw InputError(path_,
                           fmt::format("{}/species: particle {}: species {}, but a {} run has no walls "
                                       "(species 0 only)",
                                       particles_group, i, species[i], run_.flow));
  }
  double solid = 0.0;
  for (const double d : diameter) solid += std::numbers::pi / 6.0 * d * d * d;
  largest_diameter_ = *std::max_element(diameter.begin(), diameter.end());
  const double own = solid / (run_.box[0] * run_.box[1] * run_.box[2]);
  if (!(std::abs(run_.phi - own) <= 1e-6 * own))
    throw InputError(
        path_, fmt::format("/parameters attribute phi = {:.6g} is not the particles' own solid fraction "
                           "{:.6g} ({} spheres of {}/diameter in the box {} x {} x {})",
                           run_.phi, own, n, particles_group, run_.box[0], run_.box[1], run_.box[2]));
}

void CheckedReader::validate_time_axes() const {
  const std::size_t F = frames();
  const std::string axis = std::string(particles_group) + "/position";
  // One time-dependent element's step or time against the frame axis's.
  const auto read_axis = [&](const std::string& path, hid_t memory_type, int expected_class, void* out) {
    const Handle dataset(H5Dopen2(file_, path.c_str(), H5P_DEFAULT), H5Dclose);
    if (dataset.get() < 0) throw InputError(path_, "cannot open dataset " + path);
    const std::vector<std::size_t> shape = dataset_shape(dataset.get());
    if (shape != std::vector<std::size_t>{F})
      throw InputError(path_, fmt::format("dataset {} has shape {}, expected [{}] (the frames of {}/time)",
                                          path, shape_text(shape), F, axis));
    check_class(dataset.get(), path, expected_class);
    check_stored(dataset.get(), path, shape);
    if (H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
      throw InputError(path_, fmt::format("cannot read {}: {}", path, hdf5::failure_cause()));
  };
  std::vector<std::int64_t> steps(F);
  if (!hdf5::exists(file_, axis + "/step")) throw InputError(path_, "missing dataset " + axis + "/step");
  read_axis(axis + "/step", H5T_NATIVE_INT64, H5T_INTEGER, steps.data());
  for (std::size_t f = 1; f < F; ++f)
    if (!(steps[f] > steps[f - 1]))
      throw InputError(path_, fmt::format("{}/step: frame {}: step {} is not after the step {} of frame {}",
                                          axis, f, steps[f], steps[f - 1], f - 1));
  if (run_.dt > 0.0)
    for (std::size_t f = 0; f < F; ++f) {
      const double expected = static_cast<double>(steps[f]) * run_.dt;
      if (!(std::abs(time_[f] - expected) <= 1e-6 * std::max(std::abs(time_[f]), run_.dt)))
        throw InputError(
            path_, fmt::format("{}/time: frame {}: time {} is not its step {} times dt = {} ({})", axis, f,
                               time_[f], steps[f], run_.dt, expected));
    }
  std::vector<std::string> elements;
  for (const char* e :
       {"box/lees_edwards_offset", "position", "nonaffine_displacement", "velocity", "angular_velocity"})
    elements.push_back(std::string(particles_group) + "/" + e);
  for (const std::string& name : child_names(file_, "/observables"))
    elements.push_back("/observables/" + name);
  std::vector<std::int64_t> other_steps(F);
  std::vector<double> other_time(F);
  for (const std::string& element : elements) {
    if (!hdf5::exists(file_, element)) continue;  // reported by the read that needs it
    for (const char* leaf : {"/step", "/time"})
      if (!hdf5::exists(file_, element + leaf) && hdf5::exists(file_, element + "/value"))
        throw InputError(path_, "missing dataset " + element + leaf);
    if (element != axis && hdf5::exists(file_, element + "/time")) {
      read_axis(element + "/time", H5T_NATIVE_DOUBLE, H5T_FLOAT, other_time.data());
      for (std::size_t f = 0; f < F; ++f)
        if (other_time[f] != time_[f])
          throw InputError(path_,
                           fmt::format("{}/time: frame {}: time {} differs from the frame axis {}/time ({}); "
                                       "every element must share the frames",
                                       element, f, other_time[f], axis, time_[f]));
    }
    if (element != axis && hdf5::exists(file_, element + "/step")) {
      read_axis(element + "/step", H5T_NATIVE_INT64, H5T_INTEGER, other_steps.data());
      for (std::size_t f = 0; f < F; ++f)
        if (other_steps[f] != steps[f])
          throw InputError(path_,
                           fmt::format("{}/step: frame {}: step {} differs from the frame axis {}/step ({}); "
                                       "every element must share the frames",
                                       element, f, other_steps[f], axis, steps[f]));
    }
  }
}

void CheckedReader::validate_observables() const {
  const std::size_t F = frames();
  std::vector<std::string> series;
  for (const std::string& name : child_names(file_, "/observables")) series.push_back("/observables/" + name);
  series.push_back(std::string(particles_group) + "/box/lees_edwards_offset");
  const bool lammps = run_.engine == "lammps";
  for (const std::string& element : series) {
    const std::string value_path = element + "/value";
    if (!hdf5::exists(file_, value_path)) continue;  // reported by the read that needs it
    const Handle dataset(H5Dopen2(file_, value_path.c_str(), H5P_DEFAULT), H5Dclose);
    if (dataset.get() < 0) throw InputError(path_, "cannot open dataset " + value_path);
    const std::vector<std::size_t> shape = dataset_shape(dataset.get());
    if (shape.empty() || shape[0] != F)
      throw InputError(path_, fmt::format("dataset {} has shape {}, expected {} frames first", value_path,
                                          shape_text(shape), F));
    check_class(dataset.get(), value_path, H5T_FLOAT);
    check_stored(dataset.get(), value_path, shape);
    const std::uint64_t count = elements_of(shape);
    check_allocation(value_path, count, sizeof(double));
    std::vector<double> values(count);
    if (count > 0 &&
        H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
      throw InputError(path_, fmt::format("cannot read {}: {}", value_path, hdf5::failure_cause()));
    const std::string name = element.substr(element.rfind('/') + 1);
    const bool may_be_nan = lammps && budget_observable(name);
    const std::size_t per_frame = count / F;
    for (std::size_t k = 0; k < count; ++k) {
      if (std::isfinite(values[k]) || (may_be_nan && std::isnan(values[k]))) continue;
      const std::size_t f = k / per_frame, r = k % per_frame;
      std::string where = fmt::format("frame {}", f);
      if (shape.size() == 3 && per_frame == 9)
        where += fmt::format(", component {}", tensor_component(r));
      else if (shape.size() == 4 && shape[2] == 3 && shape[3] == 3)
        where += fmt::format(", layer {}, component {}", r / 9, tensor_component(r % 9));
      else if (per_frame > 1)
        where += fmt::format(", value {}", r);
      throw InputError(path_, fmt::format("{}: {}: not finite ({})", value_path, where, values[k]));
    }
    if (name == "strain")
      for (std::size_t f = 0; f < F; ++f) {
        const double expected = run_.shear_rate * time_[f];
        if (!(std::abs(values[f] - expected) <=
              1e-6 * std::max(std::abs(values[f]), std::abs(expected)) + 1e-300))
          throw InputError(path_,
                           fmt::format("{}: frame {}: strain {} is not shear_rate x time = {} x {} = {}",
                                       value_path, f, values[f], run_.shear_rate, time_[f], expected));
      }
    if (name == "lees_edwards_offset" && run_.flow != "concave")
      for (std::size_t f = 0; f < F; ++f)
        if (!(values[f] >= 0.0 && values[f] <= run_.box[0]))
          throw InputError(
              path_, fmt::format("{}: frame {}: offset {} is outside [0, {}] (the cell's x edge)", value_path,
                                 f, values[f], run_.box[0]));
  }
}

void CheckedReader::validate_frames() const {
  const std::size_t n = particles_, F = frames();
  const std::string all = particles_group;
  const std::string position_path = all + "/position/value", velocity_path = all + "/velocity/value";
  const std::string angular_path = all + "/angular_velocity/value";
  const std::string nonaffine_path = all + "/nonaffine_displacement/value";
  const Handle position(open_series(all + "/position", {n, 3}), H5Dclose);
  const Handle velocity(open_series(all + "/velocity", {n, 3}), H5Dclose);
  const Handle angular(open_series(all + "/angular_velocity", {n, 3}), H5Dclose);
  const Handle nonaffine(open_series(all + "/nonaffine_displacement", {n}), H5Dclose);
  check_allocation(position_path, saturating_product(13, n), sizeof(double));
  std::vector<double> r(3 * n), r_before(3 * n), v(3 * n), w(3 * n), x_na(n);
  const bool concave = run_.flow == "concave";
  // The coordinates written unwrapped: continuous from frame to frame.
  const std::array<bool, 3> unwrapped =
      concave ? std::array{true, true, false} : std::array{false, true, true};
  const double cell = std::max({run_.box[0], run_.box[1], run_.box[2]});
  const double timestep = run_.dt > 0.0 ? run_.dt : frame_interval_;
  const auto read_vectors = [&](hid_t dataset, const std::string& path, std::size_t f,
                                std::vector<double>& out) {
    if (const std::string why = read_frame(dataset, f, n, out.data()); !why.empty())
      throw InputError(path_, fmt::format("cannot read frame {} of {}: {}", f, path, why));
    if (const std::size_t k = first_not_finite(out.data(), 3 * n); k < 3 * n)
      throw InputError(path_,
                       fmt::format("{}: frame {}, particle {}: not finite ({})", path, f, k / 3, out[k]));
  };
  // Every frame of every per-particle element is read once here: its checksums, and the checks
  // below, hold for whatever the analysis reads later.
  std::array<double, 3> speed_before{};
  for (std::size_t f = 0; f < F; ++f) {
    read_vectors(position.get(), position_path, f, r);
    if (all_at_one_point(r.data(), n)) refuse_degenerate(path_, position_path, f, r.data());
    read_vectors(velocity.get(), velocity_path, f, v);
    read_vectors(angular.get(), angular_path, f, w);
    {
      const Handle file_space(H5Dget_space(nonaffine.get()), H5Sclose);
      const hsize_t start[2] = {f, 0}, count[2] = {1, n};
      H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
      const Handle memory_space(H5Screate_simple(1, &count[1], nullptr), H5Sclose);
      if (H5Dread(nonaffine.get(), H5T_NATIVE_DOUBLE, memory_space.get(), file_space.get(), H5P_DEFAULT,
                  x_na.data()) < 0)
        throw InputError(
            path_, fmt::format("cannot read frame {} of {}: {}", f, nonaffine_path, hdf5::failure_cause()));
      if (const std::size_t i = first_not_finite(x_na.data(), n); i < n)
        throw InputError(
            path_, fmt::format("{}: frame {}, particle {}: not finite ({})", nonaffine_path, f, i, x_na[i]));
    }
    for (std::size_t i = 0; i < n; ++i) {
      const double* x = &r[3 * i];
      if (!concave && !(x[0] >= 0.0 && x[0] < run_.box[0]))
        throw InputError(path_,
                         fmt::format("{}: frame {}, particle {}: x = {} is outside the cell [0, {}) (x is "
                                     "written wrapped into the Lees-Edwards cell)",
                                     position_path, f, i, x[0], run_.box[0]));
      if (concave && !(x[2] >= 0.0 && x[2] <= run_.box[2]))
        throw InputError(path_,
                         fmt::format("{}: frame {}, particle {}: z = {} is outside the cell [0, {}] between "
                                     "the walls",
                                     position_path, f, i, x[2], run_.box[2]));
    }
    std::array<double, 3> speed{};
    for (std::size_t k = 0; k < 3 * n; ++k) speed[k % 3] = std::max(speed[k % 3], std::abs(v[k]));
    for (int c = 0; c < 3; ++c)
      if (speed[c] * timestep > cell) {
        std::size_t i = 0;
        while (std::abs(v[3 * i + c]) != speed[c]) ++i;
        throw InputError(path_,
                         fmt::format("{}: frame {}, particle {}: v_{} = {} crosses more than the whole cell "
                                     "({} d) in one timestep ({}); not a velocity of a run",
                                     velocity_path, f, i, "xyz"[c], v[3 * i + c], cell, timestep));
      }
    for (std::size_t k = 0; k < 3 * n; ++k)
      if (std::abs(w[k]) * 0.5 * largest_diameter_ * timestep > cell)
        throw InputError(path_,
                         fmt::format("{}: frame {}, particle {}: an angular velocity of {} turns the surface "
                                     "more than the whole cell ({} d) in one timestep ({}); not a run's",
                                     angular_path, f, k / 3, w[k], cell, timestep));
    if (f > 0)
      for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
          if (!unwrapped[c]) continue;
          const double moved = std::abs(r[3 * i + c] - r_before[3 * i + c]);
          const double allowed = largest_move(time_[f] - time_[f - 1], std::max(speed[c], speed_before[c]));
          if (!(moved <= allowed))
            throw InputError(path_,
                             fmt::format("{}: frame {}, particle {}: {} moved by {:.6g} d since frame {}, "
                                         "more than the particles' speeds allow (at most {:.3g} d: |v_{}| "
                                         "up to {:.3g} at the two frames, {:.6g} apart)",
                                         position_path, f, i, "xyz"[c], moved, f - 1, allowed, "xyz"[c],
                                         std::max(speed[c], speed_before[c]), time_[f] - time_[f - 1]));
        }
    std::swap(r, r_before);
    speed_before = speed;
  }
}

}  // namespace granular::h5md
