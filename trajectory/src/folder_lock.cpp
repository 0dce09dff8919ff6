#include "granular_trajectory/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>

namespace granular {

namespace fs = std::filesystem;

namespace {

// The folders this process holds (a reader asking about its own output folder is not refused).
std::set<std::string>& held_folders() {
  static std::set<std::string> held;
  return held;
}
std::mutex& held_mutex() {
  static std::mutex m;
  return m;
}

std::string folder_key(const fs::path& dir) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(dir), ec);
  if (ec) p = fs::absolute(dir).lexically_normal();
  return p.string();
}

// This process's command line, as /proc gives it (arguments joined by spaces).
std::string own_command() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!raw.empty() && raw.back() == '\0') raw.pop_back();
  for (char& c : raw)
    if (c == '\0' || c == '\n') c = ' ';
  return raw;
}

FolderHolder parse_holder(const std::string& text) {
  FolderHolder h;
  std::istringstream in(text);
  std::string word;
  if (in >> word && word == "pid" && in >> h.pid) {
    in.ignore(1);
    std::getline(in, h.command);
  }
  return h;
}

std::string read_all(int fd) {
  std::string text;
  char buf[4096];
  off_t at = 0;
  while (text.size() < 64 * 1024) {
    const ssize_t n = ::pread(fd, buf, sizeof buf, at);
    if (n <= 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    at += n;
  }
  return text;
}

// The holder of the lock `fd` could not take, read from the file's record.
FolderHolder holder_of(int fd) { return parse_holder(read_all(fd)); }

}  // namespace

std::string FolderHolder::text() const {
  if (pid <= 0) return "a process that has not recorded itself yet";
  std::string c = command;
  if (c.size() > 300) c = c.substr(0, 297) + "...";
  return "pid " + std::to_string(pid) + (c.empty() ? std::string() : ": " + c);
}

FolderLock::FolderLock(const fs::path& dir) : dir_(dir), file_(dir / lock_file_name) {
  // The folders to create, deepest first.
  {
    fs::path p = fs::absolute(dir).lexically_normal();
    if (p.has_filename() == false) p = p.parent_path();
    while (!p.empty() && !fs::exists(p) && p != p.parent_path()) {
      created_.push_back(p);
      p = p.parent_path();
    }
  }
  // Another process may hold the folder: look before creating anything.
  if (created_.empty()) {
    if (!fs::is_directory(dir)) throw InputError(dir, "is not a folder");
    if (const auto holder = folder_holder(dir))
      throw FolderBusy(dir, "in use by another process (" + holder->text() +
                                "): one process per folder; wait for it to end or choose another folder");
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError(dir, "cannot create the folder" + (ec ? ": " + ec.message() : std::string()));
  // Take the lock; a file unlinked by a holder that was just releasing it is not the lock any
  // more: open it again.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      const int e = errno;
      for (const fs::path& p : created_) fs::remove(p, ec);
      throw InputError(file_, std::string("cannot create the lock file: ") + std::strerror(e));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      const FolderHolder holder = holder_of(fd);
      ::close(fd);
      if (e == EWOULDBLOCK)
        throw FolderBusy(dir, "in use by another process (" + holder.text() +
                                  "): one process per folder; wait for it to end or choose another folder");
      throw InputError(file_, std::string("cannot lock it: ") + std::strerror(e));
    }
    struct stat open_stat {
    }, path_stat{};
    if (::fstat(fd, &open_stat) == 0 && ::stat(file_.c_str(), &path_stat) == 0 &&
        open_stat.st_ino == path_stat.st_ino && open_stat.st_dev == path_stat.st_dev) {
      fd_ = fd;
      break;
    }
    ::close(fd);
  }
  if (fd_ < 0) throw InputError(file_, "cannot take the lock (the file keeps being replaced)");
  const std::string record = "pid " + std::to_string(::getpid()) + " " + own_command() + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, record.data(), record.size(), 0) < 0) {
    // The lock holds without the record; a refused process then names no pid.
  }
  std::lock_guard<std::mutex> guard(held_mutex());
  held_folders().insert(folder_key(dir_));
}

FolderLock::~FolderLock() {
  {
    std::lock_guard<std::mutex> guard(held_mutex());
    held_folders().erase(folder_key(dir_));
  }
  std::error_code ec;
  fs::remove(file_, ec);  // before the release: a waiting process then opens a fresh file
  if (fd_ >= 0) ::close(fd_);
  for (const fs::path& p : created_) fs::remove(p, ec);  // only while empty
}

std::optional<FolderHolder> folder_holder(const fs::path& dir) {
  {
    std::lock_guard<std::mutex> guard(held_mutex());
    if (held_folders().contains(folder_key(dir))) return std::nullopt;
  }
  const fs::path file = dir / lock_file_name;
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  std::optional<FolderHolder> out;
  if (::flock(fd, LOCK_SH | LOCK_NB) == 0)
    ::flock(fd, LOCK_UN);
  else if (errno == EWOULDBLOCK)
    out = holder_of(fd);
  ::close(fd);
  return out;
}

}  // namespace granular
