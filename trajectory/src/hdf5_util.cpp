#include "granular_trajectory/hdf5_util.hpp"

#include <algorithm>
#include <stdexcept>

namespace granular::hdf5 {

void quiet_error_stack() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

namespace {
[[noreturn]] void fail(const std::string& what) { throw std::runtime_error("HDF5: " + what); }

hid_t check(hid_t id, const std::string& what) {
  if (id < 0) fail(what);
  return id;
}

Handle make_dataspace(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return {check(H5Screate(H5S_SCALAR), "dataspace"), H5Sclose};
  return {check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "dataspace"),
          H5Sclose};
}

void remove_if_present(hid_t loc, const std::string& path) {
  if (exists(loc, path) && H5Ldelete(loc, path.c_str(), H5P_DEFAULT) < 0) fail("cannot replace " + path);
}

void write_attr_raw(hid_t obj, const std::string& name, hid_t type, const std::vector<hsize_t>& dims,
                    const void* data) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  Handle space = make_dataspace(dims);
  Handle attr{check(H5Acreate2(obj, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    "attribute " + name),
              H5Aclose};
  if (H5Awrite(attr.get(), type, data) < 0) fail("writing attribute " + name);
}

// Chunked with the Fletcher32 checksum, so that a damaged dataset fails to read instead of
// returning wrong values: one chunk, or slabs along the first dimension of at most 16 MB.
// An empty dataset has nothing to check and stays contiguous.
Handle checked_layout(const std::vector<hsize_t>& dims, std::size_t element_size) {
  Handle dcpl{H5Pcreate(H5P_DATASET_CREATE), H5Pclose};
  hsize_t elements = 1;
  for (hsize_t d : dims) elements *= d;
  if (dims.empty() || elements == 0) return dcpl;
  std::vector<hsize_t> chunk = dims;
  const hsize_t per_row = elements / dims[0];
  const hsize_t max_rows = std::max<hsize_t>(1, (hsize_t{16} << 20) / (per_row * element_size));
  chunk[0] = std::min(dims[0], max_rows);
  if (H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) < 0 ||
      H5Pset_fletcher32(dcpl.get()) < 0)
    fail("dataset creation properties");
  return dcpl;
}

template <class T>
void write_dataset_raw(hid_t loc, const std::string& path, hid_t type, std::span<const T> data,
                       const std::vector<hsize_t>& dims) {
  remove_if_present(loc, path);
  Handle space = make_dataspace(dims);
  Handle lcpl{H5Pcreate(H5P_LINK_CREATE), H5Pclose};
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  Handle dcpl = checked_layout(dims, sizeof(T));
  Handle ds{check(H5Dcreate2(loc, path.c_str(), type, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT),
                  "dataset " + path),
            H5Dclose};
  if (!data.empty() && H5Dwrite(ds.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    fail("writing " + path);
}

template <class T>
std::vector<T> read_raw(hid_t loc, const std::string& path, hid_t type) {
  if (!exists(loc, path)) fail("missing dataset " + path);
  Handle ds{check(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), "dataset " + path), H5Dclose};
  Handle space{H5Dget_space(ds.get()), H5Sclose};
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  std::vector<T> out(static_cast<std::size_t>(count));
  if (count > 0 && H5Dread(ds.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    fail("reading " + path + ": " + failure_cause());
  return out;
}
}  // namespace

namespace {
herr_t innermost_error(unsigned n, const H5E_error2_t* e, void* data) {
  if (n == 0 && e->desc) *static_cast<std::string*>(data) = e->desc;
  return 0;
}
}  // namespace

std::string failure_cause() {
  std::string desc;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost_error, &desc);
  if (desc.find("checksum") != std::string::npos)
    return "a checksum does not match (" + desc + "): the file is damaged";
  return desc.empty() ? "the HDF5 library gives no reason" : desc;
}

bool checksum_failure() { return failure_cause().find("checksum") != std::string::npos; }

bool exists(hid_t loc, const std::string& path) {
  // Check each component so that a missing parent is not an HDF5 error.
  std::size_t pos = 0;
  while (true) {
    pos = path.find('/', pos + 1);
    const std::string prefix = path.substr(0, pos);
    if (!prefix.empty() && prefix != "/" && H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

Handle file_access() {
  // The 1.8 file format: checksums on the superblock, the object headers (and with them the
  // attributes), the heaps and the other metadata, besides the Fletcher32 of the data. (The 1.10
  // format would mark a file whose writer was killed as still open, and no reader would open it
  // without h5clear.)
  Handle fapl{H5Pcreate(H5P_FILE_ACCESS), H5Pclose};
  if (H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18) < 0) fail("file access properties");
  return fapl;
}

Handle create_file(const std::string& path) {
  const Handle fapl = file_access();
  return {H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose};
}

Handle open_file_readonly(const std::string& path) { return {H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose}; }

bool close_file(Handle& file) { return H5Fclose(file.release()) >= 0; }

bool flush_file(hid_t file) { return H5Fflush(file, H5F_SCOPE_GLOBAL) >= 0; }

Handle open_object(hid_t loc, const std::string& path) {
  return {check(H5Oopen(loc, path.c_str(), H5P_DEFAULT), "object " + path), H5Oclose};
}

bool has_attr(hid_t obj, const std::string& name) { return H5Aexists(obj, name.c_str()) > 0; }

Handle open_group(hid_t loc, const std::string& path) {
  return {check(H5Gopen2(loc, path.c_str(), H5P_DEFAULT), "group " + path), H5Gclose};
}

Handle create_group(hid_t loc, const std::string& path) {
  if (exists(loc, path)) return open_group(loc, path);
  Handle lcpl{H5Pcreate(H5P_LINK_CREATE), H5Pclose};
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  return {check(H5Gcreate2(loc, path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), "group " + path),
          H5Gclose};
}

void write_attr(hid_t obj, const std::string& name, const std::string& value) {
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.get(), value.empty() ? 1 : value.size());
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  write_attr_raw(obj, name, type.get(), {}, value.empty() ? "" : value.data());
}
void write_attr(hid_t obj, const std::string& name, double value) {
  write_attr_raw(obj, name, H5T_NATIVE_DOUBLE, {}, &value);
}
void write_attr(hid_t obj, const std::string& name, std::int64_t value) {
  write_attr_raw(obj, name, H5T_NATIVE_INT64, {}, &value);
}
void write_attr(hid_t obj, const std::string& name, std::span<const std::int32_t> value) {
  write_attr_raw(obj, name, H5T_NATIVE_INT32, {value.size()}, value.data());
}
void write_attr(hid_t obj, const std::string& name, std::span<const double> value) {
  write_attr_raw(obj, name, H5T_NATIVE_DOUBLE, {value.size()}, value.data());
}
void write_attr_text(hid_t obj, const std::string& name, const std::string& value) {
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const char* data = value.c_str();
  write_attr_raw(obj, name, type.get(), {}, &data);
}
void write_attr_strings(hid_t obj, const std::string& name, const std::vector<std::string>& v) {
  std::size_t width = 1;
  for (const auto& s : v) width = std::max(width, s.size());
  std::string buf(width * v.size(), '\0');
  for (std::size_t i = 0; i < v.size(); ++i) buf.replace(i * width, v[i].size(), v[i]);
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.get(), width);
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  write_attr_raw(obj, name, type.get(), {v.size()}, buf.data());
}

void write_dataset(hid_t loc, const std::string& path, std::span<const double> data,
                   const std::vector<hsize_t>& dims) {
  write_dataset_raw(loc, path, H5T_NATIVE_DOUBLE, data, dims);
}
void write_dataset(hid_t loc, const std::string& path, std::span<const std::int64_t> data,
                   const std::vector<hsize_t>& dims) {
  write_dataset_raw(loc, path, H5T_NATIVE_INT64, data, dims);
}
void write_dataset(hid_t loc, const std::string& path, std::span<const std::uint32_t> data,
                   const std::vector<hsize_t>& dims) {
  write_dataset_raw(loc, path, H5T_NATIVE_UINT32, data, dims);
}
std::vector<double> read_doubles(hid_t loc, const std::string& path) {
  return read_raw<double>(loc, path, H5T_NATIVE_DOUBLE);
}
std::vector<double> read_frame(hid_t loc, const std::string& path, std::size_t frame) {
  if (!exists(loc, path)) fail("missing dataset " + path);
  Handle ds{check(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), "dataset " + path), H5Dclose};
  Handle space{H5Dget_space(ds.get()), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  if (dims.empty() || frame >= dims[0]) fail(path + " has no frame " + std::to_string(frame));
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = frame;
  count[0] = 1;
  H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  Handle mem{H5Screate_simple(rank, count.data(), nullptr), H5Sclose};
  hsize_t size = 1;
  for (std::size_t d = 1; d < dims.size(); ++d) size *= dims[d];
  std::vector<double> out(size);
  if (H5Dread(ds.get(), H5T_NATIVE_DOUBLE, mem.get(), space.get(), H5P_DEFAULT, out.data()) < 0)
    fail("reading " + path + ": " + failure_cause());
  return out;
}

std::vector<std::int64_t> read_int64s(hid_t loc, const std::string& path) {
  return read_raw<std::int64_t>(loc, path, H5T_NATIVE_INT64);
}
std::vector<std::uint32_t> read_uint32s(hid_t loc, const std::string& path) {
  return read_raw<std::uint32_t>(loc, path, H5T_NATIVE_UINT32);
}

std::string read_attr_string(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0) fail("missing attribute " + name);
  Handle attr{check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "attribute " + name), H5Aclose};
  Handle ftype{H5Aget_type(attr.get()), H5Tclose};
  if (H5Tget_class(ftype.get()) != H5T_STRING) fail("attribute " + name + " is not a string");
  if (H5Tis_variable_str(ftype.get()) > 0) {
    char* s = nullptr;
    Handle mtype{H5Tcopy(H5T_C_S1), H5Tclose};
    H5Tset_size(mtype.get(), H5T_VARIABLE);
    if (H5Aread(attr.get(), mtype.get(), &s) < 0) fail("reading attribute " + name);
    std::string out = s ? s : "";
    H5free_memory(s);
    return out;
  }
  const std::size_t size = H5Tget_size(ftype.get());
  std::string buf(size, '\0');
  if (H5Aread(attr.get(), ftype.get(), buf.data()) < 0) fail("reading attribute " + name);
  buf.resize(buf.find('\0') == std::string::npos ? size : buf.find('\0'));
  return buf;
}
double read_attr_double(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0) fail("missing attribute " + name);
  Handle attr{check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "attribute " + name), H5Aclose};
  double v = 0.0;
  if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) < 0) fail("reading attribute " + name);
  return v;
}
std::int64_t read_attr_int(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0) fail("missing attribute " + name);
  Handle attr{check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "attribute " + name), H5Aclose};
  std::int64_t v = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_INT64, &v) < 0) fail("reading attribute " + name);
  return v;
}

void create_extendible(hid_t loc, const std::string& path, hid_t type,
                       const std::vector<hsize_t>& frame_dims) {
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{1};
  for (hsize_t d : frame_dims) {
    dims.push_back(d);
    maxdims.push_back(d);
    chunk.push_back(d);
  }
  // Small per-frame records (scalars) are chunked over many frames.
  hsize_t frame_size = 1;
  for (hsize_t d : frame_dims) frame_size *= d;
  if (frame_size < 1024) chunk[0] = 1024 / frame_size;
  Handle space{check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()),
                     "dataspace"),
               H5Sclose};
  Handle dcpl{H5Pcreate(H5P_DATASET_CREATE), H5Pclose};
  H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
  H5Pset_fletcher32(dcpl.get());  // each chunk (a frame of particle data) checked on every read
  Handle lcpl{H5Pcreate(H5P_LINK_CREATE), H5Pclose};
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  Handle ds{check(H5Dcreate2(loc, path.c_str(), type, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT),
                  "dataset " + path),
            H5Dclose};
}

void append_frame(hid_t loc, const std::string& path, hid_t type, const void* data,
                  std::int64_t frame) {
  Handle ds{check(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), "dataset " + path), H5Dclose};
  Handle space{H5Dget_space(ds.get()), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  dims[0] = static_cast<hsize_t>(frame + 1);
  if (H5Dset_extent(ds.get(), dims.data()) < 0) fail("extending " + path);
  Handle file_space{H5Dget_space(ds.get()), H5Sclose};
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = static_cast<hsize_t>(frame);
  count[0] = 1;
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  Handle mem_space{H5Screate_simple(rank, count.data(), nullptr), H5Sclose};
  if (H5Dwrite(ds.get(), type, mem_space.get(), file_space.get(), H5P_DEFAULT, data) < 0)
    fail("writing " + path);
}

void truncate_frames(hid_t loc, const std::string& path, std::int64_t frames) {
  Handle ds{check(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), "dataset " + path), H5Dclose};
  Handle space{H5Dget_space(ds.get()), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  if (static_cast<std::int64_t>(dims[0]) < frames) fail(path + " has fewer frames than the checkpoint");
  dims[0] = static_cast<hsize_t>(frames);
  if (H5Dset_extent(ds.get(), dims.data()) < 0) fail("truncating " + path);
}

}  // namespace granular::hdf5
