// A damaged checkpoint is refused, never resumed into a run that differs from the uninterrupted
// one (issue 34, item 4: 2 of 6 three-bit flips in checkpoint.h5 were accepted): every dataset
// carries a Fletcher32 checksum and the file's metadata its own.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "granular_sim/checkpoint.hpp"
#include "granular_sim/packing.hpp"
#include "granular_sim/system.hpp"

namespace {

namespace fs = std::filesystem;

// A damaged file whose close fails stays open: no clean-up of the library at exit (as the
// programs, apps/*/main.cpp).
const bool no_hdf5_atexit = [] {
  H5dont_atexit();
  return true;
}();

fs::path checkpoint_file() {
  const fs::path dir = fs::path(GRANULAR_TEST_OUT) / "checkpoint_damage";
  fs::create_directories(dir);
  const fs::path file = dir / "checkpoint.h5";
  granular::System s;
  s.cell.shear_rate = 1e-3;
  granular::insert_random(s, {{6.0, 6.0, 6.0}, 0.3, 0.2, {0.9, 1.1}, 5});
  s.compute_forces();
  granular::write_checkpoint(file, s, {"[flow]\n", 3, 1.0, 0, 12.5});
  return file;
}

void flip(const fs::path& file, std::uint64_t byte, int bit) {
  std::fstream io(file, std::ios::in | std::ios::out | std::ios::binary);
  io.seekg(static_cast<std::streamoff>(byte));
  char c = 0;
  io.read(&c, 1);
  c = static_cast<char>(c ^ (1 << bit));
  io.seekp(static_cast<std::streamoff>(byte));
  io.write(&c, 1);
}

TEST(CheckpointDamage, FlippedPositionIsRefused) {
  const fs::path file = checkpoint_file();
  granular::System read;
  const granular::CheckpointInfo info = granular::read_checkpoint(file, read);
  EXPECT_EQ(info.frames, 3);
  EXPECT_EQ(info.last_frame_time, 12.5);
  // The bytes of a position, found by their value: flipped in the file.
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string pattern(reinterpret_cast<const char*>(&read.p.x[7]), sizeof(double));
  const auto at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos);
  flip(file, at + 3, 5);
  granular::System damaged;
  try {
    granular::read_checkpoint(file, damaged);
    ADD_FAILURE() << "a flipped position was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a checksum does not match"), std::string::npos) << e.what();
  }
}

// Three bits anywhere, 20 times: refused, or the state read is the same (the flips hit unused
// bytes).
TEST(CheckpointDamage, ThreeBitFlipsAreRefusedOrHarmless) {
  const fs::path original = checkpoint_file();
  granular::System reference;
  granular::read_checkpoint(original, reference);
  std::mt19937_64 random(6);
  const auto size = fs::file_size(original);
  for (int trial = 0; trial < 20; ++trial) {
    const fs::path copy = original.parent_path() / ("flip" + std::to_string(trial) + ".h5");
    fs::copy_file(original, copy, fs::copy_options::overwrite_existing);
    for (int k = 0; k < 3; ++k) flip(copy, random() % size, static_cast<int>(random() % 8));
    granular::System s;
    try {
      granular::read_checkpoint(copy, s);
    } catch (const std::exception&) {
      continue;  // refused
    }
    EXPECT_TRUE(s.p.x == reference.p.x && s.p.v == reference.p.v && s.p.w == reference.p.w &&
                s.p.f == reference.p.f && s.p.radius == reference.p.radius && s.step == reference.step &&
                s.time == reference.time && s.p.id == reference.p.id && s.p.image == reference.p.image)
        << "trial " << trial << ": a damaged checkpoint was read as another state";
  }
}

}  // namespace
