#pragma once
// Test-side access to a trajectory file through the HDF5 library (the real reader).
#include <hdf5.h>

#include <filesystem>
#include <string>
#include <vector>

#include "granular/hdf5_util.hpp"

namespace granular::testing {

class TrajectoryFile {
 public:
  explicit TrajectoryFile(const std::filesystem::path& p)
      : file_(H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose) {}
  bool ok() const { return file_.get() >= 0; }
  hid_t id() const { return file_.get(); }
  std::vector<double> doubles(const std::string& path) const { return hdf5::read_doubles(id(), path); }
  std::vector<double> observable(const std::string& name) const {
    return doubles("/observables/" + name + "/value");
  }
  std::int64_t parameter_int(const std::string& name) const {
    auto g = hdf5::open_group(id(), "/parameters");
    return hdf5::read_attr_int(g.get(), name);
  }

 private:
  hdf5::Handle file_;
};

}  // namespace granular::testing
