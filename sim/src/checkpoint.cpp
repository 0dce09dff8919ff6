#include "granular_sim/checkpoint.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <limits>
#include <stdexcept>
#include <tuple>

#include "granular_trajectory/disk.hpp"
#include "granular_trajectory/hdf5_util.hpp"

namespace granular {

namespace {
using hdf5::Handle;

std::array<double, 21> scalars(const System& s) {
  std::array<double, 21> a{};
  a[0] = s.time;
  a[1] = s.cell.L[0];
  a[2] = s.cell.L[1];
  a[3] = s.cell.L[2];
  a[4] = s.cell.offset;
  a[5] = s.budget.work_shear;
  a[6] = s.budget.dissipated_normal;
  a[7] = s.budget.dissipated_tangential;
  a[8] = s.budget.dissipated_sliding;
  for (int c = 0; c < 9; ++c) a[9 + c] = s.stress.contact[c];
  a[18] = s.budget.work_walls;
  return a;
}
}  // namespace

namespace {

// About the bytes of a checkpoint: the datasets below and HDF5's records.
std::uintmax_t checkpoint_bytes(const System& s, const CheckpointInfo& info) {
  const auto nl = s.neighbours.state();
  const std::size_t n = s.p.n;
  const std::size_t bytes = 8 * (21 + 9 + n * (1 + 15 + 3 + 1 + 1) + 3) + 4 * n + 4 * (nl.start.size() + nl.j.size()) +
                            8 * (nl.xi.size() + nl.disp.size()) + info.scene_toml.size();
  return static_cast<std::uintmax_t>(1.1 * static_cast<double>(bytes)) + 32 * 1024;
}

void write_checkpoint_file(hid_t id, const System& s, const CheckpointInfo& info) {
  const auto n = static_cast<hsize_t>(s.p.n);
  auto root = hdf5::open_group(id, "/");
  hdf5::write_attr(root.get(), "scene", info.scene_toml);
  hdf5::write_attr(root.get(), "frames", info.frames);
  hdf5::write_attr(root.get(), "energy_reference", info.energy_reference);
  hdf5::write_attr(root.get(), "last_frame_time", info.last_frame_time);
  hdf5::write_attr(root.get(), "step", s.step);
  hdf5::write_attr(root.get(), "threads", static_cast<std::int64_t>(s.threads));
  hdf5::write_attr(root.get(), "stress_steps", s.stress.steps);
  const auto sc = scalars(s);
  hdf5::write_dataset(id, "scalars", std::span<const double>(sc), {sc.size()});
  hdf5::write_dataset(id, "stress_kinetic", std::span<const double>(s.stress.kinetic), {9});
  hdf5::write_dataset(id, "radius", std::span<const double>(s.p.radius), {n});
  for (auto [name, v] : {std::pair{"x", &s.p.x}, {"v", &s.p.v}, {"w", &s.p.w}, {"f", &s.p.f}, {"torque", &s.p.torque}})
    hdf5::write_dataset(id, name, std::span<const double>(*v), {n, 3});
  hdf5::write_dataset(id, "image", std::span<const std::int64_t>(s.p.image), {n, 3});
  hdf5::write_dataset(id, "nonaffine_dx", std::span<const double>(s.p.nonaffine_dx), {n});
  hdf5::write_dataset(id, "species", std::span<const std::int64_t>(s.p.species), {n});
  hdf5::write_dataset(id, "id", std::span<const std::uint32_t>(s.p.id), {n});
  const auto nl = s.neighbours.state();
  hdf5::write_dataset(id, "neighbours/start", std::span<const std::uint32_t>(nl.start), {nl.start.size()});
  hdf5::write_dataset(id, "neighbours/j", std::span<const std::uint32_t>(nl.j), {nl.j.size()});
  hdf5::write_dataset(id, "neighbours/spring", std::span<const double>(nl.xi), {nl.xi.size()});
  hdf5::write_dataset(id, "neighbours/displacement", std::span<const double>(nl.disp), {nl.disp.size()});
  const std::array<double, 3> nls{nl.affine_strain, nl.max_cutoff, static_cast<double>(nl.builds)};
  hdf5::write_dataset(id, "neighbours/scalars", std::span<const double>(nls), {3});
  if (!hdf5::flush_file(id)) throw std::runtime_error("HDF5 could not flush it (is the disk full?)");
}

}  // namespace

// The checkpoint replaces the last one only once it is complete and on the disk: written into
// FILE.tmp (refused before it starts when it cannot fit), every HDF5 status checked, closed,
// fsync'ed, renamed over FILE and the folder fsync'ed. On any failure FILE.tmp is removed and
// FILE, the last good checkpoint, stays.
void write_checkpoint(const std::filesystem::path& file, const System& s, const CheckpointInfo& info) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  const std::string what = fmt::format("the checkpoint at step {} ({} frames)", s.step, info.frames);
  try {
    require_space(tmp, checkpoint_bytes(s, info), what);
    Handle f = hdf5::create_file(tmp.string());
    if (f.get() < 0) throw WriteError(tmp, what, "cannot create the file");
    try {
      write_checkpoint_file(f.get(), s, info);
    } catch (const WriteError&) {
      throw;
    } catch (const std::runtime_error& e) {
      throw WriteError(tmp, what, e.what());
    }
    if (!hdf5::close_file(f)) throw WriteError(tmp, what, "HDF5 could not close it (is the disk full?)");
    commit_file(tmp, file, what);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

std::int64_t checkpoint_frames(const std::filesystem::path& file) {
  try {
    Handle f = hdf5::open_file_readonly(file.string());
    if (f.get() < 0) return 0;
    auto root = hdf5::open_group(f.get(), "/");
    return hdf5::read_attr_int(root.get(), "frames");
  } catch (const std::runtime_error&) {
    return 0;
  }
}

CheckpointInfo read_checkpoint(const std::filesystem::path& file, System& s) {
  Handle f = hdf5::open_file_readonly(file.string());
  if (f.get() < 0) throw std::runtime_error("cannot open it as HDF5: " + hdf5::failure_cause());
  const hid_t id = f.get();
  auto root = hdf5::open_group(id, "/");
  CheckpointInfo info;
  info.scene_toml = hdf5::read_attr_string(root.get(), "scene");
  info.frames = hdf5::read_attr_int(root.get(), "frames");
  info.energy_reference = hdf5::read_attr_double(root.get(), "energy_reference");
  info.last_frame_time = hdf5::has_attr(root.get(), "last_frame_time")
                             ? hdf5::read_attr_double(root.get(), "last_frame_time")
                             : std::numeric_limits<double>::quiet_NaN();
  s.step = hdf5::read_attr_int(root.get(), "step");
  if (hdf5::has_attr(root.get(), "threads")) info.threads = hdf5::read_attr_int(root.get(), "threads");
  s.stress.steps = hdf5::read_attr_int(root.get(), "stress_steps");
  const auto radius = hdf5::read_doubles(id, "radius");
  s.p.resize(radius.size());
  for (std::size_t i = 0; i < radius.size(); ++i) s.p.set_radius(i, radius[i]);
  const std::size_t n = radius.size();
  const auto sized = [&](const char* name, std::size_t have, std::size_t want) {
    if (have != want)
      throw std::runtime_error("dataset " + std::string(name) + " holds " + std::to_string(have) +
                               " values, " + std::to_string(want) + " expected for " + std::to_string(n) +
                               " particles");
  };
  const auto sc = hdf5::read_doubles(id, "scalars");
  sized("scalars", sc.size(), 21);
  s.time = sc[0];
  s.cell.L = {sc[1], sc[2], sc[3]};
  s.cell.offset = sc[4];
  s.budget = {sc[5], sc[18], sc[6], sc[7], sc[8]};
  for (int c = 0; c < 9; ++c) s.stress.contact[c] = sc[9 + c];
  const auto sk = hdf5::read_doubles(id, "stress_kinetic");
  sized("stress_kinetic", sk.size(), 9);
  std::copy(sk.begin(), sk.end(), s.stress.kinetic.begin());
  s.p.x = hdf5::read_doubles(id, "x");
  s.p.v = hdf5::read_doubles(id, "v");
  s.p.w = hdf5::read_doubles(id, "w");
  s.p.f = hdf5::read_doubles(id, "f");
  s.p.torque = hdf5::read_doubles(id, "torque");
  s.p.image = hdf5::read_int64s(id, "image");
  s.p.nonaffine_dx = hdf5::read_doubles(id, "nonaffine_dx");
  s.p.species = hdf5::read_int64s(id, "species");
  s.p.id = hdf5::read_uint32s(id, "id");
  for (auto [name, have, per] : {std::tuple{"x", s.p.x.size(), 3},
                                 {"v", s.p.v.size(), 3},
                                 {"w", s.p.w.size(), 3},
                                 {"f", s.p.f.size(), 3},
                                 {"torque", s.p.torque.size(), 3},
                                 {"image", s.p.image.size(), 3},
                                 {"nonaffine_dx", s.p.nonaffine_dx.size(), 1},
                                 {"species", s.p.species.size(), 1},
                                 {"id", s.p.id.size(), 1}})
    sized(name, have, static_cast<std::size_t>(per) * n);
  NeighbourList::State nl;
  nl.start = hdf5::read_uint32s(id, "neighbours/start");
  nl.j = hdf5::read_uint32s(id, "neighbours/j");
  nl.xi = hdf5::read_doubles(id, "neighbours/spring");
  nl.disp = hdf5::read_doubles(id, "neighbours/displacement");
  if (!nl.start.empty()) sized("neighbours/start", nl.start.size(), n + 1);
  if ((nl.start.empty() ? !nl.j.empty() : nl.start.back() != nl.j.size()) ||
      !std::is_sorted(nl.start.begin(), nl.start.end()) ||
      std::any_of(nl.j.begin(), nl.j.end(), [&](std::uint32_t j) { return j >= n; }))
    throw std::runtime_error("the neighbour list (neighbours/start, neighbours/j) is not one of " +
                             std::to_string(n) + " particles");
  const auto nls = hdf5::read_doubles(id, "neighbours/scalars");
  sized("neighbours/scalars", nls.size(), 3);
  nl.affine_strain = nls[0];
  nl.max_cutoff = nls[1];
  nl.builds = static_cast<std::int64_t>(nls[2]);
  s.neighbours.restore(std::move(nl));
  return info;
}

}  // namespace granular
