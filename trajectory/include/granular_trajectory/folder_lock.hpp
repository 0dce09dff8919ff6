#pragma once
// One process per output folder: every command that writes into a folder (granular-sim run,
// export-lammps, each granular-analysis subcommand that writes) holds an exclusive flock on
// DIR/.granular.lock for its life, taken before anything in the folder is read or written. The
// kernel releases it on any death of the process, so a killed run leaves no stale lock; a second
// process is refused in one line naming the holder's pid and command (FolderBusy, exit code 2),
// and the folder stays as it was.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "granular_trajectory/input_error.hpp"

namespace granular {

inline constexpr const char* lock_file_name = ".granular.lock";

// A folder held by another process.
class FolderBusy : public InputError {
 public:
  using InputError::InputError;
};

// The process that holds a folder's lock, as it recorded itself in the lock file.
struct FolderHolder {
  long pid = 0;              // 0 when the holder has not written its record yet
  std::string command;       // its command line
  std::string text() const;  // "pid 123: granular-sim run ..."
};

class FolderLock {
 public:
  // Creates `dir` (and the parents it lacks) and takes its lock; FolderBusy when another process
  // holds it (nothing created or changed then).
  explicit FolderLock(const std::filesystem::path& dir);
  // Releases the lock, removes the lock file, and removes the folders the constructor created if
  // they are still empty (a refused command leaves no folder behind).
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::filesystem::path file_;
  std::vector<std::filesystem::path> created_;  // deepest first
  int fd_ = -1;
};

// The other process that holds `dir`'s lock now, if any (nullopt when the folder is free or held
// by this process).
std::optional<FolderHolder> folder_holder(const std::filesystem::path& dir);

}  // namespace granular
