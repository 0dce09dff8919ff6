#pragma once
// The run protocol of a scene: random loose insertion, compression to the target solid
// fraction while shearing, a preparation strain at fixed volume, then the measuring window with
// a frame every `run.sample_every` strain written to DIR/trajectory.h5.
#include <array>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "granular_sim/scene.hpp"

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
  // Runs longer than max_particle_steps are refused without it (check_scene_feasible).
  bool allow_long = false;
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

// Refuses, before anything is allocated or written, a scene whose values are each in range but
// cannot make the run they describe (SceneError, one line naming the scene file, the keys and
// what would work); granular-sim run and export-lammps apply the same rules:
//  - step counts that do not fit the engine's count (max_steps), and a run of more than
//    max_particle_steps particle-steps unless allow_long (--allow-long);
//  - a compression (homogeneous preparation) of less than one step, or so fast that it closes
//    neighbouring particles by more than the overlap limit within one contact time;
//  - a target solid fraction the particle count cannot reach within 1%;
//  - a particle (with its neighbour skin) larger than half the smallest cell edge;
//  - more memory than the machine has (the particles, the insertion grid of the enlarged cell,
//    the neighbour cells, the layers of the concave flow).
inline constexpr double max_steps = 9007199254740992.0;  // 2^53: counted exactly in a double
inline constexpr double max_particle_steps = 1e12;       // about 14 h on one core at 2e7 per second
void check_scene_feasible(const Scene& scene, bool allow_long);

// About the particles of a scene: its solid fraction of the cell over the mean volume of the
// diameters (uniform in the range).
double expected_particles(const Scene& scene);

}  // namespace granular
