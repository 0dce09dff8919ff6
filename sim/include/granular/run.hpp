#pragma once
// The run protocol of a scene: random loose insertion, compression to the target solid
// fraction while shearing, a preparation strain at fixed volume, then the measuring window with
// a frame every `run.sample_every` strain written to DIR/trajectory.h5.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "granular/scene.hpp"

namespace granular {

struct RunOptions {
  std::filesystem::path out_dir;
  bool resume = false;
  // Replace a run that out_dir already holds; its files stay until the new run has written its
  // first frame (the new files are written under a temporary name until then).
  bool overwrite = false;
  bool quiet = false;
  // OpenMP threads of the step (results deterministic for a fixed count); 0: auto, the count
  // System::time_threads measures fastest on the run's first state (pick_threads), or on resume
  // the checkpoint's.
  int threads = 1;
  // Wall-clock seconds between checkpoints (at sample points; each costs two fsyncs): what a
  // killed or stopped run repeats at most when resumed. 0: at every sample point.
  double checkpoint_seconds = 5.0;
  // The force loop's gap-test variant (gap_kernels.hpp): "auto" (the fastest of the candidates
  // measured on the run's own neighbour list at its start) or one by name. The variants other
  // than generic give the same trajectory to the bit.
  std::string kernel = "auto";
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

namespace h5md {
class Reader;
}

// The last frame of a trajectory as a starting state (initial.from), after the checks every such
// reader makes: the cell equals cell.size, the file holds a frame and a particle. Positions as
// stored (wrap_into_cell puts them into the cell). Throws std::runtime_error; the callers name
// the file and key.
// With initial.tile = [nx, ny] the frame holds nx ny copies of the file's particles, copy c
// shifted by (c mod nx, c div nx) cells: particle c N0 + i is the copy c of the file's particle i.
struct StoredFrame {
  std::vector<double> diameter, x, v, w;  // w: angular velocities; x, v, w 3 per particle
  int copies = 1;
};
StoredFrame read_last_frame(const h5md::Reader& file, const Scene& scene);
// The frame (positions wrapped into `box`) copied tile[0] x tile[1] times along x and y; the
// velocities of every copy after the first get independent normal perturbations of 1e-6 of the
// rms velocity (seeded), so that the copies part instead of moving in step.
void tile_laterally(StoredFrame& frame, const std::array<double, 3>& box, const std::array<int, 2>& tile,
                    std::int64_t seed);
// Opens the trajectory of initial.from, refuses an incomplete one and hands it to `read` with
// the error factory `bad` (a SceneError naming the scene file and key); any other
// std::runtime_error of `read` is reported through `bad` too.
using InitialFromError = std::function<SceneError(const std::string& what)>;
void read_initial_from(const Scene& scene,
                       const std::function<void(const h5md::Reader& file, const InitialFromError& bad)>& read);
// x <- x - L floor(x / L), component by component (3 values per particle).
void wrap_into_cell(std::vector<double>& x, const std::array<double, 3>& L);

// Step counts of the protocol, rounded from the scene's strains at its timestep; shared by the
// run and by export-lammps, so that both take the same number of steps.
struct Schedule {
  std::int64_t compress = 0, homogeneous = 0, prepare = 0, measure = 0, sample = 0;
  std::int64_t switch_step() const { return compress + homogeneous; }
  std::int64_t measure_start() const { return compress + homogeneous + prepare; }
  std::int64_t total() const { return measure_start() + measure; }
  bool sample_point(std::int64_t step) const {
    const std::int64_t k = step - measure_start();
    return ((k % sample) + sample) % sample == 0;
  }
};
// run.dt_over_tc times the contact time of the d-d pair.
double scene_timestep(const Scene& scene);
// A concave scene started from initial.from has no compression and no homogeneous phase.
Schedule make_schedule(const Scene& scene, double dt);

// Refuses a schedule that cannot be run as meant, with one line naming the scene file, the key
// and the allowed value: a frame interval below min_sample_steps timesteps (the run would write
// a checkpoint nearly every step), more frames than max_frames, or a trajectory larger than the
// free space of out_dir (estimated from the scene's particle count; a resumed run whose
// trajectory holds frames_done frames already counts only the rest).
inline constexpr std::int64_t min_sample_steps = 10;
inline constexpr std::int64_t max_frames = 1000000;
void check_schedule(const Scene& scene, const Schedule& schedule, double dt,
                    const std::filesystem::path& out_dir, std::int64_t frames_done = 0);

}  // namespace granular
