// Writes the synthetic trajectories that the command-line tests run granular-analysis on.
#include <filesystem>
#include <iostream>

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
  SyntheticSpec concave;
  concave.flow = "concave";
  write_synthetic_trajectory(dir / "concave.h5", concave);
  return 0;
}
