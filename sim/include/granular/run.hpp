#pragma once
// The run protocol of a scene: random loose insertion, compression to the target solid
// fraction while shearing, a preparation strain at fixed volume, then the measuring window with
// a frame every `run.sample_every` strain written to DIR/trajectory.h5.
#include <filesystem>
#include <stdexcept>

#include "granular/scene.hpp"

namespace granular {

struct RunOptions {
  std::filesystem::path out_dir;
  bool resume = false;
  bool quiet = false;
  int threads = 1;  // OpenMP threads of the step (results deterministic for a fixed count)
};

// A run that stopped because the dynamics became unphysical (e.g. timestep too large).
class UnstableRun : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A concave flow whose centre has emptied: two solid blocks, not a flow (exit status 4).
class FlowSplit : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void run_scene(const Scene& scene, const RunOptions& options);

}  // namespace granular
