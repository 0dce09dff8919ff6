#pragma once
// A trajectory.h5 as the analyses read it: the trajectory library's validating reader
// (granular_trajectory/checked_reader.hpp: the layout, and every refusal of TRAJECTORY.md, "What
// readers refuse") with its tables as Eigen matrices.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "granular_trajectory/checked_reader.hpp"

namespace granular_analysis {

// One row per frame, one column per particle: displacements over a lag of k frames are then
// differences of rows k apart.
using FrameSeries = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// One row per particle (x, y, z) at a single frame.
using ParticleVectors = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

// The run description (/parameters) is the trajectory library's RunInfo, as the engine writes it
// and CheckedReader::run() reads it.
using granular::h5md::RunInfo;

class Trajectory {
 public:
  // Refuses files that are not HDF5, lack /parameters or the frame axis, or have complete != 1,
  // and files whose run description, box or time axis holds values out of range.
  explicit Trajectory(const std::filesystem::path& path);

  const std::filesystem::path& path() const { return file_.path(); }
  const RunInfo& parameters() const { return file_.run(); }
  const Eigen::Vector3d& box() const { return box_; }
  std::size_t frames() const { return file_.frames(); }
  std::size_t particles() const { return file_.particles(); }
  const std::vector<double>& time() const { return file_.time(); }
  // Spacing of the (checked) equally spaced frame times.
  double frame_interval() const { return file_.frame_interval(); }
  double window_time() const { return file_.window_time(); }
  // Largest allocation a single read may make (bytes); a read that would need more is refused
  // before allocating. Default: the machine's physical memory.
  std::uint64_t memory_limit() const { return file_.memory_limit(); }
  void set_memory_limit(std::uint64_t bytes) { file_.set_memory_limit(bytes); }

  // Every read below refuses non-finite values; positions also refuse a degenerate frame (all
  // particles at one point).
  // element: a per-particle vector under /particles/all ("position", "velocity", ...).
  ParticleVectors frame_vectors(std::string_view element, std::size_t frame) const;
  // All frames of one Cartesian component (0 = x, 1 = y, 2 = z) of a per-particle vector.
  FrameSeries vector_component(std::string_view element, int axis) const;
  // All frames of a per-particle scalar (e.g. "nonaffine_displacement").
  FrameSeries scalar_series(std::string_view element) const;
  // /observables/<name>/value, shape [F] and [F][3][3].
  std::vector<double> observable(std::string_view name) const { return file_.observable(name); }
  std::vector<Eigen::Matrix3d> observable_tensor(std::string_view name) const;
  // /observables/<name>/value of shape [F][layers][3][3] (per-layer tensors): [frame][layer].
  std::vector<std::vector<Eigen::Matrix3d>> observable_layer_tensors(std::string_view name,
                                                                     std::size_t layers) const;
  // Time-independent per-particle datasets /particles/all/<element>, shape [N]
  // ("species", "diameter", "mass", "id"). Species must be 0, 1 or 2, diameter and mass finite
  // and positive.
  std::vector<std::int64_t> particle_integers(std::string_view element) const {
    return file_.particle_integers(element);
  }
  std::vector<double> particle_reals(std::string_view element) const { return file_.particle_reals(element); }

 private:
  granular::h5md::CheckedReader file_;
  Eigen::Vector3d box_;
};

// z wrapped into [0, Lz): the coordinate in which the Lees-Edwards streaming profile is linear.
double wrap(double coordinate, double length);

}  // namespace granular_analysis
