// import-lammps on a hand-written concave-flow dump (deck of granular-sim export-lammps): species
// from the atom types, x and y unwrapped with the image flags, z as dumped, the per-layer stress
// from summed per-atom virials to a compressive-positive stress, read back with the analysis reader.
#include <gtest/gtest.h>

#include <filesystem>

#include "granular_lammps/import.hpp"
#include "granular_analysis/core/trajectory.hpp"
#include "temporary_path.hpp"

namespace {

namespace fs = std::filesystem;
const fs::path kData = GRANULAR_IMPORT_DATA;

granular_lammps::ImportLammpsOptions concave_options(const fs::path& out) {
  granular_lammps::ImportLammpsOptions o;
  o.dumps = {kData / "tiny_concave.dump"};
  o.stress = kData / "tiny_concave_stress.txt";
  o.deck = kData / "tiny_deck.lmp";
  o.layer_stress = kData / "tiny_concave_layers.txt";
  o.out_dir = out;
  return o;
}

TEST(ImportLammps, ConcaveFlowSpeciesPositionsAndLayerStress) {
  const auto out = granular_analysis::testing::temporary_path("concave");
  granular_lammps::import_lammps(concave_options(out));
  const granular_analysis::Trajectory t(out / "trajectory.h5");
  EXPECT_EQ(t.parameters().flow, "concave");
  EXPECT_EQ(t.parameters().engine, "lammps");
  EXPECT_DOUBLE_EQ(t.parameters().g, 0.001);
  EXPECT_DOUBLE_EQ(t.parameters().wall_velocity, 0.05);
  EXPECT_DOUBLE_EQ(t.parameters().layer_thickness, 2.0);
  ASSERT_EQ(t.frames(), 2u);
  ASSERT_EQ(t.particles(), 3u);

  // ids 1, 2, 3 -> particles 0, 1, 2; types 2 (bottom wall), 1 (flowing), 3 (top wall)
  const auto species = t.particle_integers("species");
  EXPECT_EQ(species, (std::vector<std::int64_t>{1, 0, 2}));
  const auto x = t.frame_vectors("position", 0);
  EXPECT_DOUBLE_EQ(x(1, 0), 2.0 + 4.0);   // ix = 1
  EXPECT_DOUBLE_EQ(x(2, 0), 3.5 - 4.0);   // ix = -1
  EXPECT_DOUBLE_EQ(x(2, 1), 3.0 + 8.0);   // iy = 2
  EXPECT_DOUBLE_EQ(x(2, 2), 3.4);         // z as dumped
  const auto v = t.frame_vectors("velocity", 0);
  EXPECT_DOUBLE_EQ(v(0, 0), -0.05);        // lab frame, no streaming shift
  EXPECT_DOUBLE_EQ(v(1, 2), 0.03);
  // non-affine displacement: running sum of f_vpa times nsample dt = 0.1
  const auto na = t.scalar_series("nonaffine_displacement");
  EXPECT_DOUBLE_EQ(na(0, 1), 0.0);
  EXPECT_NEAR(na(1, 1), 0.02 * 0.1, 1e-15);

  // layer volume Lx Ly h = 32: the first layer's sums become xx 1, yy 2, zz 3, xy 0.1, xz -0.2,
  // yz 0.3 (sign flipped: LAMMPS per-atom stress is tension positive)
  const auto layers = t.observable_layer_tensors("layer_stress_contact", 2);
  ASSERT_EQ(layers.size(), 2u);
  EXPECT_DOUBLE_EQ(layers[0][0](0, 0), 1.0);
  EXPECT_DOUBLE_EQ(layers[0][0](1, 1), 2.0);
  EXPECT_DOUBLE_EQ(layers[0][0](2, 2), 3.0);
  EXPECT_DOUBLE_EQ(layers[0][0](0, 1), 0.1);
  EXPECT_DOUBLE_EQ(layers[0][0](2, 0), -0.2);
  EXPECT_DOUBLE_EQ(layers[0][0](1, 2), 0.3);
  EXPECT_DOUBLE_EQ(layers[0][1](0, 0), 0.5);
  EXPECT_DOUBLE_EQ(layers[1][0](2, 2), 6.0);  // second frame doubles the first layer
}

TEST(ImportLammps, ConcaveFlowNeedsTheLayerStress) {
  auto o = concave_options(granular_analysis::testing::temporary_path("no_layers"));
  o.layer_stress.clear();
  EXPECT_THROW(granular_lammps::import_lammps(o), std::runtime_error);
  EXPECT_FALSE(fs::exists(o.out_dir / "trajectory.h5"));
}

}  // namespace
