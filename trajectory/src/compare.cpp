#include "granular_trajectory/compare.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <hdf5.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <optional>

#include "granular_trajectory/hdf5_util.hpp"
#include "granular_trajectory/input_error.hpp"

namespace granular::h5md {

namespace {

namespace fs = std::filesystem;
using hdf5::Handle;

struct Object {
  H5O_type_t type = H5O_TYPE_UNKNOWN;
};

// Every object below `group` (itself included), by path.
std::map<std::string, Object> objects_below(hid_t file, const std::string& group) {
  std::map<std::string, Object> out;
  if (!hdf5::exists(file, group)) return out;
  struct Visit {
    std::string root;
    std::map<std::string, Object>* out;
  } visit{group, &out};
  const Handle g(H5Oopen(file, group.c_str(), H5P_DEFAULT), H5Oclose);
#if H5_VERSION_GE(1, 12, 0)
  H5Ovisit3(
      g.get(), H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t, const char* name, const H5O_info2_t* info, void* data) -> herr_t {
#else
  H5Ovisit2(
      g.get(), H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t, const char* name, const H5O_info_t* info, void* data) -> herr_t {
#endif
        auto* v = static_cast<Visit*>(data);
        const std::string rel = name;
        const std::string path = rel == "." ? v->root : v->root + (v->root.ends_with('/') ? "" : "/") + rel;
        (*v->out)[path] = Object{info->type};
        return 0;
      },
      &visit, H5O_INFO_BASIC);
  return out;
}

std::vector<hsize_t> shape_of(hid_t space) {
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(0, H5Sget_simple_extent_ndims(space))));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

std::string shape_text(const std::vector<hsize_t>& dims) {
  return fmt::format("[{}]", fmt::join(dims, "]["));
}

// The difference of two types, or "".
std::string type_difference(hid_t ta, hid_t tb) {
  if (H5Tequal(ta, tb) > 0) return "";
  return fmt::format("types differ (class {} size {} against class {} size {})",
                     static_cast<int>(H5Tget_class(ta)), H5Tget_size(ta), static_cast<int>(H5Tget_class(tb)),
                     H5Tget_size(tb));
}

// Raw bytes of a dataset's slab [first, first + count) along its first dimension, in its
// file type (so that the comparison is of the stored values, bit for bit).
std::vector<unsigned char> read_slab(hid_t ds, hid_t type, const std::vector<hsize_t>& dims, hsize_t first,
                                     hsize_t count, const std::string& what) {
  std::size_t per_row = H5Tget_size(type);
  for (std::size_t d = 1; d < dims.size(); ++d) per_row *= static_cast<std::size_t>(dims[d]);
  std::vector<unsigned char> out(per_row * static_cast<std::size_t>(count));
  if (out.empty()) return out;
  if (dims.empty()) {
    if (H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
      throw std::runtime_error("cannot read " + what + ": " + hdf5::failure_cause());
    return out;
  }
  const Handle file_space(H5Dget_space(ds), H5Sclose);
  std::vector<hsize_t> start(dims.size(), 0), n = dims;
  start[0] = first;
  n[0] = count;
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, n.data(), nullptr);
  const Handle memory(H5Screate_simple(static_cast<int>(n.size()), n.data(), nullptr), H5Sclose);
  if (H5Dread(ds, type, memory.get(), file_space.get(), H5P_DEFAULT, out.data()) < 0)
    throw std::runtime_error("cannot read " + what + ": " + hdf5::failure_cause());
  return out;
}

std::string dataset_difference(hid_t fa, hid_t fb, const std::string& path) {
  const Handle a(H5Dopen2(fa, path.c_str(), H5P_DEFAULT), H5Dclose),
      b(H5Dopen2(fb, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (a.get() < 0 || b.get() < 0) throw std::runtime_error("cannot open dataset " + path);
  const Handle ta(H5Dget_type(a.get()), H5Tclose), tb(H5Dget_type(b.get()), H5Tclose);
  if (H5Tis_variable_str(ta.get()) > 0 || H5Tget_class(ta.get()) == H5T_VLEN)
    return path + ": a variable-length dataset, not compared";
  if (std::string t = type_difference(ta.get(), tb.get()); !t.empty()) return path + ": " + t;
  const Handle sa(H5Dget_space(a.get()), H5Sclose), sb(H5Dget_space(b.get()), H5Sclose);
  const std::vector<hsize_t> da = shape_of(sa.get()), db = shape_of(sb.get());
  if (da != db) return fmt::format("{}: shape {} against {}", path, shape_text(da), shape_text(db));
  const hsize_t rows = da.empty() ? 1 : da[0];
  std::size_t per_row = H5Tget_size(ta.get());
  for (std::size_t d = 1; d < da.size(); ++d) per_row *= static_cast<std::size_t>(da[d]);
  const hsize_t step = std::max<hsize_t>(1, (hsize_t{16} << 20) / std::max<std::size_t>(per_row, 1));
  for (hsize_t first = 0; first < rows; first += step) {
    const hsize_t count = std::min(step, rows - first);
    const auto va = read_slab(a.get(), ta.get(), da, first, count, path);
    const auto vb = read_slab(b.get(), tb.get(), db, first, count, path);
    if (va != vb) {
      const auto at = std::mismatch(va.begin(), va.end(), vb.begin()).first - va.begin();
      const std::size_t row = static_cast<std::size_t>(first) + static_cast<std::size_t>(at) / per_row;
      return fmt::format(
          "{}: values differ (first at index {} along the first dimension, byte {} of its row)", path, row,
          static_cast<std::size_t>(at) % per_row);
    }
  }
  return "";
}

// The attributes of an object, by name: their types' text and values, comparable as strings.
std::map<std::string, std::string> attributes_of(hid_t object) {
  std::map<std::string, std::string> out;
#if H5_VERSION_GE(1, 12, 0)
  H5O_info2_t info{};
  H5Oget_info3(object, &info, H5O_INFO_NUM_ATTRS);
#else
  H5O_info_t info{};
  H5Oget_info2(object, &info, H5O_INFO_NUM_ATTRS);
#endif
  for (hsize_t k = 0; k < info.num_attrs; ++k) {
    const Handle attr(H5Aopen_by_idx(object, ".", H5_INDEX_NAME, H5_ITER_INC, k, H5P_DEFAULT, H5P_DEFAULT),
                      H5Aclose);
    if (attr.get() < 0) continue;
    char name[1024] = {};
    H5Aget_name(attr.get(), sizeof name, name);
    const Handle type(H5Aget_type(attr.get()), H5Tclose);
    const Handle space(H5Aget_space(attr.get()), H5Sclose);
    const hssize_t points = H5Sget_simple_extent_npoints(space.get());
    std::string value =
        fmt::format("class {} size {} points {}: ", static_cast<int>(H5Tget_class(type.get())),
                    H5Tget_size(type.get()), points);
    if (H5Tis_variable_str(type.get()) > 0) {
      std::vector<char*> strings(static_cast<std::size_t>(std::max<hssize_t>(points, 1)), nullptr);
      const Handle memory(H5Tget_native_type(type.get(), H5T_DIR_ASCEND), H5Tclose);
      if (H5Aread(attr.get(), memory.get(), strings.data()) >= 0)
        for (char* s : strings) {
          value += s ? s : "";
          value += '\0';
        }
      H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, strings.data());
    } else {
      std::string bytes(H5Tget_size(type.get()) * static_cast<std::size_t>(std::max<hssize_t>(points, 1)),
                        '\0');
      if (H5Aread(attr.get(), type.get(), bytes.data()) >= 0) value += bytes;
    }
    out[name] = value;
  }
  return out;
}

std::string attribute_difference(hid_t fa, hid_t fb, const std::string& path) {
  const Handle a(H5Oopen(fa, path.c_str(), H5P_DEFAULT), H5Oclose),
      b(H5Oopen(fb, path.c_str(), H5P_DEFAULT), H5Oclose);
  const auto ma = attributes_of(a.get()), mb = attributes_of(b.get());
  for (const auto& [name, value] : ma) {
    const auto it = mb.find(name);
    if (it == mb.end()) return fmt::format("{}: attribute {} only in the first file", path, name);
    if (it->second != value) return fmt::format("{}: attribute {} differs", path, name);
  }
  for (const auto& [name, value] : mb)
    if (!ma.contains(name)) return fmt::format("{}: attribute {} only in the second file", path, name);
  return "";
}

Handle open_readonly(const fs::path& file) {
  if (!fs::exists(file)) throw InputError(file, "no such file");
  Handle h = hdf5::open_file_readonly(file.string());
  if (h.get() < 0) throw InputError(file, "cannot be opened as HDF5 (" + hdf5::failure_cause() + ")");
  return h;
}

}  // namespace

std::string first_difference(const fs::path& a, const fs::path& b, const std::vector<std::string>& groups) {
  hdf5::quiet_error_stack();
  const Handle fa = open_readonly(a), fb = open_readonly(b);
  try {
    for (const std::string& group : groups) {
      const auto oa = objects_below(fa.get(), group), ob = objects_below(fb.get(), group);
      if (oa.empty() && ob.empty()) return group + ": in neither file";
      for (const auto& [path, object] : oa) {
        const auto it = ob.find(path);
        if (it == ob.end()) return path + ": only in " + a.string();
        if (it->second.type != object.type) return path + ": a group in one file, a dataset in the other";
      }
      for (const auto& [path, object] : ob)
        if (!oa.contains(path)) return path + ": only in " + b.string();
      for (const auto& [path, object] : oa) {
        if (object.type == H5O_TYPE_DATASET)
          if (std::string d = dataset_difference(fa.get(), fb.get(), path); !d.empty()) return d;
        if (std::string d = attribute_difference(fa.get(), fb.get(), path); !d.empty()) return d;
      }
    }
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const InputError*>(&e)) throw;
    throw InputError(a, std::string("cannot be compared with ") + b.string() + ": " + e.what());
  }
  return "";
}

void drop_last_frame(const fs::path& file) {
  hdf5::quiet_error_stack();
  const Handle fapl = hdf5::file_access();
  const Handle f(H5Fopen(file.c_str(), H5F_ACC_RDWR, fapl.get()), H5Fclose);
  if (f.get() < 0) throw InputError(file, "cannot be opened for writing (" + hdf5::failure_cause() + ")");
  std::vector<std::string> paths;
  for (const char* group : {"/particles", "/observables"})
    for (const auto& [path, object] : objects_below(f.get(), group))
      if (object.type == H5O_TYPE_DATASET) paths.push_back(path);
  for (const std::string& path : paths) {
    const Handle ds(H5Dopen2(f.get(), path.c_str(), H5P_DEFAULT), H5Dclose);
    const Handle space(H5Dget_space(ds.get()), H5Sclose);
    std::vector<hsize_t> dims = shape_of(space.get()), max(dims.size());
    H5Sget_simple_extent_dims(space.get(), dims.data(), max.data());
    if (dims.empty() || max[0] != H5S_UNLIMITED || dims[0] == 0) continue;
    --dims[0];
    if (H5Dset_extent(ds.get(), dims.data()) < 0) throw InputError(file, "cannot shorten " + path);
  }
}

}  // namespace granular::h5md
