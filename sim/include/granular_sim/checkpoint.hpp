#pragma once
// Complete engine state in DIR/checkpoint.h5, replaced atomically, so that a killed run can be
// resumed bit-identically (see trajectory/TRAJECTORY.md).
#include <cstdint>
#include <filesystem>
#include <string>

#include "granular_sim/system.hpp"

namespace granular {

struct CheckpointInfo {
  std::string scene_toml;   // must match the scene of the resumed run
  std::int64_t frames = 0;  // trajectory frames written when the checkpoint was taken
  double energy_reference = 0.0;  // budget energy at the first frame (energy-budget monitor)
  std::int64_t threads = 0;  // read back: the System's thread count when written (0: not recorded)
  // The time of the trajectory's last counted frame (NaN without frames, or not recorded): a
  // resume checks the trajectory beside the checkpoint against it.
  double last_frame_time = 0.0;
};

void write_checkpoint(const std::filesystem::path& file, const System& s, const CheckpointInfo& info);
// Restores s (whose particle count is taken from the file) and returns the info. Every dataset
// carries a Fletcher32 checksum and the file's metadata its own: a damaged checkpoint throws.
CheckpointInfo read_checkpoint(const std::filesystem::path& file, System& s);
// The frames a checkpoint says its trajectory holds (0 when it cannot be read).
std::int64_t checkpoint_frames(const std::filesystem::path& file);

}  // namespace granular
