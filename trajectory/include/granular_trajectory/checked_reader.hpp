#pragma once
// The validating reader of trajectory.h5 (the H5MD layout of trajectory/TRAJECTORY.md), for every
// analysis of a run. Opening validates the run description and the frame axis; every later read
// validates the dataset it touches, so that a missing or malformed piece is reported by its HDF5
// path as an InputError. Values are checked as they are read (TRAJECTORY.md, "What readers
// refuse"): a non-finite or out-of-range value is an InputError naming the dataset, the frame and
// the particle. (h5md::Reader is the plain reader of a starting state: shapes only.)
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "granular_trajectory/h5md.hpp"

namespace granular::h5md {

class CheckedReader {
 public:
  // Refuses files that are not HDF5, lack /parameters or the frame axis, or have complete != 1,
  // and files whose run description, box or time axis holds values out of range.
  explicit CheckedReader(const std::filesystem::path& path);
  ~CheckedReader();
  CheckedReader(const CheckedReader&) = delete;
  CheckedReader& operator=(const CheckedReader&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // The /parameters the analyses use: scene_toml, version, flow, engine, seed, shear_rate, phi,
  // dt (0 when absent), box; for the concave flow g, wall_velocity, wall_thickness, flow_height,
  // layer_thickness. The other members keep their defaults.
  const RunInfo& run() const { return run_; }
  std::size_t frames() const { return time_.size(); }
  std::size_t particles() const { return particles_; }
  const std::vector<double>& time() const { return time_; }
  // Spacing of the (checked) equally spaced frame times.
  double frame_interval() const { return frame_interval_; }
  double window_time() const { return time_.back() - time_.front(); }
  // Largest allocation a single read may make (bytes); a read that would need more is refused
  // before allocating. Default: the machine's physical memory.
  std::uint64_t memory_limit() const { return memory_limit_; }
  void set_memory_limit(std::uint64_t bytes) { memory_limit_ = bytes; }

  // The reads of per-particle tables ask the caller for the storage of rows x columns doubles
  // (row-major) once the read has been checked, and fill it.
  using Buffer = std::function<double*(std::size_t rows, std::size_t columns)>;
  // Every read below refuses non-finite values; positions also refuse a degenerate frame (all
  // particles at one point).
  // element: a per-particle vector under /particles/all ("position", "velocity", ...): [N][3].
  void frame_vectors(std::string_view element, std::size_t frame, const Buffer& out) const;
  // All frames of one Cartesian component (0 = x, 1 = y, 2 = z) of a per-particle vector: [F][N].
  void vector_component(std::string_view element, int axis, const Buffer& out) const;
  // All frames of a per-particle scalar (e.g. "nonaffine_displacement"): [F][N].
  void scalar_series(std::string_view element, const Buffer& out) const;
  // /observables/<name>/value of shape [F]; [F][3][3] and [F][layers][3][3] as row-major values.
  std::vector<double> observable(std::string_view name) const;
  std::vector<double> observable_tensor(std::string_view name) const;
  std::vector<double> observable_layer_tensors(std::string_view name, std::size_t layers) const;
  // Time-independent per-particle datasets /particles/all/<element>, shape [N]
  // ("species", "diameter", "mass", "id"). Species must be 0, 1 or 2, diameter and mass finite
  // and positive.
  std::vector<std::int64_t> particle_integers(std::string_view element) const;
  std::vector<double> particle_reals(std::string_view element) const;

 private:
  // Opens <path>/value after checking it exists with the given trailing dimensions after [F].
  std::int64_t open_series(const std::string& path, const std::vector<std::size_t>& trailing) const;
  // Opens /particles/all/<element> after checking it exists with shape [N].
  std::int64_t open_particle_dataset(std::string_view element) const;
  // Refuses a dataset that stores less than its declared shape holds (checked once per path).
  void check_stored(std::int64_t dataset, const std::string& path,
                    const std::vector<std::size_t>& shape) const;
  // The checks of opening beyond the run description (TRAJECTORY.md, "What readers refuse"):
  // the particles' diameters, masses, ids and species and the recorded phi; every time axis
  // against the frame axis; every observable; every frame of every per-particle element (so
  // every checksum of the file is verified once).
  void validate_particles();
  void validate_time_axes() const;
  void validate_observables() const;
  void validate_frames() const;
  // Refuses a dataset whose values are not stored as `expected` (H5T_FLOAT or H5T_INTEGER).
  void check_class(std::int64_t dataset, const std::string& path, int expected) const;
  // Refuses a read of `elements` values of `element_size` bytes beyond memory_limit().
  void check_allocation(const std::string& path, std::uint64_t elements,
                        std::uint64_t element_size) const;

  std::filesystem::path path_;
  std::int64_t file_ = -1;
  RunInfo run_;
  std::size_t particles_ = 0;
  std::vector<double> time_;
  double frame_interval_ = 0.0;
  double largest_diameter_ = 0.0;
  std::uint64_t memory_limit_ = 0;
  mutable std::set<std::string> stored_;  // datasets whose storage has been checked
};

}  // namespace granular::h5md
