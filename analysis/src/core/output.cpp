#include "granular_analysis/core/output.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <system_error>

#include "granular_analysis/core/common.hpp"
#include "granular_analysis/core/error.hpp"
#include "granular_trajectory/folder_lock.hpp"
#include "granular_trajectory/output_set.hpp"

namespace fs = std::filesystem;

namespace granular_analysis {

namespace {

// Inside the output set being written (OutputSet::active()) a file goes to the set's staging
// folder, put in place with the rest of the set at its commit.
fs::path destination(const fs::path& target) {
  const granular::OutputSet* set = granular::OutputSet::active();
  return set && set->contains(target) ? set->staged(target) : target;
}

fs::path partial_name(const fs::path& target) { return target.string() + ".tmp"; }

void commit(const fs::path& partial, const fs::path& target) {
  std::error_code error;
  fs::rename(partial, target, error);
  if (error) {
    fs::remove(partial, error);
    throw InputError(target, "cannot rename from " + partial.string() + ": " + error.message());
  }
}

}  // namespace

void write_atomically(const fs::path& given, const std::function<void(std::ostream&)>& write) {
  const fs::path target = destination(given);
  const fs::path partial = partial_name(target);
  {
    std::ofstream out(partial);
    if (!out) throw InputError(partial, "cannot be created");
    write(out);
    out.close();
    if (!out) {
      const int e = errno;
      std::error_code ignored;
      fs::remove(partial, ignored);
      throw InputError(given, std::string("cannot be written (") +
                                  (e ? std::strerror(e) : "the write failed") +
                                  "); nothing of this analysis was put in place");
    }
  }
  commit(partial, target);
}

void write_file_atomically(const fs::path& given, const std::function<void(const fs::path&)>& write) {
  const fs::path target = destination(given);
  const fs::path partial = partial_name(target);
  try {
    write(partial);
  } catch (...) {
    std::error_code ignored;
    fs::remove(partial, ignored);
    throw;
  }
  if (!fs::exists(partial)) throw InputError(partial, "was not written");
  commit(partial, target);
}

void create_output_directory(const fs::path& given) {
  const fs::path dir = destination(given);
  std::error_code error;
  fs::create_directories(dir, error);
  if (error || !fs::is_directory(dir))
    throw InputError(dir, "cannot create output directory" + (error ? ": " + error.message() : ""));
}

nlohmann::json read_json(const fs::path& file) {
  // Outputs an interrupted analysis had begun to put in place are completed first (never a mix
  // of two sets), unless another process holds the folder.
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  if (granular::commit_pending(dir)) {
    const granular::FolderLock lock(dir);
    granular::complete_pending_commit(dir);
  }
  std::ifstream in(file);
  if (!in) throw InputError(file, "no such file");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, std::string("not valid JSON (") + e.what() + ")");
  }
}

void write_json(const fs::path& target, const nlohmann::json& doc) {
  write_atomically(target, [&](std::ostream& out) { out << doc.dump(2) << '\n'; });
}

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

nlohmann::json estimate(double value, double ci95) {
  return {{"value", finite_or_null(value)}, {"ci95", finite_or_null(ci95)}};
}

}  // namespace granular_analysis
