#pragma once
// Reader of trajectory.h5 (H5MD layout of trajectory/TRAJECTORY.md). Opening validates the run
// description and the frame axis; every later read validates the dataset it touches, so that a
// missing or malformed piece is reported by its HDF5 path as an InputError. Values are checked
// as they are read (trajectory/TRAJECTORY.md, "What readers refuse"): a non-finite or out-of-range
// value is an InputError naming the dataset, the frame and the particle.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace granular_analysis {

// One row per frame, one column per particle: displacements over a lag of k frames are then
// differences of rows k apart.
using FrameSeries = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// One row per particle (x, y, z) at a single frame.
using ParticleVectors = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

// The /parameters attributes the analyses need.
struct RunParameters {
  std::string scene;    // resolved scene, TOML text
  std::string version;  // package version of the writer
  std::string flow;     // "homogeneous_shear", ...
  std::string engine;   // "granular-sim" or "lammps"
  std::int64_t seed = 0;
  std::int64_t N = 0;
  double shear_rate = 0.0;
  double phi = 0.0;
  // Concave flow only (flow == "concave"; NaN otherwise): body-force acceleration g, wall
  // velocity V, wall thickness, flow height H = Lz - 2 wall_thickness, layer thickness h.
  double g = std::numeric_limits<double>::quiet_NaN();
  double wall_velocity = std::numeric_limits<double>::quiet_NaN();
  double wall_thickness = std::numeric_limits<double>::quiet_NaN();
  double flow_height = std::numeric_limits<double>::quiet_NaN();
  double layer_thickness = std::numeric_limits<double>::quiet_NaN();
};

class Trajectory {
 public:
  // Refuses files that are not HDF5, lack /parameters or the frame axis, or have complete != 1,
  // and files whose run description, box or time axis holds values out of range.
  explicit Trajectory(const std::filesystem::path& path);
  ~Trajectory();
  Trajectory(const Trajectory&) = delete;
  Trajectory& operator=(const Trajectory&) = delete;

  const std::filesystem::path& path() const { return path_; }
  const RunParameters& parameters() const { return parameters_; }
  const Eigen::Vector3d& box() const { return box_; }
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

  // Every read below refuses non-finite values; positions also refuse a degenerate frame (all
  // particles at one point).
  // element: a per-particle vector under /particles/all ("position", "velocity", ...).
  ParticleVectors frame_vectors(std::string_view element, std::size_t frame) const;
  // All frames of one Cartesian component (0 = x, 1 = y, 2 = z) of a per-particle vector.
  FrameSeries vector_component(std::string_view element, int axis) const;
  // All frames of a per-particle scalar (e.g. "nonaffine_displacement").
  FrameSeries scalar_series(std::string_view element) const;
  // /observables/<name>/value, shape [F] and [F][3][3].
  std::vector<double> observable(std::string_view name) const;
  std::vector<Eigen::Matrix3d> observable_tensor(std::string_view name) const;
  // /observables/<name>/value of shape [F][layers][3][3] (per-layer tensors): [frame][layer].
  std::vector<std::vector<Eigen::Matrix3d>> observable_layer_tensors(std::string_view name,
                                                                     std::size_t layers) const;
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
  // Refuses a read of `elements` values of `element_size` bytes beyond memory_limit().
  void check_allocation(const std::string& path, std::uint64_t elements,
                        std::uint64_t element_size) const;

  std::filesystem::path path_;
  std::int64_t file_ = -1;
  RunParameters parameters_;
  Eigen::Vector3d box_ = Eigen::Vector3d::Zero();
  std::size_t particles_ = 0;
  std::vector<double> time_;
  double frame_interval_ = 0.0;
  std::uint64_t memory_limit_ = 0;
  mutable std::set<std::string> stored_;  // datasets whose storage has been checked
};

// z wrapped into [0, Lz): the coordinate in which the Lees-Edwards streaming profile is linear.
double wrap(double coordinate, double length);

}  // namespace granular_analysis
