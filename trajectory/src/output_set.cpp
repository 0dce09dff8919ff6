#include "granular_trajectory/output_set.hpp"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include "granular_trajectory/disk.hpp"

namespace granular {

namespace fs = std::filesystem;

namespace {

OutputSet*& active_set() {
  static OutputSet* set = nullptr;
  return set;
}

constexpr const char* journal_name = ".commit";
constexpr const char* replaced_name = ".replaced";

fs::path manifest_path(const fs::path& dir, const std::string& name) {
  return dir / (".granular-" + name + ".set");
}

// The names a manifest lists (none when it is absent or unreadable).
std::vector<std::string> read_names(const fs::path& file) {
  std::vector<std::string> names;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) names.push_back(line);
  return names;
}

// fsync of every file and folder below `root`, and of `root`.
void sync_tree(const fs::path& root, const std::string& what) {
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.is_regular_file())
      sync_file(entry.path(), what);
    else if (entry.is_directory())
      sync_directory(entry.path(), what);
  }
  sync_directory(root, what);
}

void write_synced(const fs::path& file, const std::string& text, const std::string& what) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw WriteError(file, what, "the write failed (is the disk full?)");
    }
  }
  commit_file(tmp, file, what);
}

struct Journal {
  std::string name;
  std::vector<std::string> put, remove;
};

// A journal is valid only once its last line is written.
bool read_journal(const fs::path& file, Journal& j) {
  std::ifstream in(file);
  std::string line;
  bool ended = false;
  while (std::getline(in, line)) {
    if (line == "end") {
      ended = true;
      break;
    }
    const auto space = line.find(' ');
    if (space == std::string::npos) return false;
    const std::string key = line.substr(0, space), value = line.substr(space + 1);
    if (key == "set")
      j.name = value;
    else if (key == "put")
      j.put.push_back(value);
    else if (key == "remove")
      j.remove.push_back(value);
    else
      return false;
  }
  return ended && !j.name.empty();
}

// Puts the staged files of a journal in place; repeatable after an interruption at any point.
void apply(const fs::path& dir, const fs::path& staging, const Journal& j) {
  const std::string what = "the outputs staged in " + staging.string();
  std::error_code ec;
  for (const std::string& name : j.put) {
    const fs::path from = staging / name, to = dir / name;
    if (!fs::exists(fs::symlink_status(from))) continue;  // already in place
    if (fs::is_directory(from) && fs::exists(fs::symlink_status(to))) {
      const fs::path aside = staging / replaced_name / name;
      fs::create_directories(aside.parent_path());
      fs::remove_all(aside, ec);
      fs::rename(to, aside, ec);
      if (ec) throw WriteError(to, what, "cannot move the old " + name + " aside: " + ec.message());
    }
    fs::rename(from, to, ec);
    if (ec) throw WriteError(to, what, "cannot put it in place: " + ec.message());
  }
  for (const std::string& name : j.remove) {
    fs::remove_all(dir / name, ec);
    if (ec) throw WriteError(dir / name, what, "cannot remove the earlier output: " + ec.message());
  }
  std::string manifest;
  for (const std::string& name : j.put) manifest += name + "\n";
  write_synced(manifest_path(dir, j.name), manifest, "the manifest of the outputs");
  sync_directory(dir, what);
  fs::remove_all(staging, ec);
}

}  // namespace

bool commit_pending(const fs::path& dir) {
  Journal j;
  return read_journal(dir / staging_folder_name / journal_name, j);
}

void complete_pending_commit(const fs::path& dir) {
  const fs::path staging = dir / staging_folder_name;
  if (!fs::exists(staging)) return;
  Journal j;
  if (read_journal(staging / journal_name, j)) {
    apply(dir, staging, j);
  } else {
    std::error_code ec;
    fs::remove_all(staging, ec);  // a set never committed: the folder keeps the earlier one
  }
}

OutputSet::OutputSet(const fs::path& dir, std::string name, std::vector<std::string> members)
    : dir_(fs::absolute(dir).lexically_normal()),
      staging_(dir_ / staging_folder_name),
      name_(std::move(name)),
      members_(std::move(members)) {
  complete_pending_commit(dir_);
  std::error_code ec;
  fs::create_directories(staging_, ec);
  if (ec) throw WriteError(staging_, "the staging folder", "cannot create it: " + ec.message());
  previous_ = active_set();
  active_set() = this;
}

OutputSet::~OutputSet() {
  if (active_set() == this) active_set() = previous_;
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

OutputSet* OutputSet::active() { return active_set(); }

bool OutputSet::contains(const fs::path& target) const {
  const fs::path relative = fs::absolute(target).lexically_normal().lexically_relative(dir_);
  if (relative.empty()) return false;
  const fs::path first = *relative.begin();
  return first != ".." && first != staging_folder_name;
}

fs::path OutputSet::staged(const fs::path& target) const {
  const fs::path relative = fs::absolute(target).lexically_normal().lexically_relative(dir_);
  return relative == "." ? staging_ : staging_ / relative;
}

void OutputSet::commit() {
  const std::string what = "the outputs of " + dir_.string();
  Journal j;
  j.name = name_;
  std::vector<std::string> documents;  // the JSON documents go in last: readers look for them
  for (const auto& entry : fs::directory_iterator(staging_)) {
    const std::string n = entry.path().filename().string();
    if (n == journal_name || n == replaced_name) continue;
    (entry.path().extension() == ".json" ? documents : j.put).push_back(n);
  }
  std::sort(j.put.begin(), j.put.end());
  std::sort(documents.begin(), documents.end());
  j.put.insert(j.put.end(), documents.begin(), documents.end());
  std::set<std::string> earlier(members_.begin(), members_.end());
  for (const std::string& n : read_names(manifest_path(dir_, name_))) earlier.insert(n);
  for (const std::string& n : earlier)
    if (std::find(j.put.begin(), j.put.end(), n) == j.put.end() && fs::exists(fs::symlink_status(dir_ / n)))
      j.remove.push_back(n);
  sync_tree(staging_, what);
  std::string text = "set " + name_ + "\n";
  for (const std::string& n : j.put) text += "put " + n + "\n";
  for (const std::string& n : j.remove) text += "remove " + n + "\n";
  text += "end\n";
  write_synced(staging_ / journal_name, text, "the journal of the outputs");
  committed_ = true;  // from here on the set is the folder's: completed now or by the next command
  apply(dir_, staging_, j);
  if (active_set() == this) active_set() = previous_;
}

}  // namespace granular
