#pragma once
// Test-side access to a trajectory file through the trajectory library's reader (the real HDF5
// library underneath); ok() is false when the file cannot be opened.
#include <hdf5.h>

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "granular_trajectory/h5md.hpp"
#include "granular_trajectory/hdf5_util.hpp"

namespace granular::testing {

class TrajectoryFile {
 public:
  explicit TrajectoryFile(const std::filesystem::path& p) {
    try {
      reader_.emplace(p);
    } catch (const std::runtime_error&) {
    }
  }
  bool ok() const { return reader_.has_value(); }
  hid_t id() const { return reader_->file_id(); }
  std::vector<double> doubles(const std::string& path) const { return reader_->doubles(path); }
  std::vector<double> observable(const std::string& name) const { return reader_->observable(name); }
  std::int64_t parameter_int(const std::string& name) const { return reader_->parameter_int(name); }

 private:
  std::optional<h5md::Reader> reader_;
};

}  // namespace granular::testing
