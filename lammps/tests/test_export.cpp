// granular-sim export-lammps: every scene value reaches the deck or the data file, the data file
// holds the particles of the engine's own insertion, a concave scene exports its walls, and what
// LAMMPS cannot express is refused.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "granular_lammps/export.hpp"
#include "granular_sim/packing.hpp"
#include "granular_sim/run.hpp"
#include "granular_sim/scene.hpp"
#include "granular_sim/system.hpp"
#include "granular_sim/units.hpp"

namespace {

namespace fs = std::filesystem;

std::string g17(double v) { return fmt::format("{:.17g}", v); }

bool has_line(const std::string& text, const std::string& line) {
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l))
    if (l == line) return true;
  return false;
}

std::vector<std::vector<double>> section(const std::string& data, const std::string& title) {
  std::istringstream in(data);
  std::string l;
  while (std::getline(in, l) && l.rfind(title, 0) != 0) {}
  std::getline(in, l);  // blank
  std::vector<std::vector<double>> rows;
  while (std::getline(in, l) && !l.empty()) {
    std::istringstream ls(l);
    std::vector<double> row;
    double v;
    while (ls >> v) row.push_back(v);
    rows.push_back(row);
  }
  return rows;
}

// Values unlike the scene file's, so that a number taken from anywhere else would show.
const std::vector<std::string> kSet = {
    "cell.size=[7,8,9]",          "particles.phi=0.52",        "particles.phi_insert=0.15",
    "particles.seed=77",          "particles.diameter_range=[0.95,1.05]", "contact.k_n=2.0",
    "contact.kt_over_kn=0.3",     "contact.restitution=0.8",   "contact.friction=0.4",
    "neighbour.skin=0.15",        "flow.shear_rate=2e-3",      "run.dt_over_tc=0.025",
    "run.strain_compress=0.3",    "run.strain_prepare=0.4",    "run.strain_measure=0.6",
    "run.sample_every=0.1"};

TEST(LammpsExport, HomogeneousDeckCarriesEverySceneValue) {
  const auto scene = granular::load_scene(GRANULAR_SCENES "/homogeneous_shear.toml", kSet);
  const auto deck = granular_lammps::make_lammps_deck(scene);
  const std::string& d = deck.deck;

  const double gamma_n = granular::gamma_n_for(0.8, 2.0, granular::reference_m_eff);
  const double dt = 0.025 * granular::contact_time(2.0, granular::reference_m_eff, gamma_n);
  EXPECT_TRUE(has_line(d, fmt::format("pair_style      gran/hooke/history {} {} {} {} {} 1", g17(2.0), g17(0.3 * 2.0),
                                      g17(gamma_n), g17(0.5 * gamma_n), g17(0.4))))
      << d;
  EXPECT_TRUE(has_line(d, "timestep        " + g17(dt)));
  EXPECT_TRUE(has_line(d, "neighbor        " + g17(0.15) + " bin"));
  EXPECT_TRUE(has_line(d, fmt::format("fix             def all deform 1 x final 0 {} y final 0 {} z final 0 {} xz erate "
                                      "{} remap v flip yes units box", g17(7), g17(8), g17(9), g17(2e-3))));
  EXPECT_TRUE(has_line(d, fmt::format("fix             def all deform 1 xz erate {} remap v flip yes", g17(2e-3))));
  EXPECT_TRUE(has_line(d, "boundary        p p p"));
  EXPECT_TRUE(has_line(d, "# seed: 77"));
  EXPECT_TRUE(has_line(d, fmt::format("# LAMMPS input deck written by granular-sim export-lammps (granular-diffusion {})",
                                      GRANULAR_VERSION)));
  // Steps: as granular-sim counts them; the preparation rounded up to a multiple of the sample.
  const double sps = 1.0 / (2e-3 * dt);
  const auto ns = std::llround(0.1 * sps), ncomp = std::llround(0.3 * sps);
  const auto nprep = (std::llround(0.4 * sps) + ns - 1) / ns * ns, nmeas = ns * std::llround(0.6 / 0.1);
  EXPECT_TRUE(has_line(d, fmt::format("run             {}", ncomp)));
  EXPECT_TRUE(has_line(d, fmt::format("run             {}", nprep - ns)));
  EXPECT_TRUE(has_line(d, fmt::format("run             {}", nmeas)));
  EXPECT_NE(d.find(fmt::format("nsample={};ncompress={};nprepare={};nmeasure={}", ns, ncomp, nprep, nmeas)),
            std::string::npos);
  // The resolved scene is recorded line by line.
  EXPECT_TRUE(has_line(d, "#scene| seed = 77"));
  EXPECT_TRUE(has_line(d, "#scene| size = [ 7, 8, 9 ]"));

  // Data file: the particles of granular-sim's insertion (phi, phi_insert, seed, diameters).
  granular::System s;
  granular::insert_random(s, {scene.cell_size, 0.52, 0.15, {0.95, 1.05}, 77});
  ASSERT_EQ(deck.particles, static_cast<std::int64_t>(s.p.n));
  const auto atoms = section(deck.data, "Atoms");
  const auto vel = section(deck.data, "Velocities");
  ASSERT_EQ(atoms.size(), s.p.n);
  ASSERT_EQ(vel.size(), s.p.n);
  // the enlarged insertion cell, cell.size * (phi/phi_insert)^(1/3)
  EXPECT_NEAR(s.cell.L[0], 7.0 * std::cbrt(0.52 / 0.15), 1e-12);
  EXPECT_NE(deck.data.find(fmt::format("0 {} xlo xhi", g17(s.cell.L[0]))), std::string::npos);
  EXPECT_NE(deck.data.find(fmt::format("0 {} ylo yhi", g17(s.cell.L[1]))), std::string::npos);
  EXPECT_NE(deck.data.find(fmt::format("0 {} zlo zhi", g17(s.cell.L[2]))), std::string::npos);
  double solid = 0.0;
  for (std::size_t i = 0; i < s.p.n; ++i) {
    ASSERT_EQ(atoms[i].size(), 10u);
    EXPECT_DOUBLE_EQ(atoms[i][2], 2.0 * s.p.radius[i]);
    EXPECT_DOUBLE_EQ(atoms[i][3], 6.0 / std::numbers::pi);  // mass d^3
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(atoms[i][4 + k], s.p.x[3 * i + k]);
    EXPECT_DOUBLE_EQ(vel[i][1], 2e-3 * s.p.x[3 * i + 2]);  // LAMMPS streaming profile gdot (z - zlo)
    solid += std::numbers::pi / 6.0 * std::pow(atoms[i][2], 3);
  }
  EXPECT_NEAR(solid / (7.0 * 8.0 * 9.0), 0.52, 0.52 * 3e-3);
}

TEST(LammpsExport, ConcaveDeckHasWallsBodyForceAndLayers) {
  const auto out = fs::path(GRANULAR_TEST_OUT) / "lammps_export_homogeneous";
  const auto hom = granular::load_scene(
      GRANULAR_SCENES "/homogeneous_shear.toml",
      {"cell.size=[6,6,12]", "run.strain_compress=0.2", "run.strain_prepare=0.1", "run.strain_measure=0.1",
       "run.sample_every=0.05"});
  granular::run_scene(hom, {out, false, true});
  const auto scene = granular::load_scene(
      GRANULAR_SCENES "/concave_flow.toml",
      {"cell.size=[6,6,12]", "flow.g=3e-6", "flow.wall_thickness=1.5", "flow.layer_thickness=2",
       "initial.from=" + (out / "trajectory.h5").string(), "run.strain_prepare=0.2", "run.strain_measure=0.3"});
  const auto deck = granular_lammps::make_lammps_deck(scene);
  const std::string& d = deck.deck;
  const double V = 0.5 * 1e-3 * 9.0;
  EXPECT_TRUE(has_line(d, "boundary        p p f"));
  EXPECT_TRUE(has_line(d, "fix             integ flow nve/sphere"));
  EXPECT_TRUE(has_line(d, "fix             mbot wbot move linear " + g17(-V) + " 0 0"));
  EXPECT_TRUE(has_line(d, "fix             mtop wtop move linear " + g17(V) + " 0 0"));
  EXPECT_TRUE(has_line(d, fmt::format("variable        fz atom mass*{}*(2*(z>{})-1)", g17(3e-6), g17(6))));
  EXPECT_TRUE(has_line(d, fmt::format("compute         slab all chunk/atom bin/1d z 0.0 {} units box nchunk once", g17(2))));
  EXPECT_NE(d.find(fmt::format(";g={};wall_velocity={};wall_thickness={};flow_height={};layer_thickness={};layers=6",
                               g17(3e-6), g17(V), g17(1.5), g17(9), g17(2))),
            std::string::npos);
  EXPECT_EQ(d.find("fix             def"), std::string::npos);  // no Lees-Edwards deformation
  // Walls by position, at -V / +V without rotation; flowing particles keep their state.
  const auto atoms = section(deck.data, "Atoms");
  const auto vel = section(deck.data, "Velocities");
  std::size_t count[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < atoms.size(); ++i) {
    const int type = static_cast<int>(atoms[i][1]);
    const double z = atoms[i][6];
    ++count[type];
    EXPECT_EQ(type, z < 1.5 ? 2 : (z >= 10.5 ? 3 : 1));
    if (type != 1) {
      EXPECT_EQ(vel[i][1], type == 2 ? -V : V);
      for (int k = 2; k < 7; ++k) EXPECT_EQ(vel[i][k], 0.0);
    }
  }
  EXPECT_GT(count[1], 0u);
  EXPECT_GT(count[2], 0u);
  EXPECT_GT(count[3], 0u);
}

TEST(LammpsExport, RefusesWhatLammpsCannotExpress) {
  const auto exact = granular::load_scene(GRANULAR_SCENES "/homogeneous_shear.toml", {"contact.damping=exact"});
  EXPECT_THROW(granular_lammps::make_lammps_deck(exact), granular::SceneError);
  const auto concave = granular::load_scene(GRANULAR_SCENES "/concave_flow.toml", {});
  EXPECT_THROW(granular_lammps::make_lammps_deck(concave), granular::SceneError);
}

}  // namespace
