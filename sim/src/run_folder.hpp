#pragma once
// The output folder of a run (private to the engine's run protocol): what it holds already, the
// refusals before anything is touched, and the staging of the files of a replacing run.
#include <filesystem>
#include <string>

#include "granular_sim/run.hpp"

namespace granular {

// What an output folder holds already.
enum class Existing { none, finished, unfinished };

struct ExistingRun {
  Existing state = Existing::none;
  std::string what;  // how it was found
};

ExistingRun existing_run(const std::filesystem::path& dir);

// The refusals of run_scene before anything is touched (the caller holds the folder's lock, so
// an unfinished run found here is not one still running).
void check_output_folder(const RunOptions& opt, const ExistingRun& existing);

// The files of a run folder. With --overwrite over an existing run the new files take temporary
// names until the first frame is written, so that a new run that fails before it leaves the old
// one as it was.
class RunFiles {
 public:
  RunFiles(const std::filesystem::path& dir, bool staging)
      : final_traj_(dir / "trajectory.h5"), final_ckpt_(dir / "checkpoint.h5"), final_timing_(dir / "timing.txt"),
        staging_(staging) {
    const std::string suffix = staging ? ".new" : "";
    trajectory = dir / ("trajectory.h5" + suffix);
    checkpoint = dir / ("checkpoint.h5" + suffix);
    timing = dir / ("timing.txt" + suffix);
  }
  std::filesystem::path trajectory, checkpoint, timing;

  // Puts the staged files in place. rename replaces the old file in one step, so the folder
  // always holds a trajectory.h5; the open trajectory keeps being written under its new name
  // (same file).
  void commit() {
    if (!staging_) return;
    std::filesystem::rename(trajectory, final_traj_);
    std::filesystem::rename(checkpoint, final_ckpt_);
    if (std::filesystem::exists(timing))
      std::filesystem::rename(timing, final_timing_);
    else
      std::filesystem::remove(final_timing_);
    trajectory = final_traj_;
    checkpoint = final_ckpt_;
    timing = final_timing_;
    staging_ = false;
  }

 private:
  std::filesystem::path final_traj_, final_ckpt_, final_timing_;
  bool staging_;
};

}  // namespace granular
