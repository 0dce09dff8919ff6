#include "granular_trajectory/disk.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

#include "granular_trajectory/input_error.hpp"

namespace granular {

namespace {

constexpr std::uintmax_t margin_bytes = 64 * 1024;

// `dir` or, where it does not exist yet, its nearest existing parent (which holds the space).
std::filesystem::path existing_folder(const std::filesystem::path& dir) {
  std::filesystem::path where = std::filesystem::absolute(dir);
  while (!where.empty() && !std::filesystem::exists(where) && where != where.parent_path())
    where = where.parent_path();
  return where;
}

}  // namespace

WriteError::WriteError(const std::filesystem::path& file, const std::string& what, const std::string& reason)
    : WriteError(file, file.string() + ": cannot write " + what + ": " + reason, 0) {}

WriteError::WriteError(const std::filesystem::path& file, const std::string& message, int)
    : std::runtime_error(message), file_(file) {}

WriteError WriteError::with_note(const std::string& note) const {
  return WriteError(file_, std::string(what()) + "; " + note, 0);
}

bool WriteError::out_of_space() const {
  const std::string m = what();
  for (const char* sign : {"no space left", "No space left", "file-size limit", "File too large",
                           "Disk quota", "errno = 28", "errno = 27", "errno = 122", "is the disk full"})
    if (m.find(sign) != std::string::npos) return true;
  return false;
}

std::string byte_text(double bytes) {
  char buf[32];
  if (bytes >= 1e9)
    std::snprintf(buf, sizeof buf, "%.2f GB", bytes / 1e9);
  else if (bytes >= 1e6)
    std::snprintf(buf, sizeof buf, "%.1f MB", bytes / 1e6);
  else
    std::snprintf(buf, sizeof buf, "%.0f kB", bytes / 1e3);
  return buf;
}

std::uintmax_t available_bytes(const std::filesystem::path& dir) {
  struct statvfs st {};
  if (statvfs(existing_folder(dir).c_str(), &st) != 0) return static_cast<std::uintmax_t>(-1);
  return static_cast<std::uintmax_t>(st.f_bavail) * static_cast<std::uintmax_t>(st.f_frsize);
}

void require_space(const std::filesystem::path& file, std::uintmax_t bytes, const std::string& what) {
  const std::uintmax_t available = available_bytes(std::filesystem::absolute(file).parent_path());
  if (bytes + margin_bytes > available)
    throw WriteError(file, what,
                     "no space left for it: it needs about " + byte_text(static_cast<double>(bytes + margin_bytes)) +
                         " (with 64 kB kept in reserve), its file system has " +
                         byte_text(static_cast<double>(available)) + " free");
  struct rlimit limit {};
  if (getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::exists(file, ec) ? std::filesystem::file_size(file, ec) : 0;
    if (size + bytes + margin_bytes > static_cast<std::uintmax_t>(limit.rlim_cur))
      throw WriteError(file, what,
                       "the file would grow to about " + byte_text(static_cast<double>(size + bytes + margin_bytes)) +
                           " (with 64 kB kept in reserve), beyond this process's file-size limit (ulimit -f) of " +
                           byte_text(static_cast<double>(limit.rlim_cur)));
  }
}

void sync_file(const std::filesystem::path& file, const std::string& what) {
  const int fd = ::open(file.c_str(), O_RDONLY);
  if (fd < 0) throw WriteError(file, what, std::string("cannot open it to flush it: ") + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  if (rc != 0) throw WriteError(file, what, std::string("flushing it to the disk failed: ") + std::strerror(saved));
}

void sync_directory(const std::filesystem::path& dir, const std::string& what) {
  const std::filesystem::path d = dir.empty() ? std::filesystem::path(".") : dir;
  const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) throw WriteError(d, what, std::string("cannot open the folder to flush it: ") + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  if (rc != 0 && saved != EINVAL)
    throw WriteError(d, what, std::string("flushing the folder to the disk failed: ") + std::strerror(saved));
}

void commit_file(const std::filesystem::path& tmp, const std::filesystem::path& file, const std::string& what) {
  sync_file(tmp, what);
  std::filesystem::rename(tmp, file);
  sync_directory(file.parent_path(), what);
}

void ignore_file_size_signal() { std::signal(SIGXFSZ, SIG_IGN); }

void require_open_files() {
  struct rlimit limit {};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return;
  if (limit.rlim_cur < static_cast<rlim_t>(min_open_files))
    throw InputError("ulimit -n",
                     "the limit of open files is " + std::to_string(limit.rlim_cur) + ", fewer than the " +
                         std::to_string(min_open_files) +
                         " a command needs (its HDF5 files, the folder lock, timing.txt): raise it");
}

}  // namespace granular
