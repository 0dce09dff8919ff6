// Trajectories with one bad value (or one dataset declaring more than it stores) are refused by
// the reader with an InputError naming the file, the dataset and, where it applies, the frame
// and the particle; nothing else (no internal error, no allocation failure) escapes.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>

#include "granular_analysis/concave/concave_diffusion.hpp"
#include "granular_analysis/homogeneous/diffusion.hpp"
#include "granular_analysis/core/error.hpp"
#include "granular_analysis/concave/profiles.hpp"
#include "granular_analysis/core/trajectory.hpp"
#include "synthetic_trajectory.hpp"
#include "temporary_path.hpp"

using namespace granular_analysis;
using namespace granular_analysis::testing;

namespace {

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();
constexpr double infinity = std::numeric_limits<double>::infinity();
constexpr double all_frames = -std::numeric_limits<double>::infinity();

constexpr const char* position = "/particles/all/position/value";
constexpr const char* velocity = "/particles/all/velocity/value";

// What `read` throws: "input error: <message>", "other error: <message>" or "" when it returns.
std::string outcome_of(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return std::string("input error: ") + e.what();
  } catch (const std::exception& e) {
    return std::string("other error: ") + e.what();
  }
  return "";
}

std::string refusal(const std::filesystem::path& path, const std::string& problem) {
  return "input error: " + path.string() + ": " + problem;
}

SyntheticSpec homogeneous_spec() {
  SyntheticSpec spec;
  spec.N = 10;
  spec.frames = 40;
  return spec;
}

// Flowing particles come first, so particle 3 is a flowing one.
ConcaveSpec concave_spec() {
  ConcaveSpec spec;
  spec.frames = 60;
  spec.per_layer = 5;
  spec.wall_per_layer = 5;
  return spec;
}

// A fresh valid file per case, removed at the end of the case.
class File {
 public:
  explicit File(const std::string& name, const SyntheticSpec& spec = homogeneous_spec())
      : path_(temporary_path(name)) {
    write_synthetic_trajectory(path_, spec);
  }
  File(const std::string& name, const ConcaveSpec& spec) : path_(temporary_path(name)) {
    write_synthetic_concave_trajectory(path_, spec);
  }
  ~File() { std::filesystem::remove(path_); }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The two concave commands' analyses (profiles and diffusion) and the homogeneous one.
std::string concave_profiles(const std::filesystem::path& path) {
  return outcome_of([&] {
    const Trajectory trajectory(path);
    analyse_profiles(trajectory, sample_layers(trajectory, all_frames), {});
  });
}

std::string concave_diffusion(const std::filesystem::path& path) {
  return outcome_of([&] {
    const Trajectory trajectory(path);
    analyse_concave_diffusion(trajectory, {});
  });
}

std::string homogeneous_diffusion(const std::filesystem::path& path) {
  return outcome_of([&] {
    const Trajectory trajectory(path);
    analyse_homogeneous_diffusion(trajectory, {});
  });
}

std::string opening(const std::filesystem::path& path) {
  return outcome_of([&] { const Trajectory trajectory(path); });
}

}  // namespace

TEST(BadValues, ValidFilesPass) {
  const File homogeneous("valid.h5");
  EXPECT_EQ(homogeneous_diffusion(homogeneous.path()), "");
  const File concave("valid_concave.h5", concave_spec());
  EXPECT_EQ(concave_profiles(concave.path()), "");
}

TEST(BadValues, NonFiniteVelocityOfOneParticleInConcaveFlow) {
  for (const double bad : {not_a_number, infinity, -infinity}) {
    const File file("velocity.h5", concave_spec());
    set_dataset_element(file.path(), velocity, {12, 3, 0}, bad);
    const std::string expected =
        refusal(file.path(), std::string(velocity) + ": frame 12, particle 3: not finite (" +
                                 (std::isnan(bad) ? "nan"
                                  : bad > 0       ? "inf"
                                                  : "-inf") +
                                 ")");
    EXPECT_EQ(concave_profiles(file.path()), expected);
    EXPECT_EQ(concave_diffusion(file.path()), expected);
  }
}

TEST(BadValues, NonFinitePositionIsNotBinned) {
  {
    const File file("concave_z.h5", concave_spec());
    set_dataset_element(file.path(), position, {7, 3, 2}, not_a_number);
    const std::string expected =
        refusal(file.path(), std::string(position) + ": frame 7, particle 3: not finite (nan)");
    EXPECT_EQ(concave_profiles(file.path()), expected);
    EXPECT_EQ(concave_diffusion(file.path()), expected);
  }
  {
    const File file("homogeneous_z.h5");
    set_dataset_element(file.path(), position, {5, 2, 2}, infinity);
    EXPECT_EQ(homogeneous_diffusion(file.path()),
              refusal(file.path(), std::string(position) + ": frame 5, particle 2: not finite (inf)"));
    // Refused at opening, before any analysis reads it.
    EXPECT_EQ(opening(file.path()),
              refusal(file.path(), std::string(position) + ": frame 5, particle 2: not finite (inf)"));
  }
}

TEST(BadValues, FrameWithEveryParticleAtOnePointIsDegenerate) {
  const File file("zeros.h5");
  set_dataset_frame(file.path(), position, 4, 0.0);
  set_dataset_frame(file.path(), velocity, 4, 0.0);
  const std::string expected = refusal(
      file.path(), std::string(position) +
                       ": frame 4: every particle is at the same position (0, 0, 0); degenerate frame");
  EXPECT_EQ(homogeneous_diffusion(file.path()), expected);
  EXPECT_EQ(opening(file.path()), expected);  // refused at opening, whatever reads it later
}

TEST(BadValues, ParticlesSharingOneCoordinateAreNotDegenerate) {
  const File file("plane.h5");
  for (std::uint64_t i = 0; i < homogeneous_spec().N; ++i)
    set_dataset_element(file.path(), position, {4, i, 1}, 2.5);
  const Trajectory trajectory(file.path());
  EXPECT_EQ(outcome_of([&] { trajectory.vector_component("position", 1); }), "");
  EXPECT_EQ(outcome_of([&] { trajectory.frame_vectors("position", 4); }), "");
}

TEST(BadValues, NonFiniteObservables) {
  {
    const File file("stress.h5");
    set_dataset_element(file.path(), "/observables/stress_contact/value", {6, 0, 2}, infinity);
    EXPECT_EQ(
        homogeneous_diffusion(file.path()),
        refusal(file.path(), "/observables/stress_contact/value: frame 6, component xz: not finite (inf)"));
  }
  {
    const File file("kinetic.h5");
    set_dataset_element(file.path(), "/observables/stress_kinetic/value", {0, 1, 1}, not_a_number);
    EXPECT_EQ(
        homogeneous_diffusion(file.path()),
        refusal(file.path(), "/observables/stress_kinetic/value: frame 0, component yy: not finite (nan)"));
  }
  {
    const File file("layer_stress.h5", concave_spec());
    set_dataset_element(file.path(), "/observables/layer_stress_contact/value", {5, 4, 2, 2}, not_a_number);
    EXPECT_EQ(concave_profiles(file.path()),
              refusal(file.path(),
                      "/observables/layer_stress_contact/value: frame 5, layer 4, "
                      "component zz: not finite (nan)"));
  }
  {
    const File file("strain.h5", concave_spec());
    set_dataset_element(file.path(), "/observables/strain/value", {9}, -infinity);
    EXPECT_EQ(concave_diffusion(file.path()),
              refusal(file.path(), "/observables/strain/value: frame 9: not finite (-inf)"));
  }
}

TEST(BadValues, MassAndDiameterMustBeFiniteAndPositive) {
  struct Case {
    const char* dataset;
    double value;
    const char* problem;
  };
  for (const Case& c :
       {Case{"mass", 0.0, "not positive (0)"}, Case{"diameter", 0.0, "not positive (0)"},
        Case{"diameter", -1.0, "not positive (-1)"}, Case{"mass", infinity, "not finite (inf)"},
        Case{"diameter", not_a_number, "not finite (nan)"}}) {
    const File file("particles.h5", concave_spec());
    set_dataset_element(file.path(), std::string("/particles/all/") + c.dataset, {3}, c.value);
    const std::string expected =
        refusal(file.path(), std::string("/particles/all/") + c.dataset + ": particle 3: " + c.problem);
    EXPECT_EQ(concave_profiles(file.path()), expected);
    EXPECT_EQ(concave_diffusion(file.path()), expected);
  }
}

TEST(BadValues, SpeciesOutsideZeroOneTwo) {
  for (const int bad : {3, -1}) {
    const File file("species.h5", concave_spec());
    set_dataset_element(file.path(), "/particles/all/species", {3}, bad);
    EXPECT_EQ(concave_profiles(file.path()),
              refusal(file.path(), fmt::format("/particles/all/species: particle 3: species {}, "
                                               "expected 0 (flowing), 1 (bottom wall) or 2 (top "
                                               "wall)",
                                               bad)));
  }
}

TEST(BadValues, NonFiniteDisplacementIsAnInputErrorNotAFitFailure) {
  const File file("displacement.h5");
  set_dataset_element(file.path(), "/particles/all/nonaffine_displacement/value", {9, 4}, not_a_number);
  EXPECT_EQ(homogeneous_diffusion(file.path()),
            refusal(file.path(),
                    "/particles/all/nonaffine_displacement/value: frame 9, particle "
                    "4: not finite (nan)"));
}

TEST(BadValues, NonFiniteAngularVelocity) {
  const File file("angular.h5", concave_spec());
  set_dataset_element(file.path(), "/particles/all/angular_velocity/value", {2, 8, 1}, infinity);
  // Refused at opening, although the analyses read it only for the snapshots.
  EXPECT_EQ(opening(file.path()), refusal(file.path(),
                                          "/particles/all/angular_velocity/value: frame 2, particle 8: not "
                                          "finite (inf)"));
}

TEST(BadValues, DeclaredSizeBeyondStorageIsRefusedBeforeAllocating) {
  for (const std::uint64_t frames : {std::uint64_t{1} << 28, std::uint64_t{1} << 31}) {
    const File file("frames.h5");
    declare_larger_dataset(file.path(), "/particles/all/position/time", {frames});
    const std::string outcome = opening(file.path());
    EXPECT_EQ(outcome.rfind(refusal(file.path(), fmt::format("/particles/all/position/time: "
                                                             "declares shape [{}] (",
                                                             frames)),
                            0),
              0u)
        << outcome;
    EXPECT_NE(outcome.find("but stores 320 bytes; the data is missing"), std::string::npos) << outcome;
  }
  {
    // N = 2^28 particles declared, 10 stored.
    const std::uint64_t N = std::uint64_t{1} << 28;
    const std::uint64_t F = homogeneous_spec().frames;
    const File file("particles.h5");
    set_integer_attribute(file.path(), "/parameters", "N", static_cast<std::int64_t>(N));
    declare_larger_dataset(file.path(), "/particles/all/diameter", {N});
    declare_larger_dataset(file.path(), "/particles/all/mass", {N});
    declare_larger_dataset(file.path(), position, {F, N, 3});
    // The opening reads the diameters first (their solid fraction against phi).
    const std::string expected = refusal(file.path(),
                                         "/particles/all/diameter: declares shape [268435456] (2.15 GB) but "
                                         "stores 80 bytes; the data is missing (truncated or never written)");
    EXPECT_EQ(opening(file.path()), expected);
    EXPECT_EQ(homogeneous_diffusion(file.path()), expected);
  }
}

TEST(BadValues, ReadsBeyondTheMemoryLimitAreRefused) {
  const File file("limit.h5");
  Trajectory trajectory(file.path());
  trajectory.set_memory_limit(500);
  EXPECT_EQ(outcome_of([&] { trajectory.frame_vectors("position", 3); }), "");
  EXPECT_EQ(outcome_of([&] { trajectory.vector_component("position", 0); }),
            refusal(file.path(), std::string(position) + ": reading it needs 3.2 kB of memory, "
                                                         "more than the limit of 500 bytes"));
}

TEST(BadValues, RunParametersOutOfRange) {
  struct Case {
    const char* name;
    double value;
    const char* problem;
  };
  for (const Case& c :
       {Case{"phi", 1.5, "phi = 1.5 is not in (0, 1)"}, Case{"phi", 0.0, "phi = 0 is not in (0, 1)"},
        Case{"phi", not_a_number, "phi = nan is not in (0, 1)"},
        Case{"shear_rate", infinity, "shear_rate = inf is not finite"},
        Case{"dt", not_a_number, "dt = nan is not finite"}, Case{"dt", 0.0, "dt = 0 is not positive"}}) {
    const File file("parameters.h5");
    set_real_attribute(file.path(), "/parameters", c.name, c.value);
    EXPECT_EQ(opening(file.path()), refusal(file.path(), std::string("/parameters attribute ") + c.problem));
  }
  for (const char* name : {"g", "wall_velocity", "wall_thickness", "flow_height", "layer_thickness"}) {
    const File file("concave_parameters.h5", concave_spec());
    set_real_attribute(file.path(), "/parameters", name, -infinity);
    EXPECT_EQ(opening(file.path()),
              refusal(file.path(), std::string("/parameters attribute ") + name + " = -inf is not finite"));
  }
}

TEST(BadValues, BoxEdgesFiniteAndPositive) {
  {
    const File file("edge_inf.h5");
    set_dataset_element(file.path(), "/particles/all/box/edges", {2}, infinity);
    EXPECT_EQ(opening(file.path()),
              refusal(file.path(), "/particles/all/box/edges: edge z = inf is not finite"));
  }
  {
    const File file("edge_zero.h5");
    set_dataset_element(file.path(), "/particles/all/box/edges", {0}, 0.0);
    EXPECT_EQ(opening(file.path()),
              refusal(file.path(), "/particles/all/box/edges: edge x = 0 is not positive"));
  }
}

TEST(BadValues, TimeAxisFiniteAndIncreasing) {
  {
    const File file("time_nan.h5");
    set_dataset_element(file.path(), "/particles/all/position/time", {17}, not_a_number);
    EXPECT_EQ(opening(file.path()),
              refusal(file.path(), "/particles/all/position/time: frame 17: not finite (nan)"));
  }
  {
    const File file("time_repeated.h5");
    set_dataset_element(file.path(), "/particles/all/position/time", {5}, 4.0);
    EXPECT_EQ(opening(file.path()), refusal(file.path(),
                                            "/particles/all/position/time: frame 5: time 4 is not after "
                                            "the time 4 of frame 4; the time axis must increase"));
  }
}
