// Fault injection into the trajectory library (CTest label stability): files written by the
// package's own writer, then damaged one way each, must be refused in one line naming what is
// wrong; the folder lock and the output sets must keep a folder to one process and to whole sets.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "granular_trajectory/checked_reader.hpp"
#include "granular_trajectory/compare.hpp"
#include "granular_trajectory/folder_lock.hpp"
#include "granular_trajectory/h5md.hpp"
#include "granular_trajectory/hdf5_util.hpp"
#include "granular_trajectory/input_error.hpp"
#include "granular_trajectory/output_set.hpp"

namespace {

namespace fs = std::filesystem;

// A damaged file whose close fails stays open: no clean-up of the library at exit (as the
// programs, apps/*/main.cpp).
const bool no_hdf5_atexit = [] {
  H5dont_atexit();
  return true;
}();
using granular::InputError;
namespace h5md = granular::h5md;

fs::path scratch(const std::string& name) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("granular_trajectory_" + std::string(test->test_suite_name()) + "_" +
                                        test->name() + "_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

constexpr std::size_t N = 27;
constexpr std::size_t F = 12;
constexpr double L = 6.0, gdot = 1e-3, dt = 0.1;
constexpr std::int64_t steps_per_frame = 10;

// A small homogeneous-shear trajectory the readers accept: 27 unit spheres on a lattice in a
// 6 d cell, moving a little from frame to frame.
fs::path sound_trajectory(const std::string& name) {
  const fs::path path = scratch(name);
  h5md::RunInfo info;
  info.scene_toml = "[flow]\nkind = \"homogeneous_shear\"\n";
  info.scene_file = "test.toml";
  info.version = "test";
  info.seed = 7;
  info.shear_rate = gdot;
  info.dt = dt;
  info.phi = static_cast<double>(N) * std::numbers::pi / 6.0 / (L * L * L);
  info.box = {L, L, L};
  std::vector<std::int64_t> id(N);
  for (std::size_t i = 0; i < N; ++i) id[i] = static_cast<std::int64_t>(i);
  const std::vector<double> diameter(N, 1.0), mass(N, 1.0);
  h5md::Writer w(path, info, id, diameter, mass);
  std::mt19937_64 random(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<double> x(3 * N), v(3 * N), omega(3 * N), nonaffine(N, 0.0);
  for (std::size_t f = 0; f < F; ++f) {
    const std::int64_t step = static_cast<std::int64_t>(f) * steps_per_frame;
    const double time = static_cast<double>(step) * dt;
    for (std::size_t i = 0; i < N; ++i)
      for (int c = 0; c < 3; ++c) {
        const double lattice = 1.0 + 2.0 * static_cast<double>((i / (c == 0 ? 1 : c == 1 ? 3 : 9)) % 3);
        x[3 * i + c] = lattice + noise(random);
        v[3 * i + c] = noise(random);
        omega[3 * i + c] = noise(random);
      }
    h5md::FrameView frame{step, time, std::fmod(gdot * L * time, L), x, nonaffine, v, omega};
    h5md::ObservableSample o;
    o.strain = gdot * time;
    o.stress_contact = {1, 0, -0.3, 0, 1, 0, -0.3, 0, 1};
    o.stress_kinetic = {0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1};
    o.temperature = 1e-4;
    w.append(frame, o);
  }
  w.mark_complete();
  return path;
}

std::string refusal(const fs::path& path) {
  try {
    const h5md::CheckedReader reader(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The damage done to a copy, through the HDF5 C API.
class Damage {
 public:
  explicit Damage(const fs::path& path) : file_(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {}
  ~Damage() { H5Fclose(file_); }
  Damage(const Damage&) = delete;
  Damage& operator=(const Damage&) = delete;

  // Every value of a numeric dataset through `edit` (as doubles).
  void values(const std::string& path, const std::function<void(std::vector<double>&)>& edit) {
    const hid_t ds = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    const hid_t space = H5Dget_space(ds);
    std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
    H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    edit(v);
    H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(space);
    H5Dclose(ds);
  }
  // The dataset written again as integers (the values rounded), same shape.
  void as_integers(const std::string& path) {
    const hid_t ds = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    const hid_t space = H5Dget_space(ds);
    std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
    H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    std::vector<std::int64_t> k(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) k[i] = std::llround(v[i]);
    std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    H5Dclose(ds);
    H5Sclose(space);
    H5Ldelete(file_, path.c_str(), H5P_DEFAULT);
    const hid_t fixed = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    const hid_t copy =
        H5Dcreate2(file_, path.c_str(), H5T_NATIVE_INT64, fixed, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(copy, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, k.data());
    H5Dclose(copy);
    H5Sclose(fixed);
  }
  template <class T>
  void attribute(const std::string& name, hid_t type, T value) {
    const hid_t group = H5Gopen2(file_, "/parameters", H5P_DEFAULT);
    H5Adelete(group, name.c_str());
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attr = H5Acreate2(group, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(attr, type, &value);
    H5Aclose(attr);
    H5Sclose(space);
    H5Gclose(group);
  }

 private:
  hid_t file_;
};

// A copy of a sound trajectory with one damage, and what the reader says about it.
std::string refused_after(const std::string& name, const std::function<void(Damage&)>& damage) {
  const fs::path path = sound_trajectory(name + ".h5");
  {
    Damage d(path);
    damage(d);
  }
  return refusal(path);
}

using ::testing::HasSubstr;

TEST(Reader, SoundTrajectoryPasses) { EXPECT_EQ(refusal(sound_trajectory("sound.h5")), ""); }

// The probes of the analysis that believed any file (issue 34, item 4): each one line.
TEST(Reader, PositionOutsideTheCell) {
  EXPECT_THAT(
      refused_after(
          "outside",
          [](Damage& d) { d.values("/particles/all/position/value", [](auto& v) { v[3 * 5] = 7.5; }); }),
      HasSubstr("/particles/all/position/value: frame 0, particle 5: x = 7.5 is outside the cell [0, 6)"));
}

TEST(Reader, BoxOfOneDiameter) {
  EXPECT_THAT(
      refused_after("box",
                    [](Damage& d) { d.values("/particles/all/box/edges", [](auto& v) {
                                      v = {1, 1, 1};
                                    }); }),
      HasSubstr("/parameters attribute phi = 0.0654498 is not the particles' own solid fraction 14.1372"));
}

TEST(Reader, IntegerPositions) {
  EXPECT_THAT(
      refused_after("integers", [](Damage& d) { d.as_integers("/particles/all/position/value"); }),
      HasSubstr(
          "dataset /particles/all/position/value stores integer values, expected floating-point values"));
}

TEST(Reader, RecordedPhiNotTheParticles) {
  EXPECT_THAT(refused_after("phi", [](Damage& d) { d.attribute("phi", H5T_NATIVE_DOUBLE, 0.1); }),
              HasSubstr("/parameters attribute phi = 0.1 is not the particles' own solid fraction 0.0654"));
}

TEST(Reader, ShiftedVelocityTimeAxis) {
  EXPECT_THAT(refused_after("shifted",
                            [](Damage& d) {
                              d.values("/particles/all/velocity/time", [](auto& v) {
                                for (double& t : v) t += 1.0;
                              });
                            }),
              HasSubstr("/particles/all/velocity/time: frame 0: time 1 differs from the frame axis "
                        "/particles/all/position/time (0)"));
}

TEST(Reader, PositionOfOneE200) {
  EXPECT_THAT(
      refused_after("far",
                    [](Damage& d) {
                      d.values("/particles/all/position/value",
                               [](auto& v) { v[3 * (3 * N + 4) + 1] = 1e200; });
                    }),
      HasSubstr("/particles/all/position/value: frame 3, particle 4: y moved by 1e+200 d since frame 2"));
}

TEST(Reader, DuplicateIds) {
  EXPECT_THAT(
      refused_after("ids", [](Damage& d) { d.values("/particles/all/id", [](auto& v) { v[9] = 3; }); }),
      HasSubstr("/particles/all/id: particles 3 and 9 both have id 3"));
}

TEST(Reader, CompleteOfOneAndAHalf) {
  EXPECT_THAT(refused_after("complete", [](Damage& d) { d.attribute("complete", H5T_NATIVE_DOUBLE, 1.5); }),
              HasSubstr("attribute /parameters complete = 1.5 is stored as a real number, not an integer"));
  EXPECT_THAT(refused_after("complete2",
                            [](Damage& d) { d.attribute("complete", H5T_NATIVE_INT64, std::int64_t{2}); }),
              HasSubstr("/parameters attribute complete = 2 is not 0 or 1"));
}

TEST(Reader, ZeroMassAndMassNotOfItsDiameter) {
  EXPECT_THAT(
      refused_after("mass0", [](Damage& d) { d.values("/particles/all/mass", [](auto& v) { v[2] = 0.0; }); }),
      HasSubstr("/particles/all/mass: particle 2: not positive (0)"));
  EXPECT_THAT(
      refused_after("mass2", [](Damage& d) { d.values("/particles/all/mass", [](auto& v) { v[2] = 2.0; }); }),
      HasSubstr("/particles/all/mass: particle 2: mass 2 is not its diameter^3 = 1"));
}

TEST(Reader, SpeciesThreeAndWallsInHomogeneousShear) {
  EXPECT_THAT(
      refused_after("species3",
                    [](Damage& d) { d.values("/particles/all/species", [](auto& v) { v[4] = 3; }); }),
      HasSubstr("/particles/all/species: particle 4: species 3, expected 0 (flowing), 1 (bottom wall) or 2"));
  EXPECT_THAT(
      refused_after("species1",
                    [](Damage& d) { d.values("/particles/all/species", [](auto& v) { v[4] = 1; }); }),
      HasSubstr("/particles/all/species: particle 4: species 1, but a homogeneous_shear run has no walls"));
}

TEST(Reader, NotFiniteStrainOrTemperature) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(
      refused_after("strain",
                    [&](Damage& d) { d.values("/observables/strain/value", [&](auto& v) { v[6] = nan; }); }),
      HasSubstr("/observables/strain/value: frame 6: not finite (nan)"));
  EXPECT_THAT(refused_after("temperature",
                            [&](Damage& d) {
                              d.values("/observables/temperature/value", [&](auto& v) { v[0] = nan; });
                            }),
              HasSubstr("/observables/temperature/value: frame 0: not finite (nan)"));
  EXPECT_THAT(
      refused_after("strain_off",
                    [&](Damage& d) { d.values("/observables/strain/value", [&](auto& v) { v[6] *= 2.0; }); }),
      HasSubstr("/observables/strain/value: frame 6: strain 0.012 is not shear_rate x time"));
}

TEST(Reader, VelocityThatCrossesTheCellInOneTimestep) {
  EXPECT_THAT(refused_after("fast",
                            [](Damage& d) {
                              d.values("/particles/all/velocity/value", [](auto& v) { v[3 * 8] = 2e305; });
                            }),
              HasSubstr("/particles/all/velocity/value: frame 0, particle 8: v_x = 2e+305 crosses more than "
                        "the whole cell"));
}

TEST(Reader, TimeNotItsStepTimesDt) {
  EXPECT_THAT(refused_after("dt", [](Damage& d) { d.attribute("dt", H5T_NATIVE_DOUBLE, 0.2); }),
              HasSubstr("/particles/all/position/time: frame 1: time 1 is not its step 10 times dt = 0.2"));
}

// Where a value of a dataset sits in the file: the stored bytes of the double (Fletcher32 keeps
// the data as it is), found by their pattern.
std::uint64_t byte_of_value(const fs::path& path, const std::string& dataset, std::size_t index) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  std::vector<double> values = granular::hdf5::read_doubles(f, dataset);
  H5Fclose(f);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string pattern(reinterpret_cast<const char*>(&values.at(index)), sizeof(double));
  const auto at = bytes.find(pattern);
  EXPECT_NE(at, std::string::npos);
  EXPECT_EQ(bytes.find(pattern, at + 1), std::string::npos) << "the value is not unique in the file";
  return at;
}

void flip_bit(const fs::path& path, std::uint64_t byte, int bit) {
  std::fstream io(path, std::ios::in | std::ios::out | std::ios::binary);
  io.seekg(static_cast<std::streamoff>(byte));
  char c = 0;
  io.read(&c, 1);
  c = static_cast<char>(c ^ (1 << bit));
  io.seekp(static_cast<std::streamoff>(byte));
  io.write(&c, 1);
}

TEST(Checksums, DamagedFrameIsRefused) {
  const fs::path path = sound_trajectory("flipped.h5");
  flip_bit(path, byte_of_value(path, "/particles/all/position/value", 3 * (5 * N + 7) + 1), 2);
  // (27 particles: the frames share one chunk, whose first frame is the one named)
  EXPECT_THAT(refusal(path), HasSubstr("of /particles/all/position/value: a checksum does not match"));
  EXPECT_THROW(h5md::check_resumable(path, {"[flow]\nkind = \"homogeneous_shear\"\n", N, 7, 1, F, 1e-300}),
               InputError);
}

// Three bits flipped anywhere in the file, 40 times: the reader refuses the file, or every value
// it holds is the same as before (the flips hit unused bytes). A damaged value is never accepted.
TEST(Checksums, ThreeBitFlipsAreRefusedOrHarmless) {
  const fs::path original = sound_trajectory("original.h5");
  const auto bytes = fs::file_size(original);
  std::mt19937_64 random(34);
  int refused = 0, harmless = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const fs::path copy = scratch("flip" + std::to_string(trial) + ".h5");
    fs::copy_file(original, copy, fs::copy_options::overwrite_existing);
    for (int k = 0; k < 3; ++k) flip_bit(copy, random() % bytes, static_cast<int>(random() % 8));
    if (!refusal(copy).empty()) {
      ++refused;
    } else {
      std::string difference;
      try {
        difference = h5md::first_difference(original, copy, {"/"});
      } catch (const InputError& e) {
        difference = e.what();
      }
      EXPECT_EQ(difference, "") << "trial " << trial << ": a damaged file was accepted";
      ++harmless;
    }
    fs::remove(copy);
  }
  std::cout << refused << " of 40 refused, " << harmless << " harmless\n";
}

TEST(Resume, ForeignTrajectoryIsRefusedBeforeWriting) {
  const fs::path path = sound_trajectory("resume.h5");
  const std::string scene = "[flow]\nkind = \"homogeneous_shear\"\n";
  const double last = static_cast<double>((F - 1) * steps_per_frame) * dt;
  EXPECT_NO_THROW(h5md::check_resumable(path, {scene, N, 7, 1, F, last}));
  const auto message = [&](const h5md::ResumeIdentity& id) {
    try {
      h5md::check_resumable(path, id);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(message({scene + "x", N, 7, 1, F, last}), HasSubstr("its scene (/parameters/scene) differs"));
  EXPECT_THAT(message({scene, N + 1, 7, 1, F, last}),
              HasSubstr("it holds N = 27 particles, the checkpoint 28"));
  EXPECT_THAT(message({scene, N, 8, 1, F, last}), HasSubstr("its seed is 7, the checkpoint's 8"));
  EXPECT_THAT(message({scene, N, 7, 2, F, last}),
              HasSubstr("it was written on 1 threads, the checkpoint on 2"));
  EXPECT_THAT(message({scene, N, 7, 1, F + 5, last}),
              HasSubstr("it holds 12 frames, the checkpoint counts 17"));
  EXPECT_THAT(message({scene, N, 7, 1, F, last + 1}), HasSubstr("its frame 11 is at time 11"));
}

TEST(Compare, EveryDifferenceCounts) {
  const fs::path a = sound_trajectory("a.h5"), b = sound_trajectory("b.h5");
  EXPECT_EQ(h5md::first_difference(a, b, {"/particles", "/observables"}), "");
  const fs::path dropped = sound_trajectory("dropped.h5");
  h5md::drop_last_frame(dropped);
  EXPECT_THAT(h5md::first_difference(a, dropped, {"/particles", "/observables"}),
              HasSubstr("shape [12] against [11]"));
  const fs::path changed = sound_trajectory("changed.h5");
  {
    Damage d(changed);
    d.values("/observables/temperature/value", [](auto& v) { v[3] = std::nextafter(v[3], 1.0); });
  }
  EXPECT_THAT(h5md::first_difference(a, changed, {"/observables"}),
              HasSubstr("/observables/temperature/value: values differ (first at index 3"));
}

// The lock as another process sees it: refused naming the holder's pid; free once it is gone.
TEST(FolderLock, OneProcessPerFolder) {
  const fs::path dir = scratch("run");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  if (child == 0) {
    const granular::FolderLock lock(dir);
    const char c = 'x';
    (void)!write(ready[1], &c, 1);
    pause();
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  try {
    const granular::FolderLock second(dir);
    ADD_FAILURE() << "a second process took the lock";
  } catch (const granular::FolderBusy& e) {
    EXPECT_THAT(e.what(), HasSubstr("in use by another process (pid " + std::to_string(child)));
  }
  ASSERT_TRUE(granular::folder_holder(dir).has_value());
  EXPECT_EQ(granular::folder_holder(dir)->pid, child);
  kill(child, SIGKILL);  // the kernel releases the lock of a killed process
  waitpid(child, nullptr, 0);
  EXPECT_FALSE(granular::folder_holder(dir).has_value());
  { const granular::FolderLock again(dir); }
  EXPECT_FALSE(fs::exists(dir / granular::lock_file_name)) << "the lock file stays after the release";
  // A folder the lock created, left empty (a refused command): removed with the lock.
  const fs::path fresh = scratch("fresh") / "deeper";
  { const granular::FolderLock lock(fresh); }
  EXPECT_FALSE(fs::exists(fresh.parent_path())) << "an empty folder the lock created stays";
}

void write_text(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The earlier set: a.json, b.dat and a folder of two snapshots.
fs::path earlier_set() {
  const fs::path dir = scratch("out");
  const granular::FolderLock lock(dir);
  granular::OutputSet set(dir, "test", {"a.json", "b.dat", "snapshots"});
  write_text(set.staged(dir / "a.json"), "old a");
  write_text(set.staged(dir / "b.dat"), "old b");
  write_text(set.staged(dir / "snapshots" / "1.vtp"), "old 1");
  write_text(set.staged(dir / "snapshots" / "2.vtp"), "old 2");
  set.commit();
  return dir;
}

TEST(OutputSet, UncommittedLeavesTheEarlierSet) {
  const fs::path dir = earlier_set();
  {
    const granular::FolderLock lock(dir);
    granular::OutputSet set(dir, "test", {"a.json", "b.dat", "snapshots"});
    write_text(set.staged(dir / "a.json"), "new a");
  }
  EXPECT_EQ(read_text(dir / "a.json"), "old a");
  EXPECT_EQ(read_text(dir / "snapshots" / "2.vtp"), "old 2");
  EXPECT_FALSE(fs::exists(dir / granular::staging_folder_name));
}

TEST(OutputSet, CommitReplacesTheWholeSet) {
  const fs::path dir = earlier_set();
  {
    const granular::FolderLock lock(dir);
    granular::OutputSet set(dir, "test", {"a.json", "b.dat", "snapshots"});
    write_text(set.staged(dir / "a.json"), "new a");
    write_text(set.staged(dir / "snapshots" / "1.vtp"), "new 1");
    set.commit();
  }
  EXPECT_EQ(read_text(dir / "a.json"), "new a");
  EXPECT_EQ(read_text(dir / "snapshots" / "1.vtp"), "new 1");
  EXPECT_FALSE(fs::exists(dir / "snapshots" / "2.vtp")) << "a snapshot of the earlier set stays";
  EXPECT_FALSE(fs::exists(dir / "b.dat")) << "a member of the earlier set not written again stays";
}

TEST(OutputSet, InterruptedCommitIsCompletedNeverMixed) {
  const fs::path dir = earlier_set();
  // What a command killed after its journal leaves: the new files staged, the journal complete.
  const fs::path staging = dir / granular::staging_folder_name;
  write_text(staging / "a.json", "new a");
  write_text(staging / "b.dat", "new b");
  write_text(staging / ".commit", "set test\nput b.dat\nput a.json\nremove snapshots\nend\n");
  ASSERT_TRUE(granular::commit_pending(dir));
  {
    const granular::FolderLock lock(dir);
    granular::complete_pending_commit(dir);
  }
  EXPECT_EQ(read_text(dir / "a.json"), "new a");
  EXPECT_EQ(read_text(dir / "b.dat"), "new b");
  EXPECT_FALSE(fs::exists(dir / "snapshots"));
  // Killed before its journal was complete: discarded, the earlier set stays.
  const fs::path again = earlier_set();
  write_text(again / granular::staging_folder_name / "a.json", "newer a");
  write_text(again / granular::staging_folder_name / ".commit", "set test\nput a.json\n");
  EXPECT_FALSE(granular::commit_pending(again));
  {
    const granular::FolderLock lock(again);
    granular::OutputSet set(again, "test", {"a.json"});
  }
  EXPECT_EQ(read_text(again / "a.json"), "old a");
}

}  // namespace
