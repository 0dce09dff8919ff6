#include "granular_analysis/core/trajectory.hpp"

#include <cmath>

namespace granular_analysis {

double wrap(double coordinate, double length) {
  const double wrapped = coordinate - length * std::floor(coordinate / length);
  // Rounding can map a tiny negative coordinate onto exactly `length`.
  return wrapped < length ? wrapped : 0.0;
}

Trajectory::Trajectory(const std::filesystem::path& path)
    : file_(path), box_(file_.run().box[0], file_.run().box[1], file_.run().box[2]) {}

ParticleVectors Trajectory::frame_vectors(std::string_view element, std::size_t frame) const {
  ParticleVectors vectors;
  file_.frame_vectors(element, frame, [&](std::size_t rows, std::size_t) {
    vectors.resize(static_cast<Eigen::Index>(rows), 3);
    return vectors.data();
  });
  return vectors;
}

namespace {

// A [F][N] table of the reader into a FrameSeries.
template <class Read>
FrameSeries read_series(const Read& read) {
  FrameSeries series;
  read([&](std::size_t rows, std::size_t columns) {
    series.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(columns));
    return series.data();
  });
  return series;
}

Eigen::Matrix3d tensor_at(const std::vector<double>& values, std::size_t k) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(&values[9 * k]);
}

}  // namespace

FrameSeries Trajectory::vector_component(std::string_view element, int axis) const {
  return read_series([&](const auto& out) { file_.vector_component(element, axis, out); });
}

FrameSeries Trajectory::scalar_series(std::string_view element) const {
  return read_series([&](const auto& out) { file_.scalar_series(element, out); });
}

std::vector<Eigen::Matrix3d> Trajectory::observable_tensor(std::string_view name) const {
  const std::vector<double> values = file_.observable_tensor(name);
  std::vector<Eigen::Matrix3d> tensors(frames());
  for (std::size_t f = 0; f < frames(); ++f) tensors[f] = tensor_at(values, f);
  return tensors;
}

std::vector<std::vector<Eigen::Matrix3d>> Trajectory::observable_layer_tensors(std::string_view name,
                                                                                 std::size_t layers) const {
  const std::vector<double> values = file_.observable_layer_tensors(name, layers);
  std::vector<std::vector<Eigen::Matrix3d>> tensors(frames(), std::vector<Eigen::Matrix3d>(layers));
  for (std::size_t f = 0; f < frames(); ++f)
    for (std::size_t l = 0; l < layers; ++l) tensors[f][l] = tensor_at(values, f * layers + l);
  return tensors;
}

}  // namespace granular_analysis
