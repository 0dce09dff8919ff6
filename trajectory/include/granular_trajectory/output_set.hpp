#pragma once
// The files one command writes into a folder, put in place as a whole or not at all: every file
// is written into the staging folder DIR/.granular-staging (each fsync'ed), then a journal of
// what goes where is written and fsync'ed (the point of no return), then the staged files are
// renamed into DIR (a folder of them, e.g. snapshots/, replaces the old one whole), the set's
// earlier members that were not written again are removed, and the set's manifest
// DIR/.granular-<name>.set (its members) is written last. A command that fails or is killed
// before the journal leaves DIR as it was; one killed after it is completed by the next command
// that takes the folder (or by a reader of its outputs): never a mix of two sets.
// The caller holds the folder's lock (FolderLock) for the set's life.
#include <filesystem>
#include <string>
#include <vector>

namespace granular {

inline constexpr const char* staging_folder_name = ".granular-staging";

class OutputSet {
 public:
  // Completes or discards what an interrupted command left in `dir`, then starts an empty
  // staging folder. `name` names the set (its manifest); `members` are the names directly in
  // `dir` that belong to the set even when this command does not write them (removed at commit).
  OutputSet(const std::filesystem::path& dir, std::string name, std::vector<std::string> members);
  // Not committed: the staging folder is removed and `dir` keeps its earlier set.
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  const std::filesystem::path& dir() const { return dir_; }
  const std::filesystem::path& staging() const { return staging_; }
  // Whether `target` lies in dir() (or below it), and where it is written until the commit.
  bool contains(const std::filesystem::path& target) const;
  std::filesystem::path staged(const std::filesystem::path& target) const;

  // Puts every staged file in place together (WriteError when that fails; before the journal is
  // on the disk `dir` is then unchanged).
  void commit();

  // The set this process is writing (the analysis's writers send its files there), or nullptr.
  static OutputSet* active();

 private:
  std::filesystem::path dir_, staging_;
  std::string name_;
  std::vector<std::string> members_;
  bool committed_ = false;
  OutputSet* previous_ = nullptr;
};

// Whether `dir` holds a journal of a commit that was interrupted while its files were being put
// in place, and its completion (the caller holds the folder's lock).
bool commit_pending(const std::filesystem::path& dir);
void complete_pending_commit(const std::filesystem::path& dir);

}  // namespace granular
