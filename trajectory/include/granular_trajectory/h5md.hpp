#pragma once
// Writer of trajectory.h5 in the H5MD 1.1 layout described in trajectory/TRAJECTORY.md.
// One frame = particle data + one sample of every observable, appended together so that all
// time-dependent elements share the same step/time datasets.
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace granular::h5md {

struct RunInfo {
  std::string scene_toml;  // resolved scene text (after --set overrides)
  std::string scene_file;
  std::string flow = "homogeneous_shear";
  std::string engine = "granular-sim";
  std::string version;  // package version of the writer
  std::int64_t seed = 0;
  std::int64_t threads = 1;  // threads of the step: the order of force sums depends on it
  std::string threads_choice;  // granular-sim --threads auto: the measurement behind the count
  std::string kernel;        // the force loop's gap-test variant (granular-sim; speed only)
  double shear_rate = 0.0;
  double dt = 0.0;
  double phi = 0.0;  // actual solid fraction
  std::array<double, 3> box{};
  // concave flow (layers > 0): walls, body force and per-layer observables
  double g = 0.0;
  double wall_velocity = 0.0;
  double wall_thickness = 0.0;
  double flow_height = 0.0;
  double layer_thickness = 0.0;
  std::int64_t layers = 0;
};

struct FrameView {
  std::int64_t step = 0;
  double time = 0.0;
  double lees_edwards_offset = 0.0;
  std::span<const double> position;                // 3N, x wrapped, y z unwrapped
  std::span<const double> nonaffine_displacement;  // N
  std::span<const double> velocity;                // 3N, lab frame
  std::span<const double> angular_velocity;        // 3N
};

// Quantities without a value (e.g. energies from an engine that does not report them) are NaN.
struct ObservableSample {
  double strain = 0.0;
  std::array<double, 9> stress_contact{};  // row-major 3x3, compressive positive
  std::array<double, 9> stress_kinetic{};
  double temperature = 0.0;
  double kinetic_energy = 0.0;
  double kinetic_energy_lab = 0.0;
  double rotational_energy = 0.0;
  double elastic_energy = 0.0;
  double work_shear = 0.0;
  double dissipated_normal = 0.0;
  double dissipated_tangential = 0.0;
  double dissipated_sliding = 0.0;
  // concave flow only
  std::vector<double> layer_stress_contact;  // layers x 9
  double work_walls = 0.0;
};

class Writer {
 public:
  // Creates (truncates) the file, writes /h5md, /parameters (complete = 0) and the
  // time-independent particle data.
  Writer(const std::filesystem::path& path, const RunInfo& info, std::span<const std::int64_t> id,
         std::span<const double> diameter, std::span<const double> mass,
         std::span<const std::int64_t> species = {});
  // Reopens an existing file for appending (resume); keeps the first `frames_to_keep` frames.
  Writer(const std::filesystem::path& path, std::int64_t frames_to_keep);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Appends a frame; refused (WriteError) when the disk or the file-size limit cannot take it.
  void append(const FrameView& frame, const ObservableSample& sample);
  std::int64_t frames() const { return frames_; }
  // Hands the appended frames to the operating system (HDF5's flush): after this the file is
  // consistent up to the last appended frame. WriteError when it fails.
  void flush();
  // flush and fsync: the frames are on the disk (before a checkpoint counts them).
  void sync();
  // About the bytes a frame adds to the file.
  std::uintmax_t frame_bytes() const;
  // The open file was renamed (a staged run put in place): later checks and flushes use `path`.
  void moved_to(const std::filesystem::path& path) { path_ = path; }
  // Sets /parameters complete = 1 and flushes.
  void mark_complete();
  // Raw HDF5 file id, for writers of extra groups (e.g. /checkpoint).
  std::int64_t file_id() const { return file_; }
  std::size_t particles() const { return n_; }
  void set_attribute(const std::string& name, std::int64_t value);

 private:
  void write_header(const RunInfo& info, std::span<const std::int64_t> id, std::span<const double> diameter,
                    std::span<const double> mass, std::span<const std::int64_t> species);
  void reopen(std::int64_t frames_to_keep);
  void abandon();
  std::filesystem::path path_;
  std::int64_t file_ = -1;
  std::size_t n_ = 0;
  std::size_t layers_ = 0;
  std::int64_t frames_ = 0;
};

// What a checkpoint says about the trajectory it continues.
struct ResumeIdentity {
  std::string scene_toml;
  std::size_t particles = 0;
  std::int64_t seed = 0;
  std::int64_t threads = 0;      // 0: not recorded
  std::int64_t frames = 0;       // the frames the checkpoint counts
  double last_frame_time = 0.0;  // the time of its last frame (NaN: not recorded)
};

// Refuses (InputError naming the file and what differs) a trajectory that is not the one a
// checkpoint continues (another scene, N, seed or thread count, fewer frames than it counts,
// another time at its last frame), and one whose kept frames do not read back (a checksum fails):
// before anything is written to it.
void check_resumable(const std::filesystem::path& trajectory, const ResumeIdentity& expected);

// Read access to the run description and the frames of a trajectory.h5, for the readers that
// start from a state of it (initial.from, export-lammps) and for the tests. Every failure throws
// std::runtime_error naming the HDF5 object; nothing is validated beyond the shapes.
class Reader {
 public:
  // Throws "not a readable HDF5 file" when the file cannot be opened as HDF5.
  explicit Reader(const std::filesystem::path& path);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Attributes of /parameters.
  std::string parameter_string(const std::string& name) const;
  double parameter_double(const std::string& name) const;
  std::int64_t parameter_int(const std::string& name) const;

  std::vector<double> doubles(const std::string& dataset) const;
  std::vector<std::int64_t> int64s(const std::string& dataset) const;
  // Frame `frame` of /particles/all/<element>/value (position, velocity, angular_velocity, ...).
  std::vector<double> particle_frame(const std::string& element, std::size_t frame) const;
  // Values of /observables/<name>/value over the frames.
  std::vector<double> observable(const std::string& name) const;

  std::array<double, 3> box() const;         // /particles/all/box/edges
  std::vector<double> diameter() const;      // /particles/all/diameter
  std::size_t frames() const;                // length of the frame axis
  std::int64_t file_id() const { return file_; }

 private:
  std::int64_t file_ = -1;
};

}  // namespace granular::h5md
