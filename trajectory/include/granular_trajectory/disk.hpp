#pragma once
// Writing to a disk that may fill up: a write that cannot fit is refused before it starts, a write
// that fails is reported, and a file replaces another only once it is complete and on the disk.
// A WriteError names the file, what was being written and why; the callers leave the folder as
// it was before the write (granular-sim exits 5: sim/README.md, "Exit status").
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace granular {

class WriteError : public std::runtime_error {
 public:
  WriteError(const std::filesystem::path& file, const std::string& what, const std::string& reason);
  const std::filesystem::path& file() const { return file_; }
  // The same error with a sentence added (e.g. the space the rest of a run needs).
  WriteError with_note(const std::string& note) const;
  // Whether the cause is a full disk or the file-size limit (and not, say, too many open files).
  bool out_of_space() const;

 private:
  WriteError(const std::filesystem::path& file, const std::string& message, int);
  std::filesystem::path file_;
};

// Refuses (WriteError) a write of about `bytes` into `file` that cannot fit: the space available
// on its file system (the nearest existing folder's) less a margin of 64 KiB, and the file-size
// limit of the process (ulimit -f) against the file's size after the write.
void require_space(const std::filesystem::path& file, std::uintmax_t bytes, const std::string& what);

// The bytes available for a new file in `dir` (or its nearest existing parent); the largest
// value when the file system cannot be asked.
std::uintmax_t available_bytes(const std::filesystem::path& dir);

// fsync of a file and of a folder (after a rename in it); WriteError on failure.
void sync_file(const std::filesystem::path& file, const std::string& what);
void sync_directory(const std::filesystem::path& dir, const std::string& what);

// A complete temporary file in the place of `file`: tmp fsync'ed, renamed over file, the folder
// fsync'ed (WriteError on failure; the caller removes tmp).
void commit_file(const std::filesystem::path& tmp, const std::filesystem::path& file, const std::string& what);

// Refuses (InputError naming "ulimit -n") a limit of open files below min_open_files: a command
// would otherwise fail on its first file and could blame the disk.
inline constexpr long min_open_files = 16;
void require_open_files();

// Writes past the file-size limit fail with EFBIG instead of killing the process (SIGXFSZ).
void ignore_file_size_signal();

// "1.5 MB", "820 kB".
std::string byte_text(double bytes);

}  // namespace granular
