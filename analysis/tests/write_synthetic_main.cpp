// Writes the synthetic trajectories that the command-line tests run granular-analysis on.
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <limits>

#include "synthetic_trajectory.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: analysis-write-synthetic DIR\n";
    return 2;
  }
  namespace fs = std::filesystem;
  using granular_analysis::testing::SyntheticSpec;
  using granular_analysis::testing::write_synthetic_trajectory;
  const fs::path dir = argv[1];
  fs::create_directories(dir);

  write_synthetic_trajectory(dir / "good.h5", SyntheticSpec{});
  SyntheticSpec incomplete;
  incomplete.complete = 0;
  write_synthetic_trajectory(dir / "incomplete.h5", incomplete);
  SyntheticSpec missing;
  missing.omit = "/particles/all/nonaffine_displacement/value";
  write_synthetic_trajectory(dir / "missing_nonaffine.h5", missing);
  SyntheticSpec other_flow;
  other_flow.flow = "plane_couette";
  write_synthetic_trajectory(dir / "other_flow.h5", other_flow);

  using granular_analysis::testing::ConcaveSpec;
  using granular_analysis::testing::write_synthetic_concave_trajectory;
  ConcaveSpec concave;
  concave.frames = 401;
  concave.per_layer = 30;
  concave.wall_per_layer = 10;
  write_synthetic_concave_trajectory(dir / "concave.h5", concave);
  ConcaveSpec small;
  small.frames = 60;
  small.per_layer = 5;
  small.wall_per_layer = 5;
  ConcaveSpec split = small;
  split.empty_half_width = 3.0;
  write_synthetic_concave_trajectory(dir / "concave_split.h5", split);
  ConcaveSpec no_layer_stress = small;
  no_layer_stress.omit = "/observables/layer_stress_contact/value";
  write_synthetic_concave_trajectory(dir / "concave_no_layer_stress.h5", no_layer_stress);
  ConcaveSpec no_species = small;
  no_species.omit = "/particles/all/species";
  write_synthetic_concave_trajectory(dir / "concave_no_species.h5", no_species);
  ConcaveSpec growing = small;
  growing.frames = 200;
  growing.per_layer = 20;
  growing.T_growth = 2.0;  // T triples over the window; nothing else changes
  growing.hop_probability = 0.0;
  growing.redraw_probability = 0.5;
  write_synthetic_concave_trajectory(dir / "concave_nonstationary.h5", growing);

  // One bad value (or one dataset declaring more than it stores) each.
  using granular_analysis::testing::declare_larger_dataset;
  using granular_analysis::testing::set_dataset_element;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  write_synthetic_trajectory(dir / "nan_displacement.h5", SyntheticSpec{});
  set_dataset_element(dir / "nan_displacement.h5", "/particles/all/nonaffine_displacement/value",
                      {12, 34}, nan);
  write_synthetic_trajectory(dir / "huge_time_axis.h5", SyntheticSpec{});
  declare_larger_dataset(dir / "huge_time_axis.h5", "/particles/all/position/time",
                         {std::uint64_t{1} << 31});
  write_synthetic_concave_trajectory(dir / "concave_nan_velocity.h5", small);
  set_dataset_element(dir / "concave_nan_velocity.h5", "/particles/all/velocity/value",
                      {12, 3, 0}, nan);
  write_synthetic_concave_trajectory(dir / "concave_zero_diameter.h5", small);
  set_dataset_element(dir / "concave_zero_diameter.h5", "/particles/all/diameter", {3}, 0.0);
  // Valid values, but no particle ever moves: the MSD is zero and cannot be fitted.
  write_synthetic_trajectory(dir / "frozen.h5", SyntheticSpec{});
  granular_analysis::testing::repeat_first_frame(dir / "frozen.h5", "/particles/all/position/value");
  granular_analysis::testing::repeat_first_frame(dir / "frozen.h5",
                                                 "/particles/all/nonaffine_displacement/value");
  // Read only by the particle snapshots, but refused at opening (every frame is read there once).
  write_synthetic_concave_trajectory(dir / "concave_nan_angular_velocity.h5", small);
  set_dataset_element(dir / "concave_nan_angular_velocity.h5",
                      "/particles/all/angular_velocity/value", {0, 3, 1}, nan);
  return 0;
}
