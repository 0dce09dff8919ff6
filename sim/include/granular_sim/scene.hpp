#pragma once
// Scene files: TOML, every parameter stated in the file (no hidden defaults in the code), plus
// `--set section.key=value` overrides. Unknown keys, wrong types and out-of-range values are
// SceneError with a one-line message naming the file, the key and the allowed range.
#include <array>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "granular_sim/contact_law.hpp"

namespace granular {

class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The two flows of the paper: flow.kind of a scene, "flow" of /parameters in trajectory.h5.
enum class Flow { homogeneous_shear, concave };
std::string_view flow_name(Flow flow);                      // "homogeneous_shear", "concave"
std::optional<Flow> flow_from_name(std::string_view name);  // nullopt for any other name

struct Scene {
  std::string file;
  std::string resolved_toml;  // the scene after overrides, as TOML text

  Flow flow = Flow::homogeneous_shear;
  std::array<double, 3> cell_size{};
  double phi = 0.0;
  double phi_insert = 0.0;
  std::int64_t seed = 0;
  std::array<double, 2> diameter_range{};
  double k_n = 0.0, kt_over_kn = 0.0, restitution = 0.0, friction = 0.0;
  DampingConvention damping = DampingConvention::lammps;
  double shear_rate = 0.0;
  double skin = 0.0;
  double dt_over_tc = 0.0;
  double strain_compress = 0.0, strain_prepare = 0.0, strain_measure = 0.0, sample_every = 0.0;
  double energy_tolerance = 0.0;  // stop when |budget residual| exceeds this fraction of the work

  // concave flow only
  double g = 0.0;
  double wall_thickness = 0.0;
  double layer_thickness = 0.0;
  std::string initial_from;
  std::array<int, 2> initial_tile{1, 1};  // copies of the initial.from state along x and y
  double strain_homogeneous = 0.0;
  double flow_height() const { return cell_size[2] - 2.0 * wall_thickness; }
  double wall_velocity() const { return 0.5 * shear_rate * flow_height(); }
};

// Loads `file`, applies `overrides` ("section.key=value", value in TOML syntax or a bare
// string) and validates every key.
Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides);

// The keys a scene accepts, with their types and ranges (for --help and the docs).
std::string describe_scene_keys();

}  // namespace granular
