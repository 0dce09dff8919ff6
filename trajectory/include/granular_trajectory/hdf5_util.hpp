#pragma once
// Small RAII and helper layer over the HDF5 C API, shared by the trajectory writer and the
// checkpoint. Every failure throws std::runtime_error naming the object.
#include <hdf5.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace granular::hdf5 {

class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      close_ = o.close_;
      o.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  // Gives up ownership without closing (for a close whose status the caller checks).
  hid_t release() {
    const hid_t id = id_;
    id_ = -1;
    return id;
  }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// Stops the library printing its error stack: failures are reported by the callers' exceptions,
// which name the file, instead.
void quiet_error_stack();
// Why the last failing HDF5 call failed: the innermost description on the library's error stack
// (a checksum failure is named as such: the file is damaged).
std::string failure_cause();
bool checksum_failure();

// Files: the handle's id is negative when the file cannot be created or opened (the caller names
// the file in its error); close_file reports whether the close, which writes what is still
// buffered, succeeded; flush_file hands the buffered data to the operating system.
// Files are created in the HDF5 1.8 format (metadata checksums) and every dataset with data is
// chunked with the Fletcher32 filter: a damaged file fails to read instead of giving wrong values.
Handle create_file(const std::string& path);     // truncates an existing file
Handle file_access();                            // the access properties of create_file (the format bounds)
Handle open_file_readonly(const std::string& path);
bool close_file(Handle& file);
bool flush_file(hid_t file);

Handle open_group(hid_t loc, const std::string& path);
// Any object (group or dataset) by path, to attach attributes to.
Handle open_object(hid_t loc, const std::string& path);
bool has_attr(hid_t obj, const std::string& name);
Handle create_group(hid_t loc, const std::string& path);  // creates missing parents
bool exists(hid_t loc, const std::string& path);

void write_attr(hid_t obj, const std::string& name, const std::string& value);
void write_attr(hid_t obj, const std::string& name, double value);
void write_attr(hid_t obj, const std::string& name, std::int64_t value);
void write_attr(hid_t obj, const std::string& name, std::span<const std::int32_t> value);
void write_attr(hid_t obj, const std::string& name, std::span<const double> value);
// A variable-length UTF-8 string (what h5py reads as str), for files read by other tools.
void write_attr_text(hid_t obj, const std::string& name, const std::string& value);
void write_attr_strings(hid_t obj, const std::string& name, const std::vector<std::string>& v);

// Fixed-size datasets (replaced if present).
void write_dataset(hid_t loc, const std::string& path, std::span<const double> data,
                   const std::vector<hsize_t>& dims);
void write_dataset(hid_t loc, const std::string& path, std::span<const std::int64_t> data,
                   const std::vector<hsize_t>& dims);
void write_dataset(hid_t loc, const std::string& path, std::span<const std::uint32_t> data,
                   const std::vector<hsize_t>& dims);
std::vector<double> read_doubles(hid_t loc, const std::string& path);
// One frame (first index) of a dataset growing along its first dimension.
std::vector<double> read_frame(hid_t loc, const std::string& path, std::size_t frame);
std::vector<std::int64_t> read_int64s(hid_t loc, const std::string& path);
std::vector<std::uint32_t> read_uint32s(hid_t loc, const std::string& path);
std::string read_attr_string(hid_t obj, const std::string& name);
double read_attr_double(hid_t obj, const std::string& name);
std::int64_t read_attr_int(hid_t obj, const std::string& name);

// Dataset growing along its first dimension (frames).
void create_extendible(hid_t loc, const std::string& path, hid_t type,
                       const std::vector<hsize_t>& frame_dims);
void append_frame(hid_t loc, const std::string& path, hid_t type, const void* data,
                  std::int64_t frame);
void truncate_frames(hid_t loc, const std::string& path, std::int64_t frames);

}  // namespace granular::hdf5
